// Groups of a collection from its all-pairs score matrix, as in the paper's
// Fig. 8 and Table 3: two shapes are linked when their score (the mean of the
// two directions, NVE being nearly symmetric) is at most Threshold, and a
// group is a connected set of links (single linkage). Groups are numbered
// 0, 1, ... in the order of their first member.
#ifndef vtkShapeSimShapeGrouping_h
#define vtkShapeSimShapeGrouping_h

#include "ShapeSimCollectionsModule.h"
#include "vtkObject.h"

#include <vector>

class SHAPESIMCOLLECTIONS_EXPORT vtkShapeSimShapeGrouping : public vtkObject
{
public:
  static vtkShapeSimShapeGrouping* New();
  vtkTypeMacro(vtkShapeSimShapeGrouping, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  vtkSetMacro(Threshold, double);
  vtkGetMacro(Threshold, double);

  // `scores` is n x n row-major; false when it is not.
  bool Compute(const std::vector<double>& scores, size_t n);

  // Group of each shape, and the shapes ordered by group (then by index).
  const std::vector<int>& GetGroups() const { return this->Groups; }
  std::vector<int> GetOrder() const;
  int GetNumberOfGroups() const { return this->NumberOfGroups; }

protected:
  vtkShapeSimShapeGrouping();
  ~vtkShapeSimShapeGrouping() override;

  double Threshold = 10.0;

private:
  vtkShapeSimShapeGrouping(const vtkShapeSimShapeGrouping&) = delete;
  void operator=(const vtkShapeSimShapeGrouping&) = delete;

  std::vector<int> Groups;
  int NumberOfGroups = 0;
};

#endif
