#include "vtkShapeSimShapeSource.h"
#include "vtkShapeSimErrorCode.h"

#include "vtkCellArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMath.h"
#include "vtkMatrix4x4.h"
#include "vtkObjectFactory.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkTransform.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <functional>
#include <random>

vtkStandardNewMacro(vtkShapeSimShapeSource);

namespace
{
using Point = std::array<double, 3>;

const char* const
  ShapeNames[] = { "box", "sphere", "ellipsoid", "torus", "capsule", "banana", "apple" };

// A surface of revolution-like sheet from pole to pole: `at(u, v)` for u in
// [0, 1] (u = 0 and u = 1 are the poles, single points) and v in [0, 2pi).
// Each shape's parameterisation runs v anticlockwise about +z, so the
// outward normal is (d/dv x d/du); the triangles are wound accordingly.
void PoleToPoleSurface(int rings,
  int segments,
  const std::function<Point(double, double)>& at,
  vtkPoints* points,
  vtkCellArray* triangles)
{
  const double twoPi = 2.0 * vtkMath::Pi();
  const vtkIdType south = points->InsertNextPoint(at(0.0, 0.0).data());
  for (int i = 1; i < rings; ++i)
  {
    for (int j = 0; j < segments; ++j)
    {
      points->InsertNextPoint(at(double(i) / rings, twoPi * j / segments).data());
    }
  }
  const vtkIdType north = points->InsertNextPoint(at(1.0, 0.0).data());
  auto ring = [&](int i, int j) -> vtkIdType { return 1 + (i - 1) * segments + (j % segments); };
  for (int j = 0; j < segments; ++j)
  {
    const vtkIdType first[3] = { south, ring(1, j + 1), ring(1, j) };
    triangles->InsertNextCell(3, first);
    const vtkIdType last[3] = { north, ring(rings - 1, j), ring(rings - 1, j + 1) };
    triangles->InsertNextCell(3, last);
  }
  for (int i = 1; i < rings - 1; ++i)
  {
    for (int j = 0; j < segments; ++j)
    {
      const vtkIdType a[3] = { ring(i, j), ring(i + 1, j + 1), ring(i + 1, j) };
      const vtkIdType b[3] = { ring(i, j), ring(i, j + 1), ring(i + 1, j + 1) };
      triangles->InsertNextCell(3, a);
      triangles->InsertNextCell(3, b);
    }
  }
}

void BoxSurface(const double size[3], vtkPoints* points, vtkCellArray* triangles)
{
  for (int k = 0; k < 8; ++k)
  {
    points->InsertNextPoint((k & 1 ? 0.5 : -0.5) * size[0],
      (k & 2 ? 0.5 : -0.5) * size[1],
      (k & 4 ? 0.5 : -0.5) * size[2]);
  }
  // Outward-wound quads of the unit cube, corners indexed by bit pattern zyx.
  const int quads[6][4] = {
    { 0, 4, 6, 2 }, { 1, 3, 7, 5 }, { 0, 1, 5, 4 }, { 2, 6, 7, 3 }, { 0, 2, 3, 1 }, { 4, 5, 7, 6 }
  };
  for (const auto& q : quads)
  {
    const vtkIdType a[3] = { q[0], q[1], q[2] };
    const vtkIdType b[3] = { q[0], q[2], q[3] };
    triangles->InsertNextCell(3, a);
    triangles->InsertNextCell(3, b);
  }
}

void TorusSurface(double centreRadius,
  double tubeRadius,
  int segments,
  vtkPoints* points,
  vtkCellArray* triangles)
{
  const double twoPi = 2.0 * vtkMath::Pi();
  const int around = segments;                  // along the centre circle
  const int across = std::max(8, segments / 2); // around the tube
  for (int i = 0; i < around; ++i)
  {
    const double u = twoPi * i / around;
    for (int j = 0; j < across; ++j)
    {
      const double v = twoPi * j / across;
      const double rho = centreRadius + tubeRadius * std::cos(v);
      points->InsertNextPoint(rho * std::cos(u), rho * std::sin(u), tubeRadius * std::sin(v));
    }
  }
  auto id = [&](int i, int j) -> vtkIdType { return (i % around) * across + (j % across); };
  for (int i = 0; i < around; ++i)
  {
    for (int j = 0; j < across; ++j)
    {
      const vtkIdType a[3] = { id(i, j), id(i + 1, j), id(i + 1, j + 1) };
      const vtkIdType b[3] = { id(i, j), id(i + 1, j + 1), id(i, j + 1) };
      triangles->InsertNextCell(3, a);
      triangles->InsertNextCell(3, b);
    }
  }
}
}

vtkShapeSimShapeSource::vtkShapeSimShapeSource()
{
  this->SetNumberOfInputPorts(0);
}

bool vtkShapeSimShapeSource::SetShapeByName(const char* name)
{
  for (int shape = Box; shape <= Apple; ++shape)
  {
    if (name && std::strcmp(name, ShapeNames[shape]) == 0)
    {
      this->SetShape(shape);
      return true;
    }
  }
  return false;
}

const char* vtkShapeSimShapeSource::GetShapeName(int shape)
{
  return (shape >= Box && shape <= Apple) ? ShapeNames[shape] : "unknown";
}

void vtkShapeSimShapeSource::RandomPose(vtkTypeUInt64 seed, vtkTransform* pose)
{
  std::mt19937_64 generator(seed);
  std::normal_distribution<double> gaussian;
  double q[4];
  double norm = 0.0;
  do
  {
    norm = 0.0;
    for (double& c : q)
    {
      c = gaussian(generator);
      norm += c * c;
    }
  } while (norm < 1e-12);
  norm = std::sqrt(norm);
  const double angle = 2.0 * std::acos(std::min(1.0, std::abs(q[0]) / norm));
  const double sign = q[0] < 0.0 ? -1.0 : 1.0;
  std::uniform_real_distribution<double> offset(-100.0, 100.0);
  std::uniform_real_distribution<double> logScale(std::log(0.5), std::log(2.0));
  pose->Identity();
  pose->PostMultiply();
  pose->Scale(std::exp(logScale(generator)), 0.0, 0.0);
  const double scale = pose->GetMatrix()->GetElement(0, 0);
  pose->Identity();
  pose->Scale(scale, scale, scale);
  if (angle > 0.0)
  {
    pose->RotateWXYZ(vtkMath::DegreesFromRadians(angle), sign * q[1], sign * q[2], sign * q[3]);
  }
  const double tx = offset(generator), ty = offset(generator), tz = offset(generator);
  pose->Translate(tx, ty, tz);
}

int vtkShapeSimShapeSource::RequestData(vtkInformation*,
  vtkInformationVector**,
  vtkInformationVector* outputVector)
{
  vtkPolyData* output = vtkPolyData::GetData(outputVector);
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> triangles;

  const int segments = this->Resolution;
  const double pi = vtkMath::Pi();
  const double r = this->Radius;
  // On a sphere-like sheet u runs from the south pole (z < 0) to the north
  // pole and (x, y) = rho (cos v, sin v).
  auto polar = [](double rho, double z, double v) -> Point {
    return { rho * std::cos(v), rho * std::sin(v), z };
  };

  switch (this->Shape)
  {
    case Box:
      BoxSurface(this->Size, points, triangles);
      break;
    case Sphere:
    case Ellipsoid:
    {
      const double a = this->Shape == Sphere ? r : this->Size[0];
      const double b = this->Shape == Sphere ? r : this->Size[1];
      const double c = this->Shape == Sphere ? r : this->Size[2];
      PoleToPoleSurface(
        segments / 2,
        segments,
        [&](double u, double v) -> Point
        {
          const double theta = pi * (1.0 - u);
          return { a * std::sin(theta) * std::cos(v),
            b * std::sin(theta) * std::sin(v),
            c * std::cos(theta) };
        },
        points,
        triangles);
      break;
    }
    case Apple:
    {
      // Radius dips near both poles: the stem dimple on top, a shallower one below.
      const double depth = this->DimpleDepth;
      const double width = 0.35;
      PoleToPoleSurface(
        segments / 2,
        segments,
        [&](double u, double v) -> Point
        {
          const double theta = pi * (1.0 - u); // 0 at the top
          const double dip = depth * std::exp(-theta * theta / (width * width)) +
                             0.5 * depth * std::exp(-(pi - theta) * (pi - theta) / (width * width));
          const double radius = r * (1.0 - dip) * (1.0 + 0.08 * std::sin(theta));
          return polar(radius * std::sin(theta), radius * std::cos(theta), v);
        },
        points,
        triangles);
      break;
    }
    case Capsule:
    case Banana:
    {
      // Meridian profile by arc length: south cap, straight part, north cap.
      const double halfLength = 0.5 * this->Length;
      const double capArc = 0.5 * pi * r;
      const double total = 2.0 * capArc + this->Length;
      const bool bent = this->Shape == Banana && this->BendAngle > 0.0;
      const double taper = this->Shape == Banana ? this->Taper : 0.0;
      const double bendRadius = bent ? this->Length / this->BendAngle : 0.0;
      const int rings = std::max(4, int(segments * total / (2.0 * pi * r)));
      PoleToPoleSurface(
        rings,
        segments,
        [&](double u, double v) -> Point
        {
          const double s = u * total;
          double z, rho;
          if (s < capArc)
          {
            const double phi = s / r; // 0 at the pole
            z = -halfLength - r * std::cos(phi);
            rho = r * std::sin(phi);
          }
          else if (s > total - capArc)
          {
            const double phi = (total - s) / r;
            z = halfLength + r * std::cos(phi);
            rho = r * std::sin(phi);
          }
          else
          {
            z = s - capArc - halfLength;
            rho = r;
          }
          // Taper scales the whole cross-section (and cap) towards the ends.
          const double t = halfLength > 0.0 ? std::min(1.0, std::abs(z) / (halfLength + r)) : 0.0;
          const double scale = 1.0 - taper * t * t;
          if (!bent)
          {
            return polar(rho * scale, z, v);
          }
          // Bend the z axis into an arc of radius bendRadius in the xz plane
          // through the origin (the middle of the centre line stays there);
          // the caps follow the end tangents so the surface stays smooth.
          const double along = std::clamp(z, -halfLength, halfLength);
          const double beyond = z - along;
          const double angle = along / bendRadius;
          const double tangent[3] = { std::sin(angle), 0.0, std::cos(angle) };
          const double normal[3] = { std::cos(angle), 0.0, -std::sin(angle) };
          const double centre[3] = {
            bendRadius * (1.0 - std::cos(angle)), 0.0, bendRadius * std::sin(angle)
          };
          const double x = rho * scale * std::cos(v);
          const double y = rho * scale * std::sin(v);
          return { centre[0] + beyond * tangent[0] + x * normal[0],
            y,
            centre[2] + beyond * tangent[2] + x * normal[2] };
        },
        points,
        triangles);
      break;
    }
    case Torus:
      TorusSurface(this->Length, r, segments, points, triangles);
      break;
    default:
      vtkErrorMacro("Unknown shape " << this->Shape);
      this->SetErrorCode(vtkShapeSimErrorCode::BadInput);
      return 0;
  }

  output->SetPoints(points);
  output->SetPolys(triangles);
  return 1;
}

void vtkShapeSimShapeSource::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Shape: " << GetShapeName(this->Shape) << "\n";
  os << indent << "Size: " << this->Size[0] << " " << this->Size[1] << " " << this->Size[2] << "\n";
  os << indent << "Radius: " << this->Radius << "\n";
  os << indent << "Length: " << this->Length << "\n";
  os << indent << "BendAngle: " << this->BendAngle << "\n";
  os << indent << "Taper: " << this->Taper << "\n";
  os << indent << "DimpleDepth: " << this->DimpleDepth << "\n";
  os << indent << "Resolution: " << this->Resolution << "\n";
}
