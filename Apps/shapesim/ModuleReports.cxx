// The SharedReports.h functions only the commands of the command module use
// (CommandModule.h): search results, retrieval, groups, the whole reports of
// index, search and matrix, alignment, comparison and compare's --out folder.
// Built into that module, so shapesim's own commands (props, sdf) do not load
// the collections, rendering and MPI these need.
#include "CollectionSupport.h"
#include "MpiSupport.h"
#include "SharedReports.h"

#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkIdList.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkMatrix4x4.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"
#include "vtkShapeSimDeviationView.h"
#include "vtkShapeSimHistogramChart.h"
#include "vtkShapeSimIndexSearch.h"
#include "vtkShapeSimPoseAlignment.h"
#include "vtkShapeSimRenderWindowFactory.h"
#include "vtkShapeSimRetrievalMetrics.h"
#include "vtkShapeSimShapeComparison.h"
#include "vtkShapeSimShapeGrouping.h"
#include "vtkShapeSimShapeIndex.h"
#include "vtkShapeSimShardedIndex.h"
#include "vtkShapeSimSignedDistanceField.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

#include <array>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <utility>

namespace shapesim
{
void AddParallelTimings(nlohmann::json& timings)
{
  timings["ranks"] = mpi::Size();
  timings["threads_per_rank"] = vtkSMPTools::GetEstimatedNumberOfThreads();
}

//------------------------------------------------------------------------------
nlohmann::json SearchResultsJson(vtkTable* results)
{
  auto* paths = vtkStringArray::SafeDownCast(results->GetColumnByName("path"));
  auto* transforms = vtkDataArray::SafeDownCast(results->GetColumnByName("transform"));
  const auto value = [results](const char* name, vtkIdType row)
  { return vtkDataArray::SafeDownCast(results->GetColumnByName(name))->GetTuple1(row); };
  nlohmann::json list = nlohmann::json::array();
  for (vtkIdType r = 0; r < results->GetNumberOfRows(); ++r)
  {
    list.push_back({ { "file", paths->GetValue(r) },
      { "nve", value("nve", r) },
      { "nve_ab", value("nve_ab", r) },
      { "nve_ba", value("nve_ba", r) },
      { "rank", r + 1 },
      { "symmetric_difference", value("symmetric_difference", r) },
      { "scale", value("scale", r) },
      { "reflected", value("reflected", r) != 0 },
      { "transform", MatrixJson(transforms->GetTuple(r)) } });
  }
  return list;
}

std::string SearchResultsCsv(const nlohmann::json& results)
{
  // The numbers as the JSON writes them (shortest round trip).
  std::ostringstream csv;
  csv << std::setprecision(10) << "rank,file,nve,nve_ab,nve_ba,symmetric_difference\n";
  for (const auto& item : results)
  {
    csv << item["rank"] << "," << item["file"].get<std::string>() << "," << item["nve"] << ","
        << item["nve_ab"] << "," << item["nve_ba"] << "," << item["symmetric_difference"] << "\n";
  }
  return csv.str();
}

std::string SearchResultsText(const nlohmann::json& results)
{
  std::ostringstream text;
  for (const auto& item : results)
  {
    text << std::setw(3) << item["rank"].get<int>() << "  " << std::fixed << std::setprecision(3)
         << std::setw(9) << item["nve"].get<double>() << "  " << item["file"].get<std::string>()
         << "\n";
  }
  return text.str();
}

std::string SearchReport(const SearchOptions& options,
  vtkShapeSimIndexSearch* search,
  vtkShapeSimCollectionDescriber* query,
  nlohmann::json timings,
  Clock::time_point start,
  std::unique_ptr<OutputFolder>& folder)
{
  vtkTable* results = search->GetOutput();
  LogValues(options.Common,
    "note: ",
    vtkStringArray::SafeDownCast(results->GetFieldData()->GetAbstractArray("Notes")));
  const std::vector<std::string> indexFiles = ShardFileNames(search->GetIndex());
  nlohmann::json report;
  report["query"] = options.Query;
  report["index"] = options.Indexes.size() == 1 ? nlohmann::json(options.Indexes[0])
                                                : nlohmann::json(options.Indexes);
  if (indexFiles.size() > 1)
  {
    report["shards"] = indexFiles;
  }
  const auto entries = static_cast<size_t>(
    vtkDataArray::SafeDownCast(results->GetFieldData()->GetArray("NumberOfEntries"))->GetTuple1(0));
  report["entries"] = entries;
  report["k"] = results->GetNumberOfRows();
  report["resolution"] = search->GetIndex()->GetResolution();
  report["allow_reflection"] = options.Matcher.AllowReflection;
  report["results"] = SearchResultsJson(results);
  const std::vector<std::string> queryNotes =
    Lines(query->GetStatusTable()->GetValueByName(0, "notes").ToString());
  if (!queryNotes.empty())
  {
    report["query_notes"] = queryNotes;
  }
  timings["ms_per_entry"] =
    1000.0 * timings["scan_seconds"].get<double>() / static_cast<double>(entries);
  timings["total_seconds"] = SecondsSince(start);
  AddParallelTimings(timings);
  report["timings"] = timings;
  if (!options.OutputDirectory.empty())
  {
    // Query and results in the query's frame, written and checked into a
    // temporary folder that takes the place of --out only when every file
    // is whole.
    folder = WriteSearchFolder(options.Common,
      options.OutputDirectory,
      vtkPolyData::SafeDownCast(query->GetSurfaces()->GetBlock(0)),
      results,
      options.Indexes.front(),
      report);
    report["out"] = options.OutputDirectory;
  }
  return options.Common.Json ? JsonText(report) + "\n" : SearchResultsText(report["results"]);
}

//------------------------------------------------------------------------------
nlohmann::json SkippedFilesJson(vtkTable* status, vtkStringArray* files)
{
  nlohmann::json skipped = nlohmann::json::array();
  for (vtkIdType i = 0; i < files->GetNumberOfValues(); ++i)
  {
    if (status->GetValueByName(i, "status").ToInt() != vtkShapeSimCollectionDescriber::Described)
    {
      skipped.push_back({ { "file", files->GetValue(i) },
        { "error", status->GetValueByName(i, "error").ToString() } });
    }
  }
  return skipped;
}

nlohmann::json ScoreRowsJson(vtkTable* scores)
{
  nlohmann::json rows = nlohmann::json::array();
  for (vtkIdType i = 0; i < scores->GetNumberOfRows(); ++i)
  {
    rows.push_back(nlohmann::json::array());
    for (vtkIdType j = 0; j < scores->GetNumberOfRows(); ++j) // (square)
    {
      rows.back().push_back(scores->GetValue(i, j).ToDouble());
    }
  }
  return rows;
}

nlohmann::json GroupsJson(vtkTable* scores,
  vtkStringArray* files,
  double threshold,
  vtkIntArray* groups)
{
  vtkNew<vtkShapeSimShapeGrouping> grouping;
  grouping->SetThreshold(threshold);
  grouping->Compute(scores);
  grouping->GetGroups(groups);
  nlohmann::json members = nlohmann::json::array();
  for (int g = 0; g < grouping->GetNumberOfGroups(); ++g)
  {
    members.push_back(nlohmann::json::array());
    for (vtkIdType i = 0; i < files->GetNumberOfValues(); ++i)
    {
      if (grouping->GetGroup(i) == g)
      {
        members.back().push_back(files->GetValue(i));
      }
    }
  }
  return {
    { "threshold", threshold }, { "count", grouping->GetNumberOfGroups() }, { "members", members }
  };
}

nlohmann::json RetrievalJson(vtkTable* scores,
  vtkStringArray* files,
  vtkStringArray* labels,
  vtkStringArray* sources,
  const std::string& labelBy,
  const std::string& unseenBy)
{
  vtkNew<vtkShapeSimRetrievalMetrics> metrics;
  metrics->Compute(scores, labels, sources->GetNumberOfValues() ? sources : nullptr);
  vtkNew<vtkTable> cells, queries;
  metrics->GetConfusionTable(cells);
  metrics->GetQueryTable(queries);
  nlohmann::json confusion;
  for (vtkIdType c = 0; c < cells->GetNumberOfRows(); ++c)
  {
    confusion[cells->GetValueByName(c, "label").ToString()]
             [cells->GetValueByName(c, "nearest_label").ToString()] =
               cells->GetValueByName(c, "count").ToInt();
  }
  nlohmann::json misses = nlohmann::json::array();
  for (vtkIdType i = 0; i < queries->GetNumberOfRows(); ++i)
  {
    const vtkIdType nearest = queries->GetValueByName(i, "nearest").ToInt();
    if (queries->GetValueByName(i, "miss").ToInt())
    {
      misses.push_back({ { "query", files->GetValue(i) },
        { "label", labels->GetValue(i) },
        { "nearest", files->GetValue(nearest) },
        { "nearest_label", labels->GetValue(nearest) },
        { "nve", queries->GetValueByName(i, "nearest_score").ToDouble() } });
    }
  }
  return { { "label_by", labelBy },
    { "unseen_by", unseenBy },
    { "nearest_neighbour_accuracy", metrics->GetNearestNeighbourAccuracy() },
    { "mean_average_precision", metrics->GetMeanAveragePrecision() },
    { "first_tier", metrics->GetFirstTier() },
    { "queries", metrics->GetNumberOfQueries() },
    { "singletons", metrics->GetNumberOfSingletons() },
    { "confusion", confusion },
    { "misses", misses } };
}

std::string RetrievalSummary(const nlohmann::json& retrieval)
{
  const std::string unseenBy = retrieval["unseen_by"].get<std::string>();
  std::ostringstream summary;
  summary << std::fixed << std::setprecision(3) << "labels by "
          << retrieval["label_by"].get<std::string>()
          << (unseenBy.empty() ? "" : ", candidates of other " + unseenBy) << ": "
          << retrieval["queries"].get<long long>() << " queries, nearest-neighbour accuracy "
          << retrieval["nearest_neighbour_accuracy"].get<double>() << ", mean average precision "
          << retrieval["mean_average_precision"].get<double>() << ", first tier "
          << retrieval["first_tier"].get<double>() << "\n";
  for (const auto& miss : retrieval["misses"])
  {
    summary << "  miss: " << miss["query"].get<std::string>() << " ("
            << miss["label"].get<std::string>() << ") -> " << miss["nearest"].get<std::string>()
            << " (" << miss["nearest_label"].get<std::string>() << ")\n";
  }
  return summary.str();
}

std::string MatrixReport(const MatrixOptions& options,
  vtkTable* scores,
  const DescribedCollection& shapes,
  nlohmann::json timings,
  Clock::time_point start,
  OutputFiles& output)
{
  const auto n = static_cast<size_t>(shapes.Files->GetNumberOfValues());
  nlohmann::json report;
  report["shapes"] = n;
  report["resolution"] = shapes.Resolution;
  report["bins"] = options.Shapes.Bins;
  report["allow_reflection"] = options.Matcher.AllowReflection;
  if (!options.Output.empty())
  {
    output.Stage(options.Output, CsvText(scores, 10, "query", shapes.Files));
    report["matrix"] = options.Output;
  }
  else
  {
    report["nve"] = ScoreRowsJson(scores);
  }
  report["files"] = StringsJson(shapes.Files);
  report["skipped"] = shapes.Skipped;
  vtkNew<vtkIntArray> groups;
  if (options.Group >= 0.0)
  {
    report["groups"] = GroupsJson(scores, shapes.Files, options.Group, groups);
  }
  std::string summary;
  if (shapes.Labels->GetNumberOfValues() > 0)
  {
    report["retrieval"] = RetrievalJson(scores,
      shapes.Files,
      shapes.Labels,
      shapes.Sources,
      options.Shapes.LabelBy,
      options.Shapes.UnseenBy);
    summary = RetrievalSummary(report["retrieval"]);
  }

  // The heat map, beside the CSV unless --png says where.
  std::string picture = options.Picture;
  if (picture.empty() && !options.Output.empty())
  {
    picture = std::filesystem::path(options.Output).replace_extension(".png").string();
  }
  if (!picture.empty() && picture != "none")
  {
    output.Stage(picture,
      HeatMapPng(scores,
        shapes.Files,
        groups,
        shapes.Labels,
        "NVE, " + std::to_string(n) + " shapes, resolution " +
          std::to_string(options.Shapes.Resolution) +
          (options.Matcher.AllowReflection ? ", reflections allowed" : ""),
        picture));
    report["picture"] = picture;
  }
  timings["total_seconds"] = SecondsSince(start);
  AddParallelTimings(timings);
  report["timings"] = timings;
  std::string text = options.Common.Json ? JsonText(report) + "\n" : summary;
  if (!options.Common.Json && !options.Output.empty())
  {
    text += "matrix: " + options.Output + "\n";
  }
  return text;
}

//------------------------------------------------------------------------------
nlohmann::json IndexReportJson(vtkShapeSimShardedIndex* index,
  const std::string& output,
  vtkTable* changes,
  const std::vector<std::string>& files,
  long long entries,
  double validateSeconds,
  Clock::time_point start)
{
  nlohmann::json added = nlohmann::json::array(), updated = nlohmann::json::array(),
                 unchanged = nlohmann::json::array(), skipped = nlohmann::json::array();
  double describeSeconds = 0.0;
  auto* change = vtkIntArray::SafeDownCast(changes->GetColumnByName("change"));
  for (size_t i = 0; i < files.size(); ++i)
  {
    const auto row = static_cast<vtkIdType>(i);
    switch (change->GetValue(row))
    {
      case vtkShapeSimShardedIndex::Unchanged:
        unchanged.push_back(files[i]);
        break;
      case vtkShapeSimShardedIndex::Skipped:
        skipped.push_back(
          { { "file", files[i] }, { "error", changes->GetValueByName(row, "error").ToString() } });
        break;
      case vtkShapeSimShardedIndex::Added:
      case vtkShapeSimShardedIndex::Updated:
        describeSeconds += changes->GetValueByName(row, "describe_seconds").ToDouble();
        (change->GetValue(row) == vtkShapeSimShardedIndex::Added ? added : updated)
          .push_back(files[i]);
        break;
      default:
        break;
    }
  }
  const std::vector<std::string> paths = ShardFileNames(index);
  nlohmann::json report;
  report["index"] = output;
  if (paths.size() > 1)
  {
    report["shards"] = paths;
  }
  report["resolution"] = index->GetResolution();
  report["bins"] = index->GetNumberOfBins();
  report["format_version"] = vtkShapeSimShapeIndex::FormatVersion;
  report["added"] = added;
  report["updated"] = updated;
  report["unchanged"] = unchanged;
  report["skipped"] = skipped;
  report["entries"] = entries;
  const size_t described = added.size() + updated.size();
  report["timings"] = { { "total_seconds", SecondsSince(start) },
    { "validate_seconds", validateSeconds },
    { "describe_seconds", describeSeconds },
    { "seconds_per_shape", described ? describeSeconds / described : 0.0 },
    { "ranks", mpi::Size() } };
  std::uintmax_t bytes = 0;
  for (const std::string& path : paths)
  {
    bytes += std::filesystem::file_size(path);
  }
  report["bytes"] = bytes;
  return report;
}

std::string IndexReportText(const nlohmann::json& report)
{
  std::ostringstream text;
  text << report["index"].get<std::string>() << ": " << report["entries"].get<long long>()
       << " shapes";
  if (report.contains("shards"))
  {
    text << " in " << report["shards"].size() << " shards";
  }
  text << " (" << report["added"].size() << " added, " << report["updated"].size() << " updated, "
       << report["unchanged"].size() << " unchanged, " << report["skipped"].size() << " skipped)\n";
  return text.str();
}

//------------------------------------------------------------------------------
nlohmann::json AlignmentJson(vtkShapeSimPoseAlignment* align)
{
  nlohmann::json json;
  json["transform"] = RowMajorJson(align->GetMatrix());
  json["scale"] = align->GetScale();
  json["symmetric_difference"] = align->GetSymmetricDifference();
  json["case"] = align->GetCaseName();
  json["reflected"] = align->GetReflected();
  double rotation[9];
  align->GetCanonicalRotation(rotation);
  json["canonical_rotation"] = std::vector<double>(rotation, rotation + 9);
  json["candidates"] = nlohmann::json::array();
  for (const auto& c : align->GetCandidates())
  {
    json["candidates"].push_back({ { "rotation", std::vector<double>(c.Rotation, c.Rotation + 9) },
      { "symmetric_difference", c.SymmetricDifference },
      { "proper", c.Proper } });
  }
  const int* dims = align->GetGridDimensions();
  json["grid"] = { { "dimensions", { dims[0], dims[1], dims[2] } },
    { "voxel_size", align->GetVoxelSize() } };
  json["warnings"] = align->GetWarnings();
  return json;
}

std::string AlignmentText(vtkShapeSimPoseAlignment* align,
  const std::string& moving,
  const std::string& fixed)
{
  std::ostringstream text;
  text << moving << " -> " << fixed << "\n"
       << "  case " << align->GetCaseName() << ", " << align->GetCandidates().size()
       << " candidates, symmetric difference " << align->GetSymmetricDifference()
       << (align->GetReflected() ? " (reflected)" : "") << "\n"
       << "  scale " << align->GetScale() << "\n  transform (row-major):\n";
  for (int i = 0; i < 4; ++i)
  {
    text << "   ";
    for (int j = 0; j < 4; ++j)
    {
      text << " " << align->GetMatrix()->GetElement(i, j);
    }
    text << "\n";
  }
  return text.str();
}

//------------------------------------------------------------------------------
std::string FixedText(double value, int digits)
{
  std::ostringstream text;
  text << std::fixed << std::setprecision(digits) << value;
  return text.str();
}

nlohmann::json ComparisonJson(vtkShapeSimShapeComparison* comparison,
  const std::string& a,
  const std::string& b)
{
  const int* dims = comparison->GetGridDimensions();
  const bool zbuffer = comparison->GetBackend() == vtkShapeSimSignedDistanceField::ZBuffer;
  nlohmann::json report = { { "a", a },
    { "b", b },
    { "nve", comparison->GetNormalizedVolumeError() },
    { "nve_ab", comparison->GetNormalizedVolumeErrorAB() },
    { "nve_ba", comparison->GetNormalizedVolumeErrorBA() },
    { "mean_exterior_distance_ab", comparison->GetMeanExteriorDistanceAB() },
    { "mean_exterior_distance_ba", comparison->GetMeanExteriorDistanceBA() },
    { "transform", RowMajorJson(comparison->GetMatrix()) },
    { "scale", comparison->GetScale() },
    { "symmetric_difference", comparison->GetSymmetricDifference() },
    { "alignment_case", comparison->GetAlignmentCase() },
    { "candidates", comparison->GetNumberOfCandidates() },
    { "reflected", comparison->GetReflected() },
    { "resolution", comparison->GetResolution() },
    { "grid", { dims[0], dims[1], dims[2] } },
    { "bins", comparison->GetNumberOfBins() },
    { "backend", vtkShapeSimSignedDistanceField::GetBackendName(comparison->GetBackend()) },
    { "warnings", comparison->GetWarnings() } };
  if (zbuffer)
  {
    const std::string gl = comparison->GetRenderBackend();
    report["gl"] = gl.empty() ? "default" : gl;
    report["propagation"] =
      vtkShapeSimSignedDistanceField::GetPropagationName(comparison->GetZBufferPropagation());
  }
  return report;
}

std::string ComparisonText(vtkShapeSimShapeComparison* comparison)
{
  return "NVE " + FixedText(comparison->GetNormalizedVolumeError(), 6) + "  (A->B " +
         FixedText(comparison->GetNormalizedVolumeErrorAB(), 6) + ", B->A " +
         FixedText(comparison->GetNormalizedVolumeErrorBA(), 6) + ")  symmetric difference " +
         FixedText(comparison->GetSymmetricDifference(), 4) + "\n";
}

namespace
{
// A picture algorithm's PNG bytes; its failure named by `what`.
std::string PngOf(vtkAlgorithm* picture, const std::string& path, const std::string& what)
{
  UpdateOrThrow(picture, what, what + ": ");
  return PngBytes(vtkImageData::SafeDownCast(picture->GetOutputDataObject(0)), path);
}

// Short names for captions: the file names, or the last two path components
// when the file names alone are the same (femur_r.ply vs femur_r.ply).
std::pair<std::string, std::string> DisplayNames(const std::string& a, const std::string& b)
{
  namespace fs = std::filesystem;
  const fs::path pa(a), pb(b);
  if (pa.filename() != pb.filename())
  {
    return { pa.filename().string(), pb.filename().string() };
  }
  auto twoLevels = [](const fs::path& p)
  { return (p.parent_path().filename() / p.filename()).string(); };
  return { twoLevels(pa), twoLevels(pb) };
}
}

ComparisonFolder::ComparisonFolder(const std::string& directory,
  const std::string& gl,
  bool preloadDriver)
  : Directory(directory)
  , GL(gl)
  , Preload(preloadDriver)
{
  CheckReplaceableOutputFolder(directory, "report.json");
}

void ComparisonFolder::PreloadDriver()
{
  if (this->Preload && !this->DriverLoaded.valid())
  {
    this->DriverLoaded = std::async(std::launch::async,
      [gl = this->GL] { vtkShapeSimRenderWindowFactory::PreloadBackend(gl.c_str()); });
  }
}

void ComparisonFolder::Write(vtkShapeSimShapeComparison* comparison,
  const nlohmann::json& report,
  nlohmann::json& timings)
{
  const auto start = Clock::now();
  CheckReplaceableOutputFolder(this->Directory, "report.json");
  this->Folder = std::make_unique<OutputFolder>(this->Directory);
  OutputFolder& folder = *this->Folder;
  const std::string& shown = this->Directory;
  auto name = [&](const char* file) { return (std::filesystem::path(shown) / file).string(); };
  // The XML files are encoded on a worker while the pictures render here,
  // each side from its own copies (writers and renderers both cache the
  // arrays' ranges in them).
  vtkNew<vtkPolyData> aligned, fixed;
  vtkNew<vtkImageData> fields;
  aligned->DeepCopy(comparison->GetOutput(0));
  fixed->DeepCopy(comparison->GetOutput(1));
  fields->DeepCopy(comparison->GetOutput(2));
  double encodeSeconds = 0.0;
  auto xml = std::async(std::launch::async,
    [&]
    {
      const auto encodeStart = Clock::now();
      std::array<std::string, 3> bytes{ SurfaceBytes(name("A_aligned.vtp"), aligned),
        SurfaceBytes(name("B.vtp"), fixed),
        ImageXmlBytes(fields, name("fields.vti")) };
      encodeSeconds = SecondsSince(encodeStart);
      return bytes;
    });
  vtkTable* table = vtkTable::SafeDownCast(comparison->GetOutput(3));
  vtkNew<vtkTable> curves; // the histograms' own columns
  for (const char* column : { "offset", "h_A", "h_B" })
  {
    curves->AddColumn(table->GetColumnByName(column));
  }
  std::string chartBytes, viewBytes;
  std::exception_ptr pictureFailure;
  const auto picturesStart = Clock::now();
  try
  {
    if (this->DriverLoaded.valid())
    {
      this->DriverLoaded.get();
    }
    auto [nameA, nameB] =
      DisplayNames(report.at("a").get<std::string>(), report.at("b").get<std::string>());
    vtkNew<vtkShapeSimHistogramChart> chart;
    chart->SetInputData(table);
    chart->SetRenderBackend(comparison->GetRenderBackend());
    chart->SetTitle(("NVE = " + FixedText(comparison->GetNormalizedVolumeError(), 3) + "   (" +
                     nameA + " vs " + nameB + ")")
                      .c_str());
    chart->SetLabelA(("h_A: " + nameB + " inside offset hulls of " + nameA).c_str());
    chart->SetLabelB(("h_B: " + nameA + " inside offset hulls of " + nameB).c_str());
    chartBytes = PngOf(chart, name("histograms.png"), "histogram chart");
    vtkNew<vtkShapeSimDeviationView> view;
    view->SetInputData(0, comparison->GetOutput(0));
    view->SetInputData(1, comparison->GetOutput(1));
    view->SetRenderBackend(comparison->GetRenderBackend());
    view->SetTitleA(("A: " + nameA + " (aligned onto B)").c_str());
    view->SetTitleB(("B: " + nameB).c_str());
    view->SetColourBarTitle("distance to the other");
    viewBytes = PngOf(view, name("compare.png"), "deviation view");
  }
  catch (...)
  {
    pictureFailure = std::current_exception();
  }
  timings["pictures"] = SecondsSince(picturesStart);
  // A file's failure is reported in the order the files are listed.
  const std::array<std::string, 3> encoded = xml.get();
  timings["encode_files"] = encodeSeconds;
  if (pictureFailure)
  {
    std::rethrow_exception(pictureFailure);
  }
  folder.Write("A_aligned.vtp", encoded[0]);
  folder.Write("B.vtp", encoded[1]);
  folder.Write("fields.vti", encoded[2]);
  folder.Write("histograms.csv", CsvText(curves, 17));
  folder.Write("histograms.png", chartBytes);
  folder.Write("compare.png", viewBytes);
  nlohmann::json files = report;
  files["files"] = { "A_aligned.vtp",
    "B.vtp",
    "fields.vti",
    "histograms.csv",
    "histograms.png",
    "compare.png",
    "report.json" };
  folder.Write("report.json", JsonText(files) + "\n");
  timings["write_outputs"] = SecondsSince(start);
}

void ComparisonFolder::Commit()
{
  this->Folder->Commit();
}

}
