#include "vtkShapeSimDistanceGrid.h"

#include "vtkImageData.h"
#include "vtkObjectFactory.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <unistd.h>

vtkStandardNewMacro(vtkShapeSimDistanceGrid);

vtkShapeSimDistanceGrid::vtkShapeSimDistanceGrid()
  : MaximumNumberOfPoints(vtkShapeSimDistanceGrid::DefaultMaximumNumberOfPoints())
{
}

double vtkShapeSimDistanceGrid::DefaultMarginForVolume(double volume)
{
  return std::cbrt(std::abs(volume));
}

double vtkShapeSimDistanceGrid::DefaultMaximumNumberOfPoints()
{
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long pageSize = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || pageSize <= 0)
  {
    return 1 << 28;
  }
  return 0.5 * static_cast<double>(pages) * static_cast<double>(pageSize) / 16.0;
}

bool vtkShapeSimDistanceGrid::ComputeFromBounds(const double bounds[6])
{
  double lo[3], hi[3];
  for (int a = 0; a < 3; ++a)
  {
    if (!std::isfinite(bounds[2 * a]) || !std::isfinite(bounds[2 * a + 1]) ||
        bounds[2 * a] > bounds[2 * a + 1])
    {
      vtkErrorMacro("the shape has empty or non-finite bounds");
      return false;
    }
    lo[a] = bounds[2 * a] - this->Margin;
    hi[a] = bounds[2 * a + 1] + this->Margin;
    if (this->SymmetricAboutOrigin)
    {
      hi[a] = std::max(std::abs(lo[a]), std::abs(hi[a]));
      lo[a] = -hi[a];
    }
  }
  const double longest = std::max({ hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2] });
  if (!(longest > 0.0))
  {
    vtkErrorMacro("the shape has zero extent");
    return false;
  }
  const double spacing = longest / (this->Resolution - 1);
  int dims[3];
  double count = 1.0;
  for (int a = 0; a < 3; ++a)
  {
    // Enough points to cover the side; the tolerance keeps the longest side
    // at exactly Resolution points despite rounding.
    const double steps = std::ceil((hi[a] - lo[a]) / spacing - 1e-9);
    dims[a] = static_cast<int>(std::min(std::max(steps, 0.0), 2.0e9)) + 1;
    count *= dims[a];
  }
  if (count > this->MaximumNumberOfPoints)
  {
    std::ostringstream message;
    message << "a grid of " << dims[0] << " x " << dims[1] << " x " << dims[2]
            << " points (resolution " << this->Resolution << ") needs more memory than this machine"
            << " allows (at most " << static_cast<long long>(this->MaximumNumberOfPoints)
            << " points)";
    vtkErrorMacro(<< message.str());
    return false;
  }
  for (int a = 0; a < 3; ++a)
  {
    this->Dimensions[a] = dims[a];
    const double centre = this->SymmetricAboutOrigin ? 0.0 : 0.5 * (lo[a] + hi[a]);
    this->Origin[a] = centre - 0.5 * (dims[a] - 1) * spacing;
  }
  this->Spacing = spacing;
  this->Modified();
  return true;
}

void vtkShapeSimDistanceGrid::CopyGeometryTo(vtkImageData* image) const
{
  image->SetDimensions(this->Dimensions[0], this->Dimensions[1], this->Dimensions[2]);
  image->SetSpacing(this->Spacing, this->Spacing, this->Spacing);
  image->SetOrigin(this->Origin[0], this->Origin[1], this->Origin[2]);
}

void vtkShapeSimDistanceGrid::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Resolution: " << this->Resolution << "\n";
  os << indent << "Margin: " << this->Margin << "\n";
  os << indent << "SymmetricAboutOrigin: " << this->SymmetricAboutOrigin << "\n";
  os << indent << "MaximumNumberOfPoints: " << this->MaximumNumberOfPoints << "\n";
  os << indent << "Dimensions: " << this->Dimensions[0] << " " << this->Dimensions[1] << " "
     << this->Dimensions[2] << "\n";
  os << indent << "Spacing: " << this->Spacing << "\n";
  os << indent << "Origin: " << this->Origin[0] << " " << this->Origin[1] << " " << this->Origin[2]
     << "\n";
}
