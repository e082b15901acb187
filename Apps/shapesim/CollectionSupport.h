// What `index`, `search` and `matrix` share: expanding INPUTS (files, or
// folders searched for meshes), running the collection describer with
// progress bars and logs on stderr, and turning an algorithm's failure into
// the exit code. Describing, scoring, searching and the index's shards are
// Modules/Collections' (vtkShapeSimCollectionDescriber,
// vtkShapeSimScoreMatrix, vtkShapeSimIndexSearch, vtkShapeSimShardedIndex).
#ifndef CollectionSupport_h
#define CollectionSupport_h

#include "LoadValidatedSurface.h"
#include "ShapeSimApp.h"

#include "vtkAlgorithm.h"
#include "vtkNew.h"
#include "vtkShapeSimCollectionDescriber.h"
#include "vtkShapeSimDescriptorMatcher.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkSmartPointer.h"
#include "vtkStringArray.h"
#include "vtkTable.h"
#include "vtkWeakPointer.h"

#include <chrono>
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

// A describer (vtkShapeSimCollectionDescriber) for `files` on the lattice
// `resolution` x `bins`: the subcommand's validator settings, and the job's
// processes (mpi::Controller).
void ConfigureDescriber(vtkShapeSimCollectionDescriber* describer,
  const std::vector<std::string>& files,
  int resolution,
  int bins,
  bool skipBad);

// The same for files as a vtkStringArray.
void ConfigureDescriber(vtkShapeSimCollectionDescriber* describer,
  vtkStringArray* files,
  int resolution,
  int bins,
  bool skipBad);

// The pose search options of `matrix`: what the descriptor matcher is told,
// the numbers' defaults a default-constructed vtkShapeSimDescriptorMatcher's
// (so that matrix and search agree).
struct MatcherOptions
{
  bool AllowReflection = false;
  std::string Refine = "rigid";
  std::string PoseCriterion = "dv";
  double SymmetryTolerance = 0.0;
  double SweepStep = 0.0;
};
void AddMatcherOptions(CLI::App* sub, MatcherOptions& options);
void ConfigureMatcher(vtkShapeSimDescriptorMatcher* matcher, const MatcherOptions& options);

// Runs a describer with a "validating" and a `describing` progress bar;
// once every process's files are validated, "skipped: <file>: <defect>" for
// each bad one and "validated N files in S s (K skipped)" on stderr; after
// describing, "skipped: ..." for the files the descriptor refused (of every
// process, or with `onlyMine` of this process). A failure throws as
// RunAlgorithm, the same on every process.
void RunDescriber(const CommonOptions& options,
  vtkShapeSimCollectionDescriber* describer,
  const char* describing,
  bool onlyMine = false);

// The input positions of the rows of a describer's status table with this
// status.
std::vector<size_t> FilesWithStatus(vtkTable* status, int which);

// Updates a collection algorithm: UpdateOrThrow, the message naming the
// file at fault.
void RunAlgorithm(vtkAlgorithm* algorithm);

// A 4x4 row-major matrix as JSON rows.
nlohmann::json MatrixJson(const double m[16]);
}

#endif
