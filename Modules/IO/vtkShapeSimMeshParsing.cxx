#include "vtkShapeSimMeshParsing.h"

namespace vtkShapeSimMeshParsing
{
void CheckFaces(const ParsedMesh& mesh)
{
  const vtkIdType points = mesh.GetNumberOfPoints();
  const vtkIdType faces = mesh.GetNumberOfFaces();
  for (vtkIdType f = 0; f < faces; ++f)
  {
    const vtkIdType begin = mesh.Offsets[f], end = mesh.Offsets[f + 1];
    if (end - begin < 3)
    {
      throw ReadError(
        "face " + std::to_string(f) + " has only " + std::to_string(end - begin) + " vertices");
    }
    for (vtkIdType k = begin; k < end; ++k)
    {
      const vtkIdType id = mesh.Connectivity[k];
      if (id < 0 || id >= points)
      {
        throw ReadError("face " + std::to_string(f) + ": point index " + std::to_string(id) +
                        " out of range (" + std::to_string(points) + " points)");
      }
    }
  }
}
}
