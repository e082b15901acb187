// Corruptions of a clean triangle surface for the imperfect-mesh tests and
// benchmark: holes punched as grown patches, patches flipped, a sheet
// duplicated, two overlapping copies, triangle soup, random faces deleted.
// Deterministic for a given seed.
#ifndef CorruptedMeshes_h
#define CorruptedMeshes_h

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkNew.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <map>
#include <random>
#include <string>
#include <vector>

namespace shapesim_test
{
struct TriangleMesh
{
  std::vector<std::array<double, 3>> Points;
  std::vector<std::array<vtkIdType, 3>> Triangles;
};

inline TriangleMesh FromPolyData(vtkPolyData* surface)
{
  TriangleMesh mesh;
  mesh.Points.resize(surface->GetNumberOfPoints());
  for (vtkIdType i = 0; i < surface->GetNumberOfPoints(); ++i)
  {
    surface->GetPoint(i, mesh.Points[i].data());
  }
  auto it = vtk::TakeSmartPointer(surface->GetPolys()->NewIterator());
  for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
  {
    vtkIdType n;
    const vtkIdType* ids;
    it->GetCurrentCell(n, ids);
    for (vtkIdType k = 1; k + 1 < n; ++k)
    {
      mesh.Triangles.push_back({ ids[0], ids[k], ids[k + 1] });
    }
  }
  return mesh;
}

inline vtkSmartPointer<vtkPolyData> ToPolyData(const TriangleMesh& mesh)
{
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  for (const auto& p : mesh.Points)
  {
    points->InsertNextPoint(p.data());
  }
  vtkNew<vtkCellArray> polys;
  for (const auto& t : mesh.Triangles)
  {
    polys->InsertNextCell({ t[0], t[1], t[2] });
  }
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->SetPoints(points);
  out->SetPolys(polys);
  return out;
}

inline double TriangleArea(const TriangleMesh& m, size_t f)
{
  const auto& a = m.Points[m.Triangles[f][0]];
  const auto& b = m.Points[m.Triangles[f][1]];
  const auto& c = m.Points[m.Triangles[f][2]];
  const double u[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
  const double v[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
  const double n[3] = {
    u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]
  };
  return 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
}

// Face neighbours across edges.
inline std::vector<std::vector<size_t>> FaceNeighbours(const TriangleMesh& m)
{
  std::map<std::pair<vtkIdType, vtkIdType>, std::vector<size_t>> edges;
  for (size_t f = 0; f < m.Triangles.size(); ++f)
  {
    for (int k = 0; k < 3; ++k)
    {
      vtkIdType a = m.Triangles[f][k], b = m.Triangles[f][(k + 1) % 3];
      edges[{ std::min(a, b), std::max(a, b) }].push_back(f);
    }
  }
  std::vector<std::vector<size_t>> neighbours(m.Triangles.size());
  for (const auto& [edge, faces] : edges)
  {
    for (size_t x : faces)
    {
      for (size_t y : faces)
      {
        if (x != y)
        {
          neighbours[x].push_back(y);
        }
      }
    }
  }
  return neighbours;
}

// Marks patches grown breadth-first from random seeds, each of about
// `patchFraction` of the area, until `fraction` of the area is marked.
inline std::vector<char> GrowPatches(const TriangleMesh& m,
  double fraction,
  double patchFraction,
  unsigned seed)
{
  const auto neighbours = FaceNeighbours(m);
  double total = 0.0;
  for (size_t f = 0; f < m.Triangles.size(); ++f)
  {
    total += TriangleArea(m, f);
  }
  std::vector<char> marked(m.Triangles.size(), 0);
  std::mt19937 random(seed);
  std::uniform_int_distribution<size_t> pick(0, m.Triangles.size() - 1);
  double area = 0.0;
  int attempts = 0;
  while (area < fraction * total && attempts++ < 100000)
  {
    size_t start = pick(random);
    if (marked[start])
    {
      continue;
    }
    double patch = 0.0;
    std::deque<size_t> queue = { start };
    marked[start] = 1;
    while (!queue.empty() && patch < patchFraction * total && area < fraction * total)
    {
      const size_t f = queue.front();
      queue.pop_front();
      const double a = TriangleArea(m, f);
      patch += a;
      area += a;
      for (size_t g : neighbours[f])
      {
        if (!marked[g])
        {
          marked[g] = 1;
          queue.push_back(g);
        }
      }
    }
    // Faces queued but not reached are not part of the patch.
    for (size_t f : queue)
    {
      marked[f] = 0;
    }
  }
  return marked;
}

inline TriangleMesh WithoutFaces(const TriangleMesh& m, const std::vector<char>& drop)
{
  TriangleMesh out;
  out.Points = m.Points;
  for (size_t f = 0; f < m.Triangles.size(); ++f)
  {
    if (!drop[f])
    {
      out.Triangles.push_back(m.Triangles[f]);
    }
  }
  return out;
}

// Holes of about 1 % of the area each, covering `fraction` of it.
inline TriangleMesh PunchHoles(const TriangleMesh& m, double fraction, unsigned seed = 1)
{
  return WithoutFaces(m, GrowPatches(m, fraction, std::min(fraction, 0.01), seed));
}

inline TriangleMesh FlipPatches(const TriangleMesh& m, double fraction, unsigned seed = 2)
{
  TriangleMesh out = m;
  const auto marked = GrowPatches(m, fraction, 0.005, seed);
  for (size_t f = 0; f < m.Triangles.size(); ++f)
  {
    if (marked[f])
    {
      std::swap(out.Triangles[f][1], out.Triangles[f][2]);
    }
  }
  return out;
}

// A patch of `fraction` of the area copied (own vertices) and moved by
// `offset` along the patch's mean normal.
inline TriangleMesh DuplicateSheet(const TriangleMesh& m,
  double fraction,
  double offset,
  unsigned seed = 3)
{
  TriangleMesh out = m;
  const auto marked = GrowPatches(m, fraction, fraction, seed);
  double n[3] = { 0, 0, 0 };
  for (size_t f = 0; f < m.Triangles.size(); ++f)
  {
    if (!marked[f])
    {
      continue;
    }
    const auto& a = m.Points[m.Triangles[f][0]];
    const auto& b = m.Points[m.Triangles[f][1]];
    const auto& c = m.Points[m.Triangles[f][2]];
    const double u[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
    const double v[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
    n[0] += u[1] * v[2] - u[2] * v[1];
    n[1] += u[2] * v[0] - u[0] * v[2];
    n[2] += u[0] * v[1] - u[1] * v[0];
  }
  const double length = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  std::map<vtkIdType, vtkIdType> copy;
  for (size_t f = 0; f < m.Triangles.size(); ++f)
  {
    if (!marked[f])
    {
      continue;
    }
    std::array<vtkIdType, 3> t;
    for (int k = 0; k < 3; ++k)
    {
      auto [it, inserted] = copy.emplace(m.Triangles[f][k], out.Points.size());
      if (inserted)
      {
        auto p = m.Points[m.Triangles[f][k]];
        for (int d = 0; d < 3; ++d)
        {
          p[d] += length > 0.0 ? offset * n[d] / length : 0.0;
        }
        out.Points.push_back(p);
      }
      t[k] = it->second;
    }
    out.Triangles.push_back(t);
  }
  return out;
}

// Every triangle with its own three points.
inline TriangleMesh Soup(const TriangleMesh& m)
{
  TriangleMesh out;
  for (const auto& t : m.Triangles)
  {
    const vtkIdType base = static_cast<vtkIdType>(out.Points.size());
    for (int k = 0; k < 3; ++k)
    {
      out.Points.push_back(m.Points[t[k]]);
    }
    out.Triangles.push_back({ base, base + 1, base + 2 });
  }
  return out;
}

// The mesh and a copy rotated by `degrees` about z through the bounds'
// centre, both as soup: two overlapping, intersecting shells.
inline TriangleMesh OverlappingCopies(const TriangleMesh& m, double degrees)
{
  double lo[3] = { 1e300, 1e300, 1e300 }, hi[3] = { -1e300, -1e300, -1e300 };
  for (const auto& p : m.Points)
  {
    for (int d = 0; d < 3; ++d)
    {
      lo[d] = std::min(lo[d], p[d]);
      hi[d] = std::max(hi[d], p[d]);
    }
  }
  TriangleMesh rotated = m;
  const double a = degrees * M_PI / 180.0, c = std::cos(a), s = std::sin(a);
  const double cx = 0.5 * (lo[0] + hi[0]), cy = 0.5 * (lo[1] + hi[1]);
  for (auto& p : rotated.Points)
  {
    const double x = p[0] - cx, y = p[1] - cy;
    p[0] = cx + c * x - s * y;
    p[1] = cy + s * x + c * y;
  }
  TriangleMesh out = Soup(m);
  const TriangleMesh second = Soup(rotated);
  const vtkIdType base = static_cast<vtkIdType>(out.Points.size());
  out.Points.insert(out.Points.end(), second.Points.begin(), second.Points.end());
  for (auto t : second.Triangles)
  {
    out.Triangles.push_back({ t[0] + base, t[1] + base, t[2] + base });
  }
  return out;
}

inline TriangleMesh DeleteRandomFaces(const TriangleMesh& m, double fraction, unsigned seed = 4)
{
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<char> drop(m.Triangles.size(), 0);
  for (auto& d : drop)
  {
    d = u(random) < fraction ? 1 : 0;
  }
  return WithoutFaces(m, drop);
}
}

#endif
