// Times the signed distance backends of vtkShapeSimSignedDistanceField on a
// real bone at several resolutions, with Open3D's RaycastingScene (unsigned,
// through Python) and VTK's vtkImplicitPolyDataDistance (serial: it is not
// thread-safe) on the same grid, and checks that the values agree.
//
//   BenchmarkDistanceField [--mesh PLY] [--resolutions 64,128,256]
//     [--gl osmesa,egl] [--python /usr/bin/python3] [--no-open3d] [--no-vtk]
//     [--vtk-max-resolution N] [--no-warm-up]
//
// Prints a Markdown table on stdout and, per resolution, the exact backend's
// time against Open3D's. Before the first timed run the exact backend runs
// once untimed on a 16-point grid (unless --no-warm-up), so the process's
// one-time start-up (the SMP thread pool, first use of the libraries' code
// and heap) is not charged to the first row; Open3D's Python start-up and
// import are likewise outside its timed call. A benchmark, not a test:
// nothing here is registered with ctest.
#include "vtkShapeSimSignedDistanceField.h"

#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkImplicitPolyDataDistance.h"
#include "vtkNew.h"
#include "vtkPLYReader.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace
{
std::vector<std::string> Split(const std::string& text)
{
  std::vector<std::string> parts;
  std::stringstream stream(text);
  std::string part;
  while (std::getline(stream, part, ','))
  {
    if (!part.empty())
    {
      parts.push_back(part);
    }
  }
  return parts;
}

struct Run
{
  bool Ok = false;
  double Seconds = 0.0;
  vtkSmartPointer<vtkImageData> Field;
  std::string Error;
};

Run RunFilter(vtkPolyData* mesh,
  int resolution,
  int backend,
  const std::string& gl,
  int slicesPerRender)
{
  vtkNew<vtkShapeSimSignedDistanceField> filter;
  filter->SetInputData(mesh);
  filter->SetResolution(resolution);
  filter->SetBackend(backend);
  filter->SetRenderBackend(gl.c_str());
  filter->SetSlicesPerRender(slicesPerRender);
  const auto start = std::chrono::steady_clock::now();
  filter->Update();
  Run run;
  run.Seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.Ok = filter->GetErrorCode() == 0 &&
           filter->GetOutput()->GetPointData()->GetArray("SignedDistance") != nullptr;
  if (!run.Ok)
  {
    run.Error = "failed (error code " + std::to_string(filter->GetErrorCode()) + ")";
  }
  run.Field = filter->GetOutput();
  return run;
}

const float* Values(vtkImageData* image)
{
  return vtkFloatArray::SafeDownCast(image->GetPointData()->GetArray("SignedDistance"))
    ->GetPointer(0);
}

// Error statistics of `values` against the exact field, in voxels.
struct Agreement
{
  double MaxNear = 0.0;    // |error| within 2 voxels of the surface
  double MaxBelow = 0.0;   // largest amount below the truth (|value| < |truth|)
  double MeanFar = 0.0;    // mean |error| farther than 2 voxels
  double MaxAll = 0.0;     // |error| anywhere
  double SignsRight = 1.0; // fraction right among points farther than half a voxel
};

Agreement Compare(const float* values, const float* exact, vtkIdType n, double h, bool unsigned_)
{
  Agreement a;
  double farSum = 0.0;
  vtkIdType farCount = 0, signCount = 0, signRight = 0;
  for (vtkIdType i = 0; i < n; ++i)
  {
    const double truth = unsigned_ ? std::abs(exact[i]) : exact[i];
    const double error = (values[i] - truth) / h;
    a.MaxAll = std::max(a.MaxAll, std::abs(error));
    if (std::abs(truth) <= 2 * h)
    {
      a.MaxNear = std::max(a.MaxNear, std::abs(error));
    }
    else
    {
      farSum += std::abs(error);
      ++farCount;
    }
    a.MaxBelow = std::max(a.MaxBelow, (std::abs(truth) - std::abs(values[i])) / h);
    if (std::abs(truth) > 0.5 * h)
    {
      ++signCount;
      signRight += (values[i] < 0) == (truth < 0);
    }
  }
  a.MeanFar = farCount ? farSum / farCount : 0.0;
  a.SignsRight = signCount ? static_cast<double>(signRight) / signCount : 1.0;
  return a;
}

std::string Fixed(double value, int digits)
{
  std::ostringstream text;
  text << std::fixed << std::setprecision(digits) << value;
  return text.str();
}
}

int main(int argc, char** argv)
{
  std::string meshPath = std::string(SHAPESIM_SHARED_DATA) + "/bones/MC22/femur_r.ply";
  std::vector<int> resolutions = { 64, 128, 256 };
  std::vector<std::string> gls = { "osmesa", "egl" };
  std::string python = "/usr/bin/python3";
  bool open3d = true, vtk = true, warmUp = true;
  int vtkMaxResolution = 256;
  for (int i = 1; i < argc; ++i)
  {
    const std::string arg = argv[i];
    auto next = [&]() -> std::string
    {
      if (i + 1 >= argc)
      {
        std::cerr << arg << " needs a value" << std::endl;
        std::exit(2);
      }
      return argv[++i];
    };
    if (arg == "--mesh")
      meshPath = next();
    else if (arg == "--resolutions")
    {
      resolutions.clear();
      for (const auto& r : Split(next()))
        resolutions.push_back(std::stoi(r));
    }
    else if (arg == "--gl")
      gls = Split(next());
    else if (arg == "--python")
      python = next();
    else if (arg == "--no-open3d")
      open3d = false;
    else if (arg == "--no-vtk")
      vtk = false;
    else if (arg == "--vtk-max-resolution")
      vtkMaxResolution = std::stoi(next());
    else if (arg == "--no-warm-up")
      warmUp = false;
    else
    {
      std::cerr << "usage: " << argv[0]
                << " [--mesh PLY] [--resolutions 64,128,256] [--gl osmesa,egl] [--python PATH]"
                   " [--no-open3d] [--no-vtk] [--vtk-max-resolution N] [--no-warm-up]"
                << std::endl;
      return arg == "--help" ? 0 : 2;
    }
  }

  vtkNew<vtkPLYReader> reader;
  reader->SetFileName(meshPath.c_str());
  reader->Update();
  vtkPolyData* mesh = reader->GetOutput();
  if (mesh->GetNumberOfPolys() == 0)
  {
    std::cerr << meshPath << ": no triangles" << std::endl;
    return 2;
  }
  std::cout << "Mesh: " << meshPath << " (" << mesh->GetNumberOfPolys() << " triangles), "
            << "vtkSMPTools backend " << vtkSMPTools::GetBackend() << ", "
            << vtkSMPTools::GetEstimatedNumberOfThreads() << " threads\n\n";
  if (warmUp)
  {
    RunFilter(mesh, 16, vtkShapeSimSignedDistanceField::Exact, "", 0);
  }
  std::vector<std::string> summary;
  std::cout << "| N | grid | points | method | seconds | max err near (vox) | max below (vox) "
               "| mean err far (vox) | signs right |\n";
  std::cout << "|---|---|---|---|---|---|---|---|---|\n";

  for (const int n : resolutions)
  {
    Run exact = RunFilter(mesh, n, vtkShapeSimSignedDistanceField::Exact, "", 0);
    if (!exact.Ok)
    {
      std::cerr << "exact backend failed at N=" << n << std::endl;
      return 1;
    }
    vtkImageData* grid = exact.Field;
    const int* dims = grid->GetDimensions();
    const double h = grid->GetSpacing()[0];
    const vtkIdType points = grid->GetNumberOfPoints();
    const float* truth = Values(grid);
    const std::string gridText =
      std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" + std::to_string(dims[2]);
    auto row =
      [&](const std::string& method, double seconds, const Agreement* a, const std::string& note)
    {
      std::cout << "| " << n << " | " << gridText << " | " << points << " | " << method << " | "
                << Fixed(seconds, 3) << " | ";
      if (a)
      {
        std::cout << Fixed(a->MaxNear, 4) << " | " << Fixed(a->MaxBelow, 4) << " | "
                  << Fixed(a->MeanFar, 4) << " | "
                  << (note == "unsigned" ? std::string("n/a")
                                         : Fixed(100.0 * a->SignsRight, 3) + "%")
                  << " |";
      }
      else
      {
        std::cout << note << " | | | |";
      }
      std::cout << "\n" << std::flush;
    };
    row("exact (reference)", exact.Seconds, nullptr, "-");

    for (const auto& gl : gls)
    {
      for (const int batch : { 1, 8, 0 })
      {
        Run z = RunFilter(mesh, n, vtkShapeSimSignedDistanceField::ZBuffer, gl, batch);
        const std::string name = "zbuffer " + gl +
                                 (batch == 0 ? ", all slices that fit 2048x2048 per render"
                                             : ", " + std::to_string(batch) + " slice(s)/render");
        if (!z.Ok)
        {
          row(name, z.Seconds, nullptr, z.Error);
          continue;
        }
        const Agreement a = Compare(Values(z.Field), truth, points, h, false);
        row(name, z.Seconds, &a, "");
      }
    }

    if (open3d)
    {
      const double* o = grid->GetOrigin();
      const std::string raw = "/tmp/shapesim-benchmark-open3d.raw";
      std::ostringstream command;
      command << std::setprecision(17) << python << " " << SHAPESIM_OPEN3D_SCRIPT << " '"
              << meshPath << "' " << dims[0] << " " << dims[1] << " " << dims[2] << " " << o[0]
              << " " << o[1] << " " << o[2] << " " << h << " " << raw;
      FILE* pipe = popen(command.str().c_str(), "r");
      double seconds = -1.0;
      if (pipe)
      {
        if (std::fscanf(pipe, "%lf", &seconds) != 1)
        {
          seconds = -1.0;
        }
        pclose(pipe);
      }
      std::vector<float> distances(points);
      std::ifstream in(raw, std::ios::binary);
      if (seconds >= 0.0 &&
          in.read(reinterpret_cast<char*>(distances.data()), points * sizeof(float)))
      {
        const Agreement a = Compare(distances.data(), truth, points, h, true);
        row("Open3D compute_distance (unsigned)", seconds, &a, "unsigned");
        summary.push_back("N = " + std::to_string(n) + ": exact " + Fixed(exact.Seconds, 3) +
                          " s, Open3D " + Fixed(seconds, 3) + " s, ratio " +
                          Fixed(seconds / exact.Seconds, 2) + "x, max |difference| " +
                          Fixed(a.MaxAll, 6) + " voxel");
      }
      else
      {
        row("Open3D compute_distance (unsigned)", 0.0, nullptr, "unavailable");
      }
      std::remove(raw.c_str());
    }

    if (vtk && n <= vtkMaxResolution)
    {
      vtkNew<vtkImplicitPolyDataDistance> distance;
      distance->SetInput(mesh);
      std::vector<float> values(points);
      const auto start = std::chrono::steady_clock::now();
      for (vtkIdType i = 0; i < points; ++i)
      {
        double p[3];
        grid->GetPoint(i, p);
        values[i] = static_cast<float>(distance->EvaluateFunction(p));
      }
      const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const Agreement a = Compare(values.data(), truth, points, h, false);
      row("vtkImplicitPolyDataDistance (serial)", seconds, &a, "");
    }
  }
  if (!summary.empty())
  {
    std::cout << "\nExact backend against Open3D (same grid, same run):\n";
    for (const auto& line : summary)
    {
      std::cout << "  " << line << "\n";
    }
  }
  return 0;
}
