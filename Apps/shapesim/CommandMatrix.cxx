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
#include "SharedOptions.h"
#include "SharedReports.h"

#include "vtkFieldData.h"
#include "vtkIdList.h"
#include "vtkIntArray.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkShapeSimRetrievalMetrics.h"
#include "vtkShapeSimScoreMatrix.h"
#include "vtkShapeSimShapeGrouping.h"
#include "vtkTable.h"

#include <filesystem>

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

int RunMatrix(const MatrixOptions& options)
{
  const auto start = Clock::now();
  CheckBins(options.Bins);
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
        resolution = ReadIndexEntries(options.Index, files, descriptors); // none described again
      else
        for (const std::string& file : ExpandInputs(options.Inputs))
          files->InsertNextValue(file);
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
    skipped = SkippedFilesJson(status, files);
    vtkNew<vtkIdList> kept;
    describer->GetDescribed(descriptors, kept);
    for (vtkStringArray* column : { files.Get(), labels.Get(), sources.Get() })
      KeepValues(column, kept);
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
        report["nve"] = ScoreRowsJson(table);
      report["files"] = StringsJson(files);
      report["skipped"] = skipped;

      vtkNew<vtkIntArray> groups;
      if (options.Group >= 0.0)
      {
        vtkNew<vtkShapeSimShapeGrouping> grouping;
        grouping->SetThreshold(options.Group);
        grouping->Compute(table);
        grouping->GetGroups(groups);
        report["groups"] = GroupsJson(grouping, files, options.Group);
      }
      std::string summary;
      if (labels->GetNumberOfValues() > 0)
      {
        vtkNew<vtkShapeSimRetrievalMetrics> metrics;
        metrics->Compute(table, labels, sources->GetNumberOfValues() ? sources.Get() : nullptr);
        report["retrieval"] =
          RetrievalJson(metrics, files, labels, options.LabelBy, options.UnseenBy);
        summary = RetrievalSummary(report["retrieval"]);
      }

      // The heat map, beside the CSV unless --png says where.
      std::string picture = options.Picture;
      if (picture.empty() && !options.Output.empty())
        picture = std::filesystem::path(options.Output).replace_extension(".png").string();
      if (!picture.empty() && picture != "none")
      {
        output.Stage(picture,
          HeatMapPng(table,
            files,
            groups->GetNumberOfValues() > 0 ? groups.Get() : nullptr,
            labels->GetNumberOfValues() > 0 ? labels.Get() : nullptr,
            "NVE, " + std::to_string(n) + " shapes, resolution " +
              std::to_string(options.Resolution) +
              (options.Matcher.AllowReflection ? ", reflections allowed" : ""),
            picture));
        report["picture"] = picture;
      }

      report["timings"] = { { "validate_seconds", validateSeconds },
        { "describe_seconds", describeSeconds },
        { "score_seconds", scoreSeconds },
        { "pairs", n * n },
        { "ms_per_pair", 1000.0 * scoreSeconds / static_cast<double>(n * n) },
        { "total_seconds", SecondsSince(start) } };
      AddParallelTimings(report["timings"]);
      std::string text = options.Common.Json ? JsonText(report) + "\n" : summary;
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
  AddLatticeOptions(
    sub, options->Resolution, options->Bins, "Lattice voxels per cbrt(volume) of each shape");
  sub->add_flag("--skip-bad",
    options->SkipBad,
    "Leave out the files that cannot be used (named on stderr and in the JSON's \"skipped\"); "
    "default: stop at the first (every file is read and validated before any is described)");
  AddCommonOptions(sub, options->Common);
  AddStrictOption(sub);
  return { sub, [options] { return RunMatrix(*options); } };
}
}
