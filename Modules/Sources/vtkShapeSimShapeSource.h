// A source of closed, consistently outward-oriented triangle surfaces with
// known geometry, for tests, benchmarks and the demo: the paper's banana (a
// bent, tapered capsule) and apple (a sphere dimpled at both poles), and the
// shapes with analytic references (box, sphere, ellipsoid, torus, capsule).
//
// Every shape has its long axis along z and is centred on the origin, except
// the banana, whose bent centre line passes through the origin at its middle;
// the torus lies in the xy plane. Sizes are in the caller's units.
#ifndef vtkShapeSimShapeSource_h
#define vtkShapeSimShapeSource_h

#include "ShapeSimSourcesModule.h"
#include "vtkPolyDataAlgorithm.h"

class vtkTransform;

class SHAPESIMSOURCES_EXPORT vtkShapeSimShapeSource : public vtkPolyDataAlgorithm
{
public:
  static vtkShapeSimShapeSource* New();
  vtkTypeMacro(vtkShapeSimShapeSource, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum ShapeType
  {
    Box,
    Sphere,
    Ellipsoid,
    Torus,
    Capsule,
    Banana,
    Apple
  };

  vtkSetClampMacro(Shape, int, Box, Apple);
  vtkGetMacro(Shape, int);
  // Parses "box", "sphere", "ellipsoid", "torus", "capsule", "banana", "apple";
  // returns false (and leaves the shape unchanged) for anything else.
  bool SetShapeByName(const char* name);
  static const char* GetShapeName(int shape);

  // Box: edge lengths. Ellipsoid: semi-axes.
  vtkSetVector3Macro(Size, double);
  vtkGetVector3Macro(Size, double);

  // Sphere, apple, capsule, banana: the (maximal) radius. Torus: the tube radius.
  vtkSetClampMacro(Radius, double, 1e-12, VTK_DOUBLE_MAX);
  vtkGetMacro(Radius, double);

  // Capsule and banana: length of the straight (or bent) middle part.
  // Torus: radius of the centre circle.
  vtkSetClampMacro(Length, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(Length, double);

  // Banana: angle in radians the centre line turns through from end to end
  // (0 gives a straight capsule).
  vtkSetClampMacro(BendAngle, double, 0.0, 6.0);
  vtkGetMacro(BendAngle, double);

  // Banana: relative loss of radius towards the ends (0 none, < 1).
  vtkSetClampMacro(Taper, double, 0.0, 0.95);
  vtkGetMacro(Taper, double);

  // Apple: depth of the stem dimple relative to the radius (< 0.5).
  vtkSetClampMacro(DimpleDepth, double, 0.0, 0.45);
  vtkGetMacro(DimpleDepth, double);

  // Number of segments around a circle; the other directions follow from it.
  vtkSetClampMacro(Resolution, int, 8, 4096);
  vtkGetMacro(Resolution, int);

  // A random pose for test data, the same for the same seed: a uniformly
  // distributed rotation (normalised Gaussian quaternion), a translation
  // within 100 units and a uniform scale in [0.5, 2], into `pose`
  // (post-multiplied: scale, rotation, translation; replaces what it held).
  static void RandomPose(vtkTypeUInt64 seed, vtkTransform* pose);

protected:
  vtkShapeSimShapeSource();
  ~vtkShapeSimShapeSource() override = default;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

private:
  vtkShapeSimShapeSource(const vtkShapeSimShapeSource&) = delete;
  void operator=(const vtkShapeSimShapeSource&) = delete;

  int Shape = Sphere;
  double Size[3] = { 1.0, 1.0, 1.0 };
  double Radius = 0.5;
  double Length = 1.0;
  double BendAngle = 1.2;
  double Taper = 0.4;
  double DimpleDepth = 0.2;
  int Resolution = 64;
};

#endif
