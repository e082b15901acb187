// Brings a closed surface into the canonical pose of paper section 3.1:
// centroid at the origin, principal axes of inertia on x, y, z, scaled to unit
// volume.
//
// Convention: x carries the smallest principal moment (for an elongated shape,
// its longest direction), z the largest; the frame is right-handed (a proper
// rotation, never a mirror). The signs of the axes are those of
// vtkShapeSimMassProperties (deterministic, but arbitrary with respect to the
// shape: resolving them is vtkShapeSimPoseAlignment's job).
//
// The 4x4 matrix maps input coordinates to canonical ones:
//   p_canonical = Scale * Axes * (p - Centroid),  Scale = Volume^(-1/3),
// with the principal axes as the rows of Axes. Output points are double.
#ifndef vtkShapeSimCanonicalPose_h
#define vtkShapeSimCanonicalPose_h

#include "ShapeSimGeometryModule.h"
#include "vtkNew.h"
#include "vtkPolyDataAlgorithm.h"

class vtkMatrix4x4;
class vtkTransform;

class SHAPESIMGEOMETRY_EXPORT vtkShapeSimCanonicalPose : public vtkPolyDataAlgorithm
{
public:
  static vtkShapeSimCanonicalPose* New();
  vtkTypeMacro(vtkShapeSimCanonicalPose, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // Input -> canonical coordinates, and its inverse (valid after Update()).
  vtkMatrix4x4* GetMatrix() { return this->Matrix; }
  vtkMatrix4x4* GetInverseMatrix() { return this->InverseMatrix; }
  // The same map as a vtkTransform (for vtkTransformPolyDataFilter etc.).
  vtkTransform* GetTransform() { return this->Transform; }

  // The uniform scale factor Volume^(-1/3) and the input's mass properties.
  double GetScale() const { return this->Scale; }
  double GetVolume() const { return this->Volume; }
  const double* GetCentroid() const VTK_SIZEHINT(3) { return this->Centroid; }
  // Principal moments of the input (ascending), and of the canonical shape
  // (the same divided by Volume^(5/3)).
  const double* GetPrincipalMoments() const VTK_SIZEHINT(3) { return this->PrincipalMoments; }
  void GetCanonicalMoments(double moments[3]) const;

protected:
  vtkShapeSimCanonicalPose();
  ~vtkShapeSimCanonicalPose() override;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

private:
  vtkShapeSimCanonicalPose(const vtkShapeSimCanonicalPose&) = delete;
  void operator=(const vtkShapeSimCanonicalPose&) = delete;

  vtkNew<vtkMatrix4x4> Matrix;
  vtkNew<vtkMatrix4x4> InverseMatrix;
  vtkNew<vtkTransform> Transform;
  double Scale = 1.0;
  double Volume = 0.0;
  double Centroid[3] = { 0, 0, 0 };
  double PrincipalMoments[3] = { 0, 0, 0 };
};

#endif
