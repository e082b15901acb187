// The streaming scan of vtkShapeSimIndexScan with C++ types (a prepared
// query shape, a vector of hits, a progress callback), for the module's own
// vtkShapeSimIndexSearch and its tests: a private header, outside the
// wrapped and installed surface (the public one is ScanDescriptor).
#ifndef vtkShapeSimIndexScanHits_h
#define vtkShapeSimIndexScanHits_h

#include "ShapeSimCollectionsModule.h"
#include "vtkShapeSimDescriptorMatcher.h"
#include "vtkShapeSimDescriptorMatching.h"

#include <functional>
#include <string>
#include <vector>

class vtkShapeSimShapeIndex;

struct vtkShapeSimIndexHit
{
  std::string Path; // as indexed
  std::string Key;
  vtkShapeSimMatchResult Result;
};

// Scores `query` against every entry of the open `index`, in index order,
// `batchSize` entries decoded and scored at a time (in parallel, one
// reusable shape per thread), calling `progress` (if any) with the number of
// entries done after each batch. False after the index's VTK error (and
// error code, vtkShapeSimShapeIndex "Failures") when an entry cannot be read
// or is not a descriptor of the index's lattice ("corrupt entry <path>:
// <reason>"), or the index is not open; false alone for a null index.
SHAPESIMCOLLECTIONS_EXPORT bool vtkShapeSimScanIndex(vtkShapeSimShapeIndex* index,
  const vtkShapeSimDescriptorMatcher* matcher,
  const vtkShapeSimPreparedShape& query,
  int batchSize,
  std::vector<vtkShapeSimIndexHit>& hits,
  const std::function<void(size_t)>& progress);

#endif
