#include "ShapeSimApp.h"

#include "vtkNew.h"
#include "vtkOBJWriter.h"
#include "vtkPLYWriter.h"
#include "vtkPolyData.h"
#include "vtkPolyDataWriter.h"
#include "vtkSTLWriter.h"
#include "vtkXMLPolyDataWriter.h"

#include <algorithm>
#include <cctype>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <random>
#include <system_error>

namespace shapesim
{
void AddCommonOptions(CLI::App* sub, CommonOptions& options)
{
  sub->add_flag("--json", options.Json, "Print one JSON object on stdout");
  sub->add_flag("-q,--quiet", options.Quiet, "No log lines on stderr");
}

void PrintJson(const nlohmann::json& object)
{
  // Non-finite numbers would make invalid JSON; nlohmann writes them as null.
  std::cout << object.dump(2) << std::endl;
}

void Log(const CommonOptions& options, const std::string& line)
{
  if (!options.Quiet)
  {
    std::cerr << "shapesim: " << line << std::endl;
  }
}

void WriteFileAtomically(const std::string& path,
  const std::function<bool(const std::string&)>& write)
{
  namespace fs = std::filesystem;
  const fs::path target(path);
  if (target.has_parent_path() && !fs::is_directory(target.parent_path()))
  {
    throw InputError(path, "output directory does not exist");
  }
  // Same directory, so the rename is atomic; keep the extension, since VTK
  // writers and readers choose the format by it.
  std::random_device entropy;
  const fs::path temporary = target.parent_path() / (".shapesim-" + std::to_string(entropy()) +
                                                      "-" + target.filename().string());
  bool written = false;
  try
  {
    written = write(temporary.string());
  }
  catch (...)
  {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw;
  }
  std::error_code error;
  if (!written)
  {
    fs::remove(temporary, error);
    throw InternalError("could not write " + path);
  }
  fs::rename(temporary, target, error);
  if (error)
  {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw InternalError("could not write " + path + ": " + error.message());
  }
}

void WriteSurface(const std::string& path, vtkPolyData* surface)
{
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(),
    extension.end(),
    extension.begin(),
    [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  auto writeWith = [&](auto writer)
  {
    WriteFileAtomically(path,
      [&](const std::string& temporary)
      {
        writer->SetFileName(temporary.c_str());
        writer->SetInputData(surface);
        return writer->Write() == 1;
      });
  };
  if (extension == ".vtp")
  {
    vtkNew<vtkXMLPolyDataWriter> writer;
    // Inline binary, not appended: Debian's ParaView 5.11 fails to parse
    // appended data with libexpat 2.5.0-1+deb12u5 (fine with +deb12u1).
    writer->SetDataModeToBinary();
    writer->SetCompressorTypeToZLib();
    writeWith(writer.Get());
  }
  else if (extension == ".vtk")
  {
    vtkNew<vtkPolyDataWriter> writer;
    writer->SetFileTypeToBinary();
    writeWith(writer.Get());
  }
  else if (extension == ".stl")
  {
    vtkNew<vtkSTLWriter> writer;
    writer->SetFileTypeToBinary();
    writeWith(writer.Get());
  }
  else if (extension == ".ply")
  {
    vtkNew<vtkPLYWriter> writer;
    writer->SetFileTypeToBinary();
    writeWith(writer.Get());
  }
  else if (extension == ".obj")
  {
    vtkNew<vtkOBJWriter> writer;
    writeWith(writer.Get());
  }
  else
  {
    throw UsageError(path + ": cannot write a surface with extension '" + extension +
                     "' (use .vtp, .vtk, .stl, .ply or .obj)");
  }
}
}
