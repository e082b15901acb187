// libFuzzer target for the class-label CSV of `shapesim matrix --labels`
// (vtkShapeSimCollectionLabels): each input is written to a per-process
// .csv in /dev/shm, read with the label taken from one column and from two,
// and looked up for a few files, as the matrix report does. Any crash,
// sanitizer report, timeout or allocation past libFuzzer's limits is a
// finding; a clean refusal (a VTK error) is the expected answer.
// SHAPESIM_FUZZ_VERBOSE=1 prints each verdict on stderr.
#include "vtkShapeSimCollectionLabels.h"
#include "vtkShapeSimErrorObserver.h"

#include "vtkIdList.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkOutputWindow.h"
#include "vtkStringArray.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

namespace
{
// Swallows everything VTK would print: errors of hostile input are expected.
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
  struct stat status;
  std::string directory = "/dev/shm";
  if (stat(directory.c_str(), &status) != 0 || !S_ISDIR(status.st_mode))
  {
    const char* tmp = std::getenv("TMPDIR");
    directory = tmp && *tmp ? tmp : "/tmp";
  }
  InputPath() = directory + "/shapesim-fuzz-" + std::to_string(getpid()) + ".csv";
  std::atexit(RemoveInputFile);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size)
{
  const std::string& path = InputPath();
  if (!WriteInput(path, data, size))
  {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort(); // the harness cannot work; not a finding
  }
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
