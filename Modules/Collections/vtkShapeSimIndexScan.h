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

  const std::string& GetErrorMessage() const { return this->ErrorMessage; }

  // Scores `query`, a descriptor image (vtkShapeSimShapeDescriptor's
  // output, on the index's lattice), against every entry of the open
  // `index`: `hits` is emptied and gets one row per entry in index order,
  // columns "path", "key" (strings) and those of
  // vtkShapeSimDescriptorMatcher::CompareDescriptors. Every entry is
  // validated before it is decoded ("corrupt entry <path>: <reason>").
  // ProgressEvent (fraction of entries done) after each batch. Returns 0
  // after a VTK error (GetErrorMessage()), else 1.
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

  std::string ErrorMessage;
};

#endif
