#include "vtkShapeSimIndexScan.h"

#include "vtkShapeSimShapeIndex.h"

#include "vtkObjectFactory.h"
#include "vtkSMPThreadLocal.h"
#include "vtkSMPTools.h"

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
