// ReadValidateBenchmark: the first step of every command, reading a mesh with
// vtkShapeSimMeshReader and validating it with vtkShapeSimSurfaceValidator
// (winding-number fallback on, as `shapesim` runs it), in one process, so the
// figures leave out the program's start. Prints the median and the fastest
// of `repeats` runs for the read, the validation and both, in wall and in CPU
// time (on a loaded machine the CPU time is the steadier figure).
//   ReadValidateBenchmark [mesh, default bones/MC22/femur_r.ply] [repeats, default 9]
//                         [--large-pages: the shapesim program's heap policy]
#include "ProcessMemory.h"
#include "vtkShapeSimMeshReader.h"
#include "vtkShapeSimSurfaceValidator.h"

#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkTimerLog.h"

#include <algorithm>
#include <ctime>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

int main(int argc, char* argv[])
{
  const std::string mesh =
    argc > 1 ? argv[1] : std::string(SHAPESIM_SHARED_DATA) + "/bones/MC22/femur_r.ply";
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 9;
  if (argc > 3 && std::string(argv[3]) == "--large-pages")
  {
    shapesim::UseLargeHeapPages();
  }
  std::vector<double> read, validate, readCpu, validateCpu;
  vtkIdType faces = 0;
  for (int r = 0; r < repeats; ++r)
  {
    const std::clock_t cpuStart = std::clock();
    const double start = vtkTimerLog::GetUniversalTime();
    vtkNew<vtkShapeSimMeshReader> reader;
    reader->SetFileName(mesh.c_str());
    reader->Update();
    const double middle = vtkTimerLog::GetUniversalTime();
    const std::clock_t cpuMiddle = std::clock();
    vtkNew<vtkShapeSimSurfaceValidator> validator;
    validator->SetWindingNumberFallback(true);
    validator->SetInputConnection(reader->GetOutputPort());
    validator->Update();
    const double end = vtkTimerLog::GetUniversalTime();
    const std::clock_t cpuEnd = std::clock();
    if (reader->GetErrorCode() || validator->GetErrorCode())
    {
      std::cerr << mesh << ": not read and validated\n";
      return 1;
    }
    faces = validator->GetOutput()->GetNumberOfPolys();
    read.push_back(middle - start);
    validate.push_back(end - middle);
    readCpu.push_back(static_cast<double>(cpuMiddle - cpuStart) / CLOCKS_PER_SEC);
    validateCpu.push_back(static_cast<double>(cpuEnd - cpuMiddle) / CLOCKS_PER_SEC);
  }
  auto report = [](const char* what, std::vector<double> seconds, std::vector<double> cpu)
  {
    std::sort(seconds.begin(), seconds.end());
    std::sort(cpu.begin(), cpu.end());
    std::cout << "| " << what << " | " << std::setprecision(3) << 1e3 * seconds[seconds.size() / 2]
              << " | " << 1e3 * seconds.front() << " | " << 1e3 * cpu[cpu.size() / 2] << " |\n";
  };
  std::vector<double> both(read.size()), bothCpu(read.size());
  for (size_t i = 0; i < read.size(); ++i)
  {
    both[i] = read[i] + validate[i];
    bothCpu[i] = readCpu[i] + validateCpu[i];
  }
  std::cout << mesh << ": " << faces << " triangles, " << repeats
            << " runs\n\n| step | median wall (ms) | fastest wall (ms) | median CPU (ms) "
               "|\n|---|---|---|---|\n";
  report("read (vtkShapeSimMeshReader)", read, readCpu);
  report("validate (vtkShapeSimSurfaceValidator)", validate, validateCpu);
  report("read + validate", both, bothCpu);
  return 0;
}
