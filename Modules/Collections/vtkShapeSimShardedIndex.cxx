#include "vtkShapeSimShardedIndex.h"

#include "vtkCommunicator.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkIntArray.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkMultiProcessController.h"
#include "vtkMultiProcessStream.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimPublicCall.h"
#include "vtkShapeSimShapeIndex.h"
#include "vtkShapeSimShapeIndexRows.h"
#include "vtkSmartPointer.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <vector>

vtkStandardNewMacro(vtkShapeSimShardedIndex);
vtkCxxSetObjectMacro(vtkShapeSimShardedIndex, Controller, vtkMultiProcessController);

struct vtkShapeSimShardedIndex::Internals
{
  std::vector<std::string> Names;
  std::vector<std::string> Paths;                             // the shards, in order
  std::vector<vtkSmartPointer<vtkShapeSimShapeIndex>> Shards; // null where not local
  // Observes every shard: a shard's failure is this object's, its message
  // prefixed with the shard's file.
  vtkNew<vtkShapeSimErrorObserver> ShardErrors;

  vtkSmartPointer<vtkShapeSimShapeIndex> NewShard()
  {
    auto shard = vtkSmartPointer<vtkShapeSimShapeIndex>::New();
    this->ShardErrors->ObserveErrorsOf(shard);
    return shard;
  }
  std::string ShardError() const
  {
    return this->ShardErrors->HasErrors() ? this->ShardErrors->GetLastError() : "failed";
  }
};

// Each public call that can fail holds one (vtkShapeSimPublicCall.h).
class vtkShapeSimShardedIndex::PublicCall : public vtkShapeSimPublicCall
{
public:
  explicit PublicCall(vtkShapeSimShardedIndex* index)
    : vtkShapeSimPublicCall(
        index->Calls, index->Failure, index->ErrorCode, [index] { index->RaiseFailure(); })
  {
  }
};

vtkShapeSimShardedIndex::vtkShapeSimShardedIndex()
  : Internal(std::make_unique<Internals>())
{
}

vtkShapeSimShardedIndex::~vtkShapeSimShardedIndex()
{
  this->Close();
  this->SetController(nullptr);
}

bool vtkShapeSimShardedIndex::Fail(const std::string& message, unsigned long code)
{
  this->Failure = message;
  this->ErrorCode = code;
  if (this->Calls == 0)
  {
    this->RaiseFailure();
  }
  return false;
}

void vtkShapeSimShardedIndex::RaiseFailure()
{
  vtkErrorMacro(<< this->Failure);
}

int vtkShapeSimShardedIndex::LocalProcess() const
{
  return this->Controller ? this->Controller->GetLocalProcessId() : 0;
}

int vtkShapeSimShardedIndex::NumberOfProcesses() const
{
  return this->Controller ? std::max(1, this->Controller->GetNumberOfProcesses()) : 1;
}

//------------------------------------------------------------------------------
std::string vtkShapeSimShardedIndex::ShardFileName(const std::string& index, int shard, int count)
{
  const std::filesystem::path path(index);
  const std::string name = path.stem().string() + "-" + std::to_string(shard + 1) + "-of-" +
                           std::to_string(count) + path.extension().string();
  return (path.parent_path() / name).string();
}

int vtkShapeSimShardedIndex::ShardOfKey(const std::string& key, int count)
{
  // FNV-1a, 64 bits: the same on every machine and every run (std::hash is not
  // guaranteed to be).
  std::uint64_t hash = 14695981039346656037ull;
  for (unsigned char c : key)
  {
    hash = (hash ^ c) * 1099511628211ull;
  }
  return static_cast<int>(hash % static_cast<std::uint64_t>(std::max(1, count)));
}

std::string vtkShapeSimShardedIndex::CanonicalKey(const std::string& path)
{
  std::error_code error;
  const auto canonical = std::filesystem::weakly_canonical(std::filesystem::absolute(path), error);
  return error ? std::filesystem::absolute(path).lexically_normal().string() : canonical.string();
}

int vtkShapeSimShardedIndex::FindShardCount(const std::string& index)
{
  const PublicCall call(this);
  namespace fs = std::filesystem;
  const fs::path path(index);
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  const std::string prefix = path.stem().string() + "-", suffix = path.extension().string();
  std::set<int> counts;
  std::error_code error;
  for (const auto& item : fs::directory_iterator(folder, error))
  {
    const std::string name = item.path().filename().string();
    if (name.size() <= prefix.size() + suffix.size() ||
        name.compare(0, prefix.size(), prefix) != 0 ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
    {
      continue;
    }
    // The middle must be "<i>-of-<S>".
    const std::string middle =
      name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
    int shard = 0, count = 0;
    char tail = 0;
    if (std::sscanf(middle.c_str(), "%d-of-%d%c", &shard, &count, &tail) == 2 && shard >= 1 &&
        count >= 1 && shard <= count &&
        middle == std::to_string(shard) + "-of-" + std::to_string(count))
    {
      counts.insert(count);
    }
  }
  if (counts.empty())
  {
    return 0;
  }
  if (counts.size() > 1)
  {
    this->Fail(index + ": shard files of " + std::to_string(counts.size()) +
               " different shard counts exist (" + ShardFileName(index, 0, *counts.begin()) + ", " +
               ShardFileName(index, 0, *counts.rbegin()) + "); remove the stale set");
    return -1;
  }
  const int count = *counts.begin();
  for (int s = 0; s < count; ++s)
  {
    if (!fs::exists(ShardFileName(index, s, count)))
    {
      this->Fail(ShardFileName(index, s, count) + ": missing: the index " + index + " has " +
                 std::to_string(count) + " shards");
      return -1;
    }
  }
  return count;
}

//------------------------------------------------------------------------------
void vtkShapeSimShardedIndex::AddFileName(const char* name)
{
  this->Internal->Names.emplace_back(name ? name : "");
  this->Modified();
}

void vtkShapeSimShardedIndex::RemoveAllFileNames()
{
  this->Internal->Names.clear();
  this->Modified();
}

int vtkShapeSimShardedIndex::GetNumberOfFileNames() const
{
  return static_cast<int>(this->Internal->Names.size());
}

const char* vtkShapeSimShardedIndex::GetFileName(int i) const
{
  return i >= 0 && i < this->GetNumberOfFileNames() ? this->Internal->Names[i].c_str() : nullptr;
}

int vtkShapeSimShardedIndex::GetNumberOfShards() const
{
  return static_cast<int>(this->Internal->Paths.size());
}

const char* vtkShapeSimShardedIndex::GetShardFileName(int shard) const
{
  return shard >= 0 && shard < this->GetNumberOfShards() ? this->Internal->Paths[shard].c_str()
                                                         : nullptr;
}

bool vtkShapeSimShardedIndex::IsShardLocal(int shard) const
{
  return this->GetShard(shard) != nullptr;
}

vtkShapeSimShapeIndex* vtkShapeSimShardedIndex::GetShard(int shard) const
{
  return shard >= 0 && shard < static_cast<int>(this->Internal->Shards.size())
           ? this->Internal->Shards[shard].Get()
           : nullptr;
}

int vtkShapeSimShardedIndex::GetShardOfKey(const std::string& key) const
{
  return ShardOfKey(key, this->GetNumberOfShards());
}

bool vtkShapeSimShardedIndex::IsKeyLocal(const std::string& key) const
{
  return this->IsShardLocal(this->GetShardOfKey(key));
}

//------------------------------------------------------------------------------
bool vtkShapeSimShardedIndex::ExpandFileNames()
{
  this->Internal->Paths.clear();
  for (const std::string& index : this->Internal->Names)
  {
    std::error_code error;
    if (std::filesystem::exists(index, error))
    {
      this->Internal->Paths.push_back(index);
      continue;
    }
    const int count = this->FindShardCount(index);
    if (count < 0)
    {
      return false;
    }
    if (count == 0)
    {
      this->Internal->Paths.push_back(index); // opening it says what is wrong
      continue;
    }
    for (int s = 0; s < count; ++s)
    {
      this->Internal->Paths.push_back(ShardFileName(index, s, count));
    }
  }
  return true;
}

int vtkShapeSimShardedIndex::OpenForReading()
{
  const PublicCall call(this);
  this->Close();
  this->Failure.clear();
  if (!this->ExpandFileNames())
  {
    return 0;
  }
  if (this->Internal->Paths.empty())
  {
    return this->Fail("no index file given", vtkErrorCode::NoFileNameError);
  }
  const std::vector<std::string>& paths = this->Internal->Paths;
  for (size_t s = 0; s < paths.size(); ++s)
  {
    auto index = this->Internal->NewShard();
    if (!index->Open(paths[s], false))
    {
      this->Close();
      return this->Fail(paths[s] + ": " + this->Internal->ShardError(), index->GetErrorCode());
    }
    if (s == 0)
    {
      this->Resolution = index->GetResolution();
      this->NumberOfBins = index->GetNumberOfBins();
      if (this->RequiredResolution > 0 && this->RequiredResolution != this->Resolution)
      {
        this->Close();
        return this->Fail(paths[s] + ": index was built at resolution " +
                          std::to_string(this->Resolution) + ", not " +
                          std::to_string(this->RequiredResolution));
      }
    }
    else if (index->GetResolution() != this->Resolution ||
             index->GetNumberOfBins() != this->NumberOfBins)
    {
      const std::string message =
        paths[s] + ": built at resolution " + std::to_string(index->GetResolution()) + " with " +
        std::to_string(index->GetNumberOfBins()) + " bins, unlike " + paths[0] + " (" +
        std::to_string(this->Resolution) + ", " + std::to_string(this->NumberOfBins) +
        "): shards of one search must share the lattice";
      this->Close();
      return this->Fail(message);
    }
    this->Internal->Shards.push_back(index);
  }
  return 1;
}

//------------------------------------------------------------------------------
// The files of the index named first: one file, or the S shards of a sharded
// one (an existing set keeps its count; another count is refused).
bool vtkShapeSimShardedIndex::ChooseShardsToWrite()
{
  this->Internal->Paths.clear();
  if (this->Internal->Names.empty())
  {
    return this->Fail("no index file given", vtkErrorCode::NoFileNameError);
  }
  const std::string& output = this->Internal->Names[0];
  const bool single = std::filesystem::exists(output);
  const int existing = single ? 0 : this->FindShardCount(output);
  if (existing < 0)
  {
    return false;
  }
  int count = existing > 0 ? existing : 1;
  if (this->RequestedNumberOfShards > 0)
  {
    if (single && this->RequestedNumberOfShards > 1)
    {
      return this->Fail(output + ": is an index of one file; --shards " +
                        std::to_string(this->RequestedNumberOfShards) + " needs a new index name");
    }
    if (existing > 0 && existing != this->RequestedNumberOfShards)
    {
      return this->Fail(output + ": is an index of " + std::to_string(existing) + " shards (" +
                        ShardFileName(output, 0, existing) + " ...), not " +
                        std::to_string(this->RequestedNumberOfShards) + ": give --shards " +
                        std::to_string(existing) + " or a new index name");
    }
    count = this->RequestedNumberOfShards;
  }
  if (existing == 0 && count == 1)
  {
    this->Internal->Paths.push_back(output);
    return true;
  }
  for (int s = 0; s < count; ++s)
  {
    this->Internal->Paths.push_back(ShardFileName(output, s, count));
  }
  return true;
}

bool vtkShapeSimShardedIndex::OpenLocalShards(int resolution, int numberOfBins)
{
  const int count = this->GetNumberOfShards();
  this->Internal->Shards.assign(static_cast<size_t>(count), nullptr);
  for (int s = this->LocalProcess(); s < count; s += this->NumberOfProcesses())
  {
    const std::string& path = this->Internal->Paths[s];
    auto index = this->Internal->NewShard();
    this->Internal->Shards[s] = index;
    index->SetLockTimeout(this->LockTimeout);
    bool existed = std::filesystem::exists(path);
    if (!existed && !index->Create(path, resolution, numberOfBins))
    {
      // Another process may have created it since: then add to it.
      if (!std::filesystem::exists(path))
      {
        return this->Fail(path + ": " + this->Internal->ShardError(), index->GetErrorCode());
      }
      existed = true;
    }
    if (existed)
    {
      if (!index->Open(path, true))
      {
        return this->Fail(path + ": " + this->Internal->ShardError(), index->GetErrorCode());
      }
      if (this->RequiredResolution > 0 && index->GetResolution() != this->RequiredResolution)
      {
        return this->Fail(path + ": index was built at resolution " +
                          std::to_string(index->GetResolution()) + ", not " +
                          std::to_string(this->RequiredResolution) + ": use another index file");
      }
      if (this->RequiredNumberOfBins > 0 && index->GetNumberOfBins() != this->RequiredNumberOfBins)
      {
        return this->Fail(path + ": index was built with " +
                          std::to_string(index->GetNumberOfBins()) + " bins, not " +
                          std::to_string(this->RequiredNumberOfBins));
      }
    }
    if (!index->Begin())
    {
      return this->Fail(
        path + ": cannot write: " + this->Internal->ShardError(), index->GetErrorCode());
    }
  }
  return true;
}

// Every process learns whether any failed to open its shards (then all fail
// with the message of the lowest that did) and the lattice of every shard,
// which must be one.
bool vtkShapeSimShardedIndex::AgreeOnLattice(bool openedHere)
{
  vtkMultiProcessStream mine;
  mine << (openedHere ? 1 : 0) << this->Failure << static_cast<unsigned int>(this->ErrorCode);
  for (int s = 0; s < this->GetNumberOfShards(); ++s)
  {
    if (vtkShapeSimShapeIndex* shard = this->GetShard(s))
    {
      mine << s << shard->GetResolution() << shard->GetNumberOfBins();
    }
  }
  std::vector<vtkMultiProcessStream> all;
  if (this->NumberOfProcesses() > 1)
  {
    this->Controller->AllGather(mine, all);
  }
  else
  {
    all.push_back(mine);
  }
  std::map<int, std::pair<int, int>> lattices;
  for (vtkMultiProcessStream& part : all)
  {
    int ok = 0;
    std::string message;
    unsigned int code = 0;
    part >> ok >> message >> code;
    if (!ok)
    {
      return this->Fail(message, code);
    }
    while (!part.Empty())
    {
      int shard = 0, resolution = 0, bins = 0;
      part >> shard >> resolution >> bins;
      lattices[shard] = { resolution, bins };
    }
  }
  if (lattices.empty())
  {
    return this->Fail("no shard was opened");
  }
  this->Resolution = lattices.begin()->second.first;
  this->NumberOfBins = lattices.begin()->second.second;
  for (const auto& [number, lattice] : lattices)
  {
    if (lattice != lattices.begin()->second)
    {
      return this->Fail(this->Internal->Paths[number] + ": shard built at resolution " +
                        std::to_string(lattice.first) + " with " + std::to_string(lattice.second) +
                        " bins, unlike " + this->Internal->Paths[0] + " (" +
                        std::to_string(this->Resolution) + ", " +
                        std::to_string(this->NumberOfBins) + ")");
    }
  }
  return true;
}

int vtkShapeSimShardedIndex::OpenForWriting(int resolution, int numberOfBins)
{
  const PublicCall call(this);
  this->Close();
  this->Failure.clear();
  // Every process chooses the same files (they look at the same folder).
  const bool opened =
    this->ChooseShardsToWrite() && this->OpenLocalShards(resolution, numberOfBins);
  if (!this->AgreeOnLattice(opened))
  {
    // A failure leaves no trace: a new shard lives in a temporary file until
    // its commit, which closing removes (the name itself may be another
    // process's index by now, so it is never removed here).
    this->Close(); // keeps the failure
    return 0;
  }
  return 1;
}

void vtkShapeSimShardedIndex::Rollback()
{
  for (auto& shard : this->Internal->Shards)
  {
    if (shard)
    {
      shard->Rollback();
    }
  }
}

void vtkShapeSimShardedIndex::Close()
{
  for (auto& shard : this->Internal->Shards)
  {
    if (shard)
    {
      shard->Rollback();
      shard->Close();
    }
  }
  this->Internal->Shards.clear();
}

//------------------------------------------------------------------------------
std::string vtkShapeSimShardedIndex::FindHash(const std::string& key)
{
  vtkShapeSimShapeIndex* shard = this->GetShard(this->GetShardOfKey(key));
  return shard ? shard->FindHash(key) : std::string();
}

bool vtkShapeSimShardedIndex::Put(const std::string& path,
  const std::string& key,
  const std::string& hash,
  vtkImageData* descriptor)
{
  const PublicCall call(this);
  const int number = this->GetShardOfKey(key);
  vtkShapeSimShapeIndex* shard = this->GetShard(number);
  if (!shard)
  {
    return this->Fail(
      path + ": its shard is not open on this process", vtkShapeSimErrorCode::InternalFailure);
  }
  if (!vtkShapeSimShapeIndexRows::Put(shard, { path, key, hash, descriptor }))
  {
    return this->Fail(this->Internal->Paths[number] + ": cannot store " + path + ": " +
                        this->Internal->ShardError(),
      vtkShapeSimErrorCode::InternalFailure);
  }
  return true;
}

bool vtkShapeSimShardedIndex::Commit()
{
  const PublicCall call(this);
  for (int s = 0; s < this->GetNumberOfShards(); ++s)
  {
    vtkShapeSimShapeIndex* shard = this->GetShard(s);
    if (shard && !shard->Commit())
    {
      return this->Fail(
        this->Internal->Paths[s] + ": cannot commit: " + this->Internal->ShardError(),
        shard->GetErrorCode());
    }
  }
  return true;
}

//------------------------------------------------------------------------------
bool vtkShapeSimShardedIndex::FindChanges(vtkStringArray* files, vtkTable* changes)
{
  const PublicCall call(this);
  this->FailedFile = -1;
  if (!files || !changes)
  {
    return this->Fail(
      "FindChanges needs the files and a table", vtkShapeSimErrorCode::InternalFailure);
  }
  changes->Initialize();
  vtkNew<vtkStringArray> paths, keys, hashes, errors;
  vtkNew<vtkIntArray> kinds;
  paths->SetName("path");
  keys->SetName("key");
  hashes->SetName("hash");
  kinds->SetName("change");
  errors->SetName("error");
  for (vtkIdType i = 0; i < files->GetNumberOfValues(); ++i)
  {
    const std::string path = files->GetValue(i);
    const std::string key = CanonicalKey(path);
    std::string hash;
    int change = NotLocal;
    if (this->IsKeyLocal(key))
    {
      hash = vtkShapeSimShapeIndex::HashFile(path);
      if (hash.empty())
      {
        this->FailedFile = i;
        return this->Fail(path + ": cannot be read", vtkErrorCode::CannotOpenFileError);
      }
      const std::string stored = this->FindHash(key);
      change = stored == hash ? Unchanged : (stored.empty() ? Added : Updated);
    }
    paths->InsertNextValue(path);
    keys->InsertNextValue(key);
    hashes->InsertNextValue(hash);
    kinds->InsertNextValue(change);
    errors->InsertNextValue("");
  }
  changes->AddColumn(paths);
  changes->AddColumn(keys);
  changes->AddColumn(hashes);
  changes->AddColumn(kinds);
  changes->AddColumn(errors);
  return true;
}

bool vtkShapeSimShardedIndex::PutChanges(vtkTable* changes,
  vtkMultiBlockDataSet* descriptors,
  vtkTable* status)
{
  const PublicCall call(this);
  this->FailedFile = -1;
  auto* paths = changes ? vtkStringArray::SafeDownCast(changes->GetColumnByName("path")) : nullptr;
  auto* keys = changes ? vtkStringArray::SafeDownCast(changes->GetColumnByName("key")) : nullptr;
  auto* hashes = changes ? vtkStringArray::SafeDownCast(changes->GetColumnByName("hash")) : nullptr;
  auto* kinds = changes ? vtkIntArray::SafeDownCast(changes->GetColumnByName("change")) : nullptr;
  auto* errors =
    changes ? vtkStringArray::SafeDownCast(changes->GetColumnByName("error")) : nullptr;
  if (!paths || !keys || !hashes || !kinds || !errors || !descriptors)
  {
    return this->Fail("PutChanges needs a table of FindChanges and the descriptors",
      vtkShapeSimErrorCode::InternalFailure);
  }
  auto* reasons = status ? vtkStringArray::SafeDownCast(status->GetColumnByName("error")) : nullptr;
  for (vtkIdType i = 0; i < changes->GetNumberOfRows(); ++i)
  {
    const int change = kinds->GetValue(i);
    if (change != Added && change != Updated)
    {
      continue;
    }
    auto* descriptor =
      i < static_cast<vtkIdType>(descriptors->GetNumberOfBlocks())
        ? vtkImageData::SafeDownCast(descriptors->GetBlock(static_cast<unsigned int>(i)))
        : nullptr;
    if (!descriptor)
    {
      kinds->SetValue(i, Skipped);
      errors->SetValue(i, reasons && i < reasons->GetNumberOfValues() ? reasons->GetValue(i) : "");
      continue;
    }
    if (!this->Put(paths->GetValue(i), keys->GetValue(i), hashes->GetValue(i), descriptor))
    {
      this->FailedFile = i;
      return false;
    }
  }
  changes->Modified();
  return true;
}

bool vtkShapeSimShardedIndex::ReadEntries(vtkTable* entries, vtkMultiBlockDataSet* descriptors)
{
  const PublicCall call(this);
  if (!entries)
  {
    return this->Fail("ReadEntries needs a table", vtkShapeSimErrorCode::InternalFailure);
  }
  std::vector<vtkShapeSimIndexEntry> all;
  for (int s = 0; s < this->GetNumberOfShards(); ++s)
  {
    vtkShapeSimShapeIndex* shard = this->GetShard(s);
    std::vector<vtkShapeSimIndexEntry> read;
    if (!shard)
    {
      return this->Fail(this->Internal->Paths[s] + ": not open on this process",
        vtkShapeSimErrorCode::InternalFailure);
    }
    if (!vtkShapeSimShapeIndexRows::ReadEntries(shard, read, descriptors != nullptr))
    {
      return this->Fail(
        this->Internal->Paths[s] + ": " + this->Internal->ShardError(), shard->GetErrorCode());
    }
    all.insert(
      all.end(), std::make_move_iterator(read.begin()), std::make_move_iterator(read.end()));
  }
  vtkShapeSimShapeIndexRows::ToTable(all, entries, descriptors);
  return true;
}

long long vtkShapeSimShardedIndex::GetNumberOfLocalEntries()
{
  long long entries = 0;
  for (auto& shard : this->Internal->Shards)
  {
    if (shard)
    {
      entries += shard->GetNumberOfEntries();
    }
  }
  return entries;
}

long long vtkShapeSimShardedIndex::GetNumberOfEntries()
{
  long long mine = this->GetNumberOfLocalEntries(), total = mine;
  if (this->NumberOfProcesses() > 1)
  {
    this->Controller->AllReduce(&mine, &total, 1, vtkCommunicator::SUM_OP);
  }
  return total;
}

bool vtkShapeSimShardedIndex::ShareChanges(vtkTable* changes)
{
  const PublicCall call(this);
  auto* kinds = changes ? vtkIntArray::SafeDownCast(changes->GetColumnByName("change")) : nullptr;
  if (!kinds)
  {
    return this->Fail(
      "ShareChanges needs a table of FindChanges", vtkShapeSimErrorCode::InternalFailure);
  }
  if (this->NumberOfProcesses() <= 1)
  {
    return true;
  }
  // Each process sends its own rows: position, then every column's value.
  const vtkIdType columns = changes->GetNumberOfColumns();
  vtkMultiProcessStream mine;
  for (vtkIdType i = 0; i < changes->GetNumberOfRows(); ++i)
  {
    if (kinds->GetValue(i) == NotLocal)
    {
      continue;
    }
    mine << static_cast<vtkTypeInt64>(i);
    for (vtkIdType c = 0; c < columns; ++c)
    {
      vtkAbstractArray* column = changes->GetColumn(c);
      if (auto* text = vtkStringArray::SafeDownCast(column))
      {
        mine << text->GetValue(i);
      }
      else if (auto* numbers = vtkDataArray::SafeDownCast(column))
      {
        mine << numbers->GetTuple1(i);
      }
    }
  }
  std::vector<vtkMultiProcessStream> all;
  this->Controller->AllGather(mine, all);
  for (vtkMultiProcessStream& part : all)
  {
    while (!part.Empty())
    {
      vtkTypeInt64 row = 0;
      part >> row;
      const auto i = static_cast<vtkIdType>(row);
      for (vtkIdType c = 0; c < columns; ++c)
      {
        vtkAbstractArray* column = changes->GetColumn(c);
        if (auto* text = vtkStringArray::SafeDownCast(column))
        {
          std::string value;
          part >> value;
          text->SetValue(i, value);
        }
        else if (auto* numbers = vtkDataArray::SafeDownCast(column))
        {
          double value = 0.0;
          part >> value;
          numbers->SetTuple1(i, value);
        }
      }
    }
  }
  changes->Modified();
  return true;
}

void vtkShapeSimShardedIndex::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "NumberOfFileNames: " << this->GetNumberOfFileNames() << "\n";
  os << indent << "RequestedNumberOfShards: " << this->RequestedNumberOfShards << "\n";
  os << indent << "LockTimeout: " << this->LockTimeout << "\n";
  os << indent << "RequiredResolution: " << this->RequiredResolution << "\n";
  os << indent << "RequiredNumberOfBins: " << this->RequiredNumberOfBins << "\n";
  os << indent << "Resolution: " << this->Resolution << "\n";
  os << indent << "NumberOfBins: " << this->NumberOfBins << "\n";
  os << indent << "Controller: " << this->Controller << "\n";
  os << indent << "ErrorCode: " << this->ErrorCode << "\n";
  for (int s = 0; s < this->GetNumberOfShards(); ++s)
  {
    os << indent << "Shard " << s << ": " << this->Internal->Paths[s]
       << (this->IsShardLocal(s) ? " (open here)" : "") << "\n";
  }
}
