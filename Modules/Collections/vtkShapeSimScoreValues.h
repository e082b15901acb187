// An n x n score matrix as the row-major values the collection classes work
// on, from either public form: a vtkTable of n numeric columns (row = query,
// vtkShapeSimScoreMatrix's output) or a data array of n * n values (a
// flattened numpy matrix). A private header of the module (not installed, not
// wrapped).
#ifndef vtkShapeSimScoreValues_h
#define vtkShapeSimScoreValues_h

#include "vtkDataArray.h"
#include "vtkTable.h"

#include <cmath>
#include <vector>

// False when `scores` is null or its size is not a square.
inline bool vtkShapeSimScoreValues(vtkDataArray* scores, std::vector<double>& values, size_t& n)
{
  if (!scores)
  {
    return false;
  }
  const vtkIdType count = scores->GetNumberOfValues();
  n = static_cast<size_t>(std::llround(std::sqrt(static_cast<double>(count))));
  if (static_cast<vtkIdType>(n * n) != count)
  {
    return false;
  }
  values.resize(n * n);
  const int components = scores->GetNumberOfComponents();
  for (vtkIdType v = 0; v < count; ++v)
  {
    values[static_cast<size_t>(v)] =
      scores->GetComponent(v / components, static_cast<int>(v % components));
  }
  return true;
}

// False when `matrix` is null, not square or has a non-numeric column.
inline bool vtkShapeSimScoreValues(vtkTable* matrix, std::vector<double>& values, size_t& n)
{
  if (!matrix || matrix->GetNumberOfColumns() != matrix->GetNumberOfRows())
  {
    return false;
  }
  n = static_cast<size_t>(matrix->GetNumberOfColumns());
  values.resize(n * n);
  for (size_t j = 0; j < n; ++j)
  {
    auto* column = vtkDataArray::SafeDownCast(matrix->GetColumn(static_cast<vtkIdType>(j)));
    if (!column || column->GetNumberOfComponents() != 1)
    {
      return false;
    }
    for (size_t i = 0; i < n; ++i)
    {
      values[i * n + j] = column->GetTuple1(static_cast<vtkIdType>(i));
    }
  }
  return true;
}

#endif
