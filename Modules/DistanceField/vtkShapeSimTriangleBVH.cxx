#include "vtkShapeSimTriangleBVH.h"

#include <algorithm>
#include <cmath>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace
{
using Vec3 = vtkShapeSimTriangleBVH::Vec3;

inline double Dot(const double* a, const double* b)
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

inline double SegmentDistance2(const double* p, const double* a, const double* b, double* x)
{
  const double ab[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
  const double ap[3] = { p[0] - a[0], p[1] - a[1], p[2] - a[2] };
  const double len2 = Dot(ab, ab);
  const double t = len2 > 0.0 ? std::min(1.0, std::max(0.0, Dot(ap, ab) / len2)) : 0.0;
  double d2 = 0.0;
  for (int k = 0; k < 3; ++k)
  {
    x[k] = a[k] + t * ab[k];
    d2 += (p[k] - x[k]) * (p[k] - x[k]);
  }
  return d2;
}

// Ericson, Real-Time Collision Detection, 5.1.5: the closest point of a
// triangle by Voronoi regions; exact up to rounding, no iteration.
inline double PointTriangleDistance2(const double* p,
  const double* a,
  const double* b,
  const double* c,
  double* closest)
{
  const double ab[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
  const double ac[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
  const double ap[3] = { p[0] - a[0], p[1] - a[1], p[2] - a[2] };
  double q[3];
  auto finish = [&](const double* x)
  {
    const double d[3] = { p[0] - x[0], p[1] - x[1], p[2] - x[2] };
    if (closest)
    {
      closest[0] = x[0];
      closest[1] = x[1];
      closest[2] = x[2];
    }
    return Dot(d, d);
  };
  const double d1 = Dot(ab, ap), d2 = Dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0)
  {
    return finish(a);
  }
  const double bp[3] = { p[0] - b[0], p[1] - b[1], p[2] - b[2] };
  const double d3 = Dot(ab, bp), d4 = Dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3)
  {
    return finish(b);
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0)
  {
    const double v = d1 - d3 > 0.0 ? d1 / (d1 - d3) : 0.0;
    q[0] = a[0] + v * ab[0];
    q[1] = a[1] + v * ab[1];
    q[2] = a[2] + v * ab[2];
    return finish(q);
  }
  const double cp[3] = { p[0] - c[0], p[1] - c[1], p[2] - c[2] };
  const double d5 = Dot(ab, cp), d6 = Dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6)
  {
    return finish(c);
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0)
  {
    const double w = d2 - d6 > 0.0 ? d2 / (d2 - d6) : 0.0;
    q[0] = a[0] + w * ac[0];
    q[1] = a[1] + w * ac[1];
    q[2] = a[2] + w * ac[2];
    return finish(q);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
  {
    const double edge = (d4 - d3) + (d5 - d6);
    const double w = edge > 0.0 ? (d4 - d3) / edge : 0.0;
    q[0] = b[0] + w * (c[0] - b[0]);
    q[1] = b[1] + w * (c[1] - b[1]);
    q[2] = b[2] + w * (c[2] - b[2]);
    return finish(q);
  }
  // Inside: barycentric weights from cross products with the normal, not from
  // va, vb, vc, whose products of dot products cancel badly for points far
  // away or thin triangles. A sliver (sine of its angle at a below 1e-6) is
  // its edges, as is a zero-area triangle that fell through the tests above.
  const double n[3] = {
    ab[1] * ac[2] - ab[2] * ac[1], ab[2] * ac[0] - ab[0] * ac[2], ab[0] * ac[1] - ab[1] * ac[0]
  };
  const double nn = Dot(n, n);
  if (!(nn > 1e-12 * Dot(ab, ab) * Dot(ac, ac)))
  {
    // The nearest of the three edges.
    double x[3], best = SegmentDistance2(p, a, b, x);
    q[0] = x[0];
    q[1] = x[1];
    q[2] = x[2];
    for (const double* e : { b, c })
    {
      const double d2 = SegmentDistance2(p, e, e == b ? c : a, x);
      if (d2 < best)
      {
        best = d2;
        q[0] = x[0];
        q[1] = x[1];
        q[2] = x[2];
      }
    }
    return finish(q);
  }
  const double apac[3] = {
    ap[1] * ac[2] - ap[2] * ac[1], ap[2] * ac[0] - ap[0] * ac[2], ap[0] * ac[1] - ap[1] * ac[0]
  };
  const double abap[3] = {
    ab[1] * ap[2] - ab[2] * ap[1], ab[2] * ap[0] - ab[0] * ap[2], ab[0] * ap[1] - ab[1] * ap[0]
  };
  const double v = Dot(apac, n) / nn, w = Dot(abap, n) / nn;
  q[0] = a[0] + ab[0] * v + ac[0] * w;
  q[1] = a[1] + ab[1] * v + ac[1] * w;
  q[2] = a[2] + ab[2] * v + ac[2] * w;
  return finish(q);
}

// Float bounds that contain the double value: rounded, then one step out.
inline float Below(double x)
{
  return -vtkShapeSimTriangleBVH::FloatAbove(-static_cast<float>(x));
}

inline float Above(double x)
{
  return vtkShapeSimTriangleBVH::FloatAbove(static_cast<float>(x));
}

inline float Area(const float* lo, const float* hi)
{
  const float d[3] = { hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2] };
  return d[0] * d[1] + d[1] * d[2] + d[2] * d[0];
}

constexpr float kInf = std::numeric_limits<float>::infinity();

// A box grown box by box (lane 3 unused, so one SSE min and max do it).
struct alignas(16) Bounds
{
  float Lo[4] = { kInf, kInf, kInf, kInf };
  float Hi[4] = { -kInf, -kInf, -kInf, -kInf };

  void Add(const float* lo, const float* hi)
  {
#if defined(__SSE2__)
    _mm_store_ps(Lo, _mm_min_ps(_mm_load_ps(Lo), _mm_load_ps(lo)));
    _mm_store_ps(Hi, _mm_max_ps(_mm_load_ps(Hi), _mm_load_ps(hi)));
#else
    for (int a = 0; a < 4; ++a)
    {
      Lo[a] = std::min(Lo[a], lo[a]);
      Hi[a] = std::max(Hi[a], hi[a]);
    }
#endif
  }
  void Add(const Bounds& b)
  {
    this->Add(b.Lo, b.Hi);
  }
};
}

// A triangle during the build: its box relative to Centre, rounded outwards
// (16-byte aligned rows for Bounds::Add), and its index. The build partitions
// these in place, so it reads memory in order.
struct alignas(16) vtkShapeSimTriangleBVH::Primitive
{
  float Lo[4];
  float Hi[4];
  int64_t Id;
};

struct vtkShapeSimTriangleBVH::Range
{
  int64_t Begin;
  int64_t End;
  Bounds Box;
};

void vtkShapeSimTriangleBVH::Build(const std::vector<Vec3>& points,
  const std::vector<std::array<int64_t, 3>>& triangles)
{
  const int64_t n = static_cast<int64_t>(triangles.size());
  this->Points = &points;
  this->Triangles = &triangles;
  this->Nodes.clear();
  this->Leaves.clear();
  double lo[3] = { kInf, kInf, kInf }, hi[3] = { -kInf, -kInf, -kInf };
  for (const auto& tri : triangles)
  {
    for (int k = 0; k < 3; ++k)
    {
      for (int a = 0; a < 3; ++a)
      {
        lo[a] = std::min(lo[a], points[tri[k]][a]);
        hi[a] = std::max(hi[a], points[tri[k]][a]);
      }
    }
  }
  this->Scale = 0.0;
  for (int a = 0; a < 3; ++a)
  {
    this->Centre[a] = n > 0 ? 0.5 * (lo[a] + hi[a]) : 0.0;
    this->Scale = std::max(this->Scale, n > 0 ? 0.5 * (hi[a] - lo[a]) : 0.0);
  }
  std::vector<Primitive> primitives(n);
  Range all{ 0, n, {} };
  for (int64_t t = 0; t < n; ++t)
  {
    Primitive& prim = primitives[t];
    prim.Id = t;
    prim.Lo[3] = prim.Hi[3] = 0.0f;
    const Vec3* v[3] = {
      &points[triangles[t][0]], &points[triangles[t][1]], &points[triangles[t][2]]
    };
    for (int a = 0; a < 3; ++a)
    {
      prim.Lo[a] = Below(std::min({ (*v[0])[a], (*v[1])[a], (*v[2])[a] }) - this->Centre[a]);
      prim.Hi[a] = Above(std::max({ (*v[0])[a], (*v[1])[a], (*v[2])[a] }) - this->Centre[a]);
    }
    all.Box.Add(prim.Lo, prim.Hi);
  }
  this->Primitives = primitives.data();
  this->Leaves.reserve(n / 2 + 1);
  this->Nodes.reserve(n / 4 + 1);
  if (n > 0)
  {
    this->BuildNode(all, 0);
  }
  this->Primitives = nullptr;
  this->Order.resize(n);
  this->Stored.resize(n);
  this->Corners.resize(9 * static_cast<size_t>(n));
  for (int64_t s = 0; s < n; ++s)
  {
    const int64_t t = primitives[s].Id;
    this->Order[s] = t;
    this->Stored[t] = s;
    for (int k = 0; k < 3; ++k)
    {
      std::copy_n(points[triangles[t][k]].data(), 3, &this->Corners[9 * s + 3 * k]);
    }
  }
}

// Splits `range` in two by a binned surface-area heuristic of the triangles'
// box centres along the longest axis of its box (16 bins), or at the median
// of that axis when all centres fall in one bin or the tree is already deep
// (the median halves, so the depth stays logarithmic and within the queries'
// fixed stacks).
void vtkShapeSimTriangleBVH::Split(Range& range, Range& left, Range& right, int depth)
{
  // Binned over the box (not the centres' box, which would cost another
  // bound per bin); the median below catches the case of one bin.
  const Bounds& box = range.Box;
  int axis = 0;
  for (int a = 1; a < 3; ++a)
  {
    if (box.Hi[a] - box.Lo[a] > box.Hi[axis] - box.Lo[axis])
    {
      axis = a;
    }
  }
  const float extent = 2.0f * (box.Hi[axis] - box.Lo[axis]);
  Primitive* prims = this->Primitives;
  if (extent > 0.0f && extent < kInf && depth < 40)
  {
    constexpr int bins = 16;
    Bounds bin[bins];
    int64_t count[bins] = {};
    const float scale = bins / extent, origin = 2.0f * box.Lo[axis];
    auto binOf = [&](const Primitive& p)
    {
      return std::max(
        0, std::min(bins - 1, static_cast<int>(scale * (p.Lo[axis] + p.Hi[axis] - origin))));
    };
    for (int64_t i = range.Begin; i < range.End; ++i)
    {
      const int b = binOf(prims[i]);
      ++count[b];
      bin[b].Add(prims[i].Lo, prims[i].Hi);
    }
    float rightCost[bins];
    Bounds suffix;
    int64_t m = 0;
    for (int b = bins - 1; b > 0; --b)
    {
      m += count[b];
      suffix.Add(bin[b]);
      rightCost[b] = m > 0 ? Area(suffix.Lo, suffix.Hi) * static_cast<float>(m) : 0.0f;
    }
    Bounds prefix;
    m = 0;
    float bestCost = kInf;
    int split = -1;
    for (int b = 1; b < bins; ++b)
    {
      m += count[b - 1];
      prefix.Add(bin[b - 1]);
      if (m == 0 || m == range.End - range.Begin)
      {
        continue;
      }
      const float cost = Area(prefix.Lo, prefix.Hi) * static_cast<float>(m) + rightCost[b];
      if (cost < bestCost)
      {
        bestCost = cost;
        split = b;
      }
    }
    if (split > 0)
    {
      const int64_t mid = std::partition(prims + range.Begin,
                            prims + range.End,
                            [&](const Primitive& p) { return binOf(p) < split; }) -
                          prims;
      left = { range.Begin, mid, {} };
      right = { mid, range.End, {} };
      for (int b = 0; b < bins; ++b)
      {
        (b < split ? left : right).Box.Add(bin[b]);
      }
      return;
    }
  }
  const int64_t mid = range.Begin + (range.End - range.Begin) / 2;
  std::nth_element(prims + range.Begin,
    prims + mid,
    prims + range.End,
    [&](const Primitive& x, const Primitive& y)
    {
      // A strict weak order even for boxes that overflowed single precision
      // (inf - inf is NaN), which std::nth_element needs to stay in bounds.
      const float a = x.Lo[axis] + x.Hi[axis], b = y.Lo[axis] + y.Hi[axis];
      return (a == a ? a : -kInf) < (b == b ? b : -kInf);
    });
  left = { range.Begin, mid, {} };
  right = { mid, range.End, {} };
  for (Range* part : { &left, &right })
  {
    for (int64_t i = part->Begin; i < part->End; ++i)
    {
      part->Box.Add(prims[i].Lo, prims[i].Hi);
    }
  }
}

int32_t vtkShapeSimTriangleBVH::BuildNode(const Range& range, int depth)
{
  // Split the part with the largest box until there are four; parts of at
  // most four triangles become leaves.
  Range parts[4] = { range, range, range, range };
  int count = 1;
  while (count < 4)
  {
    int largest = -1;
    float largestArea = -1.0f;
    for (int c = 0; c < count; ++c)
    {
      const float area = Area(parts[c].Box.Lo, parts[c].Box.Hi);
      if (parts[c].End - parts[c].Begin > 4 && area > largestArea)
      {
        largest = c;
        largestArea = area;
      }
    }
    if (largest < 0)
    {
      break;
    }
    Range left, right;
    this->Split(parts[largest], left, right, depth);
    parts[largest] = left;
    parts[count++] = right;
  }
  // Children in range order, so stored triangles follow the tree.
  std::sort(parts, parts + count, [](const Range& a, const Range& b) { return a.Begin < b.Begin; });
  const int32_t index = static_cast<int32_t>(this->Nodes.size());
  this->Nodes.emplace_back();
  int32_t child[4] = { 0, 0, 0, 0 };
  for (int c = 0; c < count; ++c)
  {
    if (parts[c].End - parts[c].Begin <= 4)
    {
      child[c] = static_cast<int32_t>(-1 - static_cast<int64_t>(this->Leaves.size()));
      this->Leaves.emplace_back();
      this->FillLeaf(this->Leaves.back(), parts[c]);
    }
    else
    {
      child[c] = this->BuildNode(parts[c], depth + 1);
    }
  }
  // Written after the recursion, which grows (and may move) the vector.
  Node& node = this->Nodes[index];
  for (int c = 0; c < 4; ++c)
  {
    for (int a = 0; a < 3; ++a)
    {
      node.Lo[a][c] = c < count ? parts[c].Box.Lo[a] : kInf;
      node.Hi[a][c] = c < count ? parts[c].Box.Hi[a] : -kInf;
    }
    node.Child[c] = c < count ? child[c] : 0;
  }
  return index;
}

void vtkShapeSimTriangleBVH::FillLeaf(Leaf& leaf, const Range& range) const
{
  const std::vector<Vec3>& points = *this->Points;
  leaf.First = static_cast<int32_t>(range.Begin);
  leaf.Count = static_cast<int32_t>(range.End - range.Begin);
  for (int k = 0; k < leaf.Count; ++k)
  {
    const auto& tri = (*this->Triangles)[this->Primitives[range.Begin + k].Id];
    double v[3][3];
    for (int i = 0; i < 3; ++i)
    {
      for (int a = 0; a < 3; ++a)
      {
        v[i][a] = points[tri[i]][a] - this->Centre[a];
      }
    }
    double ab[3], ac[3], bc[3];
    for (int a = 0; a < 3; ++a)
    {
      ab[a] = v[1][a] - v[0][a];
      ac[a] = v[2][a] - v[0][a];
      bc[a] = v[2][a] - v[1][a];
      leaf.A[a][k] = static_cast<float>(v[0][a]);
      leaf.AB[a][k] = static_cast<float>(ab[a]);
      leaf.AC[a][k] = static_cast<float>(ac[a]);
    }
    const double* edges[3] = { ab, ac, bc };
    for (int e = 0; e < 3; ++e)
    {
      const double l2 = Dot(edges[e], edges[e]);
      leaf.InvLength2[e][k] = l2 > 0.0 ? static_cast<float>(1.0 / l2) : 0.0f;
    }
    const double n[3] = {
      ab[1] * ac[2] - ab[2] * ac[1], ab[2] * ac[0] - ab[0] * ac[2], ab[0] * ac[1] - ab[1] * ac[0]
    };
    const double nn = Dot(n, n);
    // Slivers (the exact test's own threshold) keep N = M = 0: their bound is
    // the plane distance 0, so they are always tested exactly.
    if (!(nn > 1e-12 * Dot(ab, ab) * Dot(ac, ac)))
    {
      continue;
    }
    const double inv = 1.0 / std::sqrt(nn);
    const double u[3] = { n[0] * inv, n[1] * inv, n[2] * inv };
    // Edges ab, bc, ca; inward normal = n x edge for a counter-clockwise
    // triangle about n.
    const double ca[3] = { -ac[0], -ac[1], -ac[2] };
    const double* sides[3] = { ab, bc, ca };
    for (int e = 0; e < 3; ++e)
    {
      const double* d = sides[e];
      double m[3] = {
        u[1] * d[2] - u[2] * d[1], u[2] * d[0] - u[0] * d[2], u[0] * d[1] - u[1] * d[0]
      };
      const double mm = std::sqrt(Dot(m, m));
      for (int a = 0; a < 3; ++a)
      {
        leaf.M[e][a][k] = mm > 0.0 ? static_cast<float>(m[a] / mm) : 0.0f;
      }
    }
    for (int a = 0; a < 3; ++a)
    {
      leaf.N[a][k] = static_cast<float>(u[a]);
    }
  }
}

double vtkShapeSimTriangleBVH::Distance2(const double* p, int64_t stored) const
{
  const double* corners = &this->Corners[9 * stored];
  return PointTriangleDistance2(p, corners, corners + 3, corners + 6, nullptr);
}

double vtkShapeSimTriangleBVH::TriangleDistance2(const Vec3& p, int64_t t, Vec3* closest) const
{
  const auto& tri = (*this->Triangles)[t];
  const std::vector<Vec3>& points = *this->Points;
  return PointTriangleDistance2(p.data(),
    points[tri[0]].data(),
    points[tri[1]].data(),
    points[tri[2]].data(),
    closest ? closest->data() : nullptr);
}

double vtkShapeSimTriangleBVH::ClosestTriangle(const Vec3& p,
  int64_t hintTriangle,
  int64_t& nearest) const
{
  return this->ClosestTriangle(p, hintTriangle, std::numeric_limits<double>::infinity(), nearest);
}

double vtkShapeSimTriangleBVH::ClosestTriangle(const Vec3& p,
  int64_t hintTriangle,
  double maximumDistance2,
  int64_t& nearest) const
{
  double best = std::numeric_limits<double>::infinity();
  nearest = -1;
  if (this->Nodes.empty())
  {
    return best;
  }
  const double local[3] = {
    p[0] - this->Centre[0], p[1] - this->Centre[1], p[2] - this->Centre[2]
  };
  const float q[3] = {
    static_cast<float>(local[0]), static_cast<float>(local[1]), static_cast<float>(local[2])
  };
  const double magnitude = std::max({ std::abs(local[0]), std::abs(local[1]), std::abs(local[2]) });
  // Rounding q moves it by at most `slack` (2^-23 of its largest coordinate,
  // twice the bound, times sqrt 3). A float box distance b of q (itself
  // rounded by < 1e-6 relative) bounds the true distance from below by
  // sqrt(b / (1 + 1e-6)) - slack, so a box can be skipped when
  // b >= (sqrt(best) + slack)^2 (1 + 1e-6): `threshold`, rounded up. The
  // leaves' bound has more steps and data rounded to float: its error is
  // taken as 2^-16 of the magnitudes involved (> 100 times the rounding).
  const double slack = 1.7320508075688772 * std::ldexp(1.0, -23) * magnitude;
  const double leafSlack = slack + std::ldexp(1.0, -16) * (magnitude + this->Scale);
  float threshold = std::numeric_limits<float>::infinity();
  float leafThreshold = threshold;
  // The pruning thresholds for a best squared distance d2 (conservative, as
  // above).
  auto limit = [&](double d2)
  {
    const double d = std::sqrt(d2);
    const double bound = (d + slack) * (d + slack) * (1.0 + 1e-6);
    const double leafBound = (d + leafSlack) * (d + leafSlack) * (1.0 + 1e-5);
    threshold = bound < 1e38 ? Above(bound) : std::numeric_limits<float>::infinity();
    leafThreshold = leafBound < 1e38 ? Above(leafBound) : std::numeric_limits<float>::infinity();
  };
  auto improve = [&](double d2, int64_t stored)
  {
    best = d2;
    nearest = this->Order[stored];
    limit(d2);
  };
  // The cut-off prunes like a distance already found; any triangle within
  // it still improves on +inf.
  if (maximumDistance2 < std::numeric_limits<double>::infinity())
  {
    limit(maximumDistance2);
  }
  // An accepted hint is not tested again when the search meets it (the same
  // distance cannot improve on the best).
  int64_t hintStored = -1;
  if (hintTriangle >= 0)
  {
    const int64_t s = this->Stored[hintTriangle];
    const double d2 = this->Distance2(p.data(), s);
    if (d2 <= maximumDistance2)
    {
      improve(d2, s);
      hintStored = s;
    }
  }
#if defined(__SSE2__)
  const __m128 qx = _mm_set1_ps(q[0]), qy = _mm_set1_ps(q[1]), qz = _mm_set1_ps(q[2]);
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f);
#endif
  // Lower bounds of the squared distances of the leaf's triangles: the plane
  // distance where q projects inside the triangle (or nearly: 2^-18 of the
  // magnitudes), else the nearest edge's distance.
  const float inside = -static_cast<float>(std::ldexp(1.0, -18) * (magnitude + this->Scale));
  auto leafBounds = [&](const Leaf& leaf, float* out)
  {
#if defined(__SSE2__)
    const __m128 px = _mm_sub_ps(qx, _mm_load_ps(leaf.A[0]));
    const __m128 py = _mm_sub_ps(qy, _mm_load_ps(leaf.A[1]));
    const __m128 pz = _mm_sub_ps(qz, _mm_load_ps(leaf.A[2]));
    // q - b = (q - a) - ab
    const __m128 rx = _mm_sub_ps(px, _mm_load_ps(leaf.AB[0]));
    const __m128 ry = _mm_sub_ps(py, _mm_load_ps(leaf.AB[1]));
    const __m128 rz = _mm_sub_ps(pz, _mm_load_ps(leaf.AB[2]));
    alignas(16) float bc[3][4];
    for (int a = 0; a < 3; ++a)
    {
      _mm_store_ps(bc[a], _mm_sub_ps(_mm_load_ps(leaf.AC[a]), _mm_load_ps(leaf.AB[a])));
    }
    auto dot = [](__m128 ax, __m128 ay, __m128 az, const float(*v)[4])
    {
      return _mm_add_ps(
        _mm_add_ps(_mm_mul_ps(ax, _mm_load_ps(v[0])), _mm_mul_ps(ay, _mm_load_ps(v[1]))),
        _mm_mul_ps(az, _mm_load_ps(v[2])));
    };
    auto segment = [&](__m128 ax, __m128 ay, __m128 az, const float(*e)[4], const float* inv)
    {
      const __m128 t =
        _mm_min_ps(one, _mm_max_ps(zero, _mm_mul_ps(dot(ax, ay, az, e), _mm_load_ps(inv))));
      const __m128 dx = _mm_sub_ps(ax, _mm_mul_ps(t, _mm_load_ps(e[0])));
      const __m128 dy = _mm_sub_ps(ay, _mm_mul_ps(t, _mm_load_ps(e[1])));
      const __m128 dz = _mm_sub_ps(az, _mm_mul_ps(t, _mm_load_ps(e[2])));
      return _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz));
    };
    const __m128 edges = _mm_min_ps(_mm_min_ps(segment(px, py, pz, leaf.AB, leaf.InvLength2[0]),
                                      segment(px, py, pz, leaf.AC, leaf.InvLength2[1])),
      segment(rx, ry, rz, bc, leaf.InvLength2[2]));
    const __m128 plane = dot(px, py, pz, leaf.N);
    const __m128 limit = _mm_set1_ps(inside);
    const __m128 in = _mm_and_ps(_mm_and_ps(_mm_cmpge_ps(dot(px, py, pz, leaf.M[0]), limit),
                                   _mm_cmpge_ps(dot(rx, ry, rz, leaf.M[1]), limit)),
      _mm_cmpge_ps(dot(px, py, pz, leaf.M[2]), limit));
    _mm_store_ps(
      out, _mm_or_ps(_mm_and_ps(in, _mm_mul_ps(plane, plane)), _mm_andnot_ps(in, edges)));
#else
    for (int k = 0; k < 4; ++k)
    {
      float pa[3], pb[3];
      float bc[3][4] = {};
      for (int a = 0; a < 3; ++a)
      {
        pa[a] = q[a] - leaf.A[a][k];
        pb[a] = pa[a] - leaf.AB[a][k];
        bc[a][k] = leaf.AC[a][k] - leaf.AB[a][k];
      }
      auto dot = [&](const float* x, const float(*v)[4])
      { return x[0] * v[0][k] + x[1] * v[1][k] + x[2] * v[2][k]; };
      auto segment = [&](const float* x, const float(*e)[4], float inv)
      {
        const float t = std::min(1.0f, std::max(0.0f, dot(x, e) * inv));
        float sum = 0.0f;
        for (int a = 0; a < 3; ++a)
        {
          const float d = x[a] - t * e[a][k];
          sum += d * d;
        }
        return sum;
      };
      if (dot(pa, leaf.M[0]) >= inside && dot(pb, leaf.M[1]) >= inside &&
          dot(pa, leaf.M[2]) >= inside)
      {
        const float plane = dot(pa, leaf.N);
        out[k] = plane * plane;
      }
      else
      {
        out[k] = std::min({ segment(pa, leaf.AB, leaf.InvLength2[0][k]),
          segment(pa, leaf.AC, leaf.InvLength2[1][k]),
          segment(pb, bc, leaf.InvLength2[2][k]) });
      }
    }
#endif
  };

  // Depth-first, nearest child first; a node is skipped when its box is no
  // nearer than the threshold, tested again when it is popped because the
  // best may have improved since it was pushed. Leaves are searched when
  // their parent is, nearest first, without going through the stack.
  auto searchLeaf = [&](int32_t child)
  {
    const Leaf& leaf = this->Leaves[-1 - static_cast<int64_t>(child)];
    alignas(16) float bound[4];
    leafBounds(leaf, bound);
    for (int k = 0; k < leaf.Count; ++k)
    {
      if (bound[k] < leafThreshold && leaf.First + k != hintStored)
      {
        const int64_t s = leaf.First + k;
        const double d = this->Distance2(p.data(), s);
        if (d < best)
        {
          improve(d, s);
        }
      }
    }
  };
  struct Entry
  {
    int32_t Node;
    float Distance2;
  };
  TraversalStack<Entry> stack({ 0, 0.0f });
  Entry entry;
  while (stack.Pop(entry))
  {
    if (!(entry.Distance2 < threshold))
    {
      continue;
    }
    const Node& node = this->Nodes[entry.Node];
    alignas(16) float d2[4];
#if defined(__SSE2__)
    {
      const __m128 dx = _mm_max_ps(_mm_max_ps(_mm_sub_ps(_mm_load_ps(node.Lo[0]), qx),
                                     _mm_sub_ps(qx, _mm_load_ps(node.Hi[0]))),
        zero);
      const __m128 dy = _mm_max_ps(_mm_max_ps(_mm_sub_ps(_mm_load_ps(node.Lo[1]), qy),
                                     _mm_sub_ps(qy, _mm_load_ps(node.Hi[1]))),
        zero);
      const __m128 dz = _mm_max_ps(_mm_max_ps(_mm_sub_ps(_mm_load_ps(node.Lo[2]), qz),
                                     _mm_sub_ps(qz, _mm_load_ps(node.Hi[2]))),
        zero);
      _mm_store_ps(
        d2, _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz)));
    }
#else
    for (int c = 0; c < 4; ++c)
    {
      float sum = 0.0f;
      for (int a = 0; a < 3; ++a)
      {
        const float d = std::max({ node.Lo[a][c] - q[a], q[a] - node.Hi[a][c], 0.0f });
        sum += d * d;
      }
      d2[c] = sum;
    }
#endif
    // The children nearer than the threshold, nearest first.
    int hit[4], hits = 0;
    for (int c = 0; c < 4; ++c)
    {
      if (d2[c] < threshold)
      {
        int k = hits++;
        for (; k > 0 && d2[hit[k - 1]] > d2[c]; --k)
        {
          hit[k] = hit[k - 1];
        }
        hit[k] = c;
      }
    }
    // Leaves now, nearest first (they can only lower the threshold); inner
    // nodes pushed farthest first.
    for (int k = 0; k < hits; ++k)
    {
      if (node.Child[hit[k]] < 0 && d2[hit[k]] < threshold)
      {
        searchLeaf(node.Child[hit[k]]);
      }
    }
    for (int k = hits - 1; k >= 0; --k)
    {
      if (node.Child[hit[k]] >= 0 && d2[hit[k]] < threshold)
      {
        stack.Push({ node.Child[hit[k]], d2[hit[k]] });
      }
    }
  }
  return best;
}
