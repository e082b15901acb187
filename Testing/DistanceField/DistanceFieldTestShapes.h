// Shapes with known signed distance for the DistanceField tests: a box (an
// exact polyhedron), a finely tessellated sphere and torus, with the analytic
// distance and the tessellation's deviation from the smooth shape.
#ifndef DistanceFieldTestShapes_h
#define DistanceFieldTestShapes_h

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkCleanPolyData.h"
#include "vtkCubeSource.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkParametricFunctionSource.h"
#include "vtkParametricTorus.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkSphereSource.h"
#include "vtkTriangleFilter.h"

#include <algorithm>
#include <cmath>
#include <functional>

namespace shapesim_test
{
struct AnalyticShape
{
  vtkSmartPointer<vtkPolyData> Surface;
  std::function<double(const double*)> Distance; // signed, negative inside
  // Hausdorff distance between the tessellation and the smooth shape; the
  // tessellation's exact distance differs from Distance by at most this.
  double Deviation = 0.0;
};

inline vtkSmartPointer<vtkPolyData> Triangulate(vtkAlgorithm* source)
{
  vtkNew<vtkTriangleFilter> triangles;
  triangles->SetInputConnection(source->GetOutputPort());
  triangles->Update();
  return triangles->GetOutput();
}

// An off-centre box: polyhedral, so its analytic distance is exact.
inline AnalyticShape MakeBox()
{
  static const double centre[3] = { 0.1, 0.2, -0.3 };
  static const double half[3] = { 0.5, 0.3, 0.4 };
  vtkNew<vtkCubeSource> cube;
  cube->SetCenter(centre[0], centre[1], centre[2]);
  cube->SetXLength(2 * half[0]);
  cube->SetYLength(2 * half[1]);
  cube->SetZLength(2 * half[2]);
  AnalyticShape shape;
  shape.Surface = Triangulate(cube);
  shape.Distance = [](const double* p)
  {
    double q[3], outside = 0.0;
    for (int a = 0; a < 3; ++a)
    {
      q[a] = std::abs(p[a] - centre[a]) - half[a];
      outside += std::max(q[a], 0.0) * std::max(q[a], 0.0);
    }
    return std::sqrt(outside) + std::min(std::max({ q[0], q[1], q[2] }), 0.0);
  };
  return shape;
}

// Largest radial gap of triangles whose vertices lie on a sphere of `radius`
// about the origin: the triangle lies between its plane and the sphere.
inline double SphereTessellationDeviation(vtkPolyData* surface, double radius)
{
  double worst = 0.0;
  auto cells = vtk::TakeSmartPointer(surface->GetPolys()->NewIterator());
  for (cells->GoToFirstCell(); !cells->IsDoneWithTraversal(); cells->GoToNextCell())
  {
    vtkIdType n;
    const vtkIdType* ids;
    cells->GetCurrentCell(n, ids);
    double a[3], b[3], c[3];
    surface->GetPoint(ids[0], a);
    surface->GetPoint(ids[1], b);
    surface->GetPoint(ids[2], c);
    double u[3], v[3], normal[3];
    for (int k = 0; k < 3; ++k)
    {
      u[k] = b[k] - a[k];
      v[k] = c[k] - a[k];
    }
    normal[0] = u[1] * v[2] - u[2] * v[1];
    normal[1] = u[2] * v[0] - u[0] * v[2];
    normal[2] = u[0] * v[1] - u[1] * v[0];
    const double length =
      std::sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
    if (length > 0.0)
    {
      const double plane =
        std::abs(normal[0] * a[0] + normal[1] * a[1] + normal[2] * a[2]) / length;
      worst = std::max(worst, radius - plane);
    }
  }
  return worst;
}

inline AnalyticShape MakeSphere(int thetaResolution = 360, int phiResolution = 180)
{
  vtkNew<vtkSphereSource> sphere;
  sphere->SetRadius(1.0);
  sphere->SetThetaResolution(thetaResolution);
  sphere->SetPhiResolution(phiResolution);
  AnalyticShape shape;
  shape.Surface = Triangulate(sphere);
  shape.Distance = [](const double* p)
  { return std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) - 1.0; };
  shape.Deviation = SphereTessellationDeviation(shape.Surface, 1.0);
  return shape;
}

// Torus about z, ring radius 1, tube radius 0.35. Its deviation is measured
// by sampling every triangle densely (barycentric grid of step 1/8): the
// triangles are flat and their vertices lie on the torus, so the largest
// |analytic distance| over a triangle is at an interior point near its
// centroid; the dense sample bounds it to well under a percent of itself.
inline AnalyticShape MakeTorus(int uResolution = 480, int vResolution = 160)
{
  vtkNew<vtkParametricTorus> torus;
  torus->SetRingRadius(1.0);
  torus->SetCrossSectionRadius(0.35);
  vtkNew<vtkParametricFunctionSource> source;
  source->SetParametricFunction(torus);
  source->SetUResolution(uResolution);
  source->SetVResolution(vResolution);
  source->GenerateTextureCoordinatesOff();
  source->SetScalarModeToNone();
  // The parametric source repeats the seam's points (equal up to rounding):
  // merge them so the surface is closed.
  vtkNew<vtkCleanPolyData> merge;
  merge->SetInputConnection(source->GetOutputPort());
  merge->ToleranceIsAbsoluteOn();
  merge->SetAbsoluteTolerance(1e-9);
  AnalyticShape shape;
  shape.Surface = Triangulate(merge);
  shape.Distance = [](const double* p)
  {
    const double ring = std::sqrt(p[0] * p[0] + p[1] * p[1]) - 1.0;
    return std::sqrt(ring * ring + p[2] * p[2]) - 0.35;
  };
  double worst = 0.0;
  auto cells = vtk::TakeSmartPointer(shape.Surface->GetPolys()->NewIterator());
  for (cells->GoToFirstCell(); !cells->IsDoneWithTraversal(); cells->GoToNextCell())
  {
    vtkIdType n;
    const vtkIdType* ids;
    cells->GetCurrentCell(n, ids);
    double a[3], b[3], c[3];
    shape.Surface->GetPoint(ids[0], a);
    shape.Surface->GetPoint(ids[1], b);
    shape.Surface->GetPoint(ids[2], c);
    for (int i = 0; i <= 8; ++i)
    {
      for (int j = 0; i + j <= 8; ++j)
      {
        const double s = i / 8.0, t = j / 8.0;
        double p[3];
        for (int k = 0; k < 3; ++k)
        {
          p[k] = a[k] + s * (b[k] - a[k]) + t * (c[k] - a[k]);
        }
        worst = std::max(worst, std::abs(shape.Distance(p)));
      }
    }
  }
  shape.Deviation = 1.1 * worst;
  return shape;
}
}

#endif
