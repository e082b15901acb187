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
//  3. opened for writing, Begin() (integrity check, embedding fill, a
//     version-1 index's re-coding), one PutDescriptor and a Rollback, as
//     `shapesim index -o existing.db` does; then the same committed (the
//     embedding lists' update: every stored list read and checked, the new
//     row assigned, or trained with ListThreshold 1) on the per-process copy.
// The seeds are small valid indexes (resolution 6, 8 bins) and structured
// corruptions of them (Testing/Fuzz/make_collection_corpus.py).
//
// Any crash, sanitizer report, timeout or allocation past libFuzzer's limits
// is a finding; a clean refusal (an error code, a VTK error) is the expected
// answer. SHAPESIM_FUZZ_VERBOSE=1 prints each verdict on stderr.
#include "FuzzSupport.h"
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
#include "vtkSmartPointer.h"
#include "vtkTable.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace
{
using namespace shapesim_fuzz;

// The lattice of the seeds: small enough that a whole index is a few KB and
// one execution a few milliseconds under the sanitizers.
constexpr int SeedResolution = 6;
constexpr int SeedBins = 8;

vtkSmartPointer<vtkImageData>& Query()
{
  static vtkSmartPointer<vtkImageData> query;
  return query;
}

void Say(const char* step, bool ok, vtkShapeSimErrorObserver* errors)
{
  if (Verbose())
  {
    std::fprintf(stderr, "fuzz: %s: %s\n", step, ok ? "ok" : errors->GetFirstError().c_str());
  }
  errors->Clear();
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
    search->GetErrorCode() == vtkErrorCode::NoError,
    errors);
}

// 3. As the target of an incremental `index` run, rolled back or committed.
void AddTo(const std::string& path, bool commit, vtkShapeSimErrorObserver* errors)
{
  vtkNew<vtkShapeSimShapeIndex> index;
  errors->ObserveErrorsOf(index);
  index->SetLockTimeout(0);
  index->SetListThreshold(1);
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
  const bool put = index->PutDescriptor("/fuzz/query.vtp", "/fuzz/query.vtp", "0", Query());
  Say("put", put, errors);
  if (commit && put)
  {
    Say("commit", index->Commit(), errors);
  }
  index->Rollback();
  index->Close();
}
}

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
  SilenceVtk();
  MakeScratchPath(".db");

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
  RemoveScratchFiles(); // no journal of the previous input may be rolled back into this one
  const std::string& path = WriteScratchFile(data, size);
  vtkNew<vtkShapeSimErrorObserver> errors;
  ReadWhole(path, errors);
  Search(path, true, errors);
  if (vtkShapeSimIndexSearch::HasPrefilter())
  {
    Search(path, false, errors);
  }
  AddTo(path, false, errors);
  AddTo(path, true, errors);
  return 0;
}
