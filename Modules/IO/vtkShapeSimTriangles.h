// Private to ShapeSim::IO: whether a surface needs triangulating, shared by
// the reader (which triangulates what it reads) and the validator (which may
// also be given polydata straight from a pipeline).
#ifndef vtkShapeSimTriangles_h
#define vtkShapeSimTriangles_h

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"

namespace vtkShapeSimTriangles
{
// True when `surface` has no strips and every polygon is a triangle.
inline bool HasOnlyTriangles(vtkPolyData* surface)
{
  if (surface->GetNumberOfStrips() != 0)
  {
    return false;
  }
  if (!surface->GetPolys())
  {
    return true;
  }
  auto it = vtk::TakeSmartPointer(surface->GetPolys()->NewIterator());
  for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
  {
    vtkIdType size;
    const vtkIdType* ids;
    it->GetCurrentCell(size, ids);
    if (size != 3)
    {
      return false;
    }
  }
  return true;
}
}

#endif
