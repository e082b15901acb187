#include "vtkShapeSimZBufferDistance.h"

#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimSliceDepthRenderer.h"
#include "vtkShapeSimWindingNumber.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkCommand.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <vector>

vtkStandardNewMacro(vtkShapeSimZBufferDistance);

namespace
{
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since)
{
  return std::chrono::duration<double>(Clock::now() - since).count();
}

struct Point2
{
  double U, V;
};

// The cross-section of the surface with one slice plane.
struct Contour
{
  std::vector<Point2> Points;
  std::vector<std::array<int, 2>> Segments;
};

// What one slice sends to the GPU: triangles with (u, v, distance) corners,
// in coordinates relative to the slice's centre.
struct SliceGeometry
{
  std::vector<float> Corners; // x, y, z per corner, z = -distance
  bool Empty = true;
};

struct TriangleMesh
{
  std::vector<std::array<double, 3>> Points;
  std::vector<std::array<vtkIdType, 3>> Triangles;
};

// Cuts the triangles of `candidates` with the plane x[w] = level. A vertex on
// the plane counts as above it (a symbolic perturbation), so every triangle
// is cut in zero or two edges and contour points shared by two triangles are
// computed once, from the same edge: the segments form closed polygons.
void CutSlice(const TriangleMesh& surface,
  const std::vector<vtkIdType>& candidates,
  int w,
  int u,
  int v,
  double level,
  Contour& contour)
{
  std::unordered_map<unsigned long long, int> pointOfEdge;
  auto edgePoint = [&](vtkIdType a, vtkIdType b)
  {
    if (a > b)
    {
      std::swap(a, b);
    }
    const unsigned long long key =
      (static_cast<unsigned long long>(a) << 32) ^ static_cast<unsigned long long>(b);
    auto found = pointOfEdge.find(key);
    if (found != pointOfEdge.end())
    {
      return found->second;
    }
    const auto& pa = surface.Points[a];
    const auto& pb = surface.Points[b];
    const double fa = pa[w] - level, fb = pb[w] - level;
    const double t = fa / (fa - fb);
    contour.Points.push_back({ pa[u] + t * (pb[u] - pa[u]), pa[v] + t * (pb[v] - pa[v]) });
    const int index = static_cast<int>(contour.Points.size()) - 1;
    pointOfEdge.emplace(key, index);
    return index;
  };
  for (const vtkIdType t : candidates)
  {
    const auto& tri = surface.Triangles[t];
    bool above[3];
    int count = 0;
    for (int k = 0; k < 3; ++k)
    {
      above[k] = surface.Points[tri[k]][w] >= level;
      count += above[k];
    }
    if (count == 0 || count == 3)
    {
      continue;
    }
    // The lone vertex (the one on its own side) and the edges leaving it.
    int lone = 0;
    for (int k = 0; k < 3; ++k)
    {
      if ((count == 1) == above[k])
      {
        lone = k;
      }
    }
    const vtkIdType a = tri[lone], b = tri[(lone + 1) % 3], c = tri[(lone + 2) % 3];
    contour.Segments.push_back({ edgePoint(a, b), edgePoint(a, c) });
  }
}

// Adds the triangle (p, q, r) with distances (dp, dq, dr).
inline void AddTriangle(std::vector<float>& corners,
  const Point2& p,
  double dp,
  const Point2& q,
  double dq,
  const Point2& r,
  double dr)
{
  const float values[9] = { static_cast<float>(p.U),
    static_cast<float>(p.V),
    static_cast<float>(-dp),
    static_cast<float>(q.U),
    static_cast<float>(q.V),
    static_cast<float>(-dq),
    static_cast<float>(r.U),
    static_cast<float>(r.V),
    static_cast<float>(-dr) };
  corners.insert(corners.end(), values, values + 9);
}

// The distance primitives of one contour (paper section 4.2): per segment two
// quadrilaterals rising from 0 on the segment to `reach` at distance `reach`
// on either side, per vertex the part of the cone of slope 1 that the two
// quadrilaterals leave open on the convex side (overlapping them slightly, so
// rounding leaves no crack). Cone rim points lie on the circle of radius
// `reach`, every `step` radians at most: the depth between them overestimates
// the distance by a factor of at most 1/cos(step/2).
void BuildGeometry(const Contour& contour,
  const Point2& centre,
  double reach,
  double step,
  SliceGeometry& geometry)
{
  geometry.Corners.clear();
  geometry.Empty = contour.Segments.empty();
  auto local = [&](const Point2& p) { return Point2{ p.U - centre.U, p.V - centre.V }; };
  const double pi = 3.14159265358979323846;

  std::vector<std::array<int, 2>> neighbours(contour.Points.size(), { -1, -1 });
  std::vector<int> degree(contour.Points.size(), 0);
  for (const auto& s : contour.Segments)
  {
    const Point2 a = local(contour.Points[s[0]]), b = local(contour.Points[s[1]]);
    for (int e = 0; e < 2; ++e)
    {
      const int p = s[e];
      if (degree[p] < 2)
      {
        neighbours[p][degree[p]] = s[1 - e];
      }
      ++degree[p];
    }
    const double du = b.U - a.U, dv = b.V - a.V, length = std::hypot(du, dv);
    if (!(length > 0.0))
    {
      continue;
    }
    const double nu = -dv / length * reach, nv = du / length * reach;
    for (const double side : { 1.0, -1.0 })
    {
      const Point2 a2{ a.U + side * nu, a.V + side * nv }, b2{ b.U + side * nu, b.V + side * nv };
      AddTriangle(geometry.Corners, a, 0.0, b, 0.0, b2, reach);
      AddTriangle(geometry.Corners, a, 0.0, b2, reach, a2, reach);
    }
  }

  for (size_t p = 0; p < contour.Points.size(); ++p)
  {
    const Point2 apex = local(contour.Points[p]);
    double start = 0.0, sweep = 2.0 * pi; // a full cone unless the sector is known
    if (degree[p] == 2)
    {
      const Point2 q1 = local(contour.Points[neighbours[p][0]]);
      const Point2 q2 = local(contour.Points[neighbours[p][1]]);
      // Directions along the contour through the apex: q1 -> apex -> q2.
      const double e1u = apex.U - q1.U, e1v = apex.V - q1.V;
      const double e2u = q2.U - apex.U, e2v = q2.V - apex.V;
      const double l1 = std::hypot(e1u, e1v), l2 = std::hypot(e2u, e2v);
      if (l1 > 0.0 && l2 > 0.0)
      {
        const double cross = e1u * e2v - e1v * e2u, dot = e1u * e2u + e1v * e2v;
        const double turn = std::atan2(cross, dot); // signed turning angle
        if (std::abs(turn) < pi - 1e-9)
        {
          // Convex side: right of the contour for a left turn, left for a
          // right turn; the sector runs from one segment normal to the other.
          const double side = turn > 0.0 ? -1.0 : 1.0;
          start = std::atan2(e1v, e1u) + side * 0.5 * pi;
          sweep = turn;
        }
      }
    }
    const double overlap = 0.25 * step;
    const double from = start - (sweep >= 0 ? overlap : -overlap);
    const double total = sweep + (sweep >= 0 ? 2 * overlap : -2 * overlap);
    const int pieces = std::max(1, static_cast<int>(std::ceil(std::abs(total) / step)));
    Point2 previous{ apex.U + reach * std::cos(from), apex.V + reach * std::sin(from) };
    for (int i = 1; i <= pieces; ++i)
    {
      const double angle = from + total * i / pieces;
      const Point2 rim{ apex.U + reach * std::cos(angle), apex.V + reach * std::sin(angle) };
      AddTriangle(geometry.Corners, apex, 0.0, previous, reach, rim, reach);
      previous = rim;
    }
  }
}

// Inside (true) or outside of every pixel of a slice: parity of the contour
// crossings left of the pixel centre along its row (half-open in v, so a
// crossing through a contour vertex counts once).
void SignSlice(const Contour& contour,
  int nu,
  int nv,
  double ou,
  double ov,
  double h,
  std::vector<uint8_t>& inside)
{
  inside.assign(static_cast<size_t>(nu) * nv, 0);
  std::vector<std::pair<int, double>> crossings;
  for (const auto& s : contour.Segments)
  {
    const Point2& a = contour.Points[s[0]];
    const Point2& b = contour.Points[s[1]];
    const double lo = std::min(a.V, b.V), hi = std::max(a.V, b.V);
    const int j0 = std::max(0, static_cast<int>(std::ceil((lo - ov) / h)) - 1);
    const int j1 = std::min(nv - 1, static_cast<int>(std::floor((hi - ov) / h)) + 1);
    for (int j = j0; j <= j1; ++j)
    {
      const double y = ov + j * h;
      if ((a.V >= y) != (b.V >= y))
      {
        crossings.emplace_back(j, a.U + (y - a.V) * (b.U - a.U) / (b.V - a.V));
      }
    }
  }
  std::sort(crossings.begin(), crossings.end());
  size_t c = 0;
  for (int j = 0; j < nv && c < crossings.size(); ++j)
  {
    bool in = false;
    int i = 0;
    while (c < crossings.size() && crossings[c].first == j)
    {
      const double x = crossings[c].second;
      // Pixels left of this crossing keep the parity so far.
      const int end = std::min(nu, std::max(0, static_cast<int>(std::ceil((x - ou) / h))));
      for (; i < end; ++i)
      {
        inside[static_cast<size_t>(j) * nu + i] = in;
      }
      in = !in;
      ++c;
    }
    for (; i < nu; ++i)
    {
      inside[static_cast<size_t>(j) * nu + i] = in;
    }
  }
}

// One pair of neighbouring voxels in a sweep (paper, Fig. 5): propagate with
// D3D = d_xy + |dz| within one sign; across a sign change replace a and -b
// by min(a, a/(a+b)*s) and -min(b, b/(a+b)*s). Zero counts as outside.
// A slice that misses the shape has no contour and so no 2D distance: its
// voxels start at +infinity. Where such a voxel meets an inside one at 2D
// distance b, the slices do not say where between them the surface lies;
// the inside voxel is within b of the surface, so the crossing is put at
// min(b, s/2) from it, which is the rule applied with a = max(b, s - b)
// (a = infinity would put the surface on the inside voxel).
inline void Propagate(float& from, float& to, float s)
{
  const bool fromOutside = from >= 0.0f, toOutside = to >= 0.0f;
  if (fromOutside == toOutside)
  {
    to = toOutside ? std::min(to, from + s) : -std::min(-to, -from + s);
    return;
  }
  float b = fromOutside ? -to : -from;
  float a = fromOutside ? from : to;
  if (std::isinf(a) && std::isinf(b))
  {
    a = b = 0.5f * s; // neither slice met the surface (only with winding-number signs)
  }
  else if (std::isinf(a))
  {
    a = std::max(b, s - b);
  }
  else if (std::isinf(b))
  {
    // An inside voxel of a slice that met no triangle: possible only with
    // winding-number signs, where {w > 1/2} spans a hole beyond its rim.
    b = std::max(a, s - a);
  }
  const float sum = a + b;
  const float na = sum > 0.0f ? std::min(a, a / sum * s) : a;
  const float nb = sum > 0.0f ? std::min(b, b / sum * s) : b;
  if (fromOutside)
  {
    from = na;
    to = -nb;
  }
  else
  {
    from = -nb;
    to = na;
  }
}

// Where the surface crosses each grid column (the lines along the slice axis
// w through the pixel centres), in voxel units along w from the origin:
// column p = i + nu * j gets crossings[offsets[p] .. offsets[p + 1]), sorted.
// A column through a shared edge or vertex is counted once: each triangle's
// projection is oriented counter-clockwise and its edges own the points on
// them by the top-left rule of rasterisation, with each edge function
// evaluated from its lower-numbered vertex so both triangles of an edge
// compute the same value.
void CrossColumns(const TriangleMesh& surface,
  int w,
  int u,
  int v,
  int nu,
  int nv,
  const double origin[3],
  double h,
  std::vector<vtkIdType>& offsets,
  std::vector<double>& crossings)
{
  std::vector<std::pair<vtkIdType, double>> hits;
  for (const auto& tri : surface.Triangles)
  {
    vtkIdType id[3] = { tri[0], tri[1], tri[2] };
    double pu[3], pv[3], pw[3];
    auto load = [&]()
    {
      for (int k = 0; k < 3; ++k)
      {
        const auto& x = surface.Points[id[k]];
        pu[k] = (x[u] - origin[u]) / h;
        pv[k] = (x[v] - origin[v]) / h;
        pw[k] = (x[w] - origin[w]) / h;
      }
    };
    load();
    const double area = (pu[1] - pu[0]) * (pv[2] - pv[0]) - (pu[2] - pu[0]) * (pv[1] - pv[0]);
    if (!(std::abs(area) > 0.0))
    {
      continue; // parallel to the columns: its neighbours account for it
    }
    if (area < 0.0)
    {
      std::swap(id[1], id[2]);
      load();
    }
    const int i0 = std::max(0, static_cast<int>(std::ceil(std::min({ pu[0], pu[1], pu[2] }))));
    const int i1 =
      std::min(nu - 1, static_cast<int>(std::floor(std::max({ pu[0], pu[1], pu[2] }))));
    const int j0 = std::max(0, static_cast<int>(std::ceil(std::min({ pv[0], pv[1], pv[2] }))));
    const int j1 =
      std::min(nv - 1, static_cast<int>(std::floor(std::max({ pv[0], pv[1], pv[2] }))));
    for (int j = j0; j <= j1; ++j)
    {
      for (int i = i0; i <= i1; ++i)
      {
        double e[3];
        bool inside = true;
        for (int k = 0; k < 3 && inside; ++k)
        {
          int a = k, b = (k + 1) % 3; // directed edge a -> b, interior on its left
          const bool flip = id[a] > id[b];
          const int lo = flip ? b : a, hi = flip ? a : b;
          double f = (pu[hi] - pu[lo]) * (j - pv[lo]) - (pv[hi] - pv[lo]) * (i - pu[lo]);
          if (flip)
          {
            f = -f;
          }
          const double du = pu[b] - pu[a], dv = pv[b] - pv[a];
          const bool owns = dv < 0.0 || (dv == 0.0 && du > 0.0);
          inside = f > 0.0 || (f == 0.0 && owns);
          e[(k + 2) % 3] = f; // weight of the vertex opposite the edge
        }
        if (inside)
        {
          const double sum = e[0] + e[1] + e[2];
          const double z = sum != 0.0 ? (e[0] * pw[0] + e[1] * pw[1] + e[2] * pw[2]) / sum
                                      : (pw[0] + pw[1] + pw[2]) / 3.0;
          hits.emplace_back(static_cast<vtkIdType>(j) * nu + i, z);
        }
      }
    }
  }
  std::sort(hits.begin(), hits.end());
  const vtkIdType columns = static_cast<vtkIdType>(nu) * nv;
  offsets.assign(columns + 1, 0);
  crossings.resize(hits.size());
  for (size_t k = 0; k < hits.size(); ++k)
  {
    ++offsets[hits[k].first + 1];
    crossings[k] = hits[k].second;
  }
  for (vtkIdType p = 0; p < columns; ++p)
  {
    offsets[p + 1] += offsets[p];
  }
}

// In one slice, finds for every pixel p the pixel q marked in `source` that
// bounds its distance best through q's bound base[q] (the distance to a
// crossing of q's column, a point of the surface): D3D: base[q] + |p - q|,
// Euclidean: sqrt(base[q]^2 + |p - q|^2) (base[q] is then a distance along
// the column). `best` starts as base (the pixel's own value) and ends as the
// bound found; nearest[p] is q, or -1 where no source did better. The
// nearest source is carried across the slice by two raster passes over the
// 8-neighbourhood (vector propagation as in Danielsson's Euclidean distance
// mapping): it can miss the optimal source by a little, but every value it
// gives is a distance to a point of the surface, so it never underestimates.
void SpreadInSlice(int nu,
  int nv,
  double h,
  bool euclidean,
  const std::vector<float>& base,
  const std::vector<uint8_t>& source,
  std::vector<vtkIdType>& nearest,
  std::vector<float>& best)
{
  const vtkIdType n = static_cast<vtkIdType>(nu) * nv;
  best = base;
  nearest.assign(n, -1);
  for (vtkIdType p = 0; p < n; ++p)
  {
    if (source[p])
    {
      nearest[p] = p;
    }
  }
  auto offer = [&](int i, int j, int ni, int nj)
  {
    if (ni < 0 || nj < 0 || ni >= nu || nj >= nv)
    {
      return;
    }
    const vtkIdType q = nearest[static_cast<vtkIdType>(nj) * nu + ni];
    if (q < 0)
    {
      return;
    }
    const vtkIdType p = static_cast<vtkIdType>(j) * nu + i;
    const double di = i - q % nu, dj = j - q / nu, r2 = h * h * (di * di + dj * dj);
    const double bq = base[q];
    const float candidate =
      static_cast<float>(euclidean ? std::sqrt(bq * bq + r2) : bq + std::sqrt(r2));
    if (candidate < best[p])
    {
      best[p] = candidate;
      nearest[p] = q;
    }
  };
  for (int j = 0; j < nv; ++j)
  {
    for (int i = 0; i < nu; ++i)
    {
      offer(i, j, i - 1, j);
      offer(i, j, i - 1, j - 1);
      offer(i, j, i, j - 1);
      offer(i, j, i + 1, j - 1);
    }
    for (int i = nu - 1; i >= 0; --i)
    {
      offer(i, j, i + 1, j);
    }
  }
  for (int j = nv - 1; j >= 0; --j)
  {
    for (int i = nu - 1; i >= 0; --i)
    {
      offer(i, j, i + 1, j);
      offer(i, j, i + 1, j + 1);
      offer(i, j, i, j + 1);
      offer(i, j, i - 1, j + 1);
    }
    for (int i = 0; i < nu; ++i)
    {
      offer(i, j, i - 1, j);
    }
  }
  for (vtkIdType p = 0; p < n; ++p)
  {
    if (nearest[p] == p || !(best[p] < base[p]))
    {
      nearest[p] = -1;
    }
  }
}

// Lower envelope of the parabolas f[q] + (x - x[q])^2 (x strictly
// increasing), evaluated at the sorted points at[] into out[]
// (Felzenszwalb & Huttenlocher, Distance transforms of sampled functions,
// Theory of Computing 8, 2012). Scratch vectors are the caller's.
void LowerEnvelope(const std::vector<double>& x,
  const std::vector<double>& f,
  const double* at,
  int count,
  double* out,
  std::vector<int>& vertex,
  std::vector<double>& boundary)
{
  const int n = static_cast<int>(x.size());
  vertex.resize(n);
  boundary.resize(n + 1);
  int k = 0;
  vertex[0] = 0;
  boundary[0] = -std::numeric_limits<double>::infinity();
  boundary[1] = std::numeric_limits<double>::infinity();
  auto cut = [&](int q, int r)
  { return ((f[q] + x[q] * x[q]) - (f[r] + x[r] * x[r])) / (2.0 * (x[q] - x[r])); };
  for (int q = 1; q < n; ++q)
  {
    double c = cut(q, vertex[k]);
    while (c <= boundary[k]) // boundary[0] = -inf ends it
    {
      --k;
      c = cut(q, vertex[k]);
    }
    ++k;
    vertex[k] = q;
    boundary[k] = c;
    boundary[k + 1] = std::numeric_limits<double>::infinity();
  }
  int e = 0;
  for (int t = 0; t < count; ++t)
  {
    while (boundary[e + 1] < at[t])
    {
      ++e;
    }
    const double d = at[t] - x[vertex[e]];
    out[t] = f[vertex[e]] + d * d;
  }
}
}

vtkShapeSimZBufferDistance::vtkShapeSimZBufferDistance() = default;
vtkShapeSimZBufferDistance::~vtkShapeSimZBufferDistance() = default;

void vtkShapeSimZBufferDistance::SetSurface(vtkPolyData* surface)
{
  this->Surface = surface;
  this->Modified();
}

bool vtkShapeSimZBufferDistance::Compute(const int dims[3],
  const double origin[3],
  double h,
  float* values)
{
  this->ErrorCode = 0;
  this->NumberOfRenders = 0;
  this->RenderSeconds = 0.0;
  this->SweepSeconds = 0.0;
  this->SignSeconds = 0.0;
  auto fail = [this](unsigned long code, const std::string& message)
  {
    this->ErrorCode = code;
    vtkErrorMacro(<< message);
    return false;
  };
  auto progress = [this](double fraction)
  { this->InvokeEvent(vtkCommand::ProgressEvent, &fraction); };

  TriangleMesh surface;
  if (!this->Surface || !this->Surface->GetPoints() || !this->Surface->GetPolys())
  {
    return fail(vtkShapeSimErrorCode::BadInput, "the surface has no triangles");
  }
  surface.Points.resize(this->Surface->GetNumberOfPoints());
  for (vtkIdType i = 0; i < this->Surface->GetNumberOfPoints(); ++i)
  {
    this->Surface->GetPoint(i, surface.Points[i].data());
  }
  {
    auto cells = vtk::TakeSmartPointer(this->Surface->GetPolys()->NewIterator());
    for (cells->GoToFirstCell(); !cells->IsDoneWithTraversal(); cells->GoToNextCell())
    {
      vtkIdType n;
      const vtkIdType* ids;
      cells->GetCurrentCell(n, ids);
      if (n == 3)
      {
        surface.Triangles.push_back({ ids[0], ids[1], ids[2] });
      }
    }
  }
  if (surface.Triangles.empty())
  {
    return fail(vtkShapeSimErrorCode::BadInput, "the surface has no triangles");
  }
  // The rendering lives in an optional module (vtkShapeSimSliceDepthRenderer):
  // without it, say so before any work.
  if (!vtkShapeSimSliceDepthRenderer::HasImplementation())
  {
    return fail(vtkShapeSimErrorCode::NoGraphicsContext,
      vtkShapeSimSliceDepthRenderer::GetMissingImplementationMessage());
  }
  vtkSmartPointer<vtkShapeSimSliceDepthRenderer> renderer =
    vtk::TakeSmartPointer(vtkShapeSimSliceDepthRenderer::New());
  if (!renderer)
  {
    return fail(vtkShapeSimErrorCode::NoGraphicsContext,
      vtkShapeSimSliceDepthRenderer::GetMissingImplementationMessage());
  }
  // The renderer's errors become this object's (fail), with its code.
  vtkNew<vtkShapeSimErrorObserver> rendererErrors;
  rendererErrors->ObserveErrorsOf(renderer);
  renderer->SetRenderBackend(this->RenderBackend.c_str());

  // With SignByWindingNumber every grid point's side, as the exact backend
  // decides it (same triangles, same grid, same occupancy).
  std::vector<unsigned char> occupancy;
  if (this->SignByWindingNumber)
  {
    const auto signStart = Clock::now();
    std::vector<double> coordinates(3 * surface.Points.size());
    for (size_t i = 0; i < surface.Points.size(); ++i)
    {
      std::copy_n(surface.Points[i].data(), 3, coordinates.data() + 3 * i);
    }
    std::vector<int64_t> corners(3 * surface.Triangles.size());
    for (size_t t = 0; t < surface.Triangles.size(); ++t)
    {
      for (int k = 0; k < 3; ++k)
      {
        corners[3 * t + k] = static_cast<int64_t>(surface.Triangles[t][k]);
      }
    }
    vtkNew<vtkShapeSimWindingNumber> winding;
    if (!winding->SetTriangles(static_cast<int64_t>(surface.Points.size()),
          coordinates.data(),
          static_cast<int64_t>(surface.Triangles.size()),
          corners.data()))
    {
      return fail(vtkShapeSimErrorCode::BadInput, "the surface has no triangles");
    }
    occupancy.resize(static_cast<size_t>(dims[0]) * dims[1] * dims[2]);
    winding->ComputeOccupancy(dims, origin, h, occupancy.data());
    this->SignSeconds = Seconds(signStart);
  }
  const bool byWinding = this->SignByWindingNumber;

  // Slices along the shortest axis: the fewest renders.
  int w = 0;
  for (int a = 1; a < 3; ++a)
  {
    if (dims[a] < dims[w])
    {
      w = a;
    }
  }
  const int u = (w + 1) % 3, v = (w + 2) % 3;
  this->SliceAxis = w;
  const int nu = dims[u], nv = dims[v], nw = dims[w];
  const vtkIdType stride[3] = { 1, dims[0], static_cast<vtkIdType>(dims[0]) * dims[1] };

  // Depth range: the slice's diagonal bounds every in-slice distance.
  const double reach = h * (std::hypot(nu - 1, nv - 1) + 1.0);
  const double reachVoxels = reach / h;
  const double step = std::min(0.39, std::sqrt(8.0 * 0.01 / reachVoxels));
  const double nearPlane = 0.5, farPlane = 1.0 + reach;

  // Tiles: slices side by side in one window, one renderer each.
  const int across = std::max(1, this->MaximumWindowSize / nu);
  const int down = std::max(1, this->MaximumWindowSize / nv);
  int perRender = across * down;
  if (this->SlicesPerRender > 0)
  {
    perRender = std::min(perRender, this->SlicesPerRender);
  }
  perRender = std::max(1, std::min(perRender, nw));
  const int columns = std::min(across, perRender);
  const int rows = (perRender + columns - 1) / columns;
  this->SlicesPerRenderUsed = perRender;

  if (!renderer->Start(perRender, columns, nu, nv, 0.5 * nv * h, nearPlane, farPlane))
  {
    return fail(
      renderer->GetErrorCode() ? renderer->GetErrorCode() : vtkShapeSimErrorCode::NoGraphicsContext,
      rendererErrors->GetFirstError());
  }
  this->BackendUsed = renderer->GetBackendUsed();
  const int width = columns * nu, height = rows * nv;

  // Triangles by the slices they may cut (one slice of slack each side).
  std::vector<std::vector<vtkIdType>> buckets(nw);
  for (vtkIdType t = 0; t < static_cast<vtkIdType>(surface.Triangles.size()); ++t)
  {
    double lo = surface.Points[surface.Triangles[t][0]][w], hi = lo;
    for (int k = 1; k < 3; ++k)
    {
      lo = std::min(lo, surface.Points[surface.Triangles[t][k]][w]);
      hi = std::max(hi, surface.Points[surface.Triangles[t][k]][w]);
    }
    const int k0 = std::max(0, static_cast<int>(std::floor((lo - origin[w]) / h)) - 1);
    const int k1 = std::min(nw - 1, static_cast<int>(std::ceil((hi - origin[w]) / h)) + 1);
    for (int k = k0; k <= k1; ++k)
    {
      buckets[k].push_back(t);
    }
  }

  const Point2 centre{ origin[u] + 0.5 * (nu - 1) * h, origin[v] + 0.5 * (nv - 1) * h };
  std::vector<Contour> contours(perRender);
  std::vector<SliceGeometry> geometry(perRender);
  std::vector<std::vector<uint8_t>> insides(perRender);
  std::vector<float> depth(static_cast<size_t>(width) * height);
  const auto renderStart = Clock::now();
  for (int first = 0; first < nw; first += perRender)
  {
    const int count = std::min(perRender, nw - first);
    vtkSMPTools::For(0,
      count,
      [&](int begin, int end)
      {
        for (int t = begin; t < end; ++t)
        {
          const int k = first + t;
          contours[t] = Contour();
          CutSlice(surface, buckets[k], w, u, v, origin[w] + k * h, contours[t]);
          BuildGeometry(contours[t], centre, reach, step, geometry[t]);
          if (!byWinding)
          {
            SignSlice(contours[t], nu, nv, origin[u], origin[v], h, insides[t]);
          }
        }
      });
    bool anything = false;
    for (int t = 0; t < perRender; ++t)
    {
      const std::vector<float>& corners = geometry[t].Corners;
      const vtkIdType n = t < count ? static_cast<vtkIdType>(corners.size() / 3) : 0;
      renderer->SetTileTriangles(t, n, corners.data());
      anything = anything || n > 0;
    }
    if (anything)
    {
      if (!renderer->RenderDepth(depth.data()))
      {
        renderer->Finish();
        return fail(renderer->GetErrorCode() ? renderer->GetErrorCode()
                                             : vtkShapeSimErrorCode::NoGraphicsContext,
          rendererErrors->GetFirstError());
      }
      ++this->NumberOfRenders;
    }
    // Depth back to distance, signed by inside/outside.
    vtkSMPTools::For(0,
      count,
      [&](int begin, int end)
      {
        for (int t = begin; t < end; ++t)
        {
          const int k = first + t;
          const int column = t % columns, row = t / columns;
          for (int j = 0; j < nv; ++j)
          {
            vtkIdType index = k * stride[w] + j * stride[v];
            const size_t pixel = static_cast<size_t>(row * nv + j) * width + column * nu;
            for (int i = 0; i < nu; ++i, index += stride[u])
            {
              const double d =
                geometry[t].Empty
                  ? std::numeric_limits<double>::infinity()
                  : std::max(0.0, depth[pixel + i] * (farPlane - nearPlane) - (1.0 - nearPlane));
              const bool inside = byWinding ? occupancy[static_cast<size_t>(index)] != 0
                                            : insides[t][static_cast<size_t>(j) * nu + i] != 0;
              values[index] = static_cast<float>(inside ? -d : d);
            }
          }
        }
      });
    progress(0.9 * (first + count) / nw);
  }
  this->RenderSeconds = Seconds(renderStart);
  renderer->Finish();

  // Where the surface crosses each column, from the mesh.
  const auto sweepStart = Clock::now();
  std::vector<vtkIdType> offsets;
  std::vector<double> crossings;
  CrossColumns(surface, w, u, v, nu, nv, origin, h, offsets, crossings);
  const vtkIdType pixels = static_cast<vtkIdType>(nu) * nv;
  auto columnBase = [&](vtkIdType p) { return (p % nu) * stride[u] + (p / nu) * stride[v]; };

  // Every voxel's nearest crossing along its column (voxel units along w;
  // NaN where the column has none or it is farther than the slice's value).
  const bool euclidean = this->Propagation == Euclidean;
  const float none = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> crossingAt(static_cast<size_t>(pixels) * nw, none);
  vtkSMPTools::For(0,
    pixels,
    [&](vtkIdType begin, vtkIdType end)
    {
      for (vtkIdType p = begin; p < end; ++p)
      {
        const vtkIdType first = offsets[p], last = offsets[p + 1];
        const vtkIdType base = columnBase(p);
        for (vtkIdType c = first, k = 0; first < last && k < nw; ++k)
        {
          while (c + 1 < last && crossings[c + 1] <= k)
          {
            ++c;
          }
          double at = crossings[c];
          if (c + 1 < last && std::abs(crossings[c + 1] - k) < std::abs(at - k))
          {
            at = crossings[c + 1];
          }
          if (std::abs(at - k) * h < std::abs(values[base + k * stride[w]]))
          {
            crossingAt[p + k * pixels] = static_cast<float>(at);
          }
        }
      }
    });

  // Within each slice a voxel bounded by its column's crossing bounds its
  // neighbours too (SpreadInSlice). Without this, a voxel beside a face that
  // lies between two slices (next to an edge of a box) would reach the face
  // only through the slice before it, one slice gap too far. D3D: the bound
  // goes into the voxel's value; Euclidean: the source's crossing becomes a
  // site of the voxel's column (height of the crossing, squared in-slice
  // distance), so the envelope below measures the true 3D distance to it.
  std::vector<float> siteAt, siteValue;
  if (euclidean)
  {
    siteAt.assign(static_cast<size_t>(pixels) * nw, none);
    siteValue.assign(static_cast<size_t>(pixels) * nw, none);
  }
  vtkSMPTools::For(0,
    nw,
    [&](int begin, int end)
    {
      std::vector<float> base(pixels), best;
      std::vector<uint8_t> source(pixels);
      std::vector<vtkIdType> nearest;
      for (int k = begin; k < end; ++k)
      {
        bool any = false;
        for (vtkIdType p = 0; p < pixels; ++p)
        {
          const float at = crossingAt[p + k * pixels];
          const float own = std::abs(values[columnBase(p) + k * stride[w]]);
          source[p] = !std::isnan(at);
          base[p] = source[p] ? static_cast<float>(std::abs(at - k) * h) : own;
          any = any || source[p];
        }
        if (!any)
        {
          continue;
        }
        SpreadInSlice(nu, nv, h, euclidean, base, source, nearest, best);
        for (vtkIdType p = 0; p < pixels; ++p)
        {
          float& value = values[columnBase(p) + k * stride[w]];
          if (!euclidean)
          {
            if (best[p] < std::abs(value))
            {
              value = value < 0.0f ? -best[p] : best[p];
            }
          }
          else if (nearest[p] >= 0)
          {
            const vtkIdType q = nearest[p];
            const double di = p % nu - q % nu, dj = p / nu - q / nu;
            siteAt[p + k * pixels] = crossingAt[q + k * pixels];
            siteValue[p + k * pixels] = static_cast<float>(di * di + dj * dj);
          }
        }
      }
    });

  if (euclidean)
  {
    // Per column the lower envelope of the parabolas of its sites: the
    // slices (height k, d_k^2), its crossings (height z_c, 0) and the
    // neighbours' crossings found above; the voxel's distance is the
    // envelope's root at its height, its sign its slice's (voxel units).
    vtkSMPTools::For(0,
      pixels,
      [&](vtkIdType begin, vtkIdType end)
      {
        std::vector<std::pair<double, double>> sites;
        std::vector<double> x, f, at(nw), out(nw), boundary;
        std::vector<int> vertex;
        for (int k = 0; k < nw; ++k)
        {
          at[k] = k;
        }
        for (vtkIdType p = begin; p < end; ++p)
        {
          const vtkIdType base = columnBase(p);
          sites.clear();
          for (vtkIdType c = offsets[p]; c < offsets[p + 1]; ++c)
          {
            sites.emplace_back(crossings[c], 0.0);
          }
          for (int k = 0; k < nw; ++k)
          {
            const float value = values[base + k * stride[w]];
            if (!std::isinf(value))
            {
              sites.emplace_back(k, static_cast<double>(value) * value / (h * h));
            }
            const float neighbour = siteAt[p + k * pixels];
            if (!std::isnan(neighbour))
            {
              sites.emplace_back(neighbour, siteValue[p + k * pixels]);
            }
          }
          if (sites.empty())
          {
            continue; // no slice meets the shape: stays +inf
          }
          std::sort(sites.begin(), sites.end());
          x.clear();
          f.clear();
          for (const auto& [position, value] : sites)
          {
            if (x.empty() || position > x.back())
            {
              x.push_back(position);
              f.push_back(value);
            } // equal heights: the first, lowest value is kept
          }
          LowerEnvelope(x, f, at.data(), nw, out.data(), vertex, boundary);
          for (int k = 0; k < nw; ++k)
          {
            float& value = values[base + k * stride[w]];
            const float d = static_cast<float>(std::sqrt(out[k]) * h);
            value = value < 0.0f ? -d : d;
          }
        }
      });
  }
  else
  {
    // The two sweeps across the slices. Where a face lies between two slices
    // the crossings have put it where it is, so the sign-change rule finds
    // a + b <= s and changes nothing there; it still acts where the slices'
    // signs change without a crossing between them.
    const float s = static_cast<float>(h);
    auto sweep = [&](int from, int to)
    {
      vtkSMPTools::For(0,
        pixels,
        [&](vtkIdType begin, vtkIdType end)
        {
          for (vtkIdType p = begin; p < end; ++p)
          {
            const vtkIdType base = columnBase(p);
            Propagate(values[base + from * stride[w]], values[base + to * stride[w]], s);
          }
        });
    };
    for (int k = 1; k < nw; ++k)
    {
      sweep(k - 1, k);
    }
    for (int k = nw - 2; k >= 0; --k)
    {
      sweep(k + 1, k);
    }
  }
  this->SweepSeconds = Seconds(sweepStart);
  progress(1.0);
  return true;
}

void vtkShapeSimZBufferDistance::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "RenderBackend: " << this->RenderBackend << "\n";
  os << indent << "SlicesPerRender: " << this->SlicesPerRender << "\n";
  os << indent << "MaximumWindowSize: " << this->MaximumWindowSize << "\n";
  os << indent << "Propagation: " << (this->Propagation == Euclidean ? "Euclidean" : "PaperD3D")
     << "\n";
  os << indent << "SignByWindingNumber: " << this->SignByWindingNumber << "\n";
  os << indent << "BackendUsed: " << this->BackendUsed << "\n";
  os << indent << "SliceAxis: " << this->SliceAxis << "\n";
  os << indent << "NumberOfRenders: " << this->NumberOfRenders << "\n";
  os << indent << "RenderSeconds: " << this->RenderSeconds << "\n";
  os << indent << "SweepSeconds: " << this->SweepSeconds << "\n";
  os << indent << "SignSeconds: " << this->SignSeconds << "\n";
}
