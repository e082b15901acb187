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

#include "vtkShapeSimScoreMatrix.h"
#include "vtkTable.h"

#include <filesystem>

namespace shapesim
{
namespace
{
int RunMatrix(const MatrixOptions& options)
{
  const auto start = Clock::now();
  CheckBins(options.Shapes.Bins);
  if (options.Shapes.Inputs.empty() == options.Shapes.Index.empty())
    throw UsageError("give either INPUTS or --index");
  if (!options.Output.empty() && std::filesystem::is_directory(options.Output))
    throw UsageError(options.Output + " is a folder; -o names the CSV file");
  // A read-only or missing target fails now, not after the work (on every
  // rank in a collective: no rank fails alone).
  mpi::Collectively(
    [&]
    {
      if (mpi::IsRoot() && !options.Output.empty())
        CheckOutputPath(options.Output);
      if (mpi::IsRoot() && !options.Picture.empty() && options.Picture != "none")
        CheckOutputPath(options.Picture);
    });
  DescribedCollection shapes;
  DescribeCollection(options.Common, options.Shapes, shapes);
  const double describeSeconds = SecondsSince(start);

  // Rows r, r + P, ... on rank r; every rank gets the matrix.
  const auto scoring = Clock::now();
  const auto n = static_cast<size_t>(shapes.Files->GetNumberOfValues());
  vtkNew<vtkShapeSimScoreMatrix> matrix;
  ConfigureMatcher(matrix->GetMatcher(), options.Matcher);
  matrix->SetController(mpi::Controller());
  for (unsigned int i = 0; i < n; ++i)
    matrix->AddInputData(shapes.Descriptors->GetBlock(i));
  matrix->SetNames(shapes.Files);
  ProgressBar progress(
    options.Common, "scoring", static_cast<size_t>(matrix->GetNumberOfLocalRows()));
  progress.Follow(matrix);
  mpi::Collectively([&] { RunAlgorithm(matrix); });
  progress.Done();
  vtkTable* table = matrix->GetOutput();
  const double scoreSeconds = SecondsSince(scoring);
  const nlohmann::json timings = { { "validate_seconds", shapes.ValidateSeconds },
    { "describe_seconds", describeSeconds },
    { "score_seconds", scoreSeconds },
    { "pairs", n * n },
    { "ms_per_pair", 1000.0 * scoreSeconds / static_cast<double>(n * n) } };

  // Rank 0 reports and writes; the others wait for it, so all exit alike.
  mpi::OnRoot(
    [&]
    {
      OutputFiles output; // the CSV and the picture together or not at all
      const std::string text = MatrixReport(options, table, shapes, timings, start, output);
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
  sub->add_option("inputs", options->Shapes.Inputs, "Mesh files, or folders searched for meshes");
  sub->add_option("--index",
    options->Shapes.Index,
    "Use the shapes of this index (built by `shapesim index`) instead of INPUTS");
  sub->add_option("-o,--output",
    options->Output,
    "CSV file: header row and first column are the inputs as given (without it, the matrix "
    "goes into the JSON)");
  sub->add_option("--labels",
    options->Shapes.Labels,
    "CSV 'file,...,class' (paths relative to it): print nearest-neighbour accuracy, mean "
    "average precision, first tier and a confusion summary");
  sub
    ->add_option("--label-by",
      options->Shapes.LabelBy,
      "Label column(s) of --labels, comma-separated (e.g. class,side)")
    ->capture_default_str();
  sub->add_option("--unseen-by",
    options->Shapes.UnseenBy,
    "Column of --labels (e.g. subject): a query sees only shapes with another value, i.e. "
    "retrieval on subjects it has never seen");
  sub->add_option("--group",
    options->Group,
    "Group shapes whose NVE is at most THRESHOLD (single linkage, paper Fig. 8)");
  sub->add_option("--png",
    options->Picture,
    "Heat map picture (default: the CSV's name with .png; 'none' for no picture)");
  AddMatcherOptions(sub, options->Matcher);
  AddLatticeOptions(sub,
    options->Shapes.Resolution,
    options->Shapes.Bins,
    "Lattice voxels per cbrt(volume) of each shape");
  sub->add_flag("--skip-bad",
    options->Shapes.SkipBad,
    "Leave out the files that cannot be used (named on stderr and in the JSON's \"skipped\"); "
    "default: stop at the first (every file is read and validated before any is described)");
  AddCommonOptions(sub, options->Common);
  AddStrictOption(sub);
  return { sub, [options] { return RunMatrix(*options); } };
}
}
