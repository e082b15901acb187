// libFuzzer target for the collection index: each input is written to a
// per-process file in /dev/shm and handled the three ways a user's index
// file is (an index is a file people pass around, so it is hostile input
// like a mesh):
//  1. opened read-only and read whole (vtkShapeSimShapeIndex::ReadEntries,
//     every descriptor decoded, and ReadEmbeddings), as `matrix`-like tools
//     and Python scripts read it;
//  2. searched with a fixed query descriptor, exhaustively and through the
//     embedding pre-filter when the build has one (vtkShapeSimIndexSearch),
//     as `shapesim search` does;
//  3. opened for writing, Begin() (integrity check, embedding fill), one
//     PutDescriptor and a Rollback, as `shapesim index -o existing.db` does.
// The seeds are small valid indexes (resolution 6, 8 bins) and structured
// corruptions of them (Testing/Fuzz/make_index_corpus.py).
//
// Any crash, sanitizer report, timeout or allocation past libFuzzer's limits
// is a finding; a clean refusal (an error code, a VTK error) is the expected
// answer. SHAPESIM_FUZZ_VERBOSE=1 prints each verdict on stderr.
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimIndexSearch.h"
#include "vtkShapeSimShapeDescriptor.h"
#include "vtkShapeSimShapeIndex.h"
#include "vtkShapeSimShapeSource.h"
#include "vtkShapeSimShardedIndex.h"

#include "vtkErrorCode.h"
#include "vtkFloatArray.h"
#include "vtkIdTypeArray.h"
#include "vtkImageData.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkOutputWindow.h"
#include "vtkSmartPointer.h"
#include "vtkTable.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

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

// The lattice of the seeds: small enough that a whole index is a few KB and
// one execution a few milliseconds under the sanitizers.
constexpr int SeedResolution = 6;
constexpr int SeedBins = 8;

std::string& InputPath()
{
  static std::string path;
  return path;
}

vtkSmartPointer<vtkImageData>& Query()
{
  static vtkSmartPointer<vtkImageData> query;
  return query;
}

void RemoveInputFiles()
{
  if (InputPath().empty())
  {
    return;
  }
  for (const char* suffix : { "", "-journal", "-wal", "-shm" })
  {
    std::remove((InputPath() + suffix).c_str());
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

void Say(const char* step, bool ok, vtkShapeSimErrorObserver* errors)
{
  if (Verbose())
  {
    std::fprintf(stderr, "fuzz: %s: %s\n", step, ok ? "ok" : errors->GetFirstError().c_str());
  }
  errors->Clear();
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

// 1. Read-only, everything decoded.
void ReadWhole(const std::string& path, vtkShapeSimErrorObserver* errors)
{
  vtkNew<vtkShapeSimShapeIndex> index;
  errors->ObserveErrorsOf(index);
  index->SetLockTimeout(0);
  if (!index->Open(path, false))
  {
    Say("open", false, errors);
    return;
  }
  vtkNew<vtkTable> entries;
  vtkNew<vtkMultiBlockDataSet> descriptors;
  Say("read entries", index->ReadEntries(entries, descriptors), errors);
  vtkNew<vtkIdTypeArray> ids;
  vtkNew<vtkFloatArray> vectors;
  Say("read embeddings", index->ReadEmbeddings(ids, vectors) >= 0, errors);
  index->Close();
}

// 2. Searched, both ways.
void Search(const std::string& path, bool exhaustive, vtkShapeSimErrorObserver* errors)
{
  vtkNew<vtkShapeSimShardedIndex> index;
  errors->ObserveErrorsOf(index);
  index->AddFileName(path.c_str());
  index->SetLockTimeout(0);
  vtkNew<vtkShapeSimIndexSearch> search;
  errors->ObserveErrorsOf(search);
  search->SetIndex(index);
  search->SetInputData(Query());
  search->SetNumberOfResults(2);
  search->SetShortlistSize(2);
  search->SetExhaustive(exhaustive);
  search->Update();
  Say(exhaustive ? "exhaustive search" : "pre-filtered search",
    search->GetErrorCode() == vtkErrorCode::NoError, errors);
}

// 3. As the target of an incremental `index` run, rolled back.
void AddTo(const std::string& path, vtkShapeSimErrorObserver* errors)
{
  vtkNew<vtkShapeSimShapeIndex> index;
  errors->ObserveErrorsOf(index);
  index->SetLockTimeout(0);
  if (!index->Open(path, true))
  {
    Say("open for writing", false, errors);
    return;
  }
  if (!index->Begin())
  {
    Say("begin", false, errors);
    return;
  }
  Say("put", index->PutDescriptor("/fuzz/query.vtp", "/fuzz/query.vtp", "0", Query()), errors);
  index->Rollback();
  index->Close();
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
  InputPath() = directory + "/shapesim-fuzz-" + std::to_string(getpid()) + ".db";
  std::atexit(RemoveInputFiles);

  // The query: a box on the seeds' lattice, described once.
  vtkNew<vtkShapeSimShapeSource> box;
  box->SetShape(vtkShapeSimShapeSource::Box);
  box->SetSize(1.0, 0.6, 0.3);
  vtkNew<vtkShapeSimShapeDescriptor> describer;
  describer->SetInputConnection(box->GetOutputPort());
  describer->SetResolution(SeedResolution);
  describer->SetNumberOfBins(SeedBins);
  describer->Update();
  if (describer->GetErrorCode() != vtkErrorCode::NoError)
  {
    std::fprintf(stderr, "fuzz: cannot describe the query box\n");
    std::abort(); // the harness cannot work; not a finding
  }
  Query() = vtkSmartPointer<vtkImageData>::New();
  Query()->DeepCopy(describer->GetOutput());
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size)
{
  const std::string& path = InputPath();
  RemoveInputFiles(); // no journal of the previous input may be rolled back into this one
  if (!WriteInput(path, data, size))
  {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort(); // the harness cannot work; not a finding
  }
  vtkNew<vtkShapeSimErrorObserver> errors;
  ReadWhole(path, errors);
  Search(path, true, errors);
  if (vtkShapeSimIndexSearch::HasPrefilter())
  {
    Search(path, false, errors);
  }
  AddTo(path, errors);
  return 0;
}
