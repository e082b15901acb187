// What the subcommands report, built in one place: the JSON blocks (and
// their text forms) of transforms, search results, retrieval quality,
// threshold groups, an alignment, a comparison and a distance field; the
// whole reports of `index`, `search` (with its --out folder) and `matrix`
// (with its CSV and heat map); compare's --out folder; the "sdf: 10%"
// progress lines and the defects logged; the steady clock of the timings.
// The numbers are the modules' (read from their tables and getters); these
// only arrange them. What props and sdf need is defined in SharedReports.cxx
// (in the executable), the rest in ModuleReports.cxx (the command module,
// CommandModule.h).
#ifndef SharedReports_h
#define SharedReports_h

#include "ShapeSimApp.h"

#include <chrono>
#include <future>
#include <memory>
#include <string>
#include <vector>

class vtkIntArray;
class vtkMatrix4x4;
class vtkObject;
class vtkShapeSimCanonicalPose;
class vtkShapeSimCollectionDescriber;
class vtkShapeSimIndexSearch;
class vtkShapeSimPoseAlignment;
class vtkShapeSimShapeComparison;
class vtkShapeSimShardedIndex;
class vtkShapeSimSignedDistanceField;
class vtkStringArray;
class vtkTable;

namespace shapesim
{
struct DescribedCollection;
struct MatrixOptions;
struct SearchOptions;
struct LoadedSurface;

using Clock = std::chrono::steady_clock;
inline double SecondsSince(Clock::time_point start)
{
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The lines of `text` (no trailing empty line).
std::vector<std::string> Lines(const std::string& text);
// The values of a string array as a JSON array.
nlohmann::json StringsJson(vtkStringArray* values);
// Log(prefix + value) for each value of `values` (none when null).
void LogValues(const CommonOptions& options, const std::string& prefix, vtkStringArray* values);

// Log("FILE: KIND xCOUNT: ACTION") for each defect the validator found (and
// repaired) in a loaded surface.
void LogDefects(const CommonOptions& options, const LoadedSurface& loaded);

// A 4x4 matrix as 16 numbers, row-major (align, compare, sdf --canonical).
nlohmann::json RowMajorJson(vtkMatrix4x4* matrix);

// "ranks" (the job's processes) and "threads_per_rank" into `timings`.
void AddParallelTimings(nlohmann::json& timings);

// One object per row of vtkShapeSimIndexSearch's output (file, rank, nve,
// nve_ab, nve_ba, symmetric_difference, scale, reflected, transform rows).
nlohmann::json SearchResultsJson(vtkTable* results);

// What `search` reports (rank 0) of an updated search of the query
// described by `query` (ShareEachFile, KeepSurfaces): the search's notes
// logged ("note: ..."); with --out its files written into a new folder,
// returned uncommitted in `folder` (WriteSearchFolder); and the text to
// print: with --json the report (query, index, shards when several,
// entries, k, resolution, allow_reflection, the results, the query's
// validation notes when any, `timings` with ms_per_entry and the total since
// `start`), else the result lines (SearchResultsText).
std::string SearchReport(const SearchOptions& options,
  vtkShapeSimIndexSearch* search,
  vtkShapeSimCollectionDescriber* query,
  nlohmann::json timings,
  Clock::time_point start,
  std::unique_ptr<OutputFolder>& folder);

// results.csv of `search --out`, from SearchResultsJson's list.
std::string SearchResultsCsv(const nlohmann::json& results);
// The text lines of `search`: "  1      0.123  path".
std::string SearchResultsText(const nlohmann::json& results);

// {file, error} of each row of a describer's status table (rows in the order
// of `files`) whose file was not described (vtkShapeSimCollectionDescriber).
nlohmann::json SkippedFilesJson(vtkTable* status, vtkStringArray* files);

// A score table (vtkShapeSimScoreMatrix's output) as rows of numbers.
nlohmann::json ScoreRowsJson(vtkTable* scores);

// What `matrix` reports (rank 0) of the score table `scores` of `shapes`:
// the CSV (-o) and the heat map (--png, else beside the CSV) staged into
// `output`, and the text to print: with --json the report (shapes,
// resolution, bins, allow_reflection, files, skipped, the scores unless in
// the CSV, groups, retrieval, `timings` with the total since `start`), else
// the retrieval summary and the CSV's name.
std::string MatrixReport(const MatrixOptions& options,
  vtkTable* scores,
  const DescribedCollection& shapes,
  nlohmann::json timings,
  Clock::time_point start,
  OutputFiles& output);

// The "groups" block of `matrix --group`: the groups of files whose scores
// are at most `threshold` (single linkage, vtkShapeSimShapeGrouping) as
// threshold, count and members (files); each file's group into `groups`.
nlohmann::json GroupsJson(vtkTable* scores,
  vtkStringArray* files,
  double threshold,
  vtkIntArray* groups);

// The "retrieval" block of `matrix --labels`: the leave-one-out retrieval
// quality of the scores with the class `labels` of `files` (and, unless
// empty, a query seeing only candidates of other `sources`;
// vtkShapeSimRetrievalMetrics), and the summary lines printed without --json.
nlohmann::json RetrievalJson(vtkTable* scores,
  vtkStringArray* files,
  vtkStringArray* labels,
  vtkStringArray* sources,
  const std::string& labelBy,
  const std::string& unseenBy);
std::string RetrievalSummary(const nlohmann::json& retrieval);

// `index`'s report of an update of the index named `output` (closed; its
// shards' names still known) from the shared change table (columns change,
// error, describe_seconds; rows in the order of `files`): index, shards
// (when several), resolution, bins, format_version, the files added,
// updated, unchanged and skipped ({file, error}), `entries`, the shards'
// bytes on disk and timings (total since `start`, `validateSeconds` of every
// process, the describing seconds of the described files, per shape,
// ranks); and its text line "OUTPUT: 6 shapes in 3 shards (6 added, 0
// updated, 0 unchanged, 0 skipped)".
nlohmann::json IndexReportJson(vtkShapeSimShardedIndex* index,
  const std::string& output,
  vtkTable* changes,
  const std::vector<std::string>& files,
  long long entries,
  double validateSeconds,
  Clock::time_point start);
std::string IndexReportText(const nlohmann::json& report);

// `align`'s report (without the file names and time), and its text form.
nlohmann::json AlignmentJson(vtkShapeSimPoseAlignment* align);
std::string AlignmentText(vtkShapeSimPoseAlignment* align,
  const std::string& moving,
  const std::string& fixed);

// `value` with `digits` digits after the point ("0.123").
std::string FixedText(double value, int digits);

// `compare`'s report of the comparison of files `a` and `b`: the numbers
// (nve, halves, pose, grid, warnings) and the settings (resolution, bins,
// backend; with zbuffer the OpenGL asked for and the propagation); and its
// text line "NVE 0.123456  (A->B ..., B->A ...)  symmetric difference ...".
nlohmann::json ComparisonJson(vtkShapeSimShapeComparison* comparison,
  const std::string& a,
  const std::string& b);
std::string ComparisonText(vtkShapeSimShapeComparison* comparison);

// The folder of `compare --out`, which appears whole or not at all. The
// constructor checks that `directory` can be written or replaced
// (CheckReplaceableOutputFolder). When nothing else will make OpenGL calls
// (`preloadDriver`: the exact backend), PreloadDriver loads the pictures'
// OpenGL driver (`gl`; Mesa's llvmpipe: 0.07-0.09 s) on a worker while the
// shapes are compared; call it once they are read: the driver's dlopen holds
// the dynamic loader's lock, which the reading threads' first allocations
// (TBB's dlopen of its allocator) wait for (reading took 0.09-0.11 s instead
// of 0.03-0.04). Write checks again and writes, from an updated
// comparison with deviation maps, A_aligned.vtp, B.vtp and fields.vti
// (encoded on a worker thread while histograms.png and compare.png render
// here), histograms.csv and report.json (`report`, with the list of files)
// into a temporary folder; a failure is that of the first file in this
// order. It adds "pictures", "encode_files" and "write_outputs" to
// `timings`. Commit renames the folder into place.
class ComparisonFolder
{
public:
  ComparisonFolder(const std::string& directory, const std::string& gl, bool preloadDriver);
  void PreloadDriver();
  void Write(vtkShapeSimShapeComparison* comparison,
    const nlohmann::json& report,
    nlohmann::json& timings);
  void Commit();

private:
  std::string Directory;
  std::string GL;
  bool Preload = false;
  std::future<void> DriverLoaded;
  std::unique_ptr<OutputFolder> Folder;
};

// `sdf`'s report of the field of `mesh` written to `output` (dims, spacing,
// origin, range, resolution, backend; with the z-buffer backend the OpenGL
// used and the render counts; "canonical": the matrix and scale of `pose`,
// null without one; `timings`), and its log line "sdf: OUTPUT: 24 x 24 x 24
// points, exact backend, 0.012 s".
nlohmann::json DistanceFieldJson(vtkShapeSimSignedDistanceField* field,
  vtkShapeSimCanonicalPose* pose,
  const std::string& mesh,
  const std::string& output,
  const nlohmann::json& timings);
std::string DistanceFieldSummary(vtkShapeSimSignedDistanceField* field, const std::string& output);

// Log lines "PREFIX10%" ... "PREFIX100%" on stderr (not with --quiet) as
// `algorithm`'s ProgressEvent passes each tenth, while this lives (none
// unless `enabled`).
class TenthsLog
{
public:
  TenthsLog(const CommonOptions& options,
    vtkObject* algorithm,
    std::string prefix,
    bool enabled = true);
  ~TenthsLog();
  TenthsLog(const TenthsLog&) = delete;
  TenthsLog& operator=(const TenthsLog&) = delete;

private:
  void OnProgress(vtkObject*, unsigned long, void* data);
  const CommonOptions& Options;
  vtkObject* Algorithm;
  std::string Prefix;
  unsigned long Tag = 0;
  int NextTenth = 1;
};
}

#endif
