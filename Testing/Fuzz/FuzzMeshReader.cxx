// libFuzzer target for one input format of vtkShapeSimMeshReader, chosen at
// compile time with -DSHAPESIM_FUZZ_EXTENSION=".ply" (or .stl .obj .off .vtp
// .vtk). Each input is written to a per-process file in /dev/shm (the reader
// takes a file name and picks the parser by extension), read, and when the
// reader accepts it, validated and measured, so the whole input path of
// `shapesim props` runs under the sanitizers.
//
// Any crash, sanitizer report, timeout or allocation past libFuzzer's
// -rss_limit_mb/-malloc_limit_mb is a finding; a clean refusal (BadInput) is
// the expected answer to hostile input. SHAPESIM_FUZZ_VERBOSE=1 in the
// environment prints each verdict on stderr (to triage a corpus).
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimMassProperties.h"
#include "vtkShapeSimMeshReader.h"
#include "vtkShapeSimSurfaceValidator.h"

#include "vtkErrorCode.h"
#include "vtkNew.h"
#include "vtkObject.h"
#include "vtkObjectFactory.h"
#include "vtkOutputWindow.h"
#include "vtkPolyData.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

#ifndef SHAPESIM_FUZZ_EXTENSION
#error "compile with -DSHAPESIM_FUZZ_EXTENSION=\".<format>\""
#endif

namespace
{
// Swallows everything VTK would print: errors of hostile input are expected
// and would drown libFuzzer's own output.
class SilentOutputWindow : public vtkOutputWindow
{
public:
  static SilentOutputWindow* New();
  vtkTypeMacro(SilentOutputWindow, vtkOutputWindow);
  void DisplayText(const char*) override {}

protected:
  SilentOutputWindow() = default;
  ~SilentOutputWindow() override = default;

private:
  SilentOutputWindow(const SilentOutputWindow&) = delete;
  void operator=(const SilentOutputWindow&) = delete;
};
vtkStandardNewMacro(SilentOutputWindow);

std::string& InputPath()
{
  static std::string path;
  return path;
}

void RemoveInputFile()
{
  if (!InputPath().empty())
  {
    std::remove(InputPath().c_str());
  }
}

bool Verbose()
{
  static const bool verbose = []
  {
    const char* value = std::getenv("SHAPESIM_FUZZ_VERBOSE");
    return value && *value && std::string(value) != "0";
  }();
  return verbose;
}

// SHAPESIM_FUZZ_WINDING=1: the validator repairs what it cannot certify
// closed with the winding number, as the shapesim app does (the library's
// default is to refuse). The occupancy grid is then 32 cells along the
// longest side instead of the app's 128: the grid's size only scales the
// work of the same code (64x fewer points), and at 128 the sanitizers make
// every accepted open input take 5-250 s.
bool WindingNumberFallback()
{
  static const bool on = []
  {
    const char* value = std::getenv("SHAPESIM_FUZZ_WINDING");
    return value && *value && std::string(value) != "0";
  }();
  return on;
}

constexpr int FuzzOccupancyResolution = 32;

bool WriteInput(const std::string& path, const std::uint8_t* data, size_t size)
{
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file)
  {
    return false;
  }
  const bool written = size == 0 || std::fwrite(data, 1, size, file) == size;
  return std::fclose(file) == 0 && written;
}
}

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
  vtkNew<SilentOutputWindow> silent;
  vtkOutputWindow::SetInstance(silent);

  // /dev/shm keeps the per-execution rewrite off the disk; elsewhere TMPDIR.
  struct stat status;
  std::string directory = "/dev/shm";
  if (stat(directory.c_str(), &status) != 0 || !S_ISDIR(status.st_mode))
  {
    const char* tmp = std::getenv("TMPDIR");
    directory = tmp && *tmp ? tmp : "/tmp";
  }
  InputPath() = directory + "/shapesim-fuzz-" + std::to_string(getpid()) + SHAPESIM_FUZZ_EXTENSION;
  std::atexit(RemoveInputFile);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size)
{
  const std::string& path = InputPath();
  if (!WriteInput(path, data, size))
  {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort(); // the harness cannot work; not a finding of the reader
  }

  // The failures' one-line messages, as a program reads them.
  vtkNew<vtkShapeSimErrorObserver> errors;
  vtkNew<vtkShapeSimMeshReader> reader;
  errors->ObserveErrorsOf(reader);
  reader->SetFileName(path.c_str());
  reader->Update();
  const unsigned long readCode = reader->GetErrorCode();
  if (readCode != vtkErrorCode::NoError)
  {
    if (Verbose())
    {
      std::fprintf(stderr,
        "fuzz: refused by reader (code %lu): %s\n",
        readCode,
        errors->GetFirstError().c_str());
    }
    return 0;
  }

  vtkNew<vtkShapeSimSurfaceValidator> validator;
  errors->ObserveErrorsOf(validator);
  validator->SetWindingNumberFallback(WindingNumberFallback());
  validator->SetOccupancyResolution(FuzzOccupancyResolution);
  validator->SetInputData(reader->GetOutput());
  validator->Update();
  if (validator->GetErrorCode() != vtkErrorCode::NoError)
  {
    if (Verbose())
    {
      std::fprintf(stderr,
        "fuzz: read (%s, %lld points, %lld faces), refused by validator: %s\n",
        reader->GetFormat().c_str(),
        static_cast<long long>(reader->GetOutput()->GetNumberOfPoints()),
        static_cast<long long>(reader->GetOutput()->GetNumberOfPolys()),
        errors->GetFirstError().c_str());
    }
    return 0;
  }

  vtkNew<vtkShapeSimMassProperties> mass;
  errors->ObserveErrorsOf(mass);
  mass->SetOccupancyResolution(FuzzOccupancyResolution);
  mass->SetInputData(validator->GetOutput());
  mass->Update();
  if (Verbose())
  {
    std::fprintf(stderr,
      "fuzz: accepted (%s, %lld faces), volume %g, mass properties %s\n",
      reader->GetFormat().c_str(),
      static_cast<long long>(validator->GetOutput()->GetNumberOfPolys()),
      validator->GetVolume(),
      mass->GetErrorCode() == vtkErrorCode::NoError ? "ok" : "refused");
  }
  return 0;
}
