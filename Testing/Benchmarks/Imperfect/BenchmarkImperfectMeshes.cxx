// The corruption suite of Documentation/imperfect-meshes.md: for clean bones,
// holes covering 1, 5, 10, 20 % of the area, 5 % of the faces flipped in
// patches, a duplicated sheet, two overlapping copies as soup, all vertices
// unmerged, 2 % of the faces deleted at random. Each corrupted mesh goes
// through the validator (winding-number fallback on, as `shapesim` does) and
// is compared with its clean original at compare's default resolution (128):
// NVE and relative volume error. Then the cost of the winding-number sign
// against the parity votes on one closed femur, at 128 points along it.
#include "CorruptedMeshes.h"

#include "vtkShapeSimDistanceGrid.h"
#include "vtkShapeSimExactDistance.h"
#include "vtkShapeSimShapeComparison.h"
#include "vtkShapeSimSurfaceLoader.h"
#include "vtkShapeSimSurfaceValidator.h"

#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"
#include "vtkTimerLog.h"

#include <cstring>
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

Validated Validate(vtkPolyData* mesh)
{
  vtkNew<vtkShapeSimSurfaceValidator> validator;
  validator->SetWindingNumberFallback(true);
  validator->SetInputData(mesh);
  validator->Update();
  Validated v;
  v.Report = validator->GetReport();
  v.Error = validator->GetErrorMessage();
  if (v.Error.empty())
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

double SignCost(const std::string& bone)
{
  vtkNew<vtkShapeSimSurfaceLoader> loader;
  auto surface = loader->Load(Path(bone));
  if (!surface)
  {
    std::cerr << loader->GetErrorMessage() << "\n";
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
  std::vector<float> parity(n), winding(n);
  double seconds[2];
  for (int mode = 0; mode < 2; ++mode)
  {
    vtkNew<vtkShapeSimExactDistance> exact;
    exact->SetSurface(surface);
    exact->SetSurfaceClosed(true);
    exact->SetSignByWindingNumber(mode == 1);
    const double start = vtkTimerLog::GetUniversalTime();
    exact->Compute(dims, origin, spacing, (mode ? winding : parity).data());
    seconds[mode] = vtkTimerLog::GetUniversalTime() - start;
  }
  size_t differ = 0;
  for (size_t i = 0; i < n; ++i)
  {
    differ += (parity[i] < 0) != (winding[i] < 0) ? 1 : 0;
  }
  std::cout
    << "\n| surface | triangles | grid | parity sign (s) | winding-number sign (s) | ratio | "
       "points whose sign differs |\n|---|---|---|---|---|---|---|\n"
    << "| " << bone << " | " << surface->GetNumberOfPolys() << " | " << dims[0] << "x" << dims[1]
    << "x" << dims[2] << " | " << std::setprecision(3) << seconds[0] << " | " << seconds[1] << " | "
    << seconds[1] / seconds[0] << " | " << differ << " of " << n << " |\n";
  return seconds[1] / seconds[0];
}
}

int main(int argc, char** argv)
{
  std::vector<std::string> bones = { "MC22/femur_r.ply",
    "JIA_MRI/patella_r.ply",
    "JIA_MRI/pelvis_no_sacrum.ply",
    "TLEM2_MRI/calcn_r.ply" };
  int resolution = 128;
  bool cost = true;
  for (int i = 1; i < argc; ++i)
  {
    if (!std::strcmp(argv[i], "--resolution") && i + 1 < argc)
    {
      resolution = std::atoi(argv[++i]);
    }
    else if (!std::strcmp(argv[i], "--no-cost"))
    {
      cost = false;
    }
    else if (!std::strcmp(argv[i], "--bones") && i + 1 < argc)
    {
      bones.clear();
      std::string list = argv[++i];
      for (size_t start = 0; start <= list.size();)
      {
        const size_t end = std::min(list.find(',', start), list.size());
        bones.push_back(list.substr(start, end - start));
        start = end + 1;
      }
    }
    else
    {
      std::cout << "ImperfectMeshesBenchmark [--bones a.ply,b.ply] [--resolution 128] "
                   "[--no-cost]\n";
      return 0;
    }
  }
  std::cout << "threads: " << vtkSMPTools::GetEstimatedNumberOfThreads()
            << ", hardware threads: " << std::thread::hardware_concurrency() << ", resolution "
            << resolution << "\n\n"
            << "| bone | corruption | faces | inside/outside | defects | NVE | volume error | "
               "seconds |\n|---|---|---|---|---|---|---|---|\n";
  using Corruption = std::function<TriangleMesh(const TriangleMesh&)>;
  for (const std::string& bone : bones)
  {
    vtkNew<vtkShapeSimSurfaceLoader> loader;
    auto clean = loader->Load(Path(bone));
    if (!clean)
    {
      std::cerr << loader->GetErrorMessage() << "\n";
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
      const double start = vtkTimerLog::GetUniversalTime();
      const TriangleMesh corrupted = corrupt(mesh);
      const Validated v = Validate(ToPolyData(corrupted));
      std::cout << "| " << bone << " | " << name << " | " << corrupted.Triangles.size() << " | ";
      if (!v.Surface)
      {
        std::cout << "refused | " << v.Error << " | - | - | - |\n" << std::flush;
        continue;
      }
      vtkNew<vtkShapeSimShapeComparison> comparison;
      comparison->SetMovingData(v.Surface);
      comparison->SetFixedData(clean);
      comparison->SetResolution(resolution);
      comparison->Update();
      const double seconds = vtkTimerLog::GetUniversalTime() - start;
      std::cout << (v.Report.InsideOutsideByWindingNumber ? "winding number" : "closed") << " | "
                << Defects(v.Report) << " | " << std::setprecision(4)
                << comparison->GetNormalizedVolumeError() << " | " << std::showpos
                << 100.0 * (v.Report.Volume - volume) / volume << std::noshowpos << " % | "
                << std::setprecision(3) << seconds << " |\n"
                << std::flush;
    }
  }
  if (cost)
  {
    SignCost("MC22/femur_r.ply");
  }
  return 0;
}
