// shapesim compare: how alike two closed surfaces are (Novotni & Klein): the
// normalised volume error after pose alignment, its two halves, and with
// --out the files that show why (aligned surfaces with deviation maps, both
// distance fields, the histograms as CSV and as a chart, a rendered view).
#include "LoadValidatedSurface.h"
#include "ShapeSimApp.h"

#include "vtkImageData.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkShapeSimDeviationView.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimHistogramChart.h"
#include "vtkShapeSimRenderWindowFactory.h"
#include "vtkShapeSimShapeComparison.h"
#include "vtkShapeSimSignedDistanceField.h"
#include "vtkTable.h"

#include <array>
#include <chrono>
#include <exception>
#include <filesystem>
#include <future>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <system_error>
#include <thread>
#include <utility>

namespace shapesim
{
namespace
{
struct CompareOptions
{
  CommonOptions Common;
  std::string FileA;
  std::string FileB;
  std::string OutputDirectory;
  int Resolution = 128;
  int AlignmentResolution = 0;
  int Bins = 200;
  std::string Backend = "exact";
  std::string GL;
  std::string Propagation = "euclidean";
  bool AllowReflection = false;
  double SymmetryTolerance = -1.0;
  double SweepStep = -1.0;
};

using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point start)
{
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// A picture algorithm's PNG bytes; its failure named by `what`.
std::string PngOf(vtkAlgorithm* picture, const std::string& path, const std::string& what)
{
  UpdateOrThrow(picture, what, what + ": ");
  return PngBytes(vtkImageData::SafeDownCast(picture->GetOutputDataObject(0)), path);
}

std::string Fixed(double value, int digits)
{
  std::ostringstream text;
  text << std::fixed << std::setprecision(digits) << value;
  return text.str();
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

// One surface read and validated, or the exception that stopped it, and how
// long it took (wall clock).
struct LoadAttempt
{
  LoadedSurface Loaded;
  std::exception_ptr Failure;
  double Seconds = 0.0;
  void Run(const std::string& path)
  {
    const auto start = Clock::now();
    try
    {
      this->Loaded = LoadValidatedSurface(path);
    }
    catch (...)
    {
      this->Failure = std::current_exception();
    }
    this->Seconds = SecondsSince(start);
  }
};

// A and B read and validated at once (one core each), with the errors of one
// after the other: A's error when both fail, B's only when A is fine.
std::pair<LoadedSurface, LoadedSurface> LoadBoth(const std::string& fileA,
  const std::string& fileB,
  nlohmann::json& timings)
{
  LoadAttempt a, b;
  std::thread reading;
  try
  {
    reading = std::thread([&b, &fileB] { b.Run(fileB); });
  }
  catch (const std::system_error&)
  {
    b.Run(fileB); // no second thread: one after the other
  }
  a.Run(fileA);
  if (reading.joinable())
  {
    reading.join();
  }
  for (const LoadAttempt* attempt : { &a, &b })
  {
    if (attempt->Failure)
    {
      std::rethrow_exception(attempt->Failure);
    }
  }
  timings["read_a"] = a.Seconds;
  timings["read_b"] = b.Seconds;
  return { std::move(a.Loaded), std::move(b.Loaded) };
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
  sub
    ->add_option("--backend",
      options->Backend,
      "Distance field: exact, or zbuffer (the paper's slice renderings)")
    ->check(CLI::IsMember({ "exact", "zbuffer" }))
    ->capture_default_str();
  sub
    ->add_option("--gl",
      options->GL,
      "OpenGL for zbuffer and the pictures: osmesa, egl or auto (default: $SHAPESIM_GL, "
      "else auto)")
    ->check(CLI::IsMember({ "osmesa", "egl", "auto" }));
  sub
    ->add_option("--propagation",
      options->Propagation,
      "zbuffer: slices to 3D by the exact Euclidean min_k sqrt(d_k^2 + dz^2) (euclidean, the "
      "default: NVE within 5% of the exact backend's at resolution 128, 11% at 64) or by the "
      "paper's D3D = d_xy + |dz| sweeps (d3d: 16-18% above, D3D overestimates away from the "
      "surface)")
    ->check(CLI::IsMember({ "d3d", "euclidean" }))
    ->capture_default_str();
  sub->add_flag("--allow-reflection",
    options->AllowReflection,
    "Also consider mirror images (e.g. match a left bone to a right one)");
  sub
    ->add_option("--symmetry-tolerance",
      options->SymmetryTolerance,
      "Relative difference below which two principal moments count as equal")
    ->check(CLI::Range(0.0, 1.0));
  sub
    ->add_option("--sweep-step,--angle-step",
      options->SweepStep,
      "Degrees between the rotations tried about a near-symmetry axis")
    ->check(CLI::Range(0.1, 90.0));
  AddCommonOptions(sub, options->Common);
  AddStrictOption(sub);

  auto run = [options]() -> int
  {
    const auto started = Clock::now();
    if (!options->OutputDirectory.empty())
    {
      CheckReplaceableOutputFolder(options->OutputDirectory, "report.json");
    }
    // The pictures' first OpenGL context loads the driver (Mesa's llvmpipe:
    // 0.07-0.09 s here). With the exact backend nothing else makes OpenGL
    // calls, so it loads on a worker while the shapes are read and compared.
    std::future<void> driverLoaded;
    if (!options->OutputDirectory.empty() && options->Backend == "exact")
    {
      driverLoaded = std::async(std::launch::async,
        [gl = options->GL] { vtkShapeSimRenderWindowFactory::PreloadBackend(gl.c_str()); });
    }
    nlohmann::json timings = nlohmann::json::object();
    auto [a, b] = LoadBoth(options->FileA, options->FileB, timings);
    Log(options->Common, "comparing " + a.File + " with " + b.File);

    vtkNew<vtkShapeSimShapeComparison> comparison;
    comparison->SetMovingData(a.Surface);
    comparison->SetFixedData(b.Surface);
    comparison->SetResolution(options->Resolution);
    comparison->SetAlignmentResolution(options->AlignmentResolution);
    comparison->SetNumberOfBins(options->Bins);
    comparison->SetBackend(options->Backend == "zbuffer" ? vtkShapeSimSignedDistanceField::ZBuffer
                                                         : vtkShapeSimSignedDistanceField::Exact);
    comparison->SetRenderBackend(options->GL.c_str());
    comparison->SetZBufferPropagation(options->Propagation == "euclidean"
                                        ? vtkShapeSimSignedDistanceField::Euclidean
                                        : vtkShapeSimSignedDistanceField::PaperD3D);
    comparison->SetAllowReflection(options->AllowReflection);
    comparison->SetSymmetryTolerance(options->SymmetryTolerance);
    comparison->SetSweepStep(options->SweepStep);
    // Only the files of --out show the deviation maps.
    comparison->SetComputeDeviationMaps(!options->OutputDirectory.empty());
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

    std::vector<double> transform(16);
    for (int r = 0; r < 4; ++r)
    {
      for (int c = 0; c < 4; ++c)
      {
        transform[4 * r + c] = comparison->GetMatrix()->GetElement(r, c);
      }
    }
    const int* dims = comparison->GetGridDimensions();
    nlohmann::json report = {
      { "a", a.File },
      { "b", b.File },
      { "nve", comparison->GetNormalizedVolumeError() },
      { "nve_ab", comparison->GetNormalizedVolumeErrorAB() },
      { "nve_ba", comparison->GetNormalizedVolumeErrorBA() },
      { "mean_exterior_distance_ab", comparison->GetMeanExteriorDistanceAB() },
      { "mean_exterior_distance_ba", comparison->GetMeanExteriorDistanceBA() },
      { "transform", transform },
      { "scale", comparison->GetScale() },
      { "symmetric_difference", comparison->GetSymmetricDifference() },
      { "alignment_case", comparison->GetAlignmentCase() },
      { "candidates", comparison->GetNumberOfCandidates() },
      { "reflected", comparison->GetReflected() },
      { "resolution", options->Resolution },
      { "grid", { dims[0], dims[1], dims[2] } },
      { "bins", options->Bins },
      { "backend", options->Backend },
      { "warnings", comparison->GetWarnings() },
    };
    if (options->Backend == "zbuffer")
    {
      report["gl"] = options->GL.empty() ? "default" : options->GL;
      report["propagation"] = options->Propagation;
    }
    for (const std::string& warning : comparison->GetWarnings())
    {
      Log(options->Common, "warning: " + warning);
    }

    // Every file is written and checked into a temporary folder; the folder
    // takes its place only when all are whole and nothing else can fail.
    std::unique_ptr<OutputFolder> folder;
    if (!options->OutputDirectory.empty())
    {
      const auto start = Clock::now();
      CheckReplaceableOutputFolder(options->OutputDirectory, "report.json");
      folder = std::make_unique<OutputFolder>(options->OutputDirectory);
      const std::string shown = options->OutputDirectory;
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
        if (driverLoaded.valid())
        {
          driverLoaded.get();
        }
        auto [nameA, nameB] = DisplayNames(a.File, b.File);
        vtkNew<vtkShapeSimHistogramChart> chart;
        chart->SetInputData(table);
        chart->SetRenderBackend(options->GL.c_str());
        chart->SetTitle(("NVE = " + Fixed(comparison->GetNormalizedVolumeError(), 3) + "   (" +
                         nameA + " vs " + nameB + ")")
                          .c_str());
        chart->SetLabelA(("h_A: " + nameB + " inside offset hulls of " + nameA).c_str());
        chart->SetLabelB(("h_B: " + nameA + " inside offset hulls of " + nameB).c_str());
        chartBytes = PngOf(chart, name("histograms.png"), "histogram chart");
        vtkNew<vtkShapeSimDeviationView> view;
        view->SetInputData(0, comparison->GetOutput(0));
        view->SetInputData(1, comparison->GetOutput(1));
        view->SetRenderBackend(options->GL.c_str());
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
      folder->Write("A_aligned.vtp", encoded[0]);
      folder->Write("B.vtp", encoded[1]);
      folder->Write("fields.vti", encoded[2]);
      folder->Write("histograms.csv", CsvText(curves, 17));
      folder->Write("histograms.png", chartBytes);
      folder->Write("compare.png", viewBytes);
      nlohmann::json files = report;
      files["files"] = { "A_aligned.vtp",
        "B.vtp",
        "fields.vti",
        "histograms.csv",
        "histograms.png",
        "compare.png",
        "report.json" };
      folder->Write("report.json", JsonText(files) + "\n");
      timings["write_outputs"] = SecondsSince(start);
      report["out"] = options->OutputDirectory;
    }
    timings["total"] = SecondsSince(started);
    report["timings"] = timings;

    std::string text;
    if (options->Common.Json)
    {
      text = JsonText(report) + "\n";
    }
    else
    {
      text = "NVE " + Fixed(comparison->GetNormalizedVolumeError(), 6) + "  (A->B " +
             Fixed(comparison->GetNormalizedVolumeErrorAB(), 6) + ", B->A " +
             Fixed(comparison->GetNormalizedVolumeErrorBA(), 6) + ")  symmetric difference " +
             Fixed(comparison->GetSymmetricDifference(), 4) + "\n";
    }
    if (folder)
    {
      folder->Commit();
      Log(options->Common, "wrote " + options->OutputDirectory);
    }
    std::cout << text << std::flush;
    return ExitCode::Success;
  };
  return { sub, run };
}
}
