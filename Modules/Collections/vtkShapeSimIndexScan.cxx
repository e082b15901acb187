#include "vtkShapeSimIndexScan.h"

#include "vtkShapeSimDescriptorMatcher.h"
#include "vtkShapeSimDescriptorMatching.h"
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
  const std::function<void(size_t)>& progress,
  std::string& error)
{
  hits.clear();
  error.clear();
  if (!index || !index->IsOpen() || !matcher)
  {
    error = "no open index";
    return false;
  }
  if (query.Resolution != index->GetResolution() || query.NumberOfBins != index->GetNumberOfBins())
  {
    error = "the query was described at another resolution or number of bins";
    return false;
  }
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
  if (!read)
  {
    error = index->GetErrorMessage();
    return false;
  }
  return error.empty();
}

void vtkShapeSimIndexScan::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "BatchSize: " << this->BatchSize << "\n";
}

//------------------------------------------------------------------------------
int vtkShapeSimIndexScan::ScanDescriptor(vtkShapeSimShapeIndex* index,
  vtkShapeSimDescriptorMatcher* matcher,
  vtkImageData* query,
  vtkTable* hits)
{
  if (!index || !index->IsOpen() || !matcher || !query || !hits)
  {
    this->ErrorMessage = "ScanDescriptor needs an open index, a matcher, a query and a table";
    vtkErrorMacro(<< this->ErrorMessage);
    return 0;
  }
  std::string error;
  const auto shape = vtkShapeSimDescriptorMatching::Prepare(query, &error);
  if (!shape)
  {
    this->ErrorMessage = "query: " + error;
    vtkErrorMacro(<< this->ErrorMessage);
    return 0;
  }
  if (shape->Resolution != index->GetResolution() ||
      shape->NumberOfBins != index->GetNumberOfBins())
  {
    this->ErrorMessage = "query: descriptor of resolution " + std::to_string(shape->Resolution) +
                         " and " + std::to_string(shape->NumberOfBins) + " bins, the index's are " +
                         std::to_string(index->GetResolution()) + " and " +
                         std::to_string(index->GetNumberOfBins());
    vtkErrorMacro(<< this->ErrorMessage);
    return 0;
  }
  const long long entries = index->GetNumberOfEntries();
  std::vector<vtkShapeSimIndexHit> found;
  const auto progress = [this, entries](size_t done)
  {
    double fraction = entries > 0 ? static_cast<double>(done) / static_cast<double>(entries) : 1.0;
    this->InvokeEvent(vtkCommand::ProgressEvent, &fraction);
  };
  if (!vtkShapeSimScanIndex(
        index, matcher, *shape, this->BatchSize, found, progress, this->ErrorMessage))
  {
    vtkErrorMacro(<< this->ErrorMessage);
    return 0;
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
