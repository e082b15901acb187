// libFuzzer target for the class-label CSV of `shapesim matrix --labels`
// (vtkShapeSimCollectionLabels): each input is written to a per-process
// .csv in /dev/shm, read with the label taken from one column and from two,
// and looked up for a few files, as the matrix report does. Any crash,
// sanitizer report, timeout or allocation past libFuzzer's limits is a
// finding; a clean refusal (a VTK error) is the expected answer.
// SHAPESIM_FUZZ_VERBOSE=1 prints each verdict on stderr.
#include "FuzzSupport.h"
#include "vtkShapeSimCollectionLabels.h"
#include "vtkShapeSimErrorObserver.h"

#include "vtkIdList.h"
#include "vtkNew.h"
#include "vtkStringArray.h"

#include <cstdint>
#include <cstdio>
#include <string>

using namespace shapesim_fuzz;

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
  SilenceVtk();
  MakeScratchPath(".csv");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size)
{
  const std::string& path = WriteScratchFile(data, size);
  vtkNew<vtkStringArray> files;
  const std::string folder = path.substr(0, path.rfind('/') + 1);
  for (const char* name : { "a.stl", "bones/b.ply", "./bones/../bones/b.ply", "", "/" })
  {
    files->InsertNextValue(folder + name);
  }
  for (const char* by : { "class", "class,side" })
  {
    vtkNew<vtkShapeSimErrorObserver> errors;
    vtkNew<vtkShapeSimCollectionLabels> labels;
    errors->ObserveErrorsOf(labels);
    labels->SetLabelBy(by);
    const int read = labels->ReadFile(path.c_str());
    vtkNew<vtkStringArray> found;
    vtkNew<vtkIdList> unlabelled;
    const vtkIdType missing = labels->GetLabels(files, found, unlabelled);
    if (Verbose())
    {
      std::fprintf(stderr,
        "fuzz: label by %s: %s, %d labelled, %lld of %lld files without\n",
        by,
        read ? "read" : errors->GetFirstError().c_str(),
        labels->GetNumberOfLabelledFiles(),
        static_cast<long long>(missing),
        static_cast<long long>(files->GetNumberOfValues()));
    }
  }
  return 0;
}
