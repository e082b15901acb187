// A query against every entry of a shape index: entries are read a batch at
// a time and decoded into one reusable shape per thread, so memory stays at a
// few descriptor boxes per thread whatever the index's size, and no entry is
// ever skipped (the top-k is that of an exhaustive scan).
#ifndef vtkShapeSimIndexScan_h
#define vtkShapeSimIndexScan_h

#include "ShapeSimCollectionsModule.h"
#include "vtkObject.h"
#include "vtkShapeSimDescriptorMatcher.h"

#include <functional>
#include <string>
#include <vector>

class vtkImageData;
class vtkShapeSimShapeIndex;
class vtkTable;

class SHAPESIMCOLLECTIONS_EXPORT vtkShapeSimIndexScan : public vtkObject
{
public:
  static vtkShapeSimIndexScan* New();
  vtkTypeMacro(vtkShapeSimIndexScan, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  struct Hit
  {
    std::string Path; // as indexed
    std::string Key;
    vtkShapeSimDescriptorMatcher::Result Result;
  };

  // Entries decoded and scored per batch (default 64).
  vtkSetClampMacro(BatchSize, int, 1, 1 << 20);
  vtkGetMacro(BatchSize, int);

  // Scores `query` against every entry of the open `index`, in index order.
  // False, with GetErrorMessage(), when an entry cannot be read or is not a
  // descriptor of the index's lattice (every entry is validated before it is
  // decoded: "corrupt entry <path>: <reason>", vtkShapeSimShapeIndex::Unpack).
  bool Scan(vtkShapeSimShapeIndex* index,
    const vtkShapeSimDescriptorMatcher* matcher,
    const vtkShapeSimDescriptorMatcher::Shape& query,
    std::vector<Hit>& hits);
  // The same, calling `progress` with the number of entries done after each batch.
  using ProgressCallback = std::function<void(size_t)>;
  bool Scan(vtkShapeSimShapeIndex* index,
    const vtkShapeSimDescriptorMatcher* matcher,
    const vtkShapeSimDescriptorMatcher::Shape& query,
    std::vector<Hit>& hits,
    const ProgressCallback& progress);
  const std::string& GetErrorMessage() const { return this->ErrorMessage; }

  // Scan() for wrapped languages: `query` is a descriptor image
  // (vtkShapeSimShapeDescriptor's output, on the index's lattice); `hits` is
  // emptied and gets one row per entry in index order, columns "path", "key"
  // (strings) and those of vtkShapeSimDescriptorMatcher::CompareDescriptors.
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
