// ReaderBenchmark: reads one mesh written as VTP in five encodings with
// vtkShapeSimMeshReader (ShapeSim's parser, plus its checks and
// triangulation) and with vtkXMLPolyDataReader + vtkTriangleFilter, and
// prints the median wall time of each and the peak memory each adds (a
// forked child per read, its peak RSS against an idle child's).
//   ReaderBenchmark [mesh, default bones/JIA_MRI/pelvis.ply] [repeats, default 5]
#include "vtkShapeSimMeshReader.h"

#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkTriangleFilter.h"
#include "vtkXMLPolyDataReader.h"
#include "vtkXMLPolyDataWriter.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

namespace
{
vtkIdType ReadOwn(const std::string& path)
{
  vtkNew<vtkShapeSimMeshReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  return reader->GetErrorCode() == 0 ? reader->GetOutput()->GetNumberOfPolys() : -1;
}

vtkIdType ReadVtk(const std::string& path)
{
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(path.c_str());
  vtkNew<vtkTriangleFilter> triangles;
  triangles->SetInputConnection(reader->GetOutputPort());
  triangles->Update();
  return triangles->GetOutput()->GetNumberOfPolys();
}

double MedianSeconds(const std::function<vtkIdType()>& read, int repeats, vtkIdType& faces)
{
  std::vector<double> times;
  for (int i = 0; i < repeats; ++i)
  {
    const auto start = std::chrono::steady_clock::now();
    faces = read();
    times.push_back(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
}

// Peak resident memory (KiB) of a forked child that runs `work`.
long ChildPeakKiB(const std::function<void()>& work)
{
  const pid_t pid = fork();
  if (pid == 0)
  {
    work();
    _exit(0);
  }
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  return usage.ru_maxrss;
}
}

int main(int argc, char* argv[])
{
  const std::string mesh =
    argc > 1 ? argv[1] : std::string(SHAPESIM_SHARED_DATA) + "/bones/JIA_MRI/pelvis.ply";
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
  vtkNew<vtkShapeSimMeshReader> source;
  source->SetFileName(mesh.c_str());
  source->Update();
  if (source->GetErrorCode() != 0)
  {
    std::cerr << mesh << ": not read (error code " << source->GetErrorCode() << ")\n";
    return 1;
  }
  const auto dir =
    std::filesystem::temp_directory_path() / ("shapesim-readers-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  std::cout << mesh << ": " << source->GetOutput()->GetNumberOfPoints() << " points, "
            << source->GetOutput()->GetNumberOfPolys() << " triangles; median of " << repeats
            << " reads\n";
  std::printf("%-16s %9s %9s %9s %7s %11s %11s\n",
    "encoding",
    "MB",
    "own s",
    "VTK s",
    "VTK/own",
    "own +MB",
    "VTK +MB");
  const long idle = ChildPeakKiB([] {});
  {
    // The same mesh through ShapeSim's PLY parser, for scale.
    vtkIdType faces = 0;
    const double own = MedianSeconds([&] { return ReadOwn(mesh); }, repeats, faces);
    const long ownPeak = ChildPeakKiB([&] { ReadOwn(mesh); }) - idle;
    std::printf("%-16s %9.2f %9.3f %9s %7s %11.1f %11s\n",
      "source (own)",
      std::filesystem::file_size(mesh) / 1e6,
      own,
      "-",
      "-",
      ownPeak / 1024.0,
      "-");
  }
  struct Encoding
  {
    const char* Name;
    int Mode; // 0 ascii, 1 binary, 2 appended
    bool Base64;
    int Compressor; // 0 none, 1 zlib, 2 lzma
  };
  for (const Encoding& e : { Encoding{ "ascii", 0, false, 0 },
         Encoding{ "binary", 1, true, 0 },
         Encoding{ "appended-raw", 2, false, 0 },
         Encoding{ "appended-zlib", 2, false, 1 },
         Encoding{ "binary-lzma", 1, true, 2 } })
  {
    const std::string path = (dir / (std::string(e.Name) + ".vtp")).string();
    vtkNew<vtkXMLPolyDataWriter> writer;
    writer->SetInputData(source->GetOutput());
    e.Mode == 0   ? writer->SetDataModeToAscii()
    : e.Mode == 1 ? writer->SetDataModeToBinary()
                  : writer->SetDataModeToAppended();
    writer->SetEncodeAppendedData(e.Base64);
    e.Compressor == 0   ? writer->SetCompressorTypeToNone()
    : e.Compressor == 1 ? writer->SetCompressorTypeToZLib()
                        : writer->SetCompressorTypeToLZMA();
    writer->SetFileName(path.c_str());
    writer->Write();
    vtkIdType ownFaces = 0, vtkFaces = 0;
    const double own = MedianSeconds([&] { return ReadOwn(path); }, repeats, ownFaces);
    const double vtk = MedianSeconds([&] { return ReadVtk(path); }, repeats, vtkFaces);
    const long ownPeak = ChildPeakKiB([&] { ReadOwn(path); }) - idle;
    const long vtkPeak = ChildPeakKiB([&] { ReadVtk(path); }) - idle;
    std::printf("%-16s %9.2f %9.3f %9.3f %7.2f %11.1f %11.1f%s\n",
      e.Name,
      std::filesystem::file_size(path) / 1e6,
      own,
      vtk,
      vtk / own,
      ownPeak / 1024.0,
      vtkPeak / 1024.0,
      ownFaces == vtkFaces ? "" : "  (face counts differ!)");
  }
  std::filesystem::remove_all(dir);
  return 0;
}
