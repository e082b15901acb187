// shapesim compare: how alike two closed surfaces are (Novotni & Klein): the
// normalised volume error after pose alignment, its two halves, and with
// --out the files that show why (aligned surfaces with deviation maps, both
// distance fields, the histograms as CSV and as a chart, a rendered view).
#include "LoadValidatedSurface.h"
#include "ShapeSimApp.h"
#include "SharedOptions.h"
#include "SharedReports.h"

#include "vtkNew.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimShapeComparison.h"

#include <array>
#include <iostream>
#include <memory>

namespace shapesim
{
namespace
{
struct CompareOptions
{
  CommonOptions Common;
  std::string FileA, FileB, OutputDirectory;
  int Resolution = 128;
  int AlignmentResolution = 0;
  int Bins = 200;
  std::string Backend = "exact", GL, Propagation = "euclidean";
  PoseSearchOptions Pose;
};

int RunCompare(const CompareOptions& options)
{
  const auto started = Clock::now();
  // Every file is written and checked into a temporary folder; the folder
  // takes its place only when all are whole and nothing else can fail.
  std::unique_ptr<ComparisonFolder> folder;
  if (!options.OutputDirectory.empty())
  {
    folder = std::make_unique<ComparisonFolder>(
      options.OutputDirectory, options.GL, options.Backend == "exact");
  }
  std::array<double, 2> readSeconds{};
  auto [a, b] = LoadValidatedSurfaces(options.FileA, options.FileB, readSeconds);
  nlohmann::json timings = { { "read_a", readSeconds[0] }, { "read_b", readSeconds[1] } };
  Log(options.Common, "comparing " + a.File + " with " + b.File);
  if (folder)
  {
    folder->PreloadDriver();
  }

  vtkNew<vtkShapeSimShapeComparison> comparison;
  comparison->SetMovingData(a.Surface);
  comparison->SetFixedData(b.Surface);
  comparison->SetResolution(options.Resolution);
  comparison->SetAlignmentResolution(options.AlignmentResolution);
  comparison->SetNumberOfBins(options.Bins);
  comparison->SetBackend(DistanceBackend(options.Backend));
  comparison->SetRenderBackend(options.GL.c_str());
  comparison->SetZBufferPropagation(ZBufferPropagation(options.Propagation));
  comparison->SetAllowReflection(options.Pose.AllowReflection);
  comparison->SetSymmetryTolerance(options.Pose.SymmetryTolerance);
  comparison->SetSweepStep(options.Pose.SweepStep);
  // Only the files of --out show the deviation maps.
  comparison->SetComputeDeviationMaps(folder != nullptr);
  {
    vtkNew<vtkShapeSimErrorObserver> observer;
    observer->ObserveErrorsOf(comparison);
    comparison->Update();
    const bool noContext = comparison->GetErrorCode() == vtkShapeSimErrorCode::NoGraphicsContext;
    ThrowIfFailed(comparison,
      observer,
      a.File + " vs " + b.File,
      noContext ? "no OpenGL context for the z-buffer backend: " : "");
  }
  for (const auto& [name, seconds] : comparison->GetTimings())
  {
    timings[name] = seconds;
  }
  nlohmann::json report = ComparisonJson(comparison, a.File, b.File);
  for (const std::string& warning : comparison->GetWarnings())
  {
    Log(options.Common, "warning: " + warning);
  }

  if (folder)
  {
    folder->Write(comparison, report, timings);
    report["out"] = options.OutputDirectory;
  }
  timings["total"] = SecondsSince(started);
  report["timings"] = timings;
  const std::string text =
    options.Common.Json ? JsonText(report) + "\n" : ComparisonText(comparison);
  if (folder)
  {
    folder->Commit();
    Log(options.Common, "wrote " + options.OutputDirectory);
  }
  std::cout << text << std::flush;
  return ExitCode::Success;
}
}

Command RegisterCompareCommand(CLI::App& app)
{
  auto options = std::make_shared<CompareOptions>();
  CLI::App* sub = app.add_subcommand("compare",
    "How alike two closed surfaces are: pose alignment of A onto B, signed distance fields "
    "on one grid, distance histograms and the normalised volume error (NVE; 0 = identical)");
  sub->add_option("A", options->FileA, "The surface moved onto B")->required();
  sub->add_option("B", options->FileB, "The fixed surface")->required();
  sub->add_option("--out",
    options->OutputDirectory,
    "Write A_aligned.vtp, B.vtp, fields.vti, histograms.csv, histograms.png, compare.png and "
    "report.json into this directory (created whole or not at all)");
  sub
    ->add_option("--resolution",
      options->Resolution,
      "Voxels along the longest side of the common distance-field grid")
    ->check(CLI::Range(16, 1024))
    ->capture_default_str();
  sub
    ->add_option("--alignment-resolution",
      options->AlignmentResolution,
      "Voxels along the longest side of the pose search's occupancy grid (default: "
      "min(resolution, 64))")
    ->check(CLI::Range(8, 1024));
  sub->add_option("--bins", options->Bins, "Histogram bins over [0, d_max]")
    ->check(CLI::Range(1, 100000))
    ->capture_default_str();
  AddBackendOption(
    sub, options->Backend, "Distance field: exact, or zbuffer (the paper's slice renderings)");
  AddGLOption(sub,
    options->GL,
    "OpenGL for zbuffer and the pictures: osmesa, egl or auto (default: $SHAPESIM_GL, else auto)");
  AddPropagationOption(sub,
    options->Propagation,
    "zbuffer: slices to 3D by the exact Euclidean min_k sqrt(d_k^2 + dz^2) (euclidean, the "
    "default: NVE within 5% of the exact backend's at resolution 128, 11% at 64) or by the "
    "paper's D3D = d_xy + |dz| sweeps (d3d: 16-18% above, D3D overestimates away from the "
    "surface)");
  AddPoseSearchOptions(sub,
    options->Pose,
    "Also consider mirror images (e.g. match a left bone to a right one)",
    "Degrees between the rotations tried about a near-symmetry axis",
    false);
  AddCommonOptions(sub, options->Common);
  AddStrictOption(sub);
  return { sub, [options] { return RunCompare(*options); } };
}
}
