#include "vtkShapeSimEmbeddingIndex.h"

#include "vtkFloatArray.h"
#include "vtkIdTypeArray.h"
#include "vtkObjectFactory.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkUnsignedCharArray.h"
#include "vtksys/SystemTools.hxx"

#include <faiss/IndexFlat.h>
#include <faiss/IndexIDMap.h>
#include <faiss/IndexIVFFlat.h>
#include <faiss/impl/FaissException.h>
#include <faiss/impl/IDSelector.h>
#include <faiss/impl/io.h>
#include <faiss/index_io.h>
#include <faiss/utils/distances.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include <omp.h>
#include <unistd.h>

vtkStandardNewMacro(vtkShapeSimEmbeddingIndex);

namespace
{
using FaissId = faiss::Index::idx_t;

// FAISS computes many distances at once through BLAS when there are at least
// distance_compute_blas_threshold query vectors; Debian's libfaiss links the
// system libblas (the reference BLAS unless an optimised one is selected),
// which was slower here than FAISS's own loop, so the loop is used always.
void UseFaissOwnDistanceLoop()
{
  faiss::distance_compute_blas_threshold = std::numeric_limits<int>::max();
}
}

struct vtkShapeSimEmbeddingIndex::Internals
{
  // The index owns its inner index (own_fields), and for an IVF the
  // quantizer; ids map to positions through rev_map.
  std::unique_ptr<faiss::IndexIDMap2> Index;

  faiss::IndexIVF* Ivf() const
  {
    return this->Index ? dynamic_cast<faiss::IndexIVF*>(this->Index->index) : nullptr;
  }
  faiss::IndexFlat* Flat() const
  {
    return this->Index ? dynamic_cast<faiss::IndexFlat*>(this->Index->index) : nullptr;
  }
};

vtkShapeSimEmbeddingIndex::vtkShapeSimEmbeddingIndex()
  : Impl(new Internals)
{
  UseFaissOwnDistanceLoop();
}

vtkShapeSimEmbeddingIndex::~vtkShapeSimEmbeddingIndex() = default;

void vtkShapeSimEmbeddingIndex::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Dimension: " << this->GetDimension() << "\n";
  os << indent << "NumberOfVectors: " << this->GetNumberOfVectors() << "\n";
  os << indent << "IndexKind: " << this->GetIndexKind() << "\n";
  os << indent << "FlatLimit: " << this->FlatLimit << "\n";
  os << indent << "Probes: " << this->Probes << "\n";
  os << indent << "SearchThreads: " << this->SearchThreads << "\n";
  os << indent << "ErrorCode: " << this->ErrorCode << "\n";
}

bool vtkShapeSimEmbeddingIndex::Fail(const std::string& message, unsigned long code)
{
  this->ErrorCode = code;
  vtkErrorMacro(<< message);
  return false;
}

namespace
{
std::unique_ptr<faiss::IndexIDMap2> NewFlat(int dimension)
{
  auto map = std::make_unique<faiss::IndexIDMap2>(new faiss::IndexFlatL2(dimension));
  map->own_fields = true;
  return map;
}
}

bool vtkShapeSimEmbeddingIndex::Initialize(int dimension)
{
  this->ErrorCode = vtkErrorCode::NoError; // a call reports its own failure only
  if (dimension < 1)
  {
    return this->Fail("an embedding index needs a dimension of at least 1");
  }
  this->Impl->Index = NewFlat(dimension);
  this->Modified();
  return true;
}

int vtkShapeSimEmbeddingIndex::GetDimension() const
{
  return this->Impl->Index ? static_cast<int>(this->Impl->Index->d) : 0;
}

long long vtkShapeSimEmbeddingIndex::GetNumberOfVectors() const
{
  return this->Impl->Index ? static_cast<long long>(this->Impl->Index->ntotal) : 0;
}

const char* vtkShapeSimEmbeddingIndex::GetIndexKind() const
{
  if (this->Impl->Ivf())
  {
    return "ivf";
  }
  return this->Impl->Flat() ? "flat" : "";
}

double vtkShapeSimEmbeddingIndex::GetMemoryBytes() const
{
  if (!this->Impl->Index)
  {
    return 0.0;
  }
  const double n = static_cast<double>(this->Impl->Index->ntotal);
  const double d = this->Impl->Index->d;
  // floats + the id map and its reverse map (about 3 words per entry), and
  // for an IVF its list ids (1 word) and centroids.
  double bytes = n * (4.0 * d + 8.0 + 3.0 * 8.0);
  if (const auto* ivf = this->Impl->Ivf())
  {
    bytes += n * 8.0 + static_cast<double>(ivf->nlist) * 4.0 * d;
  }
  return bytes;
}

bool vtkShapeSimEmbeddingIndex::Contains(vtkIdType id) const
{
  return this->Impl->Index && this->Impl->Index->rev_map.count(id) > 0;
}

bool vtkShapeSimEmbeddingIndex::AddVectors(vtkIdTypeArray* ids, vtkFloatArray* vectors)
{
  this->ErrorCode = vtkErrorCode::NoError; // a call reports its own failure only
  faiss::IndexIDMap2* index = this->Impl->Index.get();
  if (!index)
  {
    return this->Fail("the embedding index is not initialised");
  }
  if (!ids || !vectors)
  {
    return this->Fail("AddVectors needs ids and vectors");
  }
  const int d = static_cast<int>(index->d);
  if (vectors->GetNumberOfComponents() != d)
  {
    return this->Fail("vectors of " + std::to_string(vectors->GetNumberOfComponents()) +
                      " components for an index of dimension " + std::to_string(d));
  }
  const vtkIdType n = vectors->GetNumberOfTuples();
  if (ids->GetNumberOfTuples() != n || ids->GetNumberOfComponents() != 1)
  {
    return this->Fail("AddVectors: " + std::to_string(ids->GetNumberOfTuples()) + " ids for " +
                      std::to_string(n) + " vectors");
  }
  const float* x = vectors->GetPointer(0);
  for (vtkIdType i = 0; i < n * d; ++i)
  {
    if (!std::isfinite(x[i]))
    {
      return this->Fail("vector " + std::to_string(i / d) + " holds a value that is not finite");
    }
  }
  std::vector<FaissId> newIds(static_cast<size_t>(n));
  std::unordered_set<FaissId> seen;
  for (vtkIdType i = 0; i < n; ++i)
  {
    newIds[i] = static_cast<FaissId>(ids->GetValue(i));
    if (!seen.insert(newIds[i]).second || index->rev_map.count(newIds[i]))
    {
      return this->Fail("id " + std::to_string(newIds[i]) + " is already in the embedding index");
    }
  }
  if (n == 0)
  {
    return true;
  }

  const FaissId before = index->ntotal;
  const bool convert = this->Impl->Flat() && before + n > this->FlatLimit;
  try
  {
    if (!convert)
    {
      index->add_with_ids(n, x, newIds.data());
    }
    else
    {
      // Build the IVF aside from every vector (old and new), then swap: the
      // flat index stays as it was until the new one is complete.
      std::vector<float> all(static_cast<size_t>(before + n) * d);
      auto* flat = this->Impl->Flat();
      std::copy(flat->get_xb(), flat->get_xb() + static_cast<size_t>(before) * d, all.begin());
      std::copy(x, x + static_cast<size_t>(n) * d, all.begin() + static_cast<size_t>(before) * d);
      std::vector<FaissId> allIds(index->id_map.begin(), index->id_map.end());
      allIds.insert(allIds.end(), newIds.begin(), newIds.end());
      const FaissId total = before + n;
      const size_t lists =
        std::max<size_t>(1, static_cast<size_t>(std::sqrt(static_cast<double>(total))));
      auto* quantizer = new faiss::IndexFlatL2(d);
      auto* ivf = new faiss::IndexIVFFlat(quantizer, d, lists, faiss::METRIC_L2);
      ivf->own_fields = true;
      auto map = std::make_unique<faiss::IndexIDMap2>(ivf);
      map->own_fields = true;
      // k-means, 10 iterations on a random sample of at most 32 points per
      // list (FAISS subsamples; its advice is 30-256 and 25 iterations): the
      // lists only need to group the vectors, the search is exact within them.
      ivf->cp.max_points_per_centroid = 32;
      ivf->cp.niter = 10;
      ivf->train(total, all.data());
      map->add_with_ids(total, all.data(), allIds.data());
      this->Impl->Index = std::move(map);
    }
  }
  catch (const std::exception& e)
  {
    // A flat add that failed part way is undone by removing what it added.
    if (!convert && index->ntotal > before)
    {
      faiss::IDSelectorBatch added(static_cast<size_t>(n), newIds.data());
      index->remove_ids(added);
    }
    return this->Fail(std::string("FAISS could not add the vectors: ") + e.what());
  }
  this->Modified();
  return true;
}

bool vtkShapeSimEmbeddingIndex::Search(vtkFloatArray* queries,
  int k,
  vtkIdTypeArray* ids,
  vtkFloatArray* distances)
{
  this->ErrorCode = vtkErrorCode::NoError; // a call reports its own failure only
  faiss::IndexIDMap2* index = this->Impl->Index.get();
  if (!index)
  {
    return this->Fail("the embedding index is not initialised");
  }
  if (!queries || !ids || !distances || k < 1)
  {
    return this->Fail("Search needs query vectors, k >= 1 and the output arrays");
  }
  const int d = static_cast<int>(index->d);
  if (queries->GetNumberOfComponents() != d)
  {
    return this->Fail("query vectors of " + std::to_string(queries->GetNumberOfComponents()) +
                      " components for an index of dimension " + std::to_string(d));
  }
  ids->Initialize();
  distances->Initialize();
  const FaissId nq = queries->GetNumberOfTuples();
  const FaissId kk = std::min<FaissId>(k, index->ntotal);
  if (nq == 0 || kk == 0)
  {
    return true;
  }
  std::vector<float> dist(static_cast<size_t>(nq * kk));
  std::vector<FaissId> labels(static_cast<size_t>(nq * kk));
  // FAISS parallelises over the query vectors with OpenMP's default team
  // size: limited here for this call, restored after.
  const int threads = omp_get_max_threads();
  omp_set_num_threads(this->SearchThreads);
  try
  {
    if (auto* ivf = this->Impl->Ivf())
    {
      ivf->nprobe = static_cast<size_t>(std::min<int>(this->Probes, static_cast<int>(ivf->nlist)));
    }
    index->search(nq, queries->GetPointer(0), kk, dist.data(), labels.data());
  }
  catch (const std::exception& e)
  {
    omp_set_num_threads(threads);
    return this->Fail(std::string("FAISS search failed: ") + e.what());
  }
  omp_set_num_threads(threads);
  std::unordered_map<FaissId, float> best;
  for (size_t i = 0; i < labels.size(); ++i)
  {
    if (labels[i] < 0)
    {
      continue; // fewer than kk found in the probed lists
    }
    auto found = best.emplace(labels[i], dist[i]);
    if (!found.second && dist[i] < found.first->second)
    {
      found.first->second = dist[i];
    }
  }
  std::vector<std::pair<float, FaissId>> ranked;
  ranked.reserve(best.size());
  for (const auto& entry : best)
  {
    ranked.emplace_back(entry.second, entry.first);
  }
  std::sort(ranked.begin(), ranked.end());
  ranked.resize(std::min<size_t>(ranked.size(), static_cast<size_t>(k)));
  ids->SetNumberOfTuples(static_cast<vtkIdType>(ranked.size()));
  distances->SetNumberOfTuples(static_cast<vtkIdType>(ranked.size()));
  for (size_t i = 0; i < ranked.size(); ++i)
  {
    ids->SetValue(static_cast<vtkIdType>(i), static_cast<vtkIdType>(ranked[i].second));
    distances->SetValue(static_cast<vtkIdType>(i), ranked[i].first);
  }
  return true;
}

namespace
{
// What Read accepts: an id map over a flat L2 or IVF-flat index.
bool Adopt(faiss::Index* read, std::unique_ptr<faiss::IndexIDMap2>& into, std::string& error)
{
  std::unique_ptr<faiss::Index> owned(read);
  auto* map = dynamic_cast<faiss::IndexIDMap2*>(read);
  if (!map || !(dynamic_cast<faiss::IndexFlatL2*>(map->index) ||
                dynamic_cast<faiss::IndexIVFFlat*>(map->index)))
  {
    error = "not a ShapeSim embedding index (a FAISS index of another kind)";
    return false;
  }
  owned.release();
  into.reset(map);
  return true;
}
}

bool vtkShapeSimEmbeddingIndex::Write(const char* path)
{
  this->ErrorCode = vtkErrorCode::NoError; // a call reports its own failure only
  if (!this->Impl->Index || !path)
  {
    return this->Fail("Write needs an initialised index and a path");
  }
  const std::string target = path;
  const std::string temporary = target + ".new-" + std::to_string(::getpid());
  try
  {
    faiss::write_index(this->Impl->Index.get(), temporary.c_str());
  }
  catch (const std::exception& e)
  {
    vtksys::SystemTools::RemoveFile(temporary);
    return this->Fail("cannot write the embedding index " + target + ": " + e.what(),
      vtkErrorCode::CannotOpenFileError);
  }
  if (std::rename(temporary.c_str(), target.c_str()) != 0)
  {
    vtksys::SystemTools::RemoveFile(temporary);
    return this->Fail(
      "cannot move the embedding index into place: " + target, vtkErrorCode::CannotOpenFileError);
  }
  return true;
}

bool vtkShapeSimEmbeddingIndex::Read(const char* path)
{
  this->ErrorCode = vtkErrorCode::NoError; // a call reports its own failure only
  if (!path)
  {
    return this->Fail("Read needs a path");
  }
  std::unique_ptr<faiss::IndexIDMap2> read;
  std::string error;
  try
  {
    if (!Adopt(faiss::read_index(path), read, error))
    {
      return this->Fail(std::string(path) + ": " + error, vtkErrorCode::FileFormatError);
    }
  }
  catch (const std::exception& e)
  {
    return this->Fail(std::string("cannot read the embedding index ") + path + ": " + e.what(),
      vtkErrorCode::FileFormatError);
  }
  this->Impl->Index = std::move(read);
  this->Modified();
  return true;
}

bool vtkShapeSimEmbeddingIndex::WriteToArray(vtkUnsignedCharArray* bytes)
{
  this->ErrorCode = vtkErrorCode::NoError; // a call reports its own failure only
  if (!this->Impl->Index || !bytes)
  {
    return this->Fail("WriteToArray needs an initialised index and an array");
  }
  faiss::VectorIOWriter writer;
  try
  {
    faiss::write_index(this->Impl->Index.get(), &writer);
  }
  catch (const std::exception& e)
  {
    return this->Fail(std::string("cannot serialise the embedding index: ") + e.what());
  }
  bytes->SetNumberOfComponents(1);
  bytes->SetNumberOfTuples(static_cast<vtkIdType>(writer.data.size()));
  std::copy(writer.data.begin(), writer.data.end(), bytes->GetPointer(0));
  return true;
}

bool vtkShapeSimEmbeddingIndex::ReadFromArray(vtkUnsignedCharArray* bytes)
{
  this->ErrorCode = vtkErrorCode::NoError; // a call reports its own failure only
  if (!bytes || bytes->GetNumberOfComponents() != 1)
  {
    return this->Fail("ReadFromArray needs an array of bytes");
  }
  faiss::VectorIOReader reader;
  reader.data.assign(bytes->GetPointer(0), bytes->GetPointer(0) + bytes->GetNumberOfTuples());
  std::unique_ptr<faiss::IndexIDMap2> read;
  std::string error;
  try
  {
    if (!Adopt(faiss::read_index(&reader), read, error))
    {
      return this->Fail(error, vtkErrorCode::FileFormatError);
    }
  }
  catch (const std::exception& e)
  {
    return this->Fail(
      std::string("cannot read the embedding index: ") + e.what(), vtkErrorCode::FileFormatError);
  }
  this->Impl->Index = std::move(read);
  this->Modified();
  return true;
}
