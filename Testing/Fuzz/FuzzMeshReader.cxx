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
#include "FuzzSupport.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimMassProperties.h"
#include "vtkShapeSimMeshReader.h"
#include "vtkShapeSimSurfaceValidator.h"

#include "vtkErrorCode.h"
#include "vtkNew.h"
#include "vtkPolyData.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#ifndef SHAPESIM_FUZZ_EXTENSION
#error "compile with -DSHAPESIM_FUZZ_EXTENSION=\".<format>\""
#endif

namespace
{
using namespace shapesim_fuzz;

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
}

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
  SilenceVtk();
  MakeScratchPath(SHAPESIM_FUZZ_EXTENSION);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size)
{
  const std::string& path = WriteScratchFile(data, size);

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
