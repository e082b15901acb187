// The ShapeSimApp.h serialisers only the commands of the command module use
// (CommandModule.h): PNG pictures and surfaces in the mesh formats. Built into
// that module, so the executable does not load VTK's image and mesh writers.
#include "ShapeSimApp.h"

#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkOBJWriter.h"
#include "vtkPLYWriter.h"
#include "vtkPNGWriter.h"
#include "vtkPolyData.h"
#include "vtkPolyDataWriter.h"
#include "vtkSTLWriter.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkUnsignedCharArray.h"
#include "vtkXMLPolyDataWriter.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

namespace shapesim
{
namespace
{
namespace fs = std::filesystem;

std::string ErrnoText(int error)
{
  return std::strerror(error);
}

// The bytes a VTK writer wrote into a file only it knows: a memfd, named
// through /proc, for writers without (working) in-memory output: STL, OBJ,
// PLY.
// vtkPLYWriter insists on a name ending in .ply: it is given a symbolic link
// with the target's temporary name (no data blocks) pointing at the memfd.
template<typename Writer>
std::string BytesThroughMemoryFile(Writer* writer,
  const std::string& path,
  bool needsExtension = false)
{
  const int fd = memfd_create("shapesim-output", MFD_CLOEXEC);
  if (fd < 0)
  {
    throw InternalError("cannot write " + path + ": " + ErrnoText(errno));
  }
  std::string name = "/proc/self/fd/" + std::to_string(fd);
  fs::path link;
  if (needsExtension)
  {
    link = TemporaryBeside(path);
    if (symlink(name.c_str(), link.c_str()) != 0)
    {
      const int error = errno;
      close(fd);
      throw OutputError(path, ErrnoText(error));
    }
    name = link.string();
  }
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(writer);
  writer->SetFileName(name.c_str());
  const int written = writer->Write();
  if (!link.empty())
  {
    unlink(link.c_str());
  }
  std::string bytes;
  struct stat info;
  if (written == 1 && writer->GetErrorCode() == 0 && !errors->HasErrors() &&
      fstat(fd, &info) == 0 && info.st_size > 0)
  {
    bytes.resize(static_cast<size_t>(info.st_size));
    size_t done = 0;
    while (done < bytes.size())
    {
      const ssize_t n = pread(fd, &bytes[done], bytes.size() - done, static_cast<off_t>(done));
      if (n <= 0)
      {
        break;
      }
      done += static_cast<size_t>(n);
    }
    bytes.resize(done);
  }
  close(fd);
  if (bytes.empty() || errors->HasErrors())
  {
    throw InternalError("cannot write " + path + ": VTK's " + writer->GetClassName() + " failed" +
                        (errors->HasErrors() ? ": " + errors->GetFirstError() : ""));
  }
  return bytes;
}
}

std::string PngBytes(vtkImageData* image, const std::string& path)
{
  vtkNew<vtkPNGWriter> writer;
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(writer);
  writer->WriteToMemoryOn();
  writer->SetInputData(image);
  writer->Write();
  vtkUnsignedCharArray* result = writer->GetResult();
  if (writer->GetErrorCode() != 0 || errors->HasErrors() || !result ||
      result->GetNumberOfValues() == 0)
  {
    throw InternalError("cannot write " + path + ": VTK's vtkPNGWriter failed" +
                        (errors->HasErrors() ? ": " + errors->GetFirstError() : ""));
  }
  return std::string(reinterpret_cast<const char*>(result->GetPointer(0)),
    static_cast<size_t>(result->GetNumberOfValues()));
}

std::string SurfaceBytes(const std::string& path, vtkPolyData* surface)
{
  const std::string extension = LowerCaseExtension(path);
  auto failed = [&](vtkObject* writer, vtkShapeSimErrorObserver* errors)
  {
    return InternalError("cannot write " + path + ": VTK's " + writer->GetClassName() + " failed" +
                         (errors->HasErrors() ? ": " + errors->GetFirstError() : ""));
  };
  if (extension == ".vtp")
  {
    vtkNew<vtkXMLPolyDataWriter> writer;
    writer->SetInputData(surface);
    // Inline binary, not appended: Debian's ParaView 5.11 fails to parse
    // appended data with libexpat 2.5.0-1+deb12u5 (fine with +deb12u1).
    writer->SetDataModeToBinary();
    // Level 1: 1% larger than level 5, three times faster (a 35k-triangle
    // mesh with a point array: 0.99 against 0.98 MB, 20 against 63 ms).
    writer->SetCompressorTypeToZLib();
    writer->SetCompressionLevel(1);
    return XmlBytes(writer, path);
  }
  if (extension == ".vtk")
  {
    vtkNew<vtkPolyDataWriter> writer;
    vtkNew<vtkShapeSimErrorObserver> errors;
    errors->ObserveErrorsOf(writer);
    writer->SetInputData(surface);
    writer->SetFileTypeToBinary();
    writer->WriteToOutputStringOn();
    if (writer->Write() != 1 || errors->HasErrors() || writer->GetOutputStringLength() <= 0)
    {
      throw failed(writer, errors);
    }
    return std::string(reinterpret_cast<const char*>(writer->GetBinaryOutputString()),
      static_cast<size_t>(writer->GetOutputStringLength()));
  }
  if (extension == ".ply")
  {
    // Not vtkPLYWriter's WriteToOutputString: in VTK 9.1 it leaves the
    // string empty.
    vtkNew<vtkPLYWriter> writer;
    writer->SetInputData(surface);
    writer->SetFileTypeToBinary();
    return BytesThroughMemoryFile(writer.Get(), path, true);
  }
  if (extension == ".stl")
  {
    vtkNew<vtkSTLWriter> writer;
    writer->SetInputData(surface);
    writer->SetFileTypeToBinary();
    return BytesThroughMemoryFile(writer.Get(), path);
  }
  if (extension == ".obj")
  {
    vtkNew<vtkOBJWriter> writer;
    writer->SetInputData(surface);
    return BytesThroughMemoryFile(writer.Get(), path);
  }
  throw UsageError(path + ": cannot write a surface with extension '" + extension +
                   "' (use .vtp, .vtk, .stl, .ply or .obj)");
}

void WriteSurface(const std::string& path, vtkPolyData* surface)
{
  WriteFileAtomically(path, SurfaceBytes(path, surface));
}
}
