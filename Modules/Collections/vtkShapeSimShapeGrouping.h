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

class vtkDataArray;
class vtkIntArray;
class vtkTable;

class SHAPESIMCOLLECTIONS_EXPORT vtkShapeSimShapeGrouping : public vtkObject
{
public:
  static vtkShapeSimShapeGrouping* New();
  vtkTypeMacro(vtkShapeSimShapeGrouping, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  vtkSetMacro(Threshold, double);
  vtkGetMacro(Threshold, double);

  // The score matrix either as vtkShapeSimScoreMatrix's output (n numeric
  // columns, row = query) or as n * n values row-major (a flattened numpy
  // matrix). False (and a VTK error) when it is not square.
  bool Compute(vtkTable* scores);
  bool Compute(vtkDataArray* scores);

  // Group of shape i (-1 outside), every shape's group, and the shapes
  // ordered by group (then by index); the arrays are emptied first.
  int GetGroup(vtkIdType i) const;
  void GetGroups(vtkIntArray* groups) const;
  void GetOrder(vtkIntArray* order) const;
  int GetNumberOfGroups() const { return this->NumberOfGroups; }

protected:
  vtkShapeSimShapeGrouping();
  ~vtkShapeSimShapeGrouping() override;

  double Threshold = 10.0;

private:
  vtkShapeSimShapeGrouping(const vtkShapeSimShapeGrouping&) = delete;
  void operator=(const vtkShapeSimShapeGrouping&) = delete;

  void Compute(const std::vector<double>& scores, size_t n);

  std::vector<int> Groups;
  int NumberOfGroups = 0;
};

#endif
