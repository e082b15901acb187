#include "vtkShapeSimHoleFiller.h"

#include "vtkObjectFactory.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/fair.h>
#include <CGAL/Polygon_mesh_processing/refine.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/box_intersection_d.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <iterator>
#include <numeric>
#include <unordered_map>
#include <unordered_set>

vtkStandardNewMacro(vtkShapeSimHoleFiller);

namespace
{
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using LocalMesh = CGAL::Surface_mesh<Point>;
using Vertex = LocalMesh::Vertex_index;
using Halfedge = LocalMesh::Halfedge_index;
using Face = LocalMesh::Face_index;
using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, size_t>;

// A triangle of the hole's triangulation, as positions in the loop.
struct LoopTriangle
{
  LoopTriangle(int a, int b, int c)
    : Corner{ a, b, c }
  {
  }
  std::array<int, 3> Corner;
};

size_t FindRoot(std::vector<size_t>& parent, size_t x)
{
  while (parent[x] != x)
  {
    x = parent[x] = parent[parent[x]];
  }
  return x;
}
}

struct vtkShapeSimHoleFiller::Surface
{
  std::vector<Point> Points;
  std::vector<std::array<vtkIdType, 3>> Triangles;
  std::vector<vtkIdType> Labels; // per triangle
  std::vector<std::vector<vtkIdType>> FacesOfVertex;

  void AddTriangle(const std::array<vtkIdType, 3>& t, vtkIdType label)
  {
    const vtkIdType f = static_cast<vtkIdType>(this->Triangles.size());
    this->Triangles.push_back(t);
    this->Labels.push_back(label);
    for (vtkIdType id : t)
    {
      this->FacesOfVertex[id].push_back(f);
    }
  }

  Kernel::Triangle_3 Geometry(const std::array<vtkIdType, 3>& t) const
  {
    return { this->Points[t[0]], this->Points[t[1]], this->Points[t[2]] };
  }
};

vtkShapeSimHoleFiller::vtkShapeSimHoleFiller() = default;
vtkShapeSimHoleFiller::~vtkShapeSimHoleFiller() = default;

void vtkShapeSimHoleFiller::SetSurface(vtkIdType numberOfPoints,
  const double* points,
  vtkIdType numberOfTriangles,
  const vtkIdType* triangles,
  const vtkIdType* labels)
{
  this->Mesh = std::make_unique<Surface>();
  this->Mesh->Points.reserve(static_cast<size_t>(numberOfPoints));
  for (vtkIdType i = 0; i < numberOfPoints; ++i)
  {
    this->Mesh->Points.emplace_back(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
  }
  this->Mesh->FacesOfVertex.resize(static_cast<size_t>(numberOfPoints));
  this->Mesh->Triangles.reserve(static_cast<size_t>(numberOfTriangles));
  for (vtkIdType f = 0; f < numberOfTriangles; ++f)
  {
    this->Mesh->AddTriangle(
      { triangles[3 * f], triangles[3 * f + 1], triangles[3 * f + 2] }, labels ? labels[f] : 0);
  }
  this->Modified();
}

bool vtkShapeSimHoleFiller::Fail(const std::string& why)
{
  this->Failure = why;
  return false;
}

bool vtkShapeSimHoleFiller::FillHole(const std::vector<vtkIdType>& loop,
  double maxArea,
  std::vector<double>& newPoints,
  std::vector<vtkIdType>& newTriangles,
  double& area)
{
  // CGAL reports broken preconditions (hostile geometry) by exceptions: such
  // a hole is left open like any other refused fill, never a crash.
  try
  {
    return this->FillHoleUnguarded(loop, maxArea, newPoints, newTriangles, area);
  }
  catch (const std::exception& e)
  {
    newPoints.clear();
    newTriangles.clear();
    area = 0.0;
    return this->Fail(std::string("the hole filling failed (") + e.what() + ")");
  }
}

bool vtkShapeSimHoleFiller::FillHoleUnguarded(const std::vector<vtkIdType>& loop,
  double maxArea,
  std::vector<double>& newPoints,
  std::vector<vtkIdType>& newTriangles,
  double& area)
{
  namespace PMP = CGAL::Polygon_mesh_processing;
  newPoints.clear();
  newTriangles.clear();
  area = 0.0;
  this->Failure.clear();
  if (!this->Mesh || loop.size() < 3)
  {
    return this->Fail("no surface or fewer than 3 boundary edges");
  }
  Surface& s = *this->Mesh;

  // The faces within Rings vertex rings of the loop: the patch is built and
  // faired on this neighbourhood only, so the cost follows the hole's size.
  std::vector<vtkIdType> localFaces;
  std::unordered_set<vtkIdType> isLocal;
  std::unordered_set<vtkIdType> reached;
  std::vector<vtkIdType> frontier(loop.begin(), loop.end());
  for (vtkIdType v : loop)
  {
    reached.insert(v);
  }
  for (int r = 0; r < this->Rings && !frontier.empty(); ++r)
  {
    std::vector<vtkIdType> next;
    for (vtkIdType v : frontier)
    {
      for (vtkIdType f : s.FacesOfVertex[v])
      {
        if (isLocal.insert(f).second)
        {
          localFaces.push_back(f);
          for (vtkIdType w : s.Triangles[f])
          {
            if (reached.insert(w).second)
            {
              next.push_back(w);
            }
          }
        }
      }
    }
    frontier.swap(next);
  }

  // Liepa's triangulation of the loop (minimal dihedral angles, then area);
  // the face outside each boundary edge keeps it from folding over.
  const size_t n = loop.size();
  std::vector<Point> polyline, outside;
  vtkIdType label = 0;
  for (size_t i = 0; i < n; ++i)
  {
    const vtkIdType u = loop[i], v = loop[(i + 1) % n];
    polyline.push_back(s.Points[u]);
    vtkIdType third = -1;
    for (vtkIdType f : s.FacesOfVertex[u])
    {
      const auto& t = s.Triangles[f];
      for (int k = 0; k < 3; ++k)
      {
        if (t[k] == u && t[(k + 1) % 3] == v)
        {
          third = t[(k + 2) % 3];
          label = s.Labels[f];
        }
      }
    }
    if (third < 0)
    {
      return this->Fail("a boundary edge has no face running it");
    }
    outside.push_back(s.Points[third]);
  }
  std::vector<LoopTriangle> fan;
  PMP::triangulate_hole_polyline(polyline, outside, std::back_inserter(fan));
  if (fan.size() + 2 != n)
  {
    return this->Fail("no triangulation of its boundary was found");
  }
  // New faces run each boundary edge against its face: loop[1] -> loop[0].
  bool flip = false;
  for (const LoopTriangle& t : fan)
  {
    for (int k = 0; k < 3; ++k)
    {
      flip = flip || (t.Corner[k] == 0 && t.Corner[(k + 1) % 3] == 1);
    }
  }
  std::vector<std::array<vtkIdType, 3>> faces;
  faces.reserve(localFaces.size() + fan.size());
  for (vtkIdType f : localFaces)
  {
    faces.push_back(s.Triangles[f]);
  }
  for (const LoopTriangle& t : fan)
  {
    faces.push_back(
      { loop[t.Corner[0]], loop[t.Corner[flip ? 2 : 1]], loop[t.Corner[flip ? 1 : 2]] });
  }

  // One local vertex per fan of faces around a point (corners joined across
  // edges two faces run in opposite directions), the new faces included: a
  // point where two sheets touch becomes two manifold vertices, as CGAL's
  // mesh requires, unless the patch joins them.
  const size_t corners = 3 * faces.size();
  std::vector<size_t> parent(corners);
  std::iota(parent.begin(), parent.end(), 0);
  {
    struct Use
    {
      vtkIdType A, B;
      size_t Face;
      int K; // corner of A in the face
      bool Forward;
    };
    std::vector<Use> uses;
    uses.reserve(corners);
    for (size_t lf = 0; lf < faces.size(); ++lf)
    {
      const auto& t = faces[lf];
      for (int k = 0; k < 3; ++k)
      {
        const vtkIdType u = t[k], v = t[(k + 1) % 3];
        uses.push_back(u < v ? Use{ u, v, lf, k, true } : Use{ v, u, lf, (k + 1) % 3, false });
      }
    }
    std::sort(uses.begin(),
      uses.end(),
      [](const Use& x, const Use& y) { return x.A != y.A ? x.A < y.A : x.B < y.B; });
    for (size_t i = 0; i < uses.size();)
    {
      size_t j = i + 1;
      while (j < uses.size() && uses[j].A == uses[i].A && uses[j].B == uses[i].B)
      {
        ++j;
      }
      if (j - i == 2 && uses[i].Forward != uses[i + 1].Forward)
      {
        const Use& x = uses[i];
        const Use& y = uses[i + 1];
        // Corners of B: the other end of the edge in each face.
        const int xb = x.Forward ? (x.K + 1) % 3 : (x.K + 2) % 3;
        const int yb = y.Forward ? (y.K + 1) % 3 : (y.K + 2) % 3;
        parent[FindRoot(parent, 3 * x.Face + x.K)] = FindRoot(parent, 3 * y.Face + y.K);
        parent[FindRoot(parent, 3 * x.Face + xb)] = FindRoot(parent, 3 * y.Face + yb);
      }
      i = j;
    }
  }
  LocalMesh mesh;
  std::vector<vtkIdType> pointOf; // local vertex -> surface point
  std::unordered_map<size_t, Vertex> vertexOfFan;
  std::vector<Face> patch;
  for (size_t lf = 0; lf < faces.size(); ++lf)
  {
    std::array<Vertex, 3> v;
    for (int k = 0; k < 3; ++k)
    {
      const vtkIdType id = faces[lf][k];
      auto [it, inserted] = vertexOfFan.emplace(FindRoot(parent, 3 * lf + k), Vertex());
      if (inserted)
      {
        it->second = mesh.add_vertex(s.Points[id]);
        pointOf.push_back(id);
      }
      v[k] = it->second;
    }
    // Surrounding faces that do not fit a manifold mesh (edges of 3 or more
    // faces, or run twice the same way) are left out; the patch must fit.
    const Face face = mesh.add_face(v[0], v[1], v[2]);
    if (lf >= localFaces.size())
    {
      if (face == LocalMesh::null_face())
      {
        return this->Fail("its triangulation does not fit the surface (an edge it already has, "
                          "or non-manifold edges at the boundary)");
      }
      patch.push_back(face);
    }
  }

  // Refined to the density of the rim, then faired with the surrounding rings
  // fixed (Eigen's sparse LU on the (bi)harmonic system). Where the patch of
  // the asked continuity would cut the surface, lower ones are tried, down to
  // the refined triangulation alone (-1): flatter, but still closing the hole.
  const vtkIdType base = static_cast<vtkIdType>(s.Points.size());
  std::vector<std::array<vtkIdType, 3>> triangles;
  std::vector<Point> points;
  auto pointAt = [&](vtkIdType id) -> const Point&
  { return id < base ? s.Points[id] : points[id - base]; };
  auto attempt = [&](int continuity) -> bool
  {
    LocalMesh work = mesh;
    std::vector<Face> faces = patch, refined;
    std::vector<Vertex> added;
    triangles.clear();
    points.clear();
    area = 0.0;
    const size_t before = work.number_of_vertices();
    PMP::refine(work, faces, std::back_inserter(refined), std::back_inserter(added));
    if (continuity >= 0 && !added.empty() &&
        !PMP::fair(
          work, added, PMP::parameters::fairing_continuity(static_cast<unsigned int>(continuity))))
    {
      return this->Fail("the fairing system could not be solved");
    }
    faces.insert(faces.end(), refined.begin(), refined.end());

    // Back to surface ids: new vertices numbered after the surface's points.
    std::unordered_map<Vertex, vtkIdType> newId;
    for (size_t i = 0; i < added.size(); ++i)
    {
      newId.emplace(added[i], base + static_cast<vtkIdType>(i));
      points.push_back(work.point(added[i]));
    }
    auto idOf = [&](Vertex v) -> vtkIdType
    {
      if (static_cast<size_t>(v) < before)
      {
        return pointOf[v];
      }
      const auto it = newId.find(v);
      return it == newId.end() ? -1 : it->second;
    };
    for (Face f : faces)
    {
      std::array<vtkIdType, 3> t;
      int j = 0;
      for (Vertex v : CGAL::vertices_around_face(work.halfedge(f), work))
      {
        t[j++] = idOf(v);
      }
      if (j != 3 || t[0] < 0 || t[1] < 0 || t[2] < 0 || t[0] == t[1] || t[1] == t[2] ||
          t[2] == t[0])
      {
        return this->Fail("the patch has a degenerate face");
      }
      const Kernel::Triangle_3 geometry(pointAt(t[0]), pointAt(t[1]), pointAt(t[2]));
      if (geometry.is_degenerate())
      {
        return this->Fail("the patch has a degenerate face");
      }
      area += std::sqrt(CGAL::to_double(geometry.squared_area()));
      triangles.push_back(t);
    }

    if (area > maxArea)
    {
      return this->Fail("the patch would cover most of the component (a sheet's rim, not a hole)");
    }

    // Does the patch cut the surface or itself? Pairs that share a vertex meet
    // there by construction and are not tested.
    std::vector<Box> patchBoxes, surfaceBoxes;
    CGAL::Bbox_3 extent;
    for (size_t i = 0; i < triangles.size(); ++i)
    {
      const auto& t = triangles[i];
      const CGAL::Bbox_3 box = pointAt(t[0]).bbox() + pointAt(t[1]).bbox() + pointAt(t[2]).bbox();
      patchBoxes.emplace_back(box, i);
      extent += box;
    }
    for (size_t f = 0; f < s.Triangles.size(); ++f)
    {
      const auto& t = s.Triangles[f];
      const CGAL::Bbox_3 box =
        s.Points[t[0]].bbox() + s.Points[t[1]].bbox() + s.Points[t[2]].bbox();
      if (s.Labels[f] == label && CGAL::do_overlap(box, extent) && !s.Geometry(t).is_degenerate())
      {
        surfaceBoxes.emplace_back(box, f);
      }
    }
    auto shareVertex = [](const std::array<vtkIdType, 3>& x, const std::array<vtkIdType, 3>& y)
    {
      for (vtkIdType i : x)
      {
        if (std::find(y.begin(), y.end(), i) != y.end())
        {
          return true;
        }
      }
      return false;
    };
    auto geometryOf = [&](const std::array<vtkIdType, 3>& t)
    { return Kernel::Triangle_3(pointAt(t[0]), pointAt(t[1]), pointAt(t[2])); };
    bool cuts = false;
    CGAL::box_intersection_d(patchBoxes.begin(),
      patchBoxes.end(),
      surfaceBoxes.begin(),
      surfaceBoxes.end(),
      [&](const Box& p, const Box& q)
      {
        const auto& t = triangles[p.info()];
        const auto& u = s.Triangles[q.info()];
        if (!cuts && !shareVertex(t, u) && CGAL::do_intersect(geometryOf(t), s.Geometry(u)))
        {
          cuts = true;
        }
      });
    if (cuts)
    {
      return this->Fail("the patch would cut the surface");
    }
    CGAL::box_self_intersection_d(patchBoxes.begin(),
      patchBoxes.end(),
      [&](const Box& p, const Box& q)
      {
        const auto& t = triangles[p.info()];
        const auto& u = triangles[q.info()];
        if (!cuts && !shareVertex(t, u) && CGAL::do_intersect(geometryOf(t), geometryOf(u)))
        {
          cuts = true;
        }
      });
    if (cuts)
    {
      return this->Fail("the patch would intersect itself");
    }
    return true;
  };

  this->LastContinuity = -2;
  std::string first;
  for (int continuity = this->FairingContinuity; continuity >= -1; --continuity)
  {
    if (attempt(continuity))
    {
      this->LastContinuity = continuity;
      break;
    }
    first = first.empty() ? this->Failure : first;
    if (area > maxArea)
    {
      break; // no flatter patch makes a sheet's rim a hole
    }
  }
  if (this->LastContinuity < -1)
  {
    return this->Fail(first);
  }
  this->Failure.clear();

  // Accepted: into the surface, and out to the caller.
  for (const Point& p : points)
  {
    s.Points.push_back(p);
    s.FacesOfVertex.emplace_back();
    newPoints.insert(newPoints.end(), { p.x(), p.y(), p.z() });
  }
  for (const auto& t : triangles)
  {
    s.AddTriangle(t, label);
    newTriangles.insert(newTriangles.end(), t.begin(), t.end());
  }
  return true;
}

void vtkShapeSimHoleFiller::AddPatch(const std::vector<double>& newPoints,
  const std::vector<vtkIdType>& newTriangles,
  vtkIdType label)
{
  if (!this->Mesh)
  {
    return;
  }
  for (size_t i = 0; i + 2 < newPoints.size(); i += 3)
  {
    this->Mesh->Points.emplace_back(newPoints[i], newPoints[i + 1], newPoints[i + 2]);
    this->Mesh->FacesOfVertex.emplace_back();
  }
  for (size_t i = 0; i + 2 < newTriangles.size(); i += 3)
  {
    this->Mesh->AddTriangle({ newTriangles[i], newTriangles[i + 1], newTriangles[i + 2] }, label);
  }
}

void vtkShapeSimHoleFiller::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FairingContinuity: " << this->FairingContinuity << "\n";
  os << indent << "Rings: " << this->Rings << "\n";
  os << indent << "Points: " << (this->Mesh ? this->Mesh->Points.size() : 0) << "\n";
  os << indent << "Triangles: " << (this->Mesh ? this->Mesh->Triangles.size() : 0) << "\n";
}
