// The sampling grid of a signed distance field: cubic voxels, Resolution grid
// points along the longest side, the other sides following the shape's extents
// plus Margin on every side. With SymmetricAboutOrigin (for shapes in the
// canonical frame) the grid points are symmetric about the origin,
// origin = -(dims-1)/2 * spacing, so pose flips are index reversals.
#ifndef vtkShapeSimDistanceGrid_h
#define vtkShapeSimDistanceGrid_h

#include "ShapeSimDistanceFieldModule.h"
#include "vtkObject.h"

#include <string>

class vtkImageData;

class SHAPESIMDISTANCEFIELD_EXPORT vtkShapeSimDistanceGrid : public vtkObject
{
public:
  static vtkShapeSimDistanceGrid* New();
  vtkTypeMacro(vtkShapeSimDistanceGrid, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // Grid points along the longest side of the (padded) grid.
  vtkSetClampMacro(Resolution, int, 2, VTK_INT_MAX);
  vtkGetMacro(Resolution, int);

  // Distance added beyond the shape's bounds on every side, in world units.
  vtkSetClampMacro(Margin, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(Margin, double);

  // Centre the grid on the origin (symmetric grid points) instead of on the
  // centre of the bounds.
  vtkSetMacro(SymmetricAboutOrigin, bool);
  vtkGetMacro(SymmetricAboutOrigin, bool);
  vtkBooleanMacro(SymmetricAboutOrigin, bool);

  // Refuse grids with more points than this (memory the machine cannot have).
  vtkSetClampMacro(MaximumNumberOfPoints, double, 1.0, VTK_DOUBLE_MAX);
  vtkGetMacro(MaximumNumberOfPoints, double);

  // Computes dimensions, spacing and origin covering `bounds` (xmin, xmax,
  // ymin, ymax, zmin, zmax). Returns false after a VTK error (ErrorEvent)
  // naming the reason, for empty bounds or a grid above the maximum size;
  // nothing is allocated either way.
  bool ComputeFromBounds(const double bounds[6]);

  vtkGetVector3Macro(Dimensions, int);
  vtkGetVector3Macro(Origin, double);
  // Cubic voxels: the same spacing on every axis.
  double GetSpacing() const { return this->Spacing; }
  double GetNumberOfPoints() const
  {
    return static_cast<double>(this->Dimensions[0]) * this->Dimensions[1] * this->Dimensions[2];
  }

  // Gives `image` this geometry (no scalars allocated).
  void CopyGeometryTo(vtkImageData* image) const;

  // The default margin for a shape of volume `volume`: the paper's histogram
  // range d_max = cbrt(V), so exterior distances up to d_max lie on the grid.
  static double DefaultMarginForVolume(double volume);

  // A conservative default for MaximumNumberOfPoints: the points whose float
  // field plus the backends' working memory (about 16 bytes a point) fit in
  // half of the physical memory.
  static double DefaultMaximumNumberOfPoints();

protected:
  vtkShapeSimDistanceGrid();
  ~vtkShapeSimDistanceGrid() override = default;

  int Resolution = 64;
  double Margin = 0.0;
  bool SymmetricAboutOrigin = false;
  double MaximumNumberOfPoints;

  int Dimensions[3] = { 0, 0, 0 };
  double Origin[3] = { 0.0, 0.0, 0.0 };
  double Spacing = 0.0;

private:
  vtkShapeSimDistanceGrid(const vtkShapeSimDistanceGrid&) = delete;
  void operator=(const vtkShapeSimDistanceGrid&) = delete;
};

#endif
