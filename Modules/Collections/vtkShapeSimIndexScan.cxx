#include "vtkShapeSimIndexScan.h"

#include "vtkShapeSimDescriptorMatcher.h"
#include "vtkShapeSimDescriptorMatching.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimIndexScanHits.h"
#include "vtkShapeSimShapeIndex.h"
#include "vtkShapeSimShapeIndexRows.h"

#include "vtkCommand.h"
#include "vtkImageData.h"
#include "vtkObjectFactory.h"
#include "vtkSMPThreadLocal.h"
#include "vtkSMPTools.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

#include <algorithm>

vtkStandardNewMacro(vtkShapeSimIndexScan);

vtkShapeSimIndexScan::vtkShapeSimIndexScan() = default;
vtkShapeSimIndexScan::~vtkShapeSimIndexScan() = default;

bool vtkShapeSimScanIndex(vtkShapeSimShapeIndex* index,
  const vtkShapeSimDescriptorMatcher* matcher,
  const vtkShapeSimPreparedShape& query,
  int batchSize,
  std::vector<vtkShapeSimIndexHit>& hits,
  const std::function<void(size_t)>& progress)
{
  hits.clear();
  if (!index)
  {
    return false;
  }
  if (!index->IsOpen() || !matcher)
  {
    return vtkShapeSimShapeIndexRows::Fail(
      index, "no open index", vtkShapeSimErrorCode::InternalFailure);
  }
  if (query.Resolution != index->GetResolution() || query.NumberOfBins != index->GetNumberOfBins())
  {
    return vtkShapeSimShapeIndexRows::Fail(index,
      "the query was described at another resolution or number of bins",
      vtkShapeSimErrorCode::BadInput);
  }
  std::string error;
  // One decoding buffer per thread, reused for every entry it scores.
  vtkSMPThreadLocal<vtkShapeSimPreparedShape> buffers;
  std::vector<std::string> problems;
  const bool read = vtkShapeSimShapeIndexRows::ReadPacked(index,
    static_cast<size_t>(std::max(1, batchSize)),
    [&](std::vector<vtkShapeSimPackedEntry>& batch)
    {
      const size_t first = hits.size();
      hits.resize(first + batch.size());
      problems.assign(batch.size(), std::string());
      vtkSMPTools::For(0,
        static_cast<vtkIdType>(batch.size()),
        [&](vtkIdType begin, vtkIdType end)
        {
          vtkShapeSimPreparedShape& shape = buffers.Local();
          for (vtkIdType e = begin; e < end; ++e)
          {
            vtkShapeSimIndexHit& hit = hits[first + e];
            hit.Path = batch[e].Path;
            hit.Key = batch[e].Key;
            if (vtkShapeSimShapeIndexRows::Unpack(index, batch[e], shape, &problems[e]))
            {
              hit.Result = vtkShapeSimDescriptorMatching::Compare(matcher, query, shape);
              vtkShapeSimShapeIndexRows::CheckPending(batch[e], shape, &problems[e]);
            }
          }
        });
      for (const std::string& problem : problems)
      {
        if (!problem.empty())
        {
          error = problem;
          return false;
        }
      }
      if (progress)
      {
        progress(hits.size());
      }
      return true;
    });
  if (!error.empty())
  {
    return vtkShapeSimShapeIndexRows::Fail(index, error); // a corrupt entry
  }
  return read;
}

void vtkShapeSimIndexScan::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "BatchSize: " << this->BatchSize << "\n";
  os << indent << "ErrorCode: " << this->ErrorCode << "\n";
}

int vtkShapeSimIndexScan::Fail(const std::string& message, unsigned long code)
{
  this->ErrorCode = code;
  vtkErrorMacro(<< message);
  return 0;
}

//------------------------------------------------------------------------------
int vtkShapeSimIndexScan::ScanDescriptor(vtkShapeSimShapeIndex* index,
  vtkShapeSimDescriptorMatcher* matcher,
  vtkImageData* query,
  vtkTable* hits)
{
  this->ErrorCode = 0;
  if (!index || !index->IsOpen() || !matcher || !query || !hits)
  {
    return this->Fail("ScanDescriptor needs an open index, a matcher, a query and a table",
      vtkShapeSimErrorCode::InternalFailure);
  }
  std::string error;
  const auto shape = vtkShapeSimDescriptorMatching::Prepare(query, &error);
  if (!shape)
  {
    return this->Fail("query: " + error, vtkShapeSimErrorCode::BadInput);
  }
  if (shape->Resolution != index->GetResolution() ||
      shape->NumberOfBins != index->GetNumberOfBins())
  {
    return this->Fail("query: descriptor of resolution " + std::to_string(shape->Resolution) +
                        " and " + std::to_string(shape->NumberOfBins) + " bins, the index's are " +
                        std::to_string(index->GetResolution()) + " and " +
                        std::to_string(index->GetNumberOfBins()),
      vtkShapeSimErrorCode::BadInput);
  }
  const long long entries = index->GetNumberOfEntries();
  std::vector<vtkShapeSimIndexHit> found;
  const auto progress = [this, entries](size_t done)
  {
    double fraction = entries > 0 ? static_cast<double>(done) / static_cast<double>(entries) : 1.0;
    this->InvokeEvent(vtkCommand::ProgressEvent, &fraction);
  };
  // The index's failure (a corrupt entry) becomes this scan's.
  vtkNew<vtkShapeSimErrorObserver> indexErrors;
  indexErrors->ObserveErrorsOf(index);
  const bool scanned =
    vtkShapeSimScanIndex(index, matcher, *shape, this->BatchSize, found, progress);
  index->RemoveObserver(indexErrors);
  if (!scanned)
  {
    return this->Fail(
      indexErrors->HasErrors() ? indexErrors->GetLastError() : "failed", index->GetErrorCode());
  }
  vtkShapeSimDescriptorMatching::InitializeResultTable(hits, { "path", "key" });
  auto* paths = vtkStringArray::SafeDownCast(hits->GetColumnByName("path"));
  auto* keys = vtkStringArray::SafeDownCast(hits->GetColumnByName("key"));
  for (const vtkShapeSimIndexHit& hit : found)
  {
    paths->InsertNextValue(hit.Path);
    keys->InsertNextValue(hit.Key);
    vtkShapeSimDescriptorMatching::AppendResult(hits, hit.Result);
  }
  return 1;
}
