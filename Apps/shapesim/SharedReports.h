// What several subcommands report, built in one place: the JSON blocks (and
// their text forms) of transforms, search results, retrieval quality,
// threshold groups, index changes, an alignment, a comparison and a distance
// field; the "sdf: 10%" progress lines; the steady clock of the timings. The
// numbers are the modules' (read from their tables and getters); these only
// arrange them.
#ifndef SharedReports_h
#define SharedReports_h

#include "ShapeSimApp.h"

#include <chrono>
#include <string>
#include <vector>

class vtkMatrix4x4;
class vtkObject;
class vtkShapeSimPoseAlignment;
class vtkShapeSimRetrievalMetrics;
class vtkShapeSimShapeComparison;
class vtkShapeSimShapeGrouping;
class vtkShapeSimSignedDistanceField;
class vtkStringArray;
class vtkTable;

namespace shapesim
{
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

// A 4x4 matrix as 16 numbers, row-major (align, compare, sdf --canonical).
nlohmann::json RowMajorJson(vtkMatrix4x4* matrix);

// "ranks" (the job's processes) and "threads_per_rank" into `timings`.
void AddParallelTimings(nlohmann::json& timings);

// One object per row of vtkShapeSimIndexSearch's output (file, rank, nve,
// nve_ab, nve_ba, symmetric_difference, scale, reflected, transform rows).
nlohmann::json SearchResultsJson(vtkTable* results);
// results.csv of `search --out`, from SearchResultsJson's list.
std::string SearchResultsCsv(const nlohmann::json& results);
// The text lines of `search`: "  1      0.123  path".
std::string SearchResultsText(const nlohmann::json& results);

// {file, error} of each row of a describer's status table (rows in the order
// of `files`) whose file was not described (vtkShapeSimCollectionDescriber).
nlohmann::json SkippedFilesJson(vtkTable* status, vtkStringArray* files);

// A score table (vtkShapeSimScoreMatrix's output) as rows of numbers.
nlohmann::json ScoreRowsJson(vtkTable* scores);

// The "groups" block of `matrix --group`: threshold, count, members (files).
nlohmann::json GroupsJson(vtkShapeSimShapeGrouping* grouping,
  vtkStringArray* files,
  double threshold);

// The "retrieval" block of `matrix --labels` from computed metrics, and the
// summary lines printed without --json.
nlohmann::json RetrievalJson(vtkShapeSimRetrievalMetrics* metrics,
  vtkStringArray* files,
  vtkStringArray* labels,
  const std::string& labelBy,
  const std::string& unseenBy);
std::string RetrievalSummary(const nlohmann::json& retrieval);

// `index`'s lists of files from the shared change table (column change,
// error, describe_seconds; rows in the order of `files`): added, updated,
// unchanged, skipped ({file, error}); `describeSeconds` the sum over the
// described ones.
nlohmann::json IndexChangesJson(vtkTable* changes,
  const std::vector<std::string>& files,
  double& describeSeconds);

// `align`'s report (without the file names and time), and its text form.
nlohmann::json AlignmentJson(vtkShapeSimPoseAlignment* align);
std::string AlignmentText(vtkShapeSimPoseAlignment* align,
  const std::string& moving,
  const std::string& fixed);

// `compare`'s numbers of the comparison (nve, halves, pose, grid, warnings).
nlohmann::json ComparisonJson(vtkShapeSimShapeComparison* comparison);

// `sdf`'s description of the field written (dims, spacing, origin, range,
// the render counts of the z-buffer backend).
nlohmann::json DistanceFieldJson(vtkShapeSimSignedDistanceField* field, bool zbuffer);

// Log lines "PREFIX10%" ... "PREFIX100%" on stderr (not with --quiet) as
// `algorithm`'s ProgressEvent passes each tenth, while this lives.
class TenthsLog
{
public:
  TenthsLog(const CommonOptions& options, vtkObject* algorithm, std::string prefix);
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
