#include "vtkShapeSimIndexSearch.h"

#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkIdTypeArray.h"
#include "vtkImageData.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkMultiProcessController.h"
#include "vtkMultiProcessStream.h"
#include "vtkObjectFactory.h"
#include "vtkShapeSimDescriptorMatcher.h"
#include "vtkShapeSimDescriptorMatching.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimIndexScanHits.h"
#include "vtkShapeSimShapeIndex.h"
#include "vtkShapeSimShardedIndex.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

#include <algorithm>
#include <vector>

vtkStandardNewMacro(vtkShapeSimIndexSearch);
vtkCxxSetObjectMacro(vtkShapeSimIndexSearch, Index, vtkShapeSimShardedIndex);

namespace
{
// One scored entry.
struct Candidate
{
  vtkShapeSimMatchResult Result;
  int Shard = 0;
  vtkTypeInt64 Entry = 0;
  std::string Path, Key;
};

// By NVE, ties by position in the concatenated shards (what one process's
// stable sort gives), so merging per-process lists reproduces one process.
bool Before(const Candidate& a, const Candidate& b)
{
  if (a.Result.NVE != b.Result.NVE)
  {
    return a.Result.NVE < b.Result.NVE;
  }
  return a.Shard != b.Shard ? a.Shard < b.Shard : a.Entry < b.Entry;
}

void Write(vtkMultiProcessStream& stream, const Candidate& c)
{
  const auto& r = c.Result;
  stream << r.NVE << r.NVEAB << r.NVEBA << r.SymmetricDifference << r.Scale << r.Reflected
         << r.CandidatesTried;
  for (double value : r.Transform)
  {
    stream << value;
  }
  stream << c.Shard << c.Entry << c.Path << c.Key;
}

Candidate Read(vtkMultiProcessStream& stream)
{
  Candidate c;
  auto& r = c.Result;
  stream >> r.NVE >> r.NVEAB >> r.NVEBA >> r.SymmetricDifference >> r.Scale >> r.Reflected >>
    r.CandidatesTried;
  for (double& value : r.Transform)
  {
    stream >> value;
  }
  stream >> c.Shard >> c.Entry >> c.Path >> c.Key;
  return c;
}
}

vtkShapeSimIndexSearch::vtkShapeSimIndexSearch() = default;

vtkShapeSimIndexSearch::~vtkShapeSimIndexSearch()
{
  this->SetIndex(nullptr);
}

vtkMTimeType vtkShapeSimIndexSearch::GetMTime()
{
  vtkMTimeType time = this->Superclass::GetMTime();
  return this->Index ? std::max(time, this->Index->GetMTime()) : time;
}

int vtkShapeSimIndexSearch::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  this->SetErrorCode(0);
  vtkTable* output = vtkTable::GetData(outputVector, 0);
  output->Initialize();
  vtkShapeSimShardedIndex* index = this->Index;
  if (!index || !this->Matcher)
  {
    return this->Fail("no index or no matcher");
  }
  if (index->GetNumberOfShards() == 0 && !index->OpenForReading())
  {
    return this->Fail(index->GetErrorMessage());
  }
  std::string error = "no descriptor";
  vtkImageData* descriptor = vtkImageData::GetData(inputVector[0], 0);
  const auto query =
    descriptor ? vtkShapeSimDescriptorMatching::Prepare(descriptor, &error) : nullptr;
  if (!query)
  {
    return this->Fail("query: " + error);
  }
  if (query->Resolution != index->GetResolution() ||
      query->NumberOfBins != index->GetNumberOfBins())
  {
    return this->Fail("query: descriptor of resolution " + std::to_string(query->Resolution) +
                      " and " + std::to_string(query->NumberOfBins) + " bins, the index's are " +
                      std::to_string(index->GetResolution()) + " and " +
                      std::to_string(index->GetNumberOfBins()));
  }

  // Shards r, r + P, ... here, each streamed a batch at a time.
  const int rank = this->GetLocalProcess(), size = this->GetNumberOfProcesses();
  const int shards = index->GetNumberOfShards();
  double localEntries = 0.0;
  for (int s = rank; s < shards; s += size)
  {
    localEntries += static_cast<double>(index->GetShard(s)->GetNumberOfEntries());
  }
  std::vector<Candidate> mine;
  std::vector<vtkShapeSimIndexHit> hits;
  vtkTypeInt64 scanned = 0;
  int failedShard = -1;
  std::string failure;
  for (int s = rank; s < shards && failedShard < 0; s += size)
  {
    const double before = static_cast<double>(scanned);
    const auto progress = [&](size_t done)
    { this->UpdateProgress(localEntries > 0 ? (before + done) / localEntries : 1.0); };
    std::string error;
    if (!vtkShapeSimScanIndex(
          index->GetShard(s), this->Matcher, *query, this->BatchSize, hits, progress, error))
    {
      failedShard = s;
      failure = std::string(index->GetShardFileName(s)) + ": " + error;
      break;
    }
    for (size_t e = 0; e < hits.size(); ++e)
    {
      mine.push_back(
        { hits[e].Result, s, static_cast<vtkTypeInt64>(e), hits[e].Path, hits[e].Key });
    }
    scanned += static_cast<vtkTypeInt64>(hits.size());
  }
  const size_t wanted = static_cast<size_t>(this->NumberOfResults);
  std::stable_sort(mine.begin(), mine.end(), Before);
  mine.resize(std::min(mine.size(), wanted));

  // Every process's failure and top K on every process.
  vtkMultiProcessStream local;
  local << failedShard << failure << scanned << static_cast<int>(mine.size());
  for (const Candidate& c : mine)
  {
    Write(local, c);
  }
  std::vector<vtkMultiProcessStream> parts;
  if (size > 1)
  {
    this->Controller->AllGather(local, parts);
  }
  else
  {
    parts.push_back(local);
  }
  std::vector<Candidate> ranked;
  vtkTypeInt64 total = 0;
  failedShard = -1;
  for (vtkMultiProcessStream& part : parts)
  {
    int shard = -1, count = 0;
    std::string message;
    vtkTypeInt64 entries = 0;
    part >> shard >> message >> entries >> count;
    if (shard >= 0 && (failedShard < 0 || shard < failedShard))
    {
      failedShard = shard;
      failure = message;
    }
    total += entries;
    for (int c = 0; c < count; ++c)
    {
      ranked.push_back(Read(part));
    }
  }
  if (failedShard >= 0)
  {
    return this->Fail(failure);
  }
  if (total == 0)
  {
    return this->Fail(
      std::string(index->GetFileName(0) ? index->GetFileName(0) : "") + ": index has no shapes");
  }
  std::stable_sort(ranked.begin(), ranked.end(), Before);
  ranked.resize(std::min(ranked.size(), wanted));

  vtkNew<vtkTable> table;
  vtkShapeSimDescriptorMatching::InitializeResultTable(table, { "path", "key" });
  vtkNew<vtkIntArray> ranks;
  ranks->SetName("rank");
  vtkNew<vtkIntArray> shardColumn;
  shardColumn->SetName("shard");
  vtkNew<vtkIdTypeArray> entryColumn;
  entryColumn->SetName("entry");
  auto* paths = vtkStringArray::SafeDownCast(table->GetColumnByName("path"));
  auto* keys = vtkStringArray::SafeDownCast(table->GetColumnByName("key"));
  for (size_t r = 0; r < ranked.size(); ++r)
  {
    ranks->InsertNextValue(static_cast<int>(r + 1));
    paths->InsertNextValue(ranked[r].Path);
    keys->InsertNextValue(ranked[r].Key);
    vtkShapeSimDescriptorMatching::AppendResult(table, ranked[r].Result);
    shardColumn->InsertNextValue(ranked[r].Shard);
    entryColumn->InsertNextValue(static_cast<vtkIdType>(ranked[r].Entry));
  }
  output->AddColumn(ranks);
  for (vtkIdType c = 0; c < table->GetNumberOfColumns(); ++c)
  {
    output->AddColumn(table->GetColumn(c));
  }
  output->AddColumn(shardColumn);
  output->AddColumn(entryColumn);
  vtkNew<vtkIdTypeArray> entries;
  entries->SetName("NumberOfEntries");
  entries->InsertNextValue(static_cast<vtkIdType>(total));
  output->GetFieldData()->AddArray(entries);
  return 1;
}

void vtkShapeSimIndexSearch::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Index: " << this->Index << "\n";
  os << indent << "NumberOfResults: " << this->NumberOfResults << "\n";
  os << indent << "BatchSize: " << this->BatchSize << "\n";
}
