// A query against every entry of a shape index: entries are read a batch at
// a time and decoded into one reusable shape per thread, so memory stays at a
// few descriptor boxes per thread whatever the index's size, and no entry is
// ever skipped (the top-k is that of an exhaustive scan).
#ifndef vtkShapeSimIndexScan_h
#define vtkShapeSimIndexScan_h

#include "ShapeSimCollectionsModule.h"
#include "vtkObject.h"

#include <string>

class vtkImageData;
class vtkShapeSimDescriptorMatcher;
class vtkShapeSimShapeIndex;
class vtkTable;

class SHAPESIMCOLLECTIONS_EXPORT vtkShapeSimIndexScan : public vtkObject
{
public:
  static vtkShapeSimIndexScan* New();
  vtkTypeMacro(vtkShapeSimIndexScan, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // Entries decoded and scored per batch (default 64).
  vtkSetClampMacro(BatchSize, int, 1, 1 << 20);
  vtkGetMacro(BatchSize, int);

  // Of the last ScanDescriptor: 0, or after its VTK error (an ErrorEvent)
  // the kind (vtkErrorCode::FileFormatError for a corrupt entry,
  // vtkShapeSimErrorCode::BadInput for a query of another lattice,
  // InternalFailure for missing arguments).
  vtkGetMacro(ErrorCode, unsigned long);

  // Scores `query`, a descriptor image (vtkShapeSimShapeDescriptor's
  // output, on the index's lattice), against every entry of the open
  // `index`: `hits` is emptied and gets one row per entry in index order,
  // columns "path", "key" (strings) and those of
  // vtkShapeSimDescriptorMatcher::CompareDescriptors. Every entry is
  // validated before it is decoded ("corrupt entry <path>: <reason>").
  // ProgressEvent (fraction of entries done) after each batch. Returns 0
  // after a VTK error (GetErrorCode()), else 1.
  int ScanDescriptor(vtkShapeSimShapeIndex* index,
    vtkShapeSimDescriptorMatcher* matcher,
    vtkImageData* query,
    vtkTable* hits);

protected:
  vtkShapeSimIndexScan();
  ~vtkShapeSimIndexScan() override;

  int BatchSize = 64;

private:
  vtkShapeSimIndexScan(const vtkShapeSimIndexScan&) = delete;
  void operator=(const vtkShapeSimIndexScan&) = delete;

  int Fail(const std::string& message, unsigned long code);

  unsigned long ErrorCode = 0;
};

#endif
