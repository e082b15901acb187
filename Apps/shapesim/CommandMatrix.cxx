// shapesim matrix: all-pairs normalised volume error of a collection (row =
// query, column = candidate), each shape described once on the collection
// lattice; with --labels the leave-one-out retrieval quality, with --group
// the threshold groups of the paper's Fig. 8, and a heat map beside the CSV.
// Every input is read and validated before any is described
// (vtkShapeSimCollectionDescriber); --skip-bad leaves the bad ones out.
#include "CollectionSupport.h"
#include "MpiSupport.h"

#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkIntArray.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkSMPTools.h"
#include "vtkShapeSimCollectionLabels.h"
#include "vtkShapeSimDescriptorMatcher.h"
#include "vtkShapeSimMatrixHeatMap.h"
#include "vtkShapeSimRetrievalMetrics.h"
#include "vtkShapeSimScoreMatrix.h"
#include "vtkShapeSimShapeGrouping.h"
#include "vtkShapeSimShardedIndex.h"
#include "vtkStringArray.h"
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
  std::vector<std::string> Inputs;
  std::string Output;
  std::string Labels;
  std::string LabelBy = "class";
  std::string UnseenBy;
  std::string Picture;
  std::string Index;
  bool AllowReflection = false;
  std::string Refine = "rigid";
  std::string PoseCriterion = "dv";
  // The matcher's defaults (set from a default-constructed one), so that
  // matrix and search agree.
  double SymmetryTolerance = 0.0;
  double SweepStep = 0.0;
  double Group = -1.0;
  int Resolution = DefaultCollectionResolution;
  int Bins = 200;
  bool SkipBad = false;
};

// Labels of `files` from a `file,...` CSV (vtkShapeSimCollectionLabels). A
// file without a label is an InputError, or, with `missing`, listed there
// (label "").
std::vector<std::string> ReadLabels(const std::string& csv,
  const std::string& labelBy,
  const std::vector<std::string>& files,
  std::vector<size_t>* missing = nullptr)
{
  vtkNew<vtkShapeSimCollectionLabels> table;
  table->SetLabelBy(labelBy.c_str());
  if (!table->ReadFile(csv.c_str()))
  {
    throw InputError(std::string(), table->GetErrorMessage());
  }
  std::vector<std::string> labels;
  for (const std::string& file : files)
  {
    const char* label = table->GetLabel(file.c_str());
    if (!label && !missing)
    {
      throw InputError(file, "has no label in " + csv);
    }
    if (!label)
    {
      missing->push_back(labels.size());
    }
    labels.emplace_back(label ? label : "");
  }
  return labels;
}

vtkSmartPointer<vtkStringArray> Strings(const std::vector<std::string>& values)
{
  vtkNew<vtkStringArray> strings;
  for (const std::string& value : values)
    strings->InsertNextValue(value);
  return strings.Get();
}

std::string CsvField(const std::string& text)
{
  if (text.find_first_of(",\"\n") == std::string::npos)
    return text;
  std::string quoted = "\"";
  for (char c : text)
  {
    quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  }
  return quoted + "\"";
}

int RunMatrix(const MatrixOptions& options)
{
  const auto start = Clock::now();
  if (options.Bins < 1 || options.Bins > 254)
  {
    throw UsageError("--bins must be between 1 and 254");
  }
  if (options.Inputs.empty() == options.Index.empty())
  {
    throw UsageError("give either INPUTS or --index");
  }
  if (!options.Output.empty() && std::filesystem::is_directory(options.Output))
  {
    throw UsageError(options.Output + " is a folder; -o names the CSV file");
  }
  std::vector<std::string> files;
  vtkNew<vtkMultiBlockDataSet> descriptors; // one block per file
  int resolution = options.Resolution;
  std::vector<std::string> labels, sources;
  // With --skip-bad a file may lack a label if it is skipped.
  std::vector<size_t> unlabelled;
  // The same on every rank; in a collective all the same, so that a rank
  // failing alone cannot leave the others waiting.
  mpi::Collectively(
    [&]
    {
      // A read-only or missing target fails now, not after the work.
      if (mpi::IsRoot())
      {
        if (!options.Output.empty())
        {
          CheckOutputPath(options.Output);
        }
        if (!options.Picture.empty() && options.Picture != "none")
        {
          CheckOutputPath(options.Picture);
        }
      }
      if (!options.Index.empty())
      {
        // The index's descriptors (every shard of a sharded one): nothing is
        // described again.
        vtkNew<vtkShapeSimShardedIndex> index;
        index->AddFileName(options.Index.c_str());
        vtkNew<vtkTable> entries;
        if (!index->OpenForReading() || !index->ReadEntries(entries, descriptors))
        {
          throw InputError(std::string(), index->GetErrorMessage());
        }
        resolution = index->GetResolution();
        auto* keys = vtkStringArray::SafeDownCast(entries->GetColumnByName("key"));
        for (vtkIdType e = 0; e < keys->GetNumberOfValues(); ++e)
        {
          files.push_back(keys->GetValue(e));
        }
      }
      else
      {
        files = ExpandInputs(options.Inputs);
      }
      if (files.size() < 2)
      {
        throw UsageError("matrix needs at least two shapes");
      }
      if (!options.Labels.empty())
      {
        const bool skipping = options.SkipBad && options.Index.empty();
        labels =
          ReadLabels(options.Labels, options.LabelBy, files, skipping ? &unlabelled : nullptr);
        if (!options.UnseenBy.empty())
        {
          sources =
            ReadLabels(options.Labels, options.UnseenBy, files, skipping ? &unlabelled : nullptr);
        }
      }
    });

  // Each shape once (vtkShapeSimCollectionDescriber): every file read and
  // validated before any is described, under mpirun the shapes dealt by
  // cost and every rank given every descriptor (its rows meet every
  // column). With --skip-bad the bad ones are left out of rows and columns.
  nlohmann::json skippedFiles = nlohmann::json::array();
  double validateSeconds = 0.0;
  if (options.Index.empty())
  {
    const size_t n = files.size();
    vtkNew<vtkShapeSimCollectionDescriber> describer;
    ConfigureDescriber(describer, files, options.Resolution, options.Bins, options.SkipBad);
    RunDescriber(options.Common, describer, "describing");
    vtkTable* status = describer->GetStatusTable();
    validateSeconds = status->GetFieldData()->GetArray("ValidateSeconds")->GetTuple1(0);
    const auto statusOf = [status](size_t i)
    { return status->GetValueByName(static_cast<vtkIdType>(i), "status").ToInt(); };
    // A usable file needs its label (only skipped files may lack one).
    mpi::Collectively(
      [&]
      {
        for (size_t i : unlabelled)
        {
          if (statusOf(i) != vtkShapeSimCollectionDescriber::Invalid)
          {
            throw InputError(files[i], "has no label in " + options.Labels);
          }
        }
      });
    // Rows and columns for the usable files only, in input order.
    std::vector<std::string> keptFiles, keptLabels, keptSources;
    descriptors->SetNumberOfBlocks(0);
    for (size_t i = 0; i < n; ++i)
    {
      if (statusOf(i) != vtkShapeSimCollectionDescriber::Described)
      {
        skippedFiles.push_back({ { "file", files[i] },
          { "error", status->GetValueByName(static_cast<vtkIdType>(i), "error").ToString() } });
        continue;
      }
      keptFiles.push_back(files[i]);
      descriptors->SetBlock(descriptors->GetNumberOfBlocks(),
        describer->GetOutput()->GetBlock(static_cast<unsigned>(i)));
      if (!labels.empty())
      {
        keptLabels.push_back(labels[i]);
      }
      if (!sources.empty())
      {
        keptSources.push_back(sources[i]);
      }
    }
    files.swap(keptFiles);
    labels.swap(keptLabels);
    sources.swap(keptSources);
    mpi::Collectively(
      [&]
      {
        if (files.size() < 2)
        {
          throw UsageError("matrix needs at least two shapes; " +
                           std::to_string(skippedFiles.size()) + " of " + std::to_string(n) +
                           " files were skipped");
        }
      });
  }
  const double describeSeconds = SecondsSince(start);

  // Rows r, r + P, ... on rank r; every rank gets the matrix.
  const auto scoring = Clock::now();
  const size_t n = files.size();
  vtkNew<vtkShapeSimScoreMatrix> matrix;
  vtkShapeSimDescriptorMatcher* matcher = matrix->GetMatcher();
  matcher->SetAllowReflection(options.AllowReflection);
  matcher->SetRefinePose(options.Refine != "none");
  matcher->SetRefineTranslation(options.Refine == "rigid");
  matcher->SetSymmetryTolerance(options.SymmetryTolerance);
  matcher->SetSweepStep(options.SweepStep);
  matcher->SetPoseCriterion(options.PoseCriterion == "nve"
                              ? vtkShapeSimDescriptorMatcher::VolumeError
                              : vtkShapeSimDescriptorMatcher::OutsideFractions);
  matrix->SetController(mpi::Controller());
  vtkNew<vtkStringArray> names;
  for (size_t i = 0; i < n; ++i)
  {
    matrix->AddInputData(descriptors->GetBlock(static_cast<unsigned int>(i)));
    names->InsertNextValue(files[i]);
  }
  matrix->SetNames(names);
  ProgressBar progress(
    options.Common, "scoring", static_cast<size_t>(matrix->GetNumberOfLocalRows()));
  progress.Follow(matrix);
  mpi::Collectively([&] { RunAlgorithm(matrix); });
  progress.Done();
  vtkTable* table = matrix->GetOutput();
  std::vector<double> scores(n * n);
  for (size_t j = 0; j < n; ++j)
  {
    vtkDataArray* column = vtkDataArray::SafeDownCast(table->GetColumn(static_cast<vtkIdType>(j)));
    for (size_t i = 0; i < n; ++i)
    {
      scores[i * n + j] = column->GetTuple1(static_cast<vtkIdType>(i));
    }
  }
  const double scoreSeconds = SecondsSince(scoring);

  // Rank 0 reports and writes; the others wait for it, so all exit alike.
  mpi::Collectively(
    [&]
    {
      if (!mpi::IsRoot())
      {
        return;
      }
      nlohmann::json report;
      report["shapes"] = n;
      report["resolution"] = resolution;
      report["bins"] = options.Bins;
      report["allow_reflection"] = options.AllowReflection;

      // The CSV and the picture appear together or not at all: both are
      // staged (written and checked) and committed after the report is made.
      OutputFiles output;
      if (!options.Output.empty())
      {
        std::ostringstream out;
        out << std::setprecision(10);
        out << "query";
        for (const std::string& file : files)
          out << "," << CsvField(file);
        out << "\n";
        for (size_t i = 0; i < n; ++i)
        {
          out << CsvField(files[i]);
          for (size_t j = 0; j < n; ++j)
            out << "," << scores[i * n + j];
          out << "\n";
        }
        output.Stage(options.Output, out.str());
        report["matrix"] = options.Output;
      }
      else
      {
        report["nve"] = nlohmann::json::array();
        for (size_t i = 0; i < n; ++i)
        {
          report["nve"].push_back(
            std::vector<double>(scores.begin() + i * n, scores.begin() + (i + 1) * n));
        }
      }
      report["files"] = files;
      report["skipped"] = skippedFiles;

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
          nlohmann::json members = nlohmann::json::array();
          for (size_t i = 0; i < n; ++i)
            if (grouping->GetGroup(static_cast<vtkIdType>(i)) == g)
              members.push_back(files[i]);
          list.push_back(members);
        }
        report["groups"] = { { "threshold", options.Group },
          { "count", grouping->GetNumberOfGroups() },
          { "members", list } };
      }

      std::ostringstream summary;
      if (!labels.empty())
      {
        vtkNew<vtkShapeSimRetrievalMetrics> metrics;
        metrics->Compute(
          table, Strings(labels), sources.empty() ? nullptr : Strings(sources).Get());
        vtkNew<vtkTable> cells;
        metrics->GetConfusionTable(cells);
        nlohmann::json confusion;
        for (vtkIdType c = 0; c < cells->GetNumberOfRows(); ++c)
          confusion[cells->GetValueByName(c, "label").ToString()]
                   [cells->GetValueByName(c, "nearest_label").ToString()] =
                     cells->GetValueByName(c, "count").ToInt();
        nlohmann::json misses = nlohmann::json::array();
        for (size_t i = 0; i < n; ++i)
        {
          const int nearest = metrics->GetNearest(static_cast<vtkIdType>(i));
          if (metrics->GetAveragePrecision(static_cast<vtkIdType>(i)) >= 0.0 &&
              labels[nearest] != labels[i])
          {
            misses.push_back({ { "query", files[i] },
              { "label", labels[i] },
              { "nearest", files[nearest] },
              { "nearest_label", labels[nearest] },
              { "nve", scores[i * n + nearest] } });
          }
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
        {
          summary << "  miss: " << miss["query"].get<std::string>() << " ("
                  << miss["label"].get<std::string>() << ") -> "
                  << miss["nearest"].get<std::string>() << " ("
                  << miss["nearest_label"].get<std::string>() << ")\n";
        }
      }

      // The heat map, beside the CSV unless --png says where.
      std::string picture = options.Picture;
      if (picture.empty() && !options.Output.empty())
      {
        picture = (std::filesystem::path(options.Output).replace_extension(".png")).string();
      }
      if (!picture.empty() && picture != "none")
      {
        vtkNew<vtkStringArray> shortNames;
        for (const std::string& file : files)
          shortNames->InsertNextValue(
            std::filesystem::path(file).parent_path().filename().string() + "/" +
            std::filesystem::path(file).stem().string());
        vtkNew<vtkShapeSimMatrixHeatMap> heatMap;
        heatMap->SetInputData(table);
        heatMap->SetNames(shortNames);
        if (groups->GetNumberOfValues() > 0)
        {
          heatMap->SetGroups(groups);
        }
        if (!labels.empty())
        {
          heatMap->SetClassLabels(Strings(labels));
        }
        heatMap->SetTitle(("NVE, " + std::to_string(n) + " shapes, resolution " +
                           std::to_string(options.Resolution) +
                           (options.AllowReflection ? ", reflections allowed" : ""))
                            .c_str());
        vtkNew<vtkShapeSimErrorObserver> errors;
        errors->ObserveErrorsOf(heatMap);
        heatMap->Update();
        if (heatMap->GetErrorCode() != 0 || errors->HasErrors())
        {
          throw InternalError("heat map: " + errors->GetFirstError());
        }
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
      std::string text;
      if (options.Common.Json)
      {
        text = JsonText(report) + "\n";
      }
      else
      {
        text = summary.str();
        if (!options.Output.empty())
          text += "matrix: " + options.Output + "\n";
      }
      output.Commit();
      std::cout << text << std::flush;
    });
  return ExitCode::Success;
}
}

Command RegisterMatrixCommand(CLI::App& app)
{
  auto options = std::make_shared<MatrixOptions>();
  {
    vtkNew<vtkShapeSimDescriptorMatcher> defaults;
    options->SymmetryTolerance = defaults->GetSymmetryTolerance();
    options->SweepStep = defaults->GetSweepStep();
  }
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
  sub->add_flag("--allow-reflection", options->AllowReflection, "Let mirror images match");
  sub
    ->add_option("--refine",
      options->Refine,
      "Pose refinement after the flip search: rigid (rotation and shift), rotation, or none")
    ->capture_default_str()
    ->check(CLI::IsMember({ "rigid", "rotation", "none" }));
  sub
    ->add_option("--symmetry-tolerance",
      options->SymmetryTolerance,
      "Relative difference of principal moments below which their axes are interchangeable")
    ->capture_default_str()
    ->check(CLI::Range(0.0, 1.0));
  sub
    ->add_option("--sweep-step,--angle-step",
      options->SweepStep,
      "Degrees between the rotations tried about the axis of a near-cylindrical pair")
    ->capture_default_str()
    ->check(CLI::Range(1.0, 90.0));
  sub
    ->add_option("--pose-criterion",
      options->PoseCriterion,
      "What ranks candidate poses: dv (symmetric difference, the paper's) or nve")
    ->capture_default_str()
    ->check(CLI::IsMember({ "dv", "nve" }));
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
