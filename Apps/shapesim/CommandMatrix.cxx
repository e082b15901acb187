// shapesim matrix: all-pairs normalised volume error of a collection (row =
// query, column = candidate), each shape described once on the collection
// lattice; with --labels the leave-one-out retrieval quality, with --group
// the threshold groups of the paper's Fig. 8, and a heat map beside the CSV.
// The work is Modules/Collections' (vtkShapeSimCollectionDescriber: every
// input read and validated before any is described, --skip-bad leaving the
// bad ones out; vtkShapeSimScoreMatrix: rows over the ranks;
// vtkShapeSimCollectionLabels, vtkShapeSimRetrievalMetrics,
// vtkShapeSimShapeGrouping) and vtkShapeSimMatrixHeatMap's.
#include "CollectionSupport.h"
#include "MpiSupport.h"

#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkIdList.h"
#include "vtkIntArray.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkSMPTools.h"
#include "vtkShapeSimCollectionLabels.h"
#include "vtkShapeSimMatrixHeatMap.h"
#include "vtkShapeSimRetrievalMetrics.h"
#include "vtkShapeSimScoreMatrix.h"
#include "vtkShapeSimShapeGrouping.h"
#include "vtkShapeSimShardedIndex.h"
#include "vtkTable.h"

#include <filesystem>
#include <iomanip>
#include <sstream>

namespace shapesim
{
namespace
{
struct MatrixOptions
{
  CommonOptions Common;
  MatcherOptions Matcher;
  std::vector<std::string> Inputs;
  std::string Output, Labels, LabelBy = "class", UnseenBy, Picture, Index;
  double Group = -1.0;
  int Resolution = DefaultCollectionResolution;
  int Bins = 200;
  bool SkipBad = false;
};

// The `by` labels of `files` (vtkShapeSimCollectionLabels). A file without one
// is an InputError, or, given `unlabelled`, appended there.
void ReadLabels(const std::string& csv,
  const std::string& by,
  vtkStringArray* files,
  vtkStringArray* labels,
  vtkIdList* unlabelled)
{
  vtkNew<vtkShapeSimCollectionLabels> table;
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(table);
  table->SetLabelBy(by.c_str());
  if (!table->ReadFile(csv.c_str()))
    throw InputError(std::string(), errors->GetFirstError());
  vtkNew<vtkIdList> missing;
  if (table->GetLabels(files, labels, missing) > 0 && !unlabelled)
    throw InputError(files->GetValue(missing->GetId(0)), "has no label in " + csv);
  for (vtkIdType m = 0; unlabelled && m < missing->GetNumberOfIds(); ++m)
    unlabelled->InsertNextId(missing->GetId(m));
}

int RunMatrix(const MatrixOptions& options)
{
  const auto start = Clock::now();
  if (options.Bins < 1 || options.Bins > 254)
    throw UsageError("--bins must be between 1 and 254");
  if (options.Inputs.empty() == options.Index.empty())
    throw UsageError("give either INPUTS or --index");
  if (!options.Output.empty() && std::filesystem::is_directory(options.Output))
    throw UsageError(options.Output + " is a folder; -o names the CSV file");
  vtkNew<vtkStringArray> files, labels, sources;
  vtkNew<vtkMultiBlockDataSet> descriptors; // one block per file
  int resolution = options.Resolution;
  vtkNew<vtkIdList> unlabelled; // with --skip-bad only skipped files may lack a label
  // The same on every rank, in a collective: no rank fails alone.
  mpi::Collectively(
    [&]
    {
      // A read-only or missing target fails now, not after the work.
      if (mpi::IsRoot() && !options.Output.empty())
        CheckOutputPath(options.Output);
      if (mpi::IsRoot() && !options.Picture.empty() && options.Picture != "none")
        CheckOutputPath(options.Picture);
      if (!options.Index.empty())
      {
        // The index's descriptors (of every shard): nothing is described again.
        vtkNew<vtkShapeSimShardedIndex> index;
        vtkNew<vtkShapeSimErrorObserver> indexErrors;
        indexErrors->ObserveErrorsOf(index);
        index->AddFileName(options.Index.c_str());
        vtkNew<vtkTable> entries;
        if (!index->OpenForReading() || !index->ReadEntries(entries, descriptors))
          ThrowFailure(index->GetErrorCode(), indexErrors->GetLastError(), "");
        resolution = index->GetResolution();
        files->DeepCopy(entries->GetColumnByName("key"));
      }
      else
      {
        for (const std::string& file : ExpandInputs(options.Inputs))
          files->InsertNextValue(file);
      }
      if (files->GetNumberOfValues() < 2)
        throw UsageError("matrix needs at least two shapes");
      vtkIdList* missing = options.SkipBad && options.Index.empty() ? unlabelled.Get() : nullptr;
      if (!options.Labels.empty())
        ReadLabels(options.Labels, options.LabelBy, files, labels, missing);
      if (!options.Labels.empty() && !options.UnseenBy.empty())
        ReadLabels(options.Labels, options.UnseenBy, files, sources, missing);
    });

  // Each shape once; with --skip-bad the bad ones are left out of rows and
  // columns, the others kept in input order.
  nlohmann::json skipped = nlohmann::json::array();
  double validateSeconds = 0.0;
  if (options.Index.empty())
  {
    const vtkIdType given = files->GetNumberOfValues();
    vtkNew<vtkShapeSimCollectionDescriber> describer;
    ConfigureDescriber(describer, files, options.Resolution, options.Bins, options.SkipBad);
    RunDescriber(options.Common, describer, "describing");
    vtkTable* status = describer->GetStatusTable();
    validateSeconds = status->GetFieldData()->GetArray("ValidateSeconds")->GetTuple1(0);
    mpi::Collectively(
      [&]
      {
        for (vtkIdType u = 0; u < unlabelled->GetNumberOfIds(); ++u)
          if (status->GetValueByName(unlabelled->GetId(u), "status").ToInt() !=
              vtkShapeSimCollectionDescriber::Invalid)
            throw InputError(
              files->GetValue(unlabelled->GetId(u)), "has no label in " + options.Labels);
      });
    for (vtkIdType i = 0; i < given; ++i)
      if (status->GetValueByName(i, "status").ToInt() != vtkShapeSimCollectionDescriber::Described)
        skipped.push_back({ { "file", files->GetValue(i) },
          { "error", status->GetValueByName(i, "error").ToString() } });
    vtkNew<vtkIdList> kept;
    describer->GetDescribed(descriptors, kept);
    for (vtkStringArray* column : { files.Get(), labels.Get(), sources.Get() })
    {
      vtkNew<vtkStringArray> subset; // (GetTuples does not allocate)
      if (column->GetNumberOfValues() > 0)
      {
        subset->SetNumberOfValues(kept->GetNumberOfIds());
        column->GetTuples(kept, subset);
      }
      column->DeepCopy(subset);
    }
    mpi::Collectively(
      [&]
      {
        if (files->GetNumberOfValues() < 2)
          throw UsageError("matrix needs at least two shapes; " + std::to_string(skipped.size()) +
                           " of " + std::to_string(given) + " files were skipped");
      });
  }
  const double describeSeconds = SecondsSince(start);

  // Rows r, r + P, ... on rank r; every rank gets the matrix.
  const auto scoring = Clock::now();
  const auto n = static_cast<size_t>(files->GetNumberOfValues());
  vtkNew<vtkShapeSimScoreMatrix> matrix;
  ConfigureMatcher(matrix->GetMatcher(), options.Matcher);
  matrix->SetController(mpi::Controller());
  for (unsigned int i = 0; i < n; ++i)
    matrix->AddInputData(descriptors->GetBlock(i));
  matrix->SetNames(files);
  ProgressBar progress(
    options.Common, "scoring", static_cast<size_t>(matrix->GetNumberOfLocalRows()));
  progress.Follow(matrix);
  mpi::Collectively([&] { RunAlgorithm(matrix); });
  progress.Done();
  vtkTable* table = matrix->GetOutput();
  const auto score = [table](size_t i, size_t j)
  { return table->GetValue(static_cast<vtkIdType>(i), static_cast<vtkIdType>(j)).ToDouble(); };
  const double scoreSeconds = SecondsSince(scoring);

  // Rank 0 reports and writes; the others wait for it, so all exit alike.
  mpi::Collectively(
    [&]
    {
      if (!mpi::IsRoot())
        return;
      nlohmann::json report;
      report["shapes"] = n;
      report["resolution"] = resolution;
      report["bins"] = options.Bins;
      report["allow_reflection"] = options.Matcher.AllowReflection;
      // The CSV and the picture appear together or not at all.
      OutputFiles output;
      if (!options.Output.empty())
      {
        output.Stage(options.Output, CsvText(table, 10, "query", files));
        report["matrix"] = options.Output;
      }
      else
      {
        report["nve"] = nlohmann::json::array();
        for (size_t i = 0; i < n; ++i)
        {
          report["nve"].push_back(nlohmann::json::array());
          for (size_t j = 0; j < n; ++j)
            report["nve"].back().push_back(score(i, j));
        }
      }
      const auto file = [&](vtkIdType i) { return std::string(files->GetValue(i)); };
      report["files"] = nlohmann::json::array();
      for (vtkIdType i = 0; i < files->GetNumberOfValues(); ++i)
        report["files"].push_back(file(i));
      report["skipped"] = skipped;

      vtkNew<vtkIntArray> groups;
      if (options.Group >= 0.0)
      {
        vtkNew<vtkShapeSimShapeGrouping> grouping;
        grouping->SetThreshold(options.Group);
        grouping->Compute(table);
        grouping->GetGroups(groups);
        nlohmann::json list = nlohmann::json::array();
        for (int g = 0; g < grouping->GetNumberOfGroups(); ++g)
        {
          list.push_back(nlohmann::json::array());
          for (vtkIdType i = 0; i < static_cast<vtkIdType>(n); ++i)
            if (grouping->GetGroup(i) == g)
              list.back().push_back(file(i));
        }
        report["groups"] = { { "threshold", options.Group },
          { "count", grouping->GetNumberOfGroups() },
          { "members", list } };
      }

      std::ostringstream summary;
      if (labels->GetNumberOfValues() > 0)
      {
        vtkNew<vtkShapeSimRetrievalMetrics> metrics;
        metrics->Compute(table, labels, sources->GetNumberOfValues() ? sources.Get() : nullptr);
        vtkNew<vtkTable> cells, queries;
        metrics->GetConfusionTable(cells);
        metrics->GetQueryTable(queries);
        nlohmann::json confusion;
        for (vtkIdType c = 0; c < cells->GetNumberOfRows(); ++c)
          confusion[cells->GetValueByName(c, "label").ToString()]
                   [cells->GetValueByName(c, "nearest_label").ToString()] =
                     cells->GetValueByName(c, "count").ToInt();
        nlohmann::json misses = nlohmann::json::array();
        for (vtkIdType i = 0; i < queries->GetNumberOfRows(); ++i)
        {
          const vtkIdType nearest = queries->GetValueByName(i, "nearest").ToInt();
          if (queries->GetValueByName(i, "miss").ToInt())
            misses.push_back({ { "query", file(i) },
              { "label", labels->GetValue(i) },
              { "nearest", file(nearest) },
              { "nearest_label", labels->GetValue(nearest) },
              { "nve", queries->GetValueByName(i, "nearest_score").ToDouble() } });
        }
        report["retrieval"] = { { "label_by", options.LabelBy },
          { "unseen_by", options.UnseenBy },
          { "nearest_neighbour_accuracy", metrics->GetNearestNeighbourAccuracy() },
          { "mean_average_precision", metrics->GetMeanAveragePrecision() },
          { "first_tier", metrics->GetFirstTier() },
          { "queries", metrics->GetNumberOfQueries() },
          { "singletons", metrics->GetNumberOfSingletons() },
          { "confusion", confusion },
          { "misses", misses } };
        summary << std::fixed << std::setprecision(3) << "labels by " << options.LabelBy
                << (options.UnseenBy.empty() ? "" : ", candidates of other " + options.UnseenBy)
                << ": " << metrics->GetNumberOfQueries() << " queries, nearest-neighbour accuracy "
                << metrics->GetNearestNeighbourAccuracy() << ", mean average precision "
                << metrics->GetMeanAveragePrecision() << ", first tier " << metrics->GetFirstTier()
                << "\n";
        for (const auto& miss : misses)
          summary << "  miss: " << miss["query"].get<std::string>() << " ("
                  << miss["label"].get<std::string>() << ") -> "
                  << miss["nearest"].get<std::string>() << " ("
                  << miss["nearest_label"].get<std::string>() << ")\n";
      }

      // The heat map, beside the CSV unless --png says where.
      std::string picture = options.Picture;
      if (picture.empty() && !options.Output.empty())
        picture = std::filesystem::path(options.Output).replace_extension(".png").string();
      if (!picture.empty() && picture != "none")
      {
        vtkNew<vtkStringArray> shortNames;
        vtkShapeSimMatrixHeatMap::FolderAndStemNames(files, shortNames);
        vtkNew<vtkShapeSimMatrixHeatMap> heatMap;
        heatMap->SetInputData(table);
        heatMap->SetNames(shortNames);
        heatMap->SetGroups(groups->GetNumberOfValues() > 0 ? groups.Get() : nullptr);
        heatMap->SetClassLabels(labels->GetNumberOfValues() > 0 ? labels.Get() : nullptr);
        heatMap->SetTitle(("NVE, " + std::to_string(n) + " shapes, resolution " +
                           std::to_string(options.Resolution) +
                           (options.Matcher.AllowReflection ? ", reflections allowed" : ""))
                            .c_str());
        UpdateOrThrow(heatMap, std::string(), "heat map: ");
        output.Stage(picture, PngBytes(heatMap->GetOutput(), picture));
        report["picture"] = picture;
      }

      report["timings"] = { { "validate_seconds", validateSeconds },
        { "describe_seconds", describeSeconds },
        { "score_seconds", scoreSeconds },
        { "pairs", n * n },
        { "ms_per_pair", 1000.0 * scoreSeconds / static_cast<double>(n * n) },
        { "total_seconds", SecondsSince(start) },
        { "ranks", mpi::Size() },
        { "threads_per_rank", vtkSMPTools::GetEstimatedNumberOfThreads() } };
      std::string text = options.Common.Json ? JsonText(report) + "\n" : summary.str();
      if (!options.Common.Json && !options.Output.empty())
        text += "matrix: " + options.Output + "\n";
      output.Commit();
      std::cout << text << std::flush;
    });
  return ExitCode::Success;
}
}

Command RegisterMatrixCommand(CLI::App& app)
{
  auto options = std::make_shared<MatrixOptions>();
  CLI::App* sub = app.add_subcommand("matrix",
    "All-pairs normalised volume error of a collection (row = query, column = candidate)");
  sub->add_option("inputs", options->Inputs, "Mesh files, or folders searched for meshes");
  sub->add_option("--index",
    options->Index,
    "Use the shapes of this index (built by `shapesim index`) instead of INPUTS");
  sub->add_option("-o,--output",
    options->Output,
    "CSV file: header row and first column are the inputs as given (without it, the matrix "
    "goes into the JSON)");
  sub->add_option("--labels",
    options->Labels,
    "CSV 'file,...,class' (paths relative to it): print nearest-neighbour accuracy, mean "
    "average precision, first tier and a confusion summary");
  sub
    ->add_option("--label-by",
      options->LabelBy,
      "Label column(s) of --labels, comma-separated (e.g. class,side)")
    ->capture_default_str();
  sub->add_option("--unseen-by",
    options->UnseenBy,
    "Column of --labels (e.g. subject): a query sees only shapes with another value, i.e. "
    "retrieval on subjects it has never seen");
  sub->add_option("--group",
    options->Group,
    "Group shapes whose NVE is at most THRESHOLD (single linkage, paper Fig. 8)");
  sub->add_option("--png",
    options->Picture,
    "Heat map picture (default: the CSV's name with .png; 'none' for no picture)");
  AddMatcherOptions(sub, options->Matcher);
  sub
    ->add_option(
      "--resolution", options->Resolution, "Lattice voxels per cbrt(volume) of each shape")
    ->capture_default_str()
    ->check(CLI::Range(4, 1024));
  sub->add_option("--bins", options->Bins, "Histogram bins (at most 254)")->capture_default_str();
  sub->add_flag("--skip-bad",
    options->SkipBad,
    "Leave out the files that cannot be used (named on stderr and in the JSON's \"skipped\"); "
    "default: stop at the first (every file is read and validated before any is described)");
  AddCommonOptions(sub, options->Common);
  AddStrictOption(sub);
  return { sub, [options] { return RunMatrix(*options); } };
}
}
