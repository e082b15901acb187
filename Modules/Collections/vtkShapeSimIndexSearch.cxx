#include "vtkShapeSimIndexSearch.h"

#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkIdTypeArray.h"
#include "vtkImageData.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkMultiProcessController.h"
#include "vtkMultiProcessStream.h"
#include "vtkObjectFactory.h"
#include "vtkSMPThreadLocal.h"
#include "vtkSMPTools.h"
#include "vtkShapeSimDescriptorMatcher.h"
#include "vtkShapeSimDescriptorMatching.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimIndexScanHits.h"
#include "vtkShapeSimShapeEmbedding.h"
#include "vtkShapeSimShapeIndex.h"
#include "vtkShapeSimShapeIndexRows.h"
#include "vtkShapeSimShardedIndex.h"
#include "vtkStringArray.h"
#include "vtkTable.h"
#if SHAPESIM_HAVE_FAISS
#include "vtkShapeSimEmbeddingIndex.h"
#include "vtkShapeSimEmbeddingLists.h"
#endif

#include <algorithm>
#include <chrono>
#include <ctime>
#include <limits>
#include <map>
#include <set>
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
  // Orders exactly tied NVEs (OrderTies): the squared distance of the
  // entry's stored embedding to the query's nearest pose, 0 when unknown.
  double TieDistance = 0.0;
};

// The shards' read snapshots (vtkShapeSimShapeIndex::BeginReading), ended
// when it goes, also on an early return.
class ReadSnapshots
{
public:
  ReadSnapshots() = default;
  ReadSnapshots(const ReadSnapshots&) = delete;
  ReadSnapshots& operator=(const ReadSnapshots&) = delete;
  ~ReadSnapshots() { this->End(); }
  bool Begin(vtkShapeSimShapeIndex* shard)
  {
    if (!shard->BeginReading())
    {
      return false;
    }
    this->Shards.push_back(shard);
    return true;
  }
  void End()
  {
    for (vtkShapeSimShapeIndex* shard : this->Shards)
    {
      shard->EndReading();
    }
    this->Shards.clear();
  }

private:
  std::vector<vtkShapeSimShapeIndex*> Shards;
};

// By NVE, exact ties by the embedding distance to the query, then by
// position in the concatenated shards (what one process's stable sort
// gives), so merging per-process lists reproduces one process.
bool Before(const Candidate& a, const Candidate& b)
{
  if (a.Result.NVE != b.Result.NVE)
  {
    return a.Result.NVE < b.Result.NVE;
  }
  if (a.TieDistance != b.TieDistance)
  {
    return a.TieDistance < b.TieDistance;
  }
  return a.Shard != b.Shard ? a.Shard < b.Shard : a.Entry < b.Entry;
}

// Exactly tied NVEs are common in dense collections (shapes whose lattices
// agree: at resolution 16, 37 of 40 queries of 10^5 generated shapes tie at
// their 10th result, up to 4 615 entries at NVE 0; Documentation/scaling.md).
// Ordered by position alone, which of them make the top k is arbitrary, and
// a shortlist cannot reproduce it; ordered first by the stored embedding's
// distance to the query (the nearest first), the default search and the
// full scan agree. `mine` is sorted by Before (distances all 0); the entries
// that can be among the best `wanted` (NVE at most the wanted-th's) get
// their distances, read by key from their shard, and are sorted again.
void OrderTies(std::vector<Candidate>& mine,
  size_t wanted,
  vtkShapeSimShardedIndex* index,
  vtkFloatArray* poses)
{
  if (!poses || mine.size() <= 1 || wanted == 0)
  {
    return;
  }
  const double last = mine[std::min(mine.size(), wanted) - 1].Result.NVE;
  size_t contenders = 0;
  while (contenders < mine.size() && mine[contenders].Result.NVE <= last)
  {
    ++contenders;
  }
  // Every contender gets its distance, tied here or not: under MPI its NVE
  // may tie with another process's entries when the lists are merged.
  const int dimension = poses->GetNumberOfComponents();
  std::map<int, std::vector<size_t>> byShard;
  for (size_t i = 0; i < contenders; ++i)
  {
    byShard[mine[i].Shard].push_back(i);
  }
  for (const auto& shard : byShard)
  {
    std::vector<std::string> keys;
    for (size_t i : shard.second)
    {
      keys.push_back(mine[i].Key);
    }
    std::vector<float> vectors;
    std::vector<bool> found;
    vtkShapeSimShapeIndexRows::ReadEmbeddingsByKey(
      index->GetShard(shard.first), keys, dimension, vectors, found);
    for (size_t j = 0; j < keys.size(); ++j)
    {
      if (!found[j])
      {
        continue;
      }
      double best = std::numeric_limits<double>::infinity();
      for (vtkIdType p = 0; p < poses->GetNumberOfTuples(); ++p)
      {
        const float* pose = poses->GetPointer(p * dimension);
        double sum = 0.0;
        for (int c = 0; c < dimension; ++c)
        {
          const double d = static_cast<double>(pose[c]) - vectors[j * dimension + c];
          sum += d * d;
        }
        best = std::min(best, sum);
      }
      mine[shard.second[j]].TieDistance = best;
    }
  }
  std::stable_sort(mine.begin(), mine.begin() + static_cast<std::ptrdiff_t>(contenders), Before);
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
  stream << c.Shard << c.Entry << c.Path << c.Key << c.TieDistance;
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
  stream >> c.Shard >> c.Entry >> c.Path >> c.Key >> c.TieDistance;
  return c;
}

// Until the end of a search, `errors` observes the index and its shards
// (added as they are opened); then it stops.
struct IndexObserved
{
  vtkShapeSimShardedIndex* Index;
  vtkShapeSimErrorObserver* Errors;
  ~IndexObserved()
  {
    this->Index->RemoveObserver(this->Errors);
    for (int s = 0; s < this->Index->GetNumberOfShards(); ++s)
    {
      if (vtkShapeSimShapeIndex* shard = this->Index->GetShard(s))
      {
        shard->RemoveObserver(this->Errors);
      }
    }
  }
};

#if SHAPESIM_HAVE_FAISS
// One shard through the pre-filter: its embeddings' best `shortlist` for the
// query's pose vectors, those rows read and scored exactly into `found`
// (Entry = the row id, which orders a shard's rows as their positions do).
// 1 when done, 0 when the shard has no usable embeddings (`note` says why),
// -1 on a failure (`error`: the shard's or the embedding index's VTK error,
// which `errors` observes on the shard).
// Wall and CPU clocks (this process's CPU: the re-rank runs on every thread).
struct Clock
{
  std::chrono::steady_clock::time_point Wall = std::chrono::steady_clock::now();
  double Cpu = CpuNow();
  static double CpuNow()
  {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  }
  void AddTo(double* wallCpu) const
  {
    wallCpu[0] +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - this->Wall).count();
    wallCpu[1] += CpuNow() - this->Cpu;
  }
};

// What the pre-filter did, this process: seconds of the ANN (wall, CPU) and
// of the re-rank (wall, CPU), embeddings compared, lists probed.
struct PrefilterStats
{
  double Seconds[4] = { 0, 0, 0, 0 };
  long long EmbeddingsRead = 0;
  long long ListsProbed = 0;
};

int Prefilter(vtkShapeSimErrorObserver* errors,
  vtkShapeSimShapeIndex* shard,
  int s,
  vtkFloatArray* poses,
  int shortlist,
  int probes,
  const vtkShapeSimDescriptorMatcher* matcher,
  const vtkShapeSimPreparedShape& query,
  std::vector<Candidate>& found,
  PrefilterStats& stats,
  std::string& note,
  std::string& error)
{
  const Clock annClock;
  vtkNew<vtkIdTypeArray> ids;
  vtkNew<vtkFloatArray> vectors;
  // The stored lists when the index has them (validated): only the probed
  // lists' rows are read; otherwise every embedding.
  vtkShapeSimEmbeddingLists::Centroids centroids;
  const long long entries = shard->GetNumberOfEntries();
  const int listed = vtkShapeSimEmbeddingLists::ReadCentroids(shard, entries, centroids);
  if (listed < 0)
  {
    error = errors->GetLastError();
    return -1;
  }
  if (listed > 0)
  {
    const std::vector<int> lists = vtkShapeSimEmbeddingLists::Probe(
      centroids, poses->GetPointer(0), poses->GetNumberOfTuples(), probes);
    std::vector<long long> rowIds;
    std::vector<float> rowVectors;
    if (!vtkShapeSimEmbeddingLists::ReadRows(shard, centroids, entries, lists, rowIds, rowVectors))
    {
      error = errors->GetLastError();
      return -1;
    }
    stats.ListsProbed += static_cast<long long>(lists.size());
    ids->SetNumberOfTuples(static_cast<vtkIdType>(rowIds.size()));
    std::copy(rowIds.begin(), rowIds.end(), ids->GetPointer(0));
    vectors->SetNumberOfComponents(centroids.Dimension);
    vectors->SetNumberOfTuples(static_cast<vtkIdType>(rowIds.size()));
    std::copy(rowVectors.begin(), rowVectors.end(), vectors->GetPointer(0));
  }
  else
  {
    const int stored = shard->ReadEmbeddings(ids, vectors);
    if (stored <= 0)
    {
      if (stored == 0)
      {
        note = shard->GetEmbeddingsNote();
      }
      else
      {
        error = errors->GetLastError();
      }
      return stored;
    }
  }
  stats.EmbeddingsRead += ids->GetNumberOfTuples();
  if (ids->GetNumberOfTuples() == 0)
  {
    return 1;
  }
  // Exact over the rows read: all of them, or the probed lists' (so with
  // every list probed the shortlist is the flat search's).
  vtkNew<vtkShapeSimEmbeddingIndex> ann;
  errors->ObserveErrorsOf(ann);
  ann->SetFlatLimit(VTK_LONG_LONG_MAX);
  vtkNew<vtkIdTypeArray> nearest;
  vtkNew<vtkFloatArray> distances;
  if (!ann->Initialize(vectors->GetNumberOfComponents()) || !ann->AddVectors(ids, vectors) ||
      !ann->Search(poses, shortlist, nearest, distances))
  {
    error = std::string("embedding index: ") + errors->GetLastError();
    return -1;
  }
  // Read in row order: the file's order.
  std::vector<long long> wanted(static_cast<size_t>(nearest->GetNumberOfTuples()));
  for (vtkIdType i = 0; i < nearest->GetNumberOfTuples(); ++i)
  {
    wanted[i] = nearest->GetValue(i);
  }
  std::sort(wanted.begin(), wanted.end());
  annClock.AddTo(stats.Seconds);
  const Clock rerankClock;
  std::vector<vtkShapeSimPackedEntry> rows;
  if (!vtkShapeSimShapeIndexRows::ReadPackedById(shard, wanted, rows))
  {
    error = errors->GetLastError();
    return -1;
  }
  std::vector<std::string> problems(rows.size());
  std::vector<vtkShapeSimMatchResult> results(rows.size());
  vtkSMPThreadLocal<vtkShapeSimPreparedShape> buffers;
  vtkSMPTools::For(0,
    static_cast<vtkIdType>(rows.size()),
    [&](vtkIdType begin, vtkIdType end)
    {
      vtkShapeSimPreparedShape& entry = buffers.Local();
      for (vtkIdType e = begin; e < end; ++e)
      {
        if (vtkShapeSimShapeIndexRows::Unpack(shard, rows[e], entry, &problems[e]))
        {
          results[e] = vtkShapeSimDescriptorMatching::Compare(matcher, query, entry);
          vtkShapeSimShapeIndexRows::CheckPending(rows[e], entry, &problems[e]);
        }
      }
    });
  for (size_t e = 0; e < rows.size(); ++e)
  {
    if (!problems[e].empty())
    {
      error = problems[e];
      return -1;
    }
    found.push_back({ results[e],
      s,
      static_cast<vtkTypeInt64>(rows[e].Id),
      std::move(rows[e].Path),
      std::move(rows[e].Key) });
  }
  rerankClock.AddTo(stats.Seconds + 2);
  return 1;
}
#endif
}

bool vtkShapeSimIndexSearch::HasPrefilter()
{
  return SHAPESIM_HAVE_FAISS != 0;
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
  // The index's and its shards' failures become this filter's.
  vtkNew<vtkShapeSimErrorObserver> indexErrors;
  indexErrors->ObserveErrorsOf(index);
  const IndexObserved observed{ index, indexErrors };
  if (index->GetNumberOfShards() == 0 && !index->OpenForReading())
  {
    return this->Fail(indexErrors->GetLastError());
  }
  for (int s = 0; s < index->GetNumberOfShards(); ++s)
  {
    indexErrors->ObserveErrorsOf(index->GetShard(s));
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
  const bool prefilter = !this->Exhaustive && HasPrefilter();
  // A pre-filtered shard is read as one snapshot: its count, lists,
  // embeddings, shortlist rows and result positions agree with one another
  // even while another process adds to it (its commit waits for the query),
  // and the count is taken once. The full scan streams without one, so a
  // writer does not wait for it.
  ReadSnapshots snapshots;
  for (int s = rank; prefilter && s < shards; s += size)
  {
    if (!snapshots.Begin(index->GetShard(s)))
    {
      return this->Fail(
        std::string(index->GetShardFileName(s)) + ": " + indexErrors->GetLastError());
    }
  }
  double localEntries = 0.0;
  for (int s = rank; s < shards; s += size)
  {
    localEntries += static_cast<double>(index->GetShard(s)->GetNumberOfEntries());
  }
  std::vector<Candidate> mine;
  std::vector<vtkShapeSimIndexHit> hits;
  vtkTypeInt64 scanned = 0, scored = 0;
  int failedShard = -1;
  std::string failure;
  std::vector<std::string> notes;
  std::set<int> prefiltered; // shards whose candidates' Entry is a row id
#if SHAPESIM_HAVE_FAISS
  PrefilterStats stats;
#endif

  // The query in every pose the exact score may find an entry in.
  vtkNew<vtkShapeSimShapeEmbedding> embedding;
  // (The full scan needs them too: they order exactly tied NVEs, OrderTies.)
  vtkFloatArray* poses = nullptr;
  embedding->SetInputData(descriptor);
  embedding->QueryPosesOn();
  embedding->SetAllowReflection(this->Matcher->GetAllowReflection());
  embedding->SetSymmetryTolerance(this->Matcher->GetSymmetryTolerance());
  embedding->SetSweepStep(this->Matcher->GetSweepStep());
  embedding->Update();
  if (embedding->GetErrorCode() == 0)
  {
    poses = vtkFloatArray::SafeDownCast(embedding->GetOutput()->GetColumnByName("embedding"));
  }
  if (prefilter && !poses)
  {
    return this->Fail("query: the embedding failed");
  }
  if (!prefilter && !this->Exhaustive && rank == 0)
  {
    notes.emplace_back("this build has no embedding pre-filter (SHAPESIM_ENABLE_FAISS off): every "
                       "entry is scored");
  }
  const int shortlist = static_cast<int>(std::min<long long>(VTK_INT_MAX,
    this->ShortlistSize > 0 ? std::max(this->ShortlistSize, this->NumberOfResults)
                            : std::max<long long>(1000, 100LL * this->NumberOfResults)));
  for (int s = rank; s < shards && failedShard < 0; s += size)
  {
#if SHAPESIM_HAVE_FAISS
    if (prefilter)
    {
      std::string note, error;
      const size_t before = mine.size();
      const int done = Prefilter(indexErrors,
        index->GetShard(s),
        s,
        poses,
        shortlist,
        this->Probes,
        this->Matcher,
        *query,
        mine,
        stats,
        note,
        error);
      if (done < 0)
      {
        failedShard = s;
        failure = std::string(index->GetShardFileName(s)) + ": " + error;
        break;
      }
      if (done > 0)
      {
        prefiltered.insert(s);
        scanned += index->GetShard(s)->GetNumberOfEntries();
        scored += static_cast<vtkTypeInt64>(mine.size() - before);
        this->UpdateProgress(localEntries > 0 ? static_cast<double>(scanned) / localEntries : 1.0);
        continue;
      }
      notes.push_back(std::string(index->GetShardFileName(s)) + ": " + note +
                      ": every entry scored; `shapesim index` on it adds them");
      index->GetShard(s)->EndReading(); // the scan streams without a snapshot
    }
#endif
    const double before = static_cast<double>(scanned);
    const auto progress = [&](size_t done)
    { this->UpdateProgress(localEntries > 0 ? (before + done) / localEntries : 1.0); };
    if (!vtkShapeSimScanIndex(
          index->GetShard(s), this->Matcher, *query, this->BatchSize, hits, progress))
    {
      failedShard = s;
      failure = std::string(index->GetShardFileName(s)) + ": " + indexErrors->GetLastError();
      break;
    }
    for (size_t e = 0; e < hits.size(); ++e)
    {
      mine.push_back(
        { hits[e].Result, s, static_cast<vtkTypeInt64>(e), hits[e].Path, hits[e].Key });
    }
    scanned += static_cast<vtkTypeInt64>(hits.size());
    scored += static_cast<vtkTypeInt64>(hits.size());
  }
  const size_t wanted = static_cast<size_t>(this->NumberOfResults);
  std::stable_sort(mine.begin(), mine.end(), Before);
  OrderTies(mine, wanted, index, poses);
  mine.resize(std::min(mine.size(), wanted));
  // Row ids to positions (the same order within a shard), a shard at a time.
  for (int s : prefiltered)
  {
    std::vector<long long> ids, positions;
    for (const Candidate& c : mine)
    {
      if (c.Shard == s)
      {
        ids.push_back(c.Entry);
      }
    }
    index->GetShard(s)->GetEntryPositions(ids, positions);
    size_t next = 0;
    for (Candidate& c : mine)
    {
      if (c.Shard == s)
      {
        c.Entry = positions[next++];
      }
    }
  }
  snapshots.End();

  // Every process's failure, notes and top K on every process.
  vtkMultiProcessStream local;
  local << failedShard << failure << scanned << scored << static_cast<int>(notes.size());
  for (const std::string& note : notes)
  {
    local << note;
  }
  local << static_cast<int>(mine.size());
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
  vtkTypeInt64 total = 0, totalScored = 0;
  failedShard = -1;
  vtkNew<vtkStringArray> allNotes;
  allNotes->SetName("Notes");
  for (vtkMultiProcessStream& part : parts)
  {
    int shard = -1, count = 0, noteCount = 0;
    std::string message;
    vtkTypeInt64 entries = 0, entriesScored = 0;
    part >> shard >> message >> entries >> entriesScored >> noteCount;
    for (int n = 0; n < noteCount; ++n)
    {
      std::string note;
      part >> note;
      allNotes->InsertNextValue(note);
    }
    part >> count;
    if (shard >= 0 && (failedShard < 0 || shard < failedShard))
    {
      failedShard = shard;
      failure = message;
    }
    total += entries;
    totalScored += entriesScored;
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
  vtkNew<vtkIdTypeArray> scoredArray;
  scoredArray->SetName("EntriesScored");
  scoredArray->InsertNextValue(static_cast<vtkIdType>(totalScored));
  output->GetFieldData()->AddArray(scoredArray);
  output->GetFieldData()->AddArray(allNotes);
#if SHAPESIM_HAVE_FAISS
  if (prefilter)
  {
    vtkNew<vtkDoubleArray> seconds;
    seconds->SetName("PrefilterSeconds");
    seconds->SetNumberOfComponents(4);
    seconds->InsertNextTuple(stats.Seconds);
    output->GetFieldData()->AddArray(seconds);
    vtkNew<vtkIdTypeArray> read;
    read->SetName("EmbeddingsCompared");
    read->InsertNextValue(static_cast<vtkIdType>(stats.EmbeddingsRead));
    output->GetFieldData()->AddArray(read);
    vtkNew<vtkIdTypeArray> probed;
    probed->SetName("ListsProbed");
    probed->InsertNextValue(static_cast<vtkIdType>(stats.ListsProbed));
    output->GetFieldData()->AddArray(probed);
  }
#endif
  return 1;
}

void vtkShapeSimIndexSearch::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Index: " << this->Index << "\n";
  os << indent << "NumberOfResults: " << this->NumberOfResults << "\n";
  os << indent << "BatchSize: " << this->BatchSize << "\n";
  os << indent << "Exhaustive: " << this->Exhaustive << "\n";
  os << indent << "ShortlistSize: " << this->ShortlistSize << "\n";
  os << indent << "Probes: " << this->Probes << "\n";
}
