// What `index`, `search` and `matrix` share: their options, expanding INPUTS
// (files, or folders searched for meshes), running the collection describer
// with progress bars and logs on stderr (DescribeCollection: the shapes of
// `matrix` read, labelled and described), calls of a sharded index on every
// process, the pictures (heat map, search's contact sheet) and turning an
// algorithm's failure into the exit code. Describing, scoring, searching and
// the index's shards are Modules/Collections' (vtkShapeSimCollectionDescriber,
// vtkShapeSimScoreMatrix, vtkShapeSimIndexSearch, vtkShapeSimShardedIndex).
#ifndef CollectionSupport_h
#define CollectionSupport_h

#include "LoadValidatedSurface.h"
#include "ShapeSimApp.h"
#include "SharedReports.h"

#include "vtkAlgorithm.h"
#include "vtkIdList.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkNew.h"
#include "vtkShapeSimCollectionDescriber.h"
#include "vtkShapeSimDescriptorMatcher.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkSmartPointer.h"
#include "vtkStringArray.h"
#include "vtkTable.h"
#include "vtkWeakPointer.h"

class vtkIntArray;
class vtkPolyData;
class vtkShapeSimShardedIndex;

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace shapesim
{
constexpr int DefaultCollectionResolution = 32;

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

// The shapes `matrix` scores: INPUTS (files, or folders searched for meshes)
// or the entries of the index `Index`, their labels (the `LabelBy` and,
// given, `UnseenBy` columns of the label CSV `Labels`) and the lattice.
struct CollectionOptions
{
  std::vector<std::string> Inputs;
  std::string Index, Labels, LabelBy = "class", UnseenBy;
  int Resolution = DefaultCollectionResolution;
  int Bins = 200;
  bool SkipBad = false;
};

// `matrix`'s options: the shapes, the matcher, -o (the CSV file), --png (the
// heat map: default beside the CSV, "none" for none) and --group (the
// threshold; negative: no groups).
struct MatrixOptions
{
  CommonOptions Common;
  CollectionOptions Shapes;
  MatcherOptions Matcher;
  std::string Output, Picture;
  double Group = -1.0;
};

// `search`'s options: the query, the index files (or shard sets by name),
// --out, -k, --resolution (the index's required), --exhaustive,
// --shortlist and the matcher.
struct SearchOptions
{
  CommonOptions Common;
  std::string Query, OutputDirectory;
  std::vector<std::string> Indexes; // index files, or shard sets by name
  int K = 10, Resolution = 0, Shortlist = 0;
  bool Exhaustive = false;
  MatcherOptions Matcher;
};

// Those shapes, each described once: the files in input order, their labels
// (empty without a label CSV), descriptors (one block per file) and lattice
// resolution; with SkipBad the files that cannot be used are left out of
// every column and listed in Skipped ({file, error}).
struct DescribedCollection
{
  vtkNew<vtkStringArray> Files, Labels, Sources;
  vtkNew<vtkMultiBlockDataSet> Descriptors;
  int Resolution = 0;
  nlohmann::json Skipped = nlohmann::json::array();
  double ValidateSeconds = 0.0; // this process's
};

// Reads and describes them (an index's descriptors are not described
// again), on every process, each step in a collective so that no process
// fails alone: fewer than two shapes is a UsageError; a file without a label
// is an InputError, except with SkipBad one left out as invalid. Progress and
// skipped files are logged as RunDescriber does.
void DescribeCollection(const CommonOptions& common,
  const CollectionOptions& options,
  DescribedCollection& shapes);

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

// The `by` labels of `files` from the label CSV `csv`
// (vtkShapeSimCollectionLabels). A file without one is an InputError, or,
// given `unlabelled`, its position appended there.
void ReadLabels(const std::string& csv,
  const std::string& by,
  vtkStringArray* files,
  vtkStringArray* labels,
  vtkIdList* unlabelled);

// Keeps the values of `column` at the positions `kept` (in that order); an
// empty column stays empty.
void KeepValues(vtkStringArray* column, vtkIdList* kept);

// The entries of the index `path` (every shard, vtkShapeSimShardedIndex):
// their keys into `files`, their descriptors into `descriptors` (one block
// each); returns the index's resolution. A failure throws as ThrowFailure.
int ReadIndexEntries(const std::string& path,
  vtkStringArray* files,
  vtkMultiBlockDataSet* descriptors);

// For a describer of the files of `changes` (vtkShapeSimShardedIndex::
// FindChanges): this process owns the files it adds or updates (the files of
// its shards), no process the others (-1).
void OwnersOfChanges(vtkTable* changes, vtkIntArray* owners);
// Adds the column describe_seconds to `changes`: the describer's time of
// each file this process described (its `status` table), else 0.
void AddDescribeSeconds(vtkTable* changes, vtkTable* status);

// The heat map of a score table as PNG bytes (vtkShapeSimMatrixHeatMap):
// rows and columns named by the folder and stem of `files`, the `groups` and
// class `labels` unless empty, `title` above; `path` names it in errors.
std::string HeatMapPng(vtkTable* scores,
  vtkStringArray* files,
  vtkIntArray* groups,
  vtkStringArray* labels,
  const std::string& title,
  const std::string& path);

// Calls of a sharded index made by every process in a collective
// (mpi::Collectively): a call that returns false on any process throws on
// all, the index's error as ThrowFailure, with `atFile` the one of the
// lowest failing file (GetFailedFile) of any process.
class CollectiveIndexCalls
{
public:
  explicit CollectiveIndexCalls(vtkShapeSimShardedIndex* index);
  void operator()(const std::function<bool()>& call, bool atFile = false) const;

private:
  vtkShapeSimShardedIndex* Index;
  vtkNew<vtkShapeSimErrorObserver> Errors;
};

// The files of `search --out` written into a new OutputFolder `directory`,
// returned uncommitted: results.csv (the report's results), results.png
// (vtkShapeSimContactSheet::SetSearchResults: the query's `querySurface` and
// each of `results` in the query's frame, titled with the index `index`; the
// results that cannot be drawn are logged, "results.png: left out FILE:
// DEFECT", and named in the report's "picture_missing") and results.json
// (`report`). A sheet that cannot be drawn is an InternalError.
std::unique_ptr<OutputFolder> WriteSearchFolder(const CommonOptions& options,
  const std::string& directory,
  vtkPolyData* querySurface,
  vtkTable* results,
  const std::string& index,
  nlohmann::json& report);

// The files of an open index's shards, in shard order.
std::vector<std::string> ShardFileNames(vtkShapeSimShardedIndex* index);

// A 4x4 row-major matrix as JSON rows.
nlohmann::json MatrixJson(const double m[16]);
}

#endif
