#include "vtkShapeSimEmbeddingLists.h"

#include "vtkShapeSimSqliteStatement.h"

#include "vtkFloatArray.h"
#include "vtkIdTypeArray.h"
#include "vtkNew.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimShapeEmbedding.h"
#include "vtkShapeSimShapeIndex.h"

#include <sqlite3.h>

#if SHAPESIM_HAVE_FAISS
#include <faiss/Clustering.h>
#include <faiss/IndexFlat.h>
#include <faiss/utils/distances.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <sstream>
#include <unordered_map>
#include <utility>

namespace
{
using Statement = vtkShapeSimSqliteStatement;

// The k-means of the training: fixed seed (reproducible lists), FAISS's
// default iterations, at most 256 training points per list (FAISS's default
// sample).
constexpr int TrainingSeed = 1234;
constexpr int TrainingIterations = 20;
constexpr int PointsPerList = 256;

std::string ListKey(int list)
{
  return "ivf list " + std::to_string(list);
}

// Whole decimal integers only.
bool ParseInteger(const std::string& text, long long& value)
{
  if (text.empty() || text.size() > 18 || text.find_first_not_of("0123456789") != std::string::npos)
  {
    return false;
  }
  value = std::stoll(text);
  return true;
}

float SquaredDistance(const float* a, const float* b, int d)
{
#if SHAPESIM_HAVE_FAISS
  return faiss::fvec_L2sqr(a, b, static_cast<size_t>(d));
#else
  float sum = 0.0f;
  for (int i = 0; i < d; ++i)
  {
    const float t = a[i] - b[i];
    sum += t * t;
  }
  return sum;
#endif
}

int Nearest(const vtkShapeSimEmbeddingLists::Centroids& c, const float* v)
{
  int best = 0;
  float bestDistance = std::numeric_limits<float>::infinity();
  for (int l = 0; l < c.Lists; ++l)
  {
    const float d =
      SquaredDistance(v, c.Values.data() + static_cast<size_t>(l) * c.Dimension, c.Dimension);
    if (d < bestDistance)
    {
      best = l;
      bestDistance = d;
    }
  }
  return best;
}

// An embedding as stored: D floats in [0, 1]; "" or why not.
std::string CheckVector(sqlite3_stmt* s, int column, int dimension, float* to)
{
  const size_t bytes = sizeof(float) * static_cast<size_t>(dimension);
  if (sqlite3_column_type(s, column) != SQLITE_BLOB ||
      static_cast<size_t>(sqlite3_column_bytes(s, column)) != bytes)
  {
    return "an embedding is not " + std::to_string(dimension) + " floats";
  }
  std::memcpy(to, sqlite3_column_blob(s, column), bytes);
  if (!std::all_of(to, to + dimension, [](float v) { return v >= 0.0f && v <= 1.0f; }))
  {
    return "an embedding has a value outside [0, 1]";
  }
  return std::string();
}

// A list's blob: ascending positive ids, at most `entries` of them.
std::string CheckList(const void* data, int bytes, long long entries, std::vector<long long>& ids)
{
  ids.clear();
  if (bytes < 0 || bytes % 8 != 0 || static_cast<long long>(bytes / 8) > entries)
  {
    return "a list's size (" + std::to_string(bytes) +
           " bytes) is not a whole number of row ids, at most the " + std::to_string(entries) +
           " entries";
  }
  ids.resize(static_cast<size_t>(bytes / 8));
  if (bytes > 0)
  {
    std::memcpy(ids.data(), data, static_cast<size_t>(bytes));
  }
  for (size_t i = 0; i < ids.size(); ++i)
  {
    if (ids[i] <= 0 || (i > 0 && ids[i] <= ids[i - 1]))
    {
      return "a list's row ids are not ascending positive numbers";
    }
  }
  return std::string();
}
}

//------------------------------------------------------------------------------
int vtkShapeSimEmbeddingLists::ListsFor(long long entries)
{
  const double root = std::sqrt(static_cast<double>(std::max<long long>(entries, 1)));
  return static_cast<int>(std::min<double>(MaximumLists, std::max(1.0, std::round(root))));
}

int vtkShapeSimEmbeddingLists::ReadCentroids(vtkShapeSimShapeIndex* index,
  long long entries,
  Centroids& c)
{
  c = Centroids();
  sqlite3* db = index->Database;
  const auto corrupt = [index](const std::string& why)
  {
    index->Fail("corrupt index: its embedding lists: " + why);
    return -1;
  };
  vtkNew<vtkShapeSimShapeEmbedding> embedding;
  // No lists, or lists of embeddings this program does not make: the flat
  // path (ReadEmbeddings) says why.
  if (index->FileVersion < 3 || !index->EmbeddingTable ||
      index->EmbeddingSpecification != embedding->GetSpecification())
  {
    return 0;
  }
  std::string spec;
  {
    Statement meta(db, "SELECT value FROM meta WHERE key = 'ivf'");
    if (!meta)
    {
      return corrupt(sqlite3_errmsg(db));
    }
    const int rc = sqlite3_step(*meta);
    if (rc == SQLITE_DONE)
    {
      return 0;
    }
    if (rc != SQLITE_ROW || sqlite3_column_type(*meta, 0) != SQLITE_TEXT)
    {
      return corrupt("meta 'ivf' is not text");
    }
    spec = reinterpret_cast<const char*>(sqlite3_column_text(*meta, 0));
  }
  std::istringstream words(spec.substr(0, 200));
  std::string w[6], extra;
  words >> w[0] >> w[1] >> w[2] >> w[3] >> w[4] >> w[5];
  long long lists = 0, dimension = 0, trained = 0;
  if (w[0] != "lists" || w[2] != "dimension" || w[4] != "trained" || (words >> extra) ||
      !ParseInteger(w[1], lists) || !ParseInteger(w[3], dimension) || !ParseInteger(w[5], trained))
  {
    return corrupt(
      "meta 'ivf' says '" + spec.substr(0, 80) + "', not 'lists L dimension D trained N'");
  }
  if (lists < 1 || lists > MaximumLists)
  {
    return corrupt(std::to_string(lists) + " lists (1 to " + std::to_string(MaximumLists) + ")");
  }
  if (dimension != embedding->GetDimension())
  {
    return corrupt("dimension " + std::to_string(dimension) + ", the embeddings have " +
                   std::to_string(embedding->GetDimension()));
  }
  if (trained < 1)
  {
    return corrupt("trained on " + std::to_string(trained) + " entries");
  }
  // The lists' sizes before any of them is read: they hold every entry once.
  {
    Statement sizes(db,
      "SELECT count(*), total(length(value)), total(typeof(value) <> 'blob') FROM meta"
      " WHERE key >= 'ivf list ' AND key < 'ivf list!'");
    if (!sizes || sqlite3_step(*sizes) != SQLITE_ROW)
    {
      return corrupt(sqlite3_errmsg(db));
    }
    const long long count = sqlite3_column_int64(*sizes, 0);
    const double bytes = sqlite3_column_double(*sizes, 1);
    if (count != lists)
    {
      return corrupt(std::to_string(count) + " list rows for " + std::to_string(lists) + " lists");
    }
    if (sqlite3_column_double(*sizes, 2) != 0.0)
    {
      return corrupt("a list is not a blob");
    }
    if (entries >= 0 && bytes != 8.0 * static_cast<double>(entries))
    {
      return corrupt("they hold " + std::to_string(static_cast<long long>(bytes)) +
                     " bytes of row ids (8 each) for " + std::to_string(entries) + " entries");
    }
  }
  Statement blob(db, "SELECT value FROM meta WHERE key = 'ivf centroids'");
  if (!blob || sqlite3_step(*blob) != SQLITE_ROW || sqlite3_column_type(*blob, 0) != SQLITE_BLOB)
  {
    return corrupt("no centroids blob");
  }
  const long long bytes = static_cast<long long>(sizeof(float)) * lists * dimension;
  if (sqlite3_column_bytes(*blob, 0) != bytes)
  {
    return corrupt("the centroids are " + std::to_string(sqlite3_column_bytes(*blob, 0)) +
                   " bytes, not " + std::to_string(lists) + " x " + std::to_string(dimension) +
                   " floats");
  }
  c.Values.resize(static_cast<size_t>(lists * dimension));
  std::memcpy(c.Values.data(), sqlite3_column_blob(*blob, 0), static_cast<size_t>(bytes));
  if (!std::all_of(c.Values.begin(), c.Values.end(), [](float v) { return std::isfinite(v); }))
  {
    c = Centroids();
    return corrupt("a centroid is not finite");
  }
  c.Lists = static_cast<int>(lists);
  c.Dimension = static_cast<int>(dimension);
  c.Trained = trained;
  return 1;
}

std::vector<int> vtkShapeSimEmbeddingLists::Probe(const Centroids& c,
  const float* queries,
  long long count,
  int probes)
{
  const int p = std::max(1, std::min(probes, c.Lists));
  std::vector<char> chosen(static_cast<size_t>(c.Lists), 0);
  std::vector<std::pair<float, int>> order(static_cast<size_t>(c.Lists));
  for (long long q = 0; q < count; ++q)
  {
    const float* v = queries + q * c.Dimension;
    for (int l = 0; l < c.Lists; ++l)
    {
      order[l] = {
        SquaredDistance(v, c.Values.data() + static_cast<size_t>(l) * c.Dimension, c.Dimension), l
      };
    }
    std::partial_sort(order.begin(), order.begin() + p, order.end());
    for (int i = 0; i < p; ++i)
    {
      chosen[order[i].second] = 1;
    }
  }
  std::vector<int> lists;
  for (int l = 0; l < c.Lists; ++l)
  {
    if (chosen[l])
    {
      lists.push_back(l);
    }
  }
  return lists;
}

bool vtkShapeSimEmbeddingLists::ReadRows(vtkShapeSimShapeIndex* index,
  const Centroids& c,
  long long entries,
  const std::vector<int>& lists,
  std::vector<long long>& ids,
  std::vector<float>& vectors)
{
  sqlite3* db = index->Database;
  ids.clear();
  vectors.clear();
  const auto corrupt = [index](const std::string& why)
  { return index->Fail("corrupt index: its embedding lists: " + why); };
  Statement list(db, "SELECT value FROM meta WHERE key = ?");
  Statement vector(db, "SELECT vector FROM embeddings WHERE id = ?");
  if (!list || !vector)
  {
    return corrupt(sqlite3_errmsg(db));
  }
  std::vector<long long> members;
  for (int l : lists)
  {
    if (l < 0 || l >= c.Lists)
    {
      return corrupt("list " + std::to_string(l) + " asked for, of " + std::to_string(c.Lists));
    }
    const std::string key = ListKey(l);
    sqlite3_reset(*list);
    sqlite3_bind_text(*list, 1, key.c_str(), -1, SQLITE_TRANSIENT);
    if (sqlite3_step(*list) != SQLITE_ROW || sqlite3_column_type(*list, 0) != SQLITE_BLOB)
    {
      return corrupt("list " + std::to_string(l) + " is missing or not a blob");
    }
    const std::string wrong =
      CheckList(sqlite3_column_blob(*list, 0), sqlite3_column_bytes(*list, 0), entries, members);
    if (!wrong.empty())
    {
      return corrupt("list " + std::to_string(l) + ": " + wrong);
    }
    if (ids.size() + members.size() > static_cast<size_t>(entries))
    {
      return corrupt("the lists read hold more row ids than the index has entries");
    }
    ids.insert(ids.end(), members.begin(), members.end());
  }
  std::sort(ids.begin(), ids.end());
  if (std::adjacent_find(ids.begin(), ids.end()) != ids.end())
  {
    ids.clear();
    return corrupt("a row is in two lists");
  }
  vectors.resize(ids.size() * static_cast<size_t>(c.Dimension));
  for (size_t i = 0; i < ids.size(); ++i)
  {
    sqlite3_reset(*vector);
    sqlite3_bind_int64(*vector, 1, ids[i]);
    const int rc = sqlite3_step(*vector);
    if (rc != SQLITE_ROW)
    {
      const std::string why = rc == SQLITE_DONE ? "a list names row " + std::to_string(ids[i]) +
                                                    ", which has no embedding"
                                                : std::string(sqlite3_errmsg(db));
      ids.clear();
      vectors.clear();
      return corrupt(why);
    }
    const std::string wrong =
      CheckVector(*vector, 0, c.Dimension, vectors.data() + i * c.Dimension);
    if (!wrong.empty())
    {
      ids.clear();
      vectors.clear();
      return index->Fail("corrupt index: " + wrong);
    }
  }
  return true;
}

//------------------------------------------------------------------------------
bool vtkShapeSimEmbeddingLists::Drop(vtkShapeSimShapeIndex* index)
{
  return index->Execute("DELETE FROM meta WHERE key = 'ivf' OR key = 'ivf centroids' OR"
                        " (key >= 'ivf list ' AND key < 'ivf list!')");
}

bool vtkShapeSimEmbeddingLists::Update(vtkShapeSimShapeIndex* index)
{
  sqlite3* db = index->Database;
  if (index->FileVersion < 3 || !index->EmbeddingTable)
  {
    return true;
  }
  const long long entries = index->GetNumberOfEntries();
  Centroids c;
  // The writer's rows may have changed the count since the lists were
  // written: their total is not compared here, each list is checked below.
  const int have = ReadCentroids(index, -1, c);
  if (have < 0)
  {
    return false;
  }
  const bool train =
    have == 0 ? entries >= index->ListThreshold
              : static_cast<double>(entries) >= index->ListGrowth * static_cast<double>(c.Trained);
  vtkNew<vtkShapeSimShapeEmbedding> embedding;
  const int d = embedding->GetDimension();
#if SHAPESIM_HAVE_FAISS
  if (train)
  {
    vtkNew<vtkIdTypeArray> ids;
    vtkNew<vtkFloatArray> vectors;
    const int read = index->ReadEmbeddings(ids, vectors);
    if (read < 0)
    {
      return false;
    }
    if (read == 0 || ids->GetNumberOfTuples() != entries)
    {
      return true; // no complete embeddings: searched flat, nothing to list
    }
    const int lists = ListsFor(entries);
    faiss::ClusteringParameters parameters;
    parameters.niter = TrainingIterations;
    parameters.seed = TrainingSeed;
    parameters.max_points_per_centroid = PointsPerList;
    parameters.verbose = false;
    parameters.min_points_per_centroid = 1; // small test indexes: no warning

    faiss::Clustering clustering(d, lists, parameters);
    faiss::IndexFlatL2 quantizer(d);
    std::vector<faiss::Index::idx_t> assigned(static_cast<size_t>(entries));
    std::vector<float> distances(static_cast<size_t>(entries));
    const int blas = faiss::distance_compute_blas_threshold;
    faiss::distance_compute_blas_threshold = std::numeric_limits<int>::max();
    try
    {
      clustering.train(entries, vectors->GetPointer(0), quantizer);
      quantizer.reset();
      quantizer.add(lists, clustering.centroids.data());
      quantizer.search(entries, vectors->GetPointer(0), 1, distances.data(), assigned.data());
    }
    catch (const std::exception& e)
    {
      faiss::distance_compute_blas_threshold = blas;
      return index->Fail(std::string("cannot train the embedding lists: ") + e.what(),
        vtkShapeSimErrorCode::InternalFailure);
    }
    faiss::distance_compute_blas_threshold = blas;
    std::vector<std::vector<long long>> members(static_cast<size_t>(lists));
    for (vtkIdType i = 0; i < ids->GetNumberOfTuples(); ++i)
    {
      const auto l = assigned[i];
      if (l < 0 || l >= lists)
      {
        return index->Fail("cannot train the embedding lists: a row was not assigned",
          vtkShapeSimErrorCode::InternalFailure);
      }
      members[l].push_back(ids->GetValue(i)); // ascending: ReadEmbeddings is in id order
    }
    if (!Drop(index))
    {
      return false;
    }
    Statement put(db, "INSERT INTO meta VALUES(?, ?)");
    if (!put)
    {
      return index->Fail(sqlite3_errmsg(db));
    }
    const auto write = [&](const std::string& key, const void* data, size_t bytes, bool text)
    {
      sqlite3_reset(*put);
      sqlite3_bind_text(*put, 1, key.c_str(), -1, SQLITE_TRANSIENT);
      if (text)
      {
        sqlite3_bind_text(
          *put, 2, static_cast<const char*>(data), static_cast<int>(bytes), SQLITE_TRANSIENT);
      }
      else
      {
        sqlite3_bind_blob(*put, 2, bytes ? data : "", static_cast<int>(bytes), SQLITE_TRANSIENT);
      }
      return sqlite3_step(*put) == SQLITE_DONE || index->Fail(sqlite3_errmsg(db));
    };
    const std::string spec = "lists " + std::to_string(lists) + " dimension " + std::to_string(d) +
                             " trained " + std::to_string(entries);
    if (!write("ivf", spec.data(), spec.size(), true) ||
        !write("ivf centroids",
          clustering.centroids.data(),
          sizeof(float) * clustering.centroids.size(),
          false))
    {
      return false;
    }
    for (int l = 0; l < lists; ++l)
    {
      if (!write(ListKey(l), members[l].data(), sizeof(long long) * members[l].size(), false))
      {
        return false;
      }
    }
    return true;
  }
#else
  (void)train;
#endif
  const auto& changes = index->ListChanges;
  if (have == 0 || changes.empty())
  {
    return true;
  }
  // Every list, checked: together the entries at the transaction's Begin().
  std::vector<std::vector<long long>> members(static_cast<size_t>(c.Lists));
  std::unordered_map<long long, int> where;
  const auto corrupt = [index](const std::string& why)
  { return index->Fail("corrupt index: its embedding lists: " + why); };
  {
    Statement list(db, "SELECT value FROM meta WHERE key = ?");
    if (!list)
    {
      return index->Fail(sqlite3_errmsg(db));
    }
    for (int l = 0; l < c.Lists; ++l)
    {
      const std::string key = ListKey(l);
      sqlite3_reset(*list);
      sqlite3_bind_text(*list, 1, key.c_str(), -1, SQLITE_TRANSIENT);
      if (sqlite3_step(*list) != SQLITE_ROW || sqlite3_column_type(*list, 0) != SQLITE_BLOB)
      {
        return corrupt("list " + std::to_string(l) + " is missing or not a blob");
      }
      const std::string wrong = CheckList(sqlite3_column_blob(*list, 0),
        sqlite3_column_bytes(*list, 0),
        index->EntriesAtBegin,
        members[l]);
      if (!wrong.empty())
      {
        return corrupt("list " + std::to_string(l) + ": " + wrong);
      }
      for (long long id : members[l])
      {
        if (!where.emplace(id, l).second)
        {
          return corrupt("a row is in two lists");
        }
      }
    }
  }
  if (static_cast<long long>(where.size()) != index->EntriesAtBegin)
  {
    return corrupt("they hold " + std::to_string(where.size()) + " row ids for " +
                   std::to_string(index->EntriesAtBegin) + " entries");
  }
  // The transaction's changes in order: a removed row leaves its list (or
  // the rows added before it), the rows added and still there join their
  // nearest centroid's list.
  std::vector<char> dirty(static_cast<size_t>(c.Lists), 0);
  std::set<long long> pending;
  for (const auto& change : changes)
  {
    if (change.first)
    {
      pending.insert(change.second);
      continue;
    }
    if (pending.erase(change.second) > 0)
    {
      continue;
    }
    const auto found = where.find(change.second);
    if (found == where.end())
    {
      return corrupt("row " + std::to_string(change.second) + " is in no list");
    }
    auto& list = members[found->second];
    list.erase(std::lower_bound(list.begin(), list.end(), change.second));
    dirty[found->second] = 1;
    where.erase(found);
  }
  {
    Statement vector(db, "SELECT vector FROM embeddings WHERE id = ?");
    if (!vector)
    {
      return index->Fail(sqlite3_errmsg(db));
    }
    std::vector<float> v(static_cast<size_t>(d));
    for (long long id : pending)
    {
      if (where.count(id))
      {
        return corrupt("row " + std::to_string(id) + ", added now, is in a list already");
      }
      sqlite3_reset(*vector);
      sqlite3_bind_int64(*vector, 1, id);
      if (sqlite3_step(*vector) != SQLITE_ROW)
      {
        return index->Fail("the added row " + std::to_string(id) + " has no embedding",
          vtkShapeSimErrorCode::InternalFailure);
      }
      const std::string wrong = CheckVector(*vector, 0, d, v.data());
      if (!wrong.empty())
      {
        return index->Fail("corrupt index: " + wrong);
      }
      const int l = Nearest(c, v.data());
      auto& list = members[l];
      list.insert(std::lower_bound(list.begin(), list.end(), id), id);
      where.emplace(id, l);
      dirty[l] = 1;
    }
  }
  Statement put(db, "INSERT OR REPLACE INTO meta VALUES(?, ?)");
  if (!put)
  {
    return index->Fail(sqlite3_errmsg(db));
  }
  for (int l = 0; l < c.Lists; ++l)
  {
    if (!dirty[l])
    {
      continue;
    }
    const std::string key = ListKey(l);
    sqlite3_reset(*put);
    sqlite3_bind_text(*put, 1, key.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_blob(*put,
      2,
      members[l].empty() ? static_cast<const void*>("") : members[l].data(),
      static_cast<int>(sizeof(long long) * members[l].size()),
      SQLITE_TRANSIENT);
    if (sqlite3_step(*put) != SQLITE_DONE)
    {
      return index->Fail(sqlite3_errmsg(db));
    }
  }
  return true;
}
