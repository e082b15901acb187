// Exact mass properties of a closed, outward-oriented triangle surface (paper
// section 3.1): volume, area, centroid, inertia tensor about the centroid for
// unit density, principal moments (ascending) and principal axes.
//
// The moments are sums of signed tetrahedra spanned by each triangle and a
// local origin (the divergence theorem, equivalent to Mirtich 1996 and to
// Tonon 2004's closed forms). The local origin is the first vertex of the first
// triangle, so a surface far from the coordinate origin loses no digits, and the
// result moves exactly with the surface under rigid motions. Sums are
// compensated (Neumaier).
//
// Output: the input passed through, with field data arrays Volume, Area,
// Centroid (3), InertiaTensor (9, row-major), PrincipalMoments (3) and
// PrincipalAxes (9: row k is the unit axis of moment k). The axes form a
// right-handed frame. Errors (vtkShapeSimErrorCode::BadInput): no triangles,
// or a volume that is not positive (open, inside-out or degenerate surface).
//
// A surface flagged InsideOutsideByWindingNumber (vtkShapeSimWindingNumber;
// set by vtkShapeSimSurfaceValidator on surfaces it could not certify
// closed) is not closed, so the divergence theorem does not apply: volume,
// centroid and inertia are then midpoint sums of {w > 1/2} over cubic cells,
// OccupancyResolution along the longest side of the bounds (area: the
// triangles').
#ifndef vtkShapeSimMassProperties_h
#define vtkShapeSimMassProperties_h

#include "ShapeSimGeometryModule.h"
#include "vtkPolyDataAlgorithm.h"

class SHAPESIMGEOMETRY_EXPORT vtkShapeSimMassProperties : public vtkPolyDataAlgorithm
{
public:
  static vtkShapeSimMassProperties* New();
  vtkTypeMacro(vtkShapeSimMassProperties, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // Cells along the longest side for surfaces flagged for the winding
  // number (see above). Default 128.
  vtkSetClampMacro(OccupancyResolution, int, 8, 4096);
  vtkGetMacro(OccupancyResolution, int);

  // Results of the last update (zero before a successful one).
  double GetVolume() const { return this->Volume; }
  double GetArea() const { return this->Area; }
  const double* GetCentroid() const VTK_SIZEHINT(3) { return this->Centroid; }
  void GetCentroid(double c[3]) const;
  // Inertia tensor about the centroid, unit density, row-major 3x3.
  const double* GetInertiaTensor() const VTK_SIZEHINT(9) { return this->InertiaTensor; }
  void GetInertiaTensor(double tensor[9]) const;
  // Eigenvalues of the inertia tensor, ascending.
  const double* GetPrincipalMoments() const VTK_SIZEHINT(3) { return this->PrincipalMoments; }
  void GetPrincipalMoments(double moments[3]) const;
  // Row k (axes[3k..3k+2]) is the unit axis of PrincipalMoments[k];
  // axis2 = axis0 x axis1.
  const double* GetPrincipalAxes() const VTK_SIZEHINT(9) { return this->PrincipalAxes; }
  void GetPrincipalAxes(double axes[9]) const;
  void GetPrincipalAxis(int k, double axis[3]) const;

protected:
  vtkShapeSimMassProperties();
  ~vtkShapeSimMassProperties() override = default;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

private:
  vtkShapeSimMassProperties(const vtkShapeSimMassProperties&) = delete;
  void operator=(const vtkShapeSimMassProperties&) = delete;

  void Reset();
  // Principal moments and axes of `inertia`, results and field data.
  bool Finish(const double centroid[3], const double inertia[9], vtkPolyData* output);

  int OccupancyResolution = 128;
  double Volume = 0.0;
  double Area = 0.0;
  double Centroid[3] = { 0, 0, 0 };
  double InertiaTensor[9] = { 0, 0, 0, 0, 0, 0, 0, 0, 0 };
  double PrincipalMoments[3] = { 0, 0, 0 };
  double PrincipalAxes[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
};

#endif
