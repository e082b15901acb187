// Shapes and helpers shared by the Geometry tests: exact polyhedra with
// double-precision points, rigid/similarity transforms, and reading a bone with
// its orientation made consistent and outward.
#ifndef GeometryTestShapes_h
#define GeometryTestShapes_h

#include "vtkCellArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkReverseSense.h"
#include "vtkShapeSimSurfaceLoader.h"
#include "vtkSmartPointer.h"

#include <array>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace geometrytest
{
using Mat3 = std::array<std::array<double, 3>, 3>;

inline Mat3 Identity3()
{
  return Mat3{ { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } } };
}

inline Mat3 Multiply(const Mat3& a, const Mat3& b)
{
  Mat3 c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        c[i][j] += a[i][k] * b[k][j];
  return c;
}

inline Mat3 Transpose(const Mat3& a)
{
  Mat3 t{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      t[i][j] = a[j][i];
  return t;
}

// Rotation by `angle` (radians) about the unit `axis` (Rodrigues).
inline Mat3 Rotation(std::array<double, 3> axis, double angle)
{
  const double n = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
  for (double& a : axis)
    a /= n;
  const double c = std::cos(angle), s = std::sin(angle), t = 1 - c;
  const double x = axis[0], y = axis[1], z = axis[2];
  return Mat3{ { { t * x * x + c, t * x * y - s * z, t * x * z + s * y },
    { t * x * y + s * z, t * y * y + c, t * y * z - s * x },
    { t * x * z - s * y, t * y * z + s * x, t * z * z + c } } };
}

// A uniformly random rotation (random unit quaternion) from `rng`.
inline Mat3 RandomRotation(std::mt19937_64& rng)
{
  std::normal_distribution<double> normal;
  double q[4];
  double n = 0;
  for (double& v : q)
  {
    v = normal(rng);
    n += v * v;
  }
  n = std::sqrt(n);
  const double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
  return Mat3{ { { 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y) },
    { 2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x) },
    { 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y) } } };
}

// Polydata from vertices and triangles, double-precision points.
inline vtkSmartPointer<vtkPolyData> MakeMesh(const std::vector<std::array<double, 3>>& vertices,
  const std::vector<std::array<vtkIdType, 3>>& triangles)
{
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  for (const auto& v : vertices)
    points->InsertNextPoint(v.data());
  vtkNew<vtkCellArray> cells;
  for (const auto& t : triangles)
    cells->InsertNextCell(3, t.data());
  auto mesh = vtkSmartPointer<vtkPolyData>::New();
  mesh->SetPoints(points);
  mesh->SetPolys(cells);
  return mesh;
}

// Axis-aligned box [0,a]x[0,b]x[0,c], outward triangles, mapped by p -> R p + t.
inline vtkSmartPointer<vtkPolyData> MakeBox(double a,
  double b,
  double c,
  const Mat3& R = Identity3(),
  std::array<double, 3> t = { 0, 0, 0 })
{
  std::vector<std::array<double, 3>> v;
  for (int k = 0; k < 8; ++k)
  {
    const double p[3] = { (k & 1) ? a : 0.0, (k & 2) ? b : 0.0, (k & 4) ? c : 0.0 };
    std::array<double, 3> q{};
    for (int i = 0; i < 3; ++i)
      q[i] = R[i][0] * p[0] + R[i][1] * p[1] + R[i][2] * p[2] + t[i];
    v.push_back(q);
  }
  // Faces as quads (counter-clockwise seen from outside), split in two.
  const int quads[6][4] = {
    { 0, 2, 3, 1 }, { 4, 5, 7, 6 }, { 0, 1, 5, 4 }, { 2, 6, 7, 3 }, { 0, 4, 6, 2 }, { 1, 3, 7, 5 }
  };
  std::vector<std::array<vtkIdType, 3>> tris;
  for (const auto& q : quads)
  {
    tris.push_back({ q[0], q[1], q[2] });
    tris.push_back({ q[0], q[2], q[3] });
  }
  return MakeMesh(v, tris);
}

// Applies p -> s R p + t to a copy of `mesh` (points in double); a mirror
// (det R < 0) also reverses the winding so the copy stays outward-oriented.
inline vtkSmartPointer<vtkPolyData> Transformed(vtkPolyData* mesh,
  const Mat3& R,
  double s,
  const std::array<double, 3>& t)
{
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->DeepCopy(mesh);
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(mesh->GetNumberOfPoints());
  for (vtkIdType i = 0; i < mesh->GetNumberOfPoints(); ++i)
  {
    double p[3], q[3];
    mesh->GetPoint(i, p);
    for (int r = 0; r < 3; ++r)
      q[r] = s * (R[r][0] * p[0] + R[r][1] * p[1] + R[r][2] * p[2]) + t[r];
    points->SetPoint(i, q);
  }
  out->SetPoints(points);
  out->GetPointData()->Initialize();
  const double det = R[0][0] * (R[1][1] * R[2][2] - R[1][2] * R[2][1]) -
                     R[0][1] * (R[1][0] * R[2][2] - R[1][2] * R[2][0]) +
                     R[0][2] * (R[1][0] * R[2][1] - R[1][1] * R[2][0]);
  if (det < 0)
  {
    vtkNew<vtkReverseSense> reverse;
    reverse->SetInputData(out);
    reverse->ReverseCellsOn();
    reverse->ReverseNormalsOff();
    reverse->Update();
    out->DeepCopy(reverse->GetOutput());
  }
  return out;
}

// A tube along x of length `length`, elliptical cross-section with semi-axes
// ry, rz (scaled by 1 + taper * x / length), centreline bent in the x-z plane
// to z = bend * (2x / length)^2, the ellipse turned by twist * 2x / length
// about the centreline (a twist makes the tube chiral), closed by flat caps;
// outward triangles.
inline vtkSmartPointer<vtkPolyData> MakeTube(double length,
  double ry,
  double rz,
  double bend,
  double taper,
  double twist = 0.0,
  int rings = 48,
  int segments = 48)
{
  std::vector<std::array<double, 3>> v;
  for (int i = 0; i <= rings; ++i)
  {
    const double x = -length / 2 + length * i / rings;
    const double f = 1 + taper * x / length;
    const double u = 2 * x / length;
    for (int j = 0; j < segments; ++j)
    {
      const double t = 2 * M_PI * j / segments;
      const double y0 = f * ry * std::cos(t), z0 = f * rz * std::sin(t);
      const double c = std::cos(twist * u), s = std::sin(twist * u);
      v.push_back({ x, c * y0 - s * z0, bend * u * u + s * y0 + c * z0 });
    }
  }
  const vtkIdType first = static_cast<vtkIdType>(v.size());
  v.push_back({ -length / 2, 0, bend });
  v.push_back({ length / 2, 0, bend });
  std::vector<std::array<vtkIdType, 3>> tris;
  auto id = [&](int i, int j) { return static_cast<vtkIdType>(i * segments + (j % segments)); };
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j)
    {
      tris.push_back({ id(i, j), id(i + 1, j + 1), id(i + 1, j) });
      tris.push_back({ id(i, j), id(i, j + 1), id(i + 1, j + 1) });
    }
  for (int j = 0; j < segments; ++j)
  {
    tris.push_back({ first, id(0, j + 1), id(0, j) });
    tris.push_back({ first + 1, id(rings, j), id(rings, j + 1) });
  }
  // Orient outward: flip every triangle if the signed volume is negative
  // (the winding above is consistent, so this only guards the construction).
  double six = 0;
  for (const auto& t : tris)
  {
    const auto &a = v[t[0]], &b = v[t[1]], &c = v[t[2]];
    six += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
           a[2] * (b[0] * c[1] - b[1] * c[0]);
  }
  if (six < 0)
    for (auto& t : tris)
      std::swap(t[1], t[2]);
  return MakeMesh(v, tris);
}

// Root-mean-square distance between corresponding points of two meshes.
inline double VertexRms(vtkPolyData* a, vtkPolyData* b)
{
  double sum = 0;
  const vtkIdType n = a->GetNumberOfPoints();
  for (vtkIdType i = 0; i < n; ++i)
  {
    double p[3], q[3];
    a->GetPoint(i, p);
    b->GetPoint(i, q);
    sum +=
      (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]);
  }
  return std::sqrt(sum / std::max<vtkIdType>(n, 1));
}

inline std::string BonesDir()
{
  return std::string(SHAPESIM_SHARED_DATA) + "/bones";
}

inline bool HaveBones()
{
  std::ifstream f(BonesDir() + "/labels.csv");
  return f.good();
}

struct BoneEntry
{
  std::string File;
  std::string Subject;
  std::string Side;
  std::string Class;
};

inline std::vector<BoneEntry> ReadBoneLabels()
{
  std::vector<BoneEntry> entries;
  std::ifstream f(BonesDir() + "/labels.csv");
  std::string line;
  std::getline(f, line); // header
  while (std::getline(f, line))
  {
    std::stringstream ss(line);
    BoneEntry e;
    std::getline(ss, e.File, ',');
    std::getline(ss, e.Subject, ',');
    std::getline(ss, e.Side, ',');
    std::getline(ss, e.Class, ',');
    if (!e.File.empty())
      entries.push_back(e);
  }
  return entries;
}

// Reads a bone through the project's read + validate step (the same surface
// `shapesim` would use: consistent outward winding, cavities inward, debris
// and duplicates handled). Empty polydata when the loader refuses the file.
inline vtkSmartPointer<vtkPolyData> ReadBone(const std::string& relative)
{
  vtkNew<vtkShapeSimSurfaceLoader> loader;
  auto surface = loader->Load(BonesDir() + "/" + relative);
  auto out = vtkSmartPointer<vtkPolyData>::New();
  if (surface)
  {
    out->DeepCopy(surface);
    out->GetPointData()->Initialize();
  }
  return out;
}
}

#endif
