#include "vtkShapeSimIndexScan.h"

#include "vtkShapeSimShapeIndex.h"

#include "vtkCommand.h"
#include "vtkImageData.h"
#include "vtkObjectFactory.h"
#include "vtkSMPThreadLocal.h"
#include "vtkSMPTools.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

vtkStandardNewMacro(vtkShapeSimIndexScan);

vtkShapeSimIndexScan::vtkShapeSimIndexScan() = default;
vtkShapeSimIndexScan::~vtkShapeSimIndexScan() = default;

bool vtkShapeSimIndexScan::Scan(vtkShapeSimShapeIndex* index,
  const vtkShapeSimDescriptorMatcher* matcher,
  const vtkShapeSimDescriptorMatcher::Shape& query,
  std::vector<Hit>& hits)
{
  return this->Scan(index, matcher, query, hits, ProgressCallback());
}

bool vtkShapeSimIndexScan::Scan(vtkShapeSimShapeIndex* index,
  const vtkShapeSimDescriptorMatcher* matcher,
  const vtkShapeSimDescriptorMatcher::Shape& query,
  std::vector<Hit>& hits,
  const ProgressCallback& progress)
{
  hits.clear();
  this->ErrorMessage.clear();
  if (!index || !index->IsOpen() || !matcher)
  {
    this->ErrorMessage = "no open index";
    return false;
  }
  if (query.Resolution != index->GetResolution() || query.NumberOfBins != index->GetNumberOfBins())
  {
    this->ErrorMessage = "the query was described at another resolution or number of bins";
    return false;
  }
  // One decoding buffer per thread, reused for every entry it scores.
  vtkSMPThreadLocal<vtkShapeSimDescriptorMatcher::Shape> buffers;
  std::vector<std::string> problems;
  const bool read = index->ReadPacked(static_cast<size_t>(this->BatchSize),
    [&](std::vector<vtkShapeSimShapeIndex::PackedEntry>& batch)
    {
      const size_t first = hits.size();
      hits.resize(first + batch.size());
      problems.assign(batch.size(), std::string());
      vtkSMPTools::For(0,
        static_cast<vtkIdType>(batch.size()),
        [&](vtkIdType begin, vtkIdType end)
        {
          vtkShapeSimDescriptorMatcher::Shape& shape = buffers.Local();
          for (vtkIdType e = begin; e < end; ++e)
          {
            Hit& hit = hits[first + e];
            hit.Path = batch[e].Path;
            hit.Key = batch[e].Key;
            if (index->Unpack(batch[e], shape, &problems[e]))
            {
              hit.Result = matcher->Compare(query, shape);
            }
          }
        });
      for (const std::string& problem : problems)
      {
        if (!problem.empty())
        {
          this->ErrorMessage = problem;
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
    this->ErrorMessage = index->GetErrorMessage();
    return false;
  }
  return this->ErrorMessage.empty();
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
  const auto shape = vtkShapeSimDescriptorMatcher::Prepare(query, &error);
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
  std::vector<Hit> found;
  const auto progress = [this, entries](size_t done)
  {
    double fraction = entries > 0 ? static_cast<double>(done) / static_cast<double>(entries) : 1.0;
    this->InvokeEvent(vtkCommand::ProgressEvent, &fraction);
  };
  if (!this->Scan(index, matcher, *shape, found, progress))
  {
    vtkErrorMacro(<< this->ErrorMessage);
    return 0;
  }
  vtkShapeSimDescriptorMatcher::InitializeResultTable(hits, { "path", "key" });
  auto* paths = vtkStringArray::SafeDownCast(hits->GetColumnByName("path"));
  auto* keys = vtkStringArray::SafeDownCast(hits->GetColumnByName("key"));
  for (const Hit& hit : found)
  {
    paths->InsertNextValue(hit.Path);
    keys->InsertNextValue(hit.Key);
    vtkShapeSimDescriptorMatcher::AppendResult(hits, hit.Result);
  }
  return 1;
}
