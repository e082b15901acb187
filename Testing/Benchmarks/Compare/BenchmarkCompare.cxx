// Measures the comparison of two real bones end to end (read + validate,
// alignment, both distance fields, histograms, deviation maps) for the exact
// and z-buffer backends at several resolutions, and prints a Markdown table
// with the per-step wall-clock times and the NVE each gives, plus the ratio
// of the two backends' times and NVEs in the same run.
#include "vtkShapeSimShapeComparison.h"
#include "vtkShapeSimSignedDistanceField.h"
#include "vtkShapeSimSurfaceLoader.h"

#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkTimerLog.h"

#include <cstdlib>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

int main(int argc, char** argv)
{
  std::string fileA = std::string(SHAPESIM_SHARED_DATA) + "/bones/TLEM2_MRI/femur_r.ply";
  std::string fileB = std::string(SHAPESIM_SHARED_DATA) + "/bones/LHDL_CT/femur_r.ply";
  std::vector<int> resolutions = { 64, 128, 256 };
  std::string gl = "";
  int repeats = 1;
  int propagation = vtkShapeSimSignedDistanceField::Euclidean; // compare's default
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i)
  {
    if (!std::strcmp(argv[i], "--resolutions") && i + 1 < argc)
    {
      resolutions.clear();
      std::stringstream list(argv[++i]);
      for (std::string item; std::getline(list, item, ',');)
      {
        resolutions.push_back(std::atoi(item.c_str()));
      }
    }
    else if (!std::strcmp(argv[i], "--gl") && i + 1 < argc)
    {
      gl = argv[++i];
    }
    else if (!std::strcmp(argv[i], "--propagation") && i + 1 < argc)
    {
      propagation = !std::strcmp(argv[++i], "euclidean") ? vtkShapeSimSignedDistanceField::Euclidean
                                                         : vtkShapeSimSignedDistanceField::PaperD3D;
    }
    else if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc)
    {
      repeats = std::max(1, std::atoi(argv[++i]));
    }
    else if (!std::strcmp(argv[i], "--help"))
    {
      std::cout << "BenchmarkCompare [A B] [--resolutions 64,128,256] [--gl osmesa|egl] "
                   "[--repeats N] [--propagation d3d|euclidean]\n";
      return 0;
    }
    else
    {
      files.push_back(argv[i]);
    }
  }
  if (files.size() == 2)
  {
    fileA = files[0];
    fileB = files[1];
  }

  vtkNew<vtkTimerLog> timer;
  vtkSmartPointer<vtkPolyData> surfaces[2];
  double readSeconds[2];
  const std::string paths[2] = { fileA, fileB };
  for (int s = 0; s < 2; ++s)
  {
    vtkNew<vtkShapeSimSurfaceLoader> loader;
    timer->StartTimer();
    surfaces[s] = loader->Load(paths[s]);
    timer->StopTimer();
    readSeconds[s] = timer->GetElapsedTime();
    if (!surfaces[s])
    {
      std::cerr << paths[s] << ": not loaded (error code " << loader->GetErrorCode() << ")"
                << std::endl;
      return 2;
    }
  }
  std::cout << "A: " << fileA << " (" << surfaces[0]->GetNumberOfCells() << " triangles, read "
            << std::fixed << std::setprecision(3) << readSeconds[0] << " s)\n"
            << "B: " << fileB << " (" << surfaces[1]->GetNumberOfCells() << " triangles, read "
            << readSeconds[1] << " s)\n"
            << "zbuffer propagation: "
            << vtkShapeSimSignedDistanceField::GetPropagationName(propagation) << "\n"
            << "hardware threads: " << std::thread::hardware_concurrency() << ", best of "
            << repeats << "\n\n";
  std::cout << "| resolution | backend | grid | alignment s | field A s | field B s | "
               "histograms s | deviation s | total s | NVE |\n"
               "|---|---|---|---|---|---|---|---|---|---|\n";
  for (int resolution : resolutions)
  {
    std::map<int, std::pair<double, double>> totals; // backend -> (seconds, nve)
    for (int backend :
      { vtkShapeSimSignedDistanceField::Exact, vtkShapeSimSignedDistanceField::ZBuffer })
    {
      std::map<std::string, double> best;
      double bestTotal = 1e300, nve = 0.0;
      const int* dims = nullptr;
      for (int r = 0; r < repeats; ++r)
      {
        vtkNew<vtkShapeSimShapeComparison> comparison;
        comparison->SetMovingData(surfaces[0]);
        comparison->SetFixedData(surfaces[1]);
        comparison->SetResolution(resolution);
        comparison->SetBackend(backend);
        comparison->SetRenderBackend(gl.c_str());
        comparison->SetZBufferPropagation(propagation);
        timer->StartTimer();
        comparison->Update();
        timer->StopTimer();
        if (comparison->GetErrorCode() != 0)
        {
          std::cerr << "comparison failed at resolution " << resolution << std::endl;
          return 1;
        }
        if (timer->GetElapsedTime() < bestTotal)
        {
          bestTotal = timer->GetElapsedTime();
          best.clear();
          for (const auto& [name, seconds] : comparison->GetTimings())
          {
            best[name] = seconds;
          }
          nve = comparison->GetNormalizedVolumeError();
          static int keep[3];
          std::copy(comparison->GetGridDimensions(), comparison->GetGridDimensions() + 3, keep);
          dims = keep;
        }
      }
      totals[backend] = { bestTotal, nve };
      std::cout << "| " << resolution << " | "
                << vtkShapeSimSignedDistanceField::GetBackendName(backend) << " | " << dims[0]
                << "x" << dims[1] << "x" << dims[2] << " | " << best["alignment"] << " | "
                << best["distance_field_a"] << " | " << best["distance_field_b"] << " | "
                << best["histograms"] << " | " << best["deviation_maps"] << " | " << bestTotal
                << " | " << std::setprecision(4) << nve << std::setprecision(3) << " |\n";
    }
    std::cout << "| " << resolution << " | zbuffer / exact | | | | | | | "
              << totals[1].first / totals[0].first << " | " << std::setprecision(4)
              << totals[1].second / totals[0].second << std::setprecision(3) << " |\n";
  }
  return 0;
}
