// What `index`, `search` and `matrix` share: expanding INPUTS (files, or
// folders searched for meshes), turning one mesh into its descriptor at the
// collection's resolution, scoring descriptors in parallel, and a progress
// bar on stderr.
#ifndef CollectionSupport_h
#define CollectionSupport_h

#include "LoadValidatedSurface.h"
#include "ShapeSimApp.h"

#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkShapeSimCollectionValidator.h"
#include "vtkShapeSimDescriptorMatcher.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimShapeDescriptor.h"
#include "vtkSmartPointer.h"

#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace shapesim
{
constexpr int DefaultCollectionResolution = 32;

using Clock = std::chrono::steady_clock;
inline double SecondsSince(Clock::time_point start)
{
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// A progress bar on stderr: redrawn in place on a terminal, one line per
// tenth otherwise (batch logs); silent with --quiet, and on MPI ranks other
// than 0 (rank 0 shows its own share).
class ProgressBar
{
public:
  ProgressBar(const CommonOptions& options, std::string what, size_t total);
  void Step(const std::string& item = std::string());
  void Done();

private:
  bool Enabled;
  bool Terminal;
  std::string What;
  size_t Total;
  size_t Count = 0;
  int LastTenth = -1;
  Clock::time_point Start = Clock::now();
};

// Mesh files named by INPUTS: a file as given; a folder, its mesh files
// (by extension), recursively, sorted. A missing path is an InputError.
std::vector<std::string> ExpandInputs(const std::vector<std::string>& inputs);

// The absolute, normalised path that identifies a file in an index.
std::string CanonicalKey(const std::string& path);

struct Described
{
  std::string Path;
  vtkSmartPointer<vtkPolyData> Surface; // as loaded and validated
  vtkSmartPointer<vtkImageData> Descriptor;
  std::shared_ptr<const vtkShapeSimDescriptorMatcher::Shape> Shape;
  std::vector<std::string> Notes; // repairs made while loading
};

// Loads, validates and describes one mesh. Defects throw InputError naming
// the file; an impossible lattice too.
Described DescribeMesh(const std::string& path, int resolution, int bins);

// The files of a collection, read and validated before any is described
// (vtkShapeSimCollectionValidator, with the subcommand's validator settings):
// a bad file stops the command in the seconds validation takes. Each rank
// validates `mine` (input positions, ascending: the files it will describe);
// a bad file on any rank fails every rank with the first bad file in input
// order (mpi::Collectively), said once. With skipBad nothing fails for a bad
// file: every rank learns every rank's bad files (Skipped, in input order,
// each logged once on stderr as "skipped: <file>: <defect>").
struct ValidatedFiles
{
  struct SkippedFile
  {
    size_t Position = 0;
    std::string File;
    std::string Error; // "<file>: <defect>"
  };
  vtkSmartPointer<vtkShapeSimCollectionValidator> Validator; // this rank's files
  std::map<size_t, vtkIdType> Local;                         // input position -> file of Validator
  std::vector<SkippedFile> Skipped;                          // every rank's
  double Seconds = 0.0;                                      // this rank's validation

  bool IsSkipped(size_t position) const;
  // Skipped as [{"file": ..., "error": ...}] (index's and matrix's JSON).
  nlohmann::json SkippedJson() const;
};
ValidatedFiles ValidateFiles(const CommonOptions& options,
  const std::vector<std::string>& files,
  const std::vector<size_t>& mine,
  bool skipBad);

// Describes the validated file at input position `position` (one of this
// rank's), then drops its kept surface. Throws like DescribeMesh.
Described DescribeValidated(ValidatedFiles& validated, size_t position, int resolution, int bins);

// The same, called by every rank of an MPI job together: each rank computes
// the z layers of its piece and the pieces are joined on every rank, so all
// hold the descriptor one process computes, byte for byte, in about 1/P of
// its distance work. A failure on any rank is every rank's (Collectively).
// Without MPI (one rank) it is DescribeMesh.
Described DescribeMeshOnAllRanks(const std::string& path, int resolution, int bins);

// All-pairs scores, rows = queries; entry (i, j) = Compare(rows[i], cols[j]),
// computed in parallel.
std::vector<vtkShapeSimDescriptorMatcher::Result> ScoreAll(
  const vtkShapeSimDescriptorMatcher* matcher,
  const std::vector<std::shared_ptr<const vtkShapeSimDescriptorMatcher::Shape>>& rows,
  const std::vector<std::shared_ptr<const vtkShapeSimDescriptorMatcher::Shape>>& columns,
  ProgressBar* progress = nullptr);

// Sharded indexes. `-o bones.db --shards S` writes S SQLite files
// bones-1-of-S.db ... bones-S-of-S.db (no bones.db); an entry goes to shard
// ShardOfKey(key, S), a stable hash of its key, so a file always lands in the
// same shard and incremental runs find it there.
std::string ShardPath(const std::string& index, int shard, int count); // shard 0-based
int ShardOfKey(const std::string& key, int count);                     // 0-based
// The shard count of an existing set named `index` (its files
// stem-i-of-S.ext); 0 when there is none. An incomplete set, or two counts,
// is an InputError naming the missing file.
int FindShardCount(const std::string& index);
// The index files named by --index arguments: a name with no file but a
// shard set, its shards in order; anything else as given.
std::vector<std::string> ExpandIndexFiles(const std::vector<std::string>& given);

// A 4x4 row-major matrix as JSON rows.
nlohmann::json MatrixJson(const double m[16]);
}

#endif
