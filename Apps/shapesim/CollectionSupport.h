// What `index`, `search` and `matrix` share: expanding INPUTS (files, or
// folders searched for meshes), turning one mesh into its descriptor at the
// collection's resolution, and a progress bar on stderr. Scoring, searching
// and the index's shards are Modules/Collections' (vtkShapeSimScoreMatrix,
// vtkShapeSimIndexSearch, vtkShapeSimShardedIndex).
#ifndef CollectionSupport_h
#define CollectionSupport_h

#include "LoadValidatedSurface.h"
#include "ShapeSimApp.h"

#include "vtkAlgorithm.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkShapeSimCollectionValidator.h"
#include "vtkShapeSimDescriptorMatcher.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimShapeDescriptor.h"
#include "vtkSmartPointer.h"
#include "vtkWeakPointer.h"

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
  // Follows the ProgressEvent of `algorithm` (a fraction of Total), until
  // either goes away.
  void Follow(vtkObject* algorithm);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

private:
  void OnProgress(vtkObject*, unsigned long, void* data);
  vtkWeakPointer<vtkObject> Followed;
  unsigned long FollowTag = 0;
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

// Updates a collection algorithm: its error (vtkErrorMacro + error code)
// thrown as InputError (BadInput) or InternalError, with its message.
void RunAlgorithm(vtkAlgorithm* algorithm);

// A 4x4 row-major matrix as JSON rows.
nlohmann::json MatrixJson(const double m[16]);
}

#endif
