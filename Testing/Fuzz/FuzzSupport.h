// What every libFuzzer target here shares: VTK silenced (errors of hostile
// input are expected and would drown libFuzzer's output), the per-process
// scratch file each input is written to (targets take file names), and
// SHAPESIM_FUZZ_VERBOSE. One target per executable, so header-only.
#ifndef FuzzSupport_h
#define FuzzSupport_h

#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkOutputWindow.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

namespace shapesim_fuzz
{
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

inline void SilenceVtk()
{
  vtkNew<SilentOutputWindow> silent;
  vtkOutputWindow::SetInstance(silent);
}

// SHAPESIM_FUZZ_VERBOSE=1: each verdict on stderr (to triage a corpus).
inline bool Verbose()
{
  static const bool verbose = []
  {
    const char* value = std::getenv("SHAPESIM_FUZZ_VERBOSE");
    return value && *value && std::string(value) != "0";
  }();
  return verbose;
}

inline std::string& ScratchPath()
{
  static std::string path;
  return path;
}

// The scratch file and what SQLite may leave beside it.
inline void RemoveScratchFiles()
{
  if (ScratchPath().empty())
  {
    return;
  }
  for (const char* suffix : { "", "-journal", "-wal", "-shm" })
  {
    std::remove((ScratchPath() + suffix).c_str());
  }
}

// Chooses this process's scratch file (/dev/shm keeps the per-execution
// rewrite off the disk; elsewhere TMPDIR), removed at exit.
inline const std::string& MakeScratchPath(const std::string& extension)
{
  struct stat status;
  std::string directory = "/dev/shm";
  if (stat(directory.c_str(), &status) != 0 || !S_ISDIR(status.st_mode))
  {
    const char* tmp = std::getenv("TMPDIR");
    directory = tmp && *tmp ? tmp : "/tmp";
  }
  ScratchPath() = directory + "/shapesim-fuzz-" + std::to_string(getpid()) + extension;
  std::atexit(RemoveScratchFiles);
  return ScratchPath();
}

// Writes one input to the scratch file; aborts when it cannot (the harness
// cannot work then: not a finding of the code under test).
inline const std::string& WriteScratchFile(const std::uint8_t* data, size_t size)
{
  const std::string& path = ScratchPath();
  std::FILE* file = std::fopen(path.c_str(), "wb");
  const bool written = file && (size == 0 || std::fwrite(data, 1, size, file) == size);
  if (!file || std::fclose(file) != 0 || !written)
  {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path;
}
}

#endif
