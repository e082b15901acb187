// The corruption suite of Documentation/imperfect-meshes.md: for clean bones,
// holes covering 1, 5, 10, 20 % of the area, 5 % of the faces flipped in
// patches, a duplicated sheet, two overlapping copies as soup, all vertices
// unmerged, 2 % of the faces deleted at random. Each corrupted mesh goes
// through the validator (winding-number fallback on, as `shapesim` does) and
// is compared with its clean original at compare's default resolution (128):
// NVE and relative volume error. Then the cost of the winding-number sign
// against the parity votes on one closed femur, at 128 points along it.
// --backend zbuffer: the same suite with the z-buffer distance field (both
// shapes; the corrupted ones signed by winding number), beside the exact NVE.
// --only NAME,...: the corruptions whose names start with one of these.
// --no-fill: the validator's FillLargeHoles off (large holes left open for the
// winding number, as before the faired fills). --verbose: each defect's action
// to stderr.
// --volume-study: where the volume error of holed bones comes from: the
// volume of {w > 1/2} at 64, 128 and 256 cells along the longest side for the
// clean bone (the grid's own error) and for each hole fraction (the spanning
// of the holes), against the clean bone's divergence-theorem volume.
#include "CorruptedMeshes.h"

#include "vtkShapeSimDistanceGrid.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimExactDistance.h"
#include "vtkShapeSimShapeComparison.h"
#include "vtkShapeSimSignedDistanceField.h"
#include "vtkShapeSimSurfaceLoader.h"
#include "vtkShapeSimSurfaceValidator.h"
#include "vtkShapeSimWindingNumber.h"

#include "vtkFeatureEdges.h"
#include "vtkFillHolesFilter.h"
#include "vtkMassProperties.h"
#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"
#include "vtkTimerLog.h"
#include "vtkTriangleFilter.h"

#include <algorithm>
#include <cstring>
#include <ctime>
#include <functional>
#include <iomanip>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

using namespace shapesim_test;

namespace
{
std::string Path(const std::string& bone)
{
  return std::string(SHAPESIM_SHARED_DATA) + "/bones/" + bone;
}

struct Validated
{
  vtkSmartPointer<vtkPolyData> Surface;
  vtkShapeSimSurfaceReport Report;
  std::string Error;
};

// --no-fill: large holes left open, as before the faired fills.
bool FillLargeHoles = true;
// --verbose: every defect's action to stderr.
bool Verbose = false;

Validated Validate(vtkPolyData* mesh)
{
  vtkNew<vtkShapeSimSurfaceValidator> validator;
  validator->SetWindingNumberFallback(true);
  validator->SetFillLargeHoles(FillLargeHoles);
  validator->SetInputData(mesh);
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(validator);
  validator->Update();
  Validated v;
  v.Report = validator->GetReport();
  v.Error = errors->GetFirstError();
  if (validator->GetErrorCode() == 0)
  {
    v.Surface = validator->GetOutput();
  }
  return v;
}

std::string Defects(const vtkShapeSimSurfaceReport& report)
{
  std::string text;
  for (const auto& d : report.Defects)
  {
    if (d.Kind != "coincident_points" && d.Kind != "unused_points")
    {
      text += (text.empty() ? "" : ", ") + d.Kind + " x" + std::to_string(d.Count);
    }
  }
  return text.empty() ? "none" : text;
}

// The exact field's time on `surface` at the grid of `dims`: the fastest of
// `repeats` runs (a loaded machine only ever adds time) and that run's CPU.
struct Timed
{
  double Wall = 1e300, Cpu = 0.0;
};
void TimeExactField(vtkPolyData* surface, bool byWindingNumber, const int dims[3],
  const double origin[3], double spacing, std::vector<float>& values, Timed& timed)
{
  vtkNew<vtkShapeSimExactDistance> exact;
  exact->SetSurface(surface);
  exact->SetSurfaceClosed(!byWindingNumber);
  exact->SetSignByWindingNumber(byWindingNumber);
  const double start = vtkTimerLog::GetUniversalTime();
  const std::clock_t cpuStart = std::clock();
  exact->Compute(dims, origin, spacing, values.data());
  const double wall = vtkTimerLog::GetUniversalTime() - start;
  if (wall < timed.Wall)
  {
    timed.Wall = wall;
    timed.Cpu = static_cast<double>(std::clock() - cpuStart) / CLOCKS_PER_SEC;
  }
}

// The exact field signed by parity and by winding number on the closed bone,
// then by winding number on open versions of it (holes punched, validated
// without fills; two overlapping copies, validated: the walk's worst and best
// open cases), all on the clean bone's grid of 128 points along its length,
// each `repeats` times, alternated. "walked": the points of the grid that the
// occupancy's crossing walk decides (the rest are evaluated one by one).
double SignCost(const std::string& bone, int repeats)
{
  vtkNew<vtkShapeSimSurfaceLoader> loader;
  auto surface = loader->Load(Path(bone));
  if (!surface)
  {
    std::cerr << Path(bone) << ": not loaded (error code " << loader->GetErrorCode() << ")\n";
    return 0.0;
  }
  vtkNew<vtkShapeSimDistanceGrid> grid;
  grid->SetResolution(128);
  grid->ComputeFromBounds(surface->GetBounds());
  int dims[3];
  double origin[3];
  grid->GetDimensions(dims);
  grid->GetOrigin(origin);
  const double spacing = grid->GetSpacing();
  const size_t n = static_cast<size_t>(dims[0]) * dims[1] * dims[2];

  const bool fill = FillLargeHoles;
  FillLargeHoles = false;
  const TriangleMesh mesh = FromPolyData(surface);
  struct Case
  {
    std::string Name;
    vtkSmartPointer<vtkPolyData> Surface;
    Timed Time;
    std::vector<float> Values;
  };
  std::vector<Case> cases;
  cases.push_back({ "closed, parity sign", surface, {}, std::vector<float>(n) });
  cases.push_back({ "closed, winding-number sign", surface, {}, std::vector<float>(n) });
  for (const auto& [name, corrupted] :
    { std::make_pair(std::string("holes 1 %, not filled"), PunchHoles(mesh, 0.01)),
      std::make_pair(std::string("holes 5 %, not filled"), PunchHoles(mesh, 0.05)),
      std::make_pair(std::string("two overlapping copies (0.5 deg)"), OverlappingCopies(mesh, 0.5)) })
  {
    const Validated v = Validate(ToPolyData(corrupted));
    if (v.Surface)
    {
      cases.push_back({ name + ", winding-number sign", v.Surface, {}, std::vector<float>(n) });
    }
  }
  FillLargeHoles = fill;
  for (int r = 0; r < std::max(1, repeats); ++r)
  {
    for (size_t c = 0; c < cases.size(); ++c)
    {
      TimeExactField(cases[c].Surface, c > 0, dims, origin, spacing, cases[c].Values, cases[c].Time);
    }
  }
  size_t differ = 0;
  for (size_t i = 0; i < n; ++i)
  {
    differ += (cases[0].Values[i] < 0) != (cases[1].Values[i] < 0) ? 1 : 0;
  }
  std::cout << "\n" << bone << ", " << surface->GetNumberOfPolys() << " triangles, grid "
            << dims[0] << "x" << dims[1] << "x" << dims[2] << " (" << n
            << " points); closed: parity and winding-number signs differ at " << differ
            << " points\n\n| surface, sign | triangles | field (s) | CPU (s) | ratio to the parity sign "
               "| walked |\n|---|---|---|---|---|---|\n";
  for (const Case& c : cases)
  {
    vtkNew<vtkShapeSimWindingNumber> winding;
    winding->SetSurface(c.Surface);
    std::vector<unsigned char> occupancy(n);
    winding->ComputeOccupancy(dims, origin, spacing, occupancy.data());
    std::cout << "| " << c.Name << " | " << c.Surface->GetNumberOfPolys() << " | "
              << std::setprecision(3) << c.Time.Wall << " | " << c.Time.Cpu << " | "
              << c.Time.Wall / cases[0].Time.Wall << " | ";
    if (&c == &cases[0])
    {
      std::cout << "- |\n";
    }
    else
    {
      std::cout << std::setprecision(3) << 100.0 * winding->GetNumberOfWalkedPoints() / n << " % |\n";
    }
  }
  return cases[1].Time.Wall / cases[0].Time.Wall;
}

// Volume of {w > 1/2} of the (validated) surface at `resolution` cells along
// its longest side.
double OccupancyVolume(vtkPolyData* surface, int resolution)
{
  vtkNew<vtkShapeSimWindingNumber> winding;
  winding->SetSurface(surface);
  double volume = 0.0, centroid[3], inertia[9];
  return winding->ComputeOccupancyMoments(resolution, volume, centroid, inertia) ? volume : 0.0;
}

// Divergence-theorem volume after closing every hole with vtkFillHolesFilter
// (each boundary loop triangulated as one polygon: a flat-ish patch, no
// fairing), or 0 when something stays open.
double FilledVolume(vtkPolyData* surface, vtkIdType& open)
{
  vtkNew<vtkFillHolesFilter> fill;
  fill->SetInputData(surface);
  fill->SetHoleSize(1e30);
  vtkNew<vtkTriangleFilter> triangles;
  triangles->SetInputConnection(fill->GetOutputPort());
  vtkNew<vtkFeatureEdges> edges;
  edges->SetInputConnection(triangles->GetOutputPort());
  edges->BoundaryEdgesOn();
  edges->NonManifoldEdgesOff();
  edges->FeatureEdgesOff();
  edges->ManifoldEdgesOff();
  edges->Update();
  open = edges->GetOutput()->GetNumberOfLines();
  vtkNew<vtkMassProperties> mass;
  mass->SetInputConnection(triangles->GetOutputPort());
  mass->Update();
  return mass->GetVolume();
}

void VolumeStudy(const std::vector<std::string>& bones)
{
  std::cout << "\n| bone | mesh | volume error of {w > 1/2}: 64 cells | 128 cells | 256 cells | "
               "holes filled by vtkFillHolesFilter (divergence theorem) |\n"
               "|---|---|---|---|---|---|\n";
  for (const std::string& bone : bones)
  {
    vtkNew<vtkShapeSimSurfaceLoader> loader;
    auto clean = loader->Load(Path(bone));
    if (!clean)
    {
      std::cerr << Path(bone) << ": not loaded (error code " << loader->GetErrorCode() << ")\n";
      continue;
    }
    const double volume = loader->GetReport().Volume;
    const TriangleMesh mesh = FromPolyData(clean);
    for (double fraction : { 0.0, 0.01, 0.05, 0.10, 0.20 })
    {
      vtkSmartPointer<vtkPolyData> surface = clean;
      if (fraction > 0.0)
      {
        const Validated v = Validate(ToPolyData(PunchHoles(mesh, fraction)));
        if (!v.Surface)
        {
          std::cout << "| " << bone << " | holes " << 100 * fraction << " % | refused: " << v.Error
                    << " | | |\n";
          continue;
        }
        surface = v.Surface;
      }
      std::cout << "| " << bone << " | "
                << (fraction > 0.0 ? "holes " + std::to_string(int(100 * fraction + 0.5)) + " %"
                                   : std::string("clean"));
      for (int resolution : { 64, 128, 256 })
      {
        const double v = OccupancyVolume(surface, resolution);
        std::cout << " | " << std::showpos << std::setprecision(3) << 100.0 * (v - volume) / volume
                  << std::noshowpos << " %";
      }
      vtkIdType open = 0;
      const double filled = FilledVolume(surface, open);
      std::cout << " | " << std::showpos << std::setprecision(3)
                << 100.0 * (filled - volume) / volume << std::noshowpos << " %";
      if (open > 0)
      {
        std::cout << " (" << open << " boundary edges left)";
      }
      std::cout << " |\n" << std::flush;
    }
  }
}
}

int main(int argc, char** argv)
{
  std::vector<std::string> bones = { "MC22/femur_r.ply",
    "JIA_MRI/patella_r.ply",
    "JIA_MRI/pelvis_no_sacrum.ply",
    "TLEM2_MRI/calcn_r.ply" };
  int resolution = 128;
  bool cost = true, zbuffer = false, volumeStudy = false;
  int costRepeats = 1;
  std::vector<std::string> only;
  for (int i = 1; i < argc; ++i)
  {
    if (!std::strcmp(argv[i], "--resolution") && i + 1 < argc)
    {
      resolution = std::atoi(argv[++i]);
    }
    else if (!std::strcmp(argv[i], "--cost-only") && i + 1 < argc)
    {
      costRepeats = std::atoi(argv[++i]);
      std::cout << "threads: " << vtkSMPTools::GetEstimatedNumberOfThreads() << "\n";
      return SignCost("MC22/femur_r.ply", costRepeats) > 0.0 ? 0 : 1;
    }
    else if (!std::strcmp(argv[i], "--no-cost"))
    {
      cost = false;
    }
    else if (!std::strcmp(argv[i], "--backend") && i + 1 < argc)
    {
      zbuffer = !std::strcmp(argv[++i], "zbuffer");
    }
    else if (!std::strcmp(argv[i], "--no-fill"))
    {
      FillLargeHoles = false;
    }
    else if (!std::strcmp(argv[i], "--verbose"))
    {
      Verbose = true;
    }
    else if (!std::strcmp(argv[i], "--volume-study"))
    {
      volumeStudy = true;
    }
    else if ((!std::strcmp(argv[i], "--bones") || !std::strcmp(argv[i], "--only")) && i + 1 < argc)
    {
      std::vector<std::string>& target = !std::strcmp(argv[i], "--bones") ? bones : only;
      target.clear();
      std::string list = argv[++i];
      for (size_t start = 0; start <= list.size();)
      {
        const size_t end = std::min(list.find(',', start), list.size());
        target.push_back(list.substr(start, end - start));
        start = end + 1;
      }
    }
    else
    {
      std::cout << "ImperfectMeshesBenchmark [--bones a.ply,b.ply] [--resolution 128] "
                   "[--no-cost] [--backend exact|zbuffer] [--only holes,5 %] [--volume-study] "
                   "[--no-fill] [--verbose] [--cost-only REPEATS]\n";
      return 0;
    }
  }
  if (volumeStudy)
  {
    VolumeStudy(bones);
    return 0;
  }
  std::cout << "threads: " << vtkSMPTools::GetEstimatedNumberOfThreads()
            << ", hardware threads: " << std::thread::hardware_concurrency() << ", resolution "
            << resolution << "\n\n"
            << (zbuffer ? "| bone | corruption | faces | inside/outside | defects | NVE exact | "
                          "NVE zbuffer | volume error | seconds |\n"
                          "|---|---|---|---|---|---|---|---|---|\n"
                        : "| bone | corruption | faces | inside/outside | defects | NVE | volume "
                          "error | seconds |\n|---|---|---|---|---|---|---|---|\n");
  using Corruption = std::function<TriangleMesh(const TriangleMesh&)>;
  for (const std::string& bone : bones)
  {
    vtkNew<vtkShapeSimSurfaceLoader> loader;
    auto clean = loader->Load(Path(bone));
    if (!clean)
    {
      std::cerr << Path(bone) << ": not loaded (error code " << loader->GetErrorCode() << ")\n";
      return 1;
    }
    const double volume = loader->GetReport().Volume;
    const TriangleMesh mesh = FromPolyData(clean);
    double lo[6];
    clean->GetBounds(lo);
    const double diagonal = std::sqrt(
      std::pow(lo[1] - lo[0], 2) + std::pow(lo[3] - lo[2], 2) + std::pow(lo[5] - lo[4], 2));
    const std::vector<std::pair<std::string, Corruption>> corruptions = {
      { "none (clean)", [](const TriangleMesh& m) { return m; } },
      { "holes 1 %", [](const TriangleMesh& m) { return PunchHoles(m, 0.01); } },
      { "holes 5 %", [](const TriangleMesh& m) { return PunchHoles(m, 0.05); } },
      { "holes 10 %", [](const TriangleMesh& m) { return PunchHoles(m, 0.10); } },
      { "holes 20 %", [](const TriangleMesh& m) { return PunchHoles(m, 0.20); } },
      { "5 % faces flipped in patches",
        [](const TriangleMesh& m) { return FlipPatches(m, 0.05); } },
      { "duplicated sheet (5 %, 0.2 % of diagonal inside)",
        [diagonal](const TriangleMesh& m) { return DuplicateSheet(m, 0.05, -0.002 * diagonal); } },
      { "two overlapping copies as soup (0.5 deg apart)",
        [](const TriangleMesh& m) { return OverlappingCopies(m, 0.5); } },
      { "all vertices unmerged", [](const TriangleMesh& m) { return Soup(m); } },
      { "2 % faces deleted at random",
        [](const TriangleMesh& m) { return DeleteRandomFaces(m, 0.02); } },
    };
    for (const auto& [name, corrupt] : corruptions)
    {
      if (!only.empty() &&
          std::none_of(only.begin(),
            only.end(),
            [&name = name](const std::string& prefix) { return name.rfind(prefix, 0) == 0; }))
      {
        continue;
      }
      const double start = vtkTimerLog::GetUniversalTime();
      const TriangleMesh corrupted = corrupt(mesh);
      const Validated v = Validate(ToPolyData(corrupted));
      std::cout << "| " << bone << " | " << name << " | " << corrupted.Triangles.size() << " | ";
      for (const auto& d : v.Report.Defects)
      {
        std::cerr << (Verbose
                        ? "  " + d.Kind + " x" + std::to_string(d.Count) + ": " + d.Action + "\n"
                        : std::string());
      }
      if (!v.Surface)
      {
        std::cout << "refused | " << v.Error << " | - | - | - |\n" << std::flush;
        continue;
      }
      double nve[2] = { 0.0, 0.0 };
      for (int backend = 0; backend < (zbuffer ? 2 : 1); ++backend)
      {
        vtkNew<vtkShapeSimShapeComparison> comparison;
        comparison->SetMovingData(v.Surface);
        comparison->SetFixedData(clean);
        comparison->SetResolution(resolution);
        comparison->SetBackend(backend ? vtkShapeSimSignedDistanceField::ZBuffer
                                       : vtkShapeSimSignedDistanceField::Exact);
        comparison->Update();
        nve[backend] = comparison->GetErrorCode() ? -1.0 : comparison->GetNormalizedVolumeError();
      }
      const double seconds = vtkTimerLog::GetUniversalTime() - start;
      if (Verbose)
      {
        // Divergence-theorem volume of the repaired triangles (meaningful when
        // they are closed, e.g. all holes filled, even on the winding-number path).
        vtkNew<vtkMassProperties> mass;
        mass->SetInputData(v.Surface);
        mass->Update();
        std::cerr << "  divergence-theorem volume of the output: " << std::showpos
                  << 100.0 * (mass->GetVolume() - volume) / volume << std::noshowpos << " %\n";
      }
      std::cout << (v.Report.InsideOutsideByWindingNumber ? "winding number" : "closed") << " | "
                << Defects(v.Report) << " | " << std::setprecision(4) << nve[0] << " | ";
      if (zbuffer)
      {
        std::cout << nve[1] << " | ";
      }
      std::cout << std::showpos << 100.0 * (v.Report.Volume - volume) / volume << std::noshowpos
                << " % | " << std::setprecision(3) << seconds << " |\n"
                << std::flush;
    }
  }
  if (cost && !zbuffer && only.empty())
  {
    SignCost("MC22/femur_r.ply", costRepeats);
  }
  return 0;
}
