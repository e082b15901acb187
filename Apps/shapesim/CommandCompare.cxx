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
#include "vtkShapeSimShapeComparison.h"
#include "vtkShapeSimSignedDistanceField.h"
#include "vtkTable.h"
#include "vtkXMLImageDataWriter.h"
#include "vtkXMLPolyDataWriter.h"

#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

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

// Runs `algorithm`, turning its error into the exception of its class.
void UpdateOrThrow(vtkAlgorithm* algorithm, const std::string& what)
{
  vtkNew<vtkShapeSimErrorObserver> observer;
  observer->ObserveErrorsOf(algorithm);
  algorithm->Update();
  if (!observer->HasErrors() && algorithm->GetErrorCode() == 0)
  {
    return;
  }
  const std::string message =
    what + ": " + (observer->HasErrors() ? observer->GetFirstError() : "failed");
  if (algorithm->GetErrorCode() == vtkShapeSimErrorCode::BadInput)
  {
    throw InputError("", message);
  }
  throw InternalError(message);
}

template<typename Writer>
std::string XmlOf(vtkDataObject* data, const std::string& path)
{
  vtkNew<Writer> writer;
  writer->SetInputData(data);
  // Inline binary, not appended: Debian's ParaView 5.11 fails to parse
  // appended data with libexpat 2.5.0-1+deb12u5 (fine with +deb12u1).
  writer->SetDataModeToBinary();
  writer->SetCompressorTypeToZLib();
  return XmlBytes(writer, path);
}

std::string PngOf(vtkAlgorithm* picture, const std::string& path, const std::string& what)
{
  UpdateOrThrow(picture, what);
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

// --out may name a new directory in an existing one, or an earlier compare
// output (it holds report.json), which is then replaced. Checked before the
// work starts (so a read-only target fails at once) and again before writing.
void CheckOutputDirectory(const std::string& directory)
{
  namespace fs = std::filesystem;
  std::error_code error;
  fs::path target = fs::absolute(directory, error).lexically_normal();
  if (!target.has_filename())
  {
    target = target.parent_path();
  }
  if (error || !fs::is_directory(target.parent_path(), error))
  {
    throw InputError(directory, "the parent directory of --out does not exist");
  }
  if (fs::exists(target, error) &&
      !(fs::is_directory(target, error) && fs::exists(target / "report.json", error)))
  {
    throw InputError(directory,
      "--out exists and is not an earlier compare output (no report.json); not overwriting it");
  }
  CheckOutputFolder(directory);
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
      CheckOutputDirectory(options->OutputDirectory);
    }
    nlohmann::json timings = nlohmann::json::object();
    auto load = [&](const std::string& path, const char* key)
    {
      const auto start = Clock::now();
      LoadedSurface loaded = LoadValidatedSurface(path);
      timings[key] = SecondsSince(start);
      return loaded;
    };
    LoadedSurface a = load(options->FileA, "read_a");
    LoadedSurface b = load(options->FileB, "read_b");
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
      if (observer->HasErrors() || comparison->GetErrorCode() != 0)
      {
        const std::string message = observer->HasErrors() ? observer->GetFirstError() : "failed";
        if (comparison->GetErrorCode() == vtkShapeSimErrorCode::BadInput)
        {
          throw InputError(a.File + " vs " + b.File, message);
        }
        if (comparison->GetErrorCode() == vtkShapeSimErrorCode::NoGraphicsContext)
        {
          throw InternalError("no OpenGL context for the z-buffer backend: " + message);
        }
        throw InternalError(message);
      }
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
      CheckOutputDirectory(options->OutputDirectory);
      folder = std::make_unique<OutputFolder>(options->OutputDirectory);
      const std::string shown = options->OutputDirectory;
      auto name = [&](const char* file) { return (std::filesystem::path(shown) / file).string(); };
      folder->Write("A_aligned.vtp",
        XmlOf<vtkXMLPolyDataWriter>(comparison->GetOutput(0), name("A_aligned.vtp")));
      folder->Write("B.vtp", XmlOf<vtkXMLPolyDataWriter>(comparison->GetOutput(1), name("B.vtp")));
      folder->Write(
        "fields.vti", XmlOf<vtkXMLImageDataWriter>(comparison->GetOutput(2), name("fields.vti")));
      vtkTable* table = vtkTable::SafeDownCast(comparison->GetOutput(3));
      {
        std::ostringstream csv;
        csv << "offset,h_A,h_B\n" << std::setprecision(17);
        for (vtkIdType j = 0; j < table->GetNumberOfRows(); ++j)
        {
          csv << table->GetValueByName(j, "offset").ToDouble() << ","
              << table->GetValueByName(j, "h_A").ToDouble() << ","
              << table->GetValueByName(j, "h_B").ToDouble() << "\n";
        }
        folder->Write("histograms.csv", csv.str());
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
      folder->Write("histograms.png", PngOf(chart, name("histograms.png"), "histogram chart"));
      vtkNew<vtkShapeSimDeviationView> view;
      view->SetInputData(0, comparison->GetOutput(0));
      view->SetInputData(1, comparison->GetOutput(1));
      view->SetRenderBackend(options->GL.c_str());
      view->SetTitleA(("A: " + nameA + " (aligned onto B)").c_str());
      view->SetTitleB(("B: " + nameB).c_str());
      view->SetColourBarTitle("distance to the other");
      folder->Write("compare.png", PngOf(view, name("compare.png"), "deviation view"));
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
