#include "vtkShapeSimTriangleBVH.h"

#include <algorithm>
#include <cmath>
#include <limits>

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
inline double PointTriangleDistance2(const double* p, const double* a, const double* b,
  const double* c, double* closest)
{
  const double ab[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
  const double ac[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
  const double ap[3] = { p[0] - a[0], p[1] - a[1], p[2] - a[2] };
  double q[3];
  auto finish = [&](const double* x) {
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
  const double n[3] = { ab[1] * ac[2] - ab[2] * ac[1], ab[2] * ac[0] - ab[0] * ac[2],
    ab[0] * ac[1] - ab[1] * ac[0] };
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
  const double apac[3] = { ap[1] * ac[2] - ap[2] * ac[1], ap[2] * ac[0] - ap[0] * ac[2],
    ap[0] * ac[1] - ap[1] * ac[0] };
  const double abap[3] = { ab[1] * ap[2] - ab[2] * ap[1], ab[2] * ap[0] - ab[0] * ap[2],
    ab[0] * ap[1] - ab[1] * ap[0] };
  const double v = Dot(apac, n) / nn, w = Dot(abap, n) / nn;
  q[0] = a[0] + ab[0] * v + ac[0] * w;
  q[1] = a[1] + ab[1] * v + ac[1] * w;
  q[2] = a[2] + ab[2] * v + ac[2] * w;
  return finish(q);
}

inline double BoxDistance2(const double* p, const double* lo, const double* hi)
{
  double d2 = 0.0;
  for (int a = 0; a < 3; ++a)
  {
    const double d = std::max({ lo[a] - p[a], 0.0, p[a] - hi[a] });
    d2 += d * d;
  }
  return d2;
}
}

void vtkShapeSimTriangleBVH::Build(
  const std::vector<Vec3>& points, const std::vector<std::array<int64_t, 3>>& triangles)
{
  const int64_t n = static_cast<int64_t>(triangles.size());
  this->Nodes.clear();
  this->Order.resize(n);
  std::vector<Vec3> centroids(n);
  std::vector<double> corners(9 * n);
  for (int64_t t = 0; t < n; ++t)
  {
    this->Order[t] = t;
    for (int k = 0; k < 3; ++k)
    {
      const Vec3& v = points[triangles[t][k]];
      for (int a = 0; a < 3; ++a)
      {
        corners[9 * t + 3 * k + a] = v[a];
      }
    }
    for (int a = 0; a < 3; ++a)
    {
      centroids[t][a] =
        (corners[9 * t + a] + corners[9 * t + 3 + a] + corners[9 * t + 6 + a]) / 3.0;
    }
  }
  this->Corners.swap(corners);
  this->Nodes.reserve(n > 0 ? n : 1);
  if (n > 0)
  {
    this->Nodes.emplace_back();
    this->BuildNode(0, 0, n, centroids, 0);
  }
  // Store the triangle corners in leaf order.
  std::vector<double> stored(9 * n);
  this->Stored.resize(n);
  for (int64_t s = 0; s < n; ++s)
  {
    std::copy_n(&this->Corners[9 * this->Order[s]], 9, &stored[9 * s]);
    this->Stored[this->Order[s]] = s;
  }
  this->Corners.swap(stored);
  this->Boxes.resize(6 * n);
  for (int64_t s = 0; s < n; ++s)
  {
    const double* c = &this->Corners[9 * s];
    for (int a = 0; a < 3; ++a)
    {
      this->Boxes[6 * s + a] = std::min({ c[a], c[3 + a], c[6 + a] });
      this->Boxes[6 * s + 3 + a] = std::max({ c[a], c[3 + a], c[6 + a] });
    }
  }
}

void vtkShapeSimTriangleBVH::BuildNode(
  int64_t index, int64_t begin, int64_t end, const std::vector<Vec3>& centroids, int depth)
{
  Node node;
  double cmin[3], cmax[3];
  for (int a = 0; a < 3; ++a)
  {
    node.Min[a] = cmin[a] = std::numeric_limits<double>::infinity();
    node.Max[a] = cmax[a] = -std::numeric_limits<double>::infinity();
  }
  for (int64_t i = begin; i < end; ++i)
  {
    const double* c = &this->Corners[9 * this->Order[i]];
    for (int k = 0; k < 3; ++k)
    {
      for (int a = 0; a < 3; ++a)
      {
        node.Min[a] = std::min(node.Min[a], c[3 * k + a]);
        node.Max[a] = std::max(node.Max[a], c[3 * k + a]);
      }
    }
    for (int a = 0; a < 3; ++a)
    {
      cmin[a] = std::min(cmin[a], centroids[this->Order[i]][a]);
      cmax[a] = std::max(cmax[a], centroids[this->Order[i]][a]);
    }
  }
  if (end - begin <= 8) // leaf size: 4 and 2 measured slower
  {
    node.First = begin;
    node.Count = static_cast<int32_t>(end - begin);
    this->Nodes[index] = node;
    return;
  }
  int axis = 0;
  for (int a = 1; a < 3; ++a)
  {
    if (cmax[a] - cmin[a] > cmax[axis] - cmin[axis])
    {
      axis = a;
    }
  }
  // Binned surface-area heuristic along that axis; the median when it fails
  // or the tree is already 32 deep (the median keeps the depth logarithmic).
  constexpr int bins = 16;
  int64_t mid = begin + (end - begin) / 2;
  const double extent = cmax[axis] - cmin[axis];
  if (extent > 0.0 && depth < 32)
  {
    double bmin[bins][3], bmax[bins][3];
    int64_t count[bins] = {};
    for (int b = 0; b < bins; ++b)
    {
      for (int a = 0; a < 3; ++a)
      {
        bmin[b][a] = std::numeric_limits<double>::infinity();
        bmax[b][a] = -std::numeric_limits<double>::infinity();
      }
    }
    auto binOf = [&](int64_t t) {
      return std::min(bins - 1,
        static_cast<int>(bins * (centroids[t][axis] - cmin[axis]) / extent));
    };
    for (int64_t i = begin; i < end; ++i)
    {
      const int b = binOf(this->Order[i]);
      ++count[b];
      const double* c = &this->Corners[9 * this->Order[i]];
      for (int k = 0; k < 3; ++k)
      {
        for (int a = 0; a < 3; ++a)
        {
          bmin[b][a] = std::min(bmin[b][a], c[3 * k + a]);
          bmax[b][a] = std::max(bmax[b][a], c[3 * k + a]);
        }
      }
    }
    auto area = [](const double* lo, const double* hi) {
      const double d[3] = { hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2] };
      return d[0] * d[1] + d[1] * d[2] + d[2] * d[0];
    };
    double rightCost[bins];
    {
      double lo[3], hi[3];
      int64_t n = 0;
      std::copy_n(bmin[bins - 1], 3, lo);
      std::copy_n(bmax[bins - 1], 3, hi);
      for (int b = bins - 1; b > 0; --b)
      {
        n += count[b];
        for (int a = 0; a < 3; ++a)
        {
          lo[a] = std::min(lo[a], bmin[b][a]);
          hi[a] = std::max(hi[a], bmax[b][a]);
        }
        rightCost[b] = n > 0 ? area(lo, hi) * n : 0.0;
      }
    }
    double lo[3], hi[3];
    int64_t n = 0;
    std::copy_n(bmin[0], 3, lo);
    std::copy_n(bmax[0], 3, hi);
    double bestCost = std::numeric_limits<double>::infinity();
    int split = -1;
    for (int b = 1; b < bins; ++b)
    {
      n += count[b - 1];
      for (int a = 0; a < 3; ++a)
      {
        lo[a] = std::min(lo[a], bmin[b - 1][a]);
        hi[a] = std::max(hi[a], bmax[b - 1][a]);
      }
      if (n == 0 || n == end - begin)
      {
        continue;
      }
      const double cost = area(lo, hi) * n + rightCost[b];
      if (cost < bestCost)
      {
        bestCost = cost;
        split = b;
      }
    }
    if (split > 0)
    {
      mid = std::partition(this->Order.begin() + begin, this->Order.begin() + end,
              [&](int64_t t) { return binOf(t) < split; }) -
        this->Order.begin();
    }
  }
  if (mid == begin || mid == end || extent <= 0.0)
  {
    mid = begin + (end - begin) / 2;
    std::nth_element(this->Order.begin() + begin, this->Order.begin() + mid,
      this->Order.begin() + end,
      [&](int64_t x, int64_t y) { return centroids[x][axis] < centroids[y][axis]; });
  }
  // Children are adjacent so an inner node needs one index; write the node
  // before recursing, since the recursion grows (and may move) the vector.
  const int64_t left = static_cast<int64_t>(this->Nodes.size());
  node.First = left;
  node.Count = 0;
  this->Nodes[index] = node;
  this->Nodes.emplace_back();
  this->Nodes.emplace_back();
  this->BuildNode(left, begin, mid, centroids, depth + 1);
  this->BuildNode(left + 1, mid, end, centroids, depth + 1);
}

double vtkShapeSimTriangleBVH::TriangleDistance2(const Vec3& p, int64_t t, Vec3* closest) const
{
  const double* c = &this->Corners[9 * this->Stored[t]];
  return PointTriangleDistance2(p.data(), c, c + 3, c + 6, closest ? closest->data() : nullptr);
}

double vtkShapeSimTriangleBVH::ClosestTriangle(
  const Vec3& p, int64_t hintTriangle, int64_t& nearest) const
{
  double best = std::numeric_limits<double>::infinity();
  nearest = -1;
  if (this->Nodes.empty())
  {
    return best;
  }
  if (hintTriangle >= 0)
  {
    best = this->TriangleDistance2(p, hintTriangle);
    nearest = hintTriangle;
  }
  // Depth-first, nearer child first; a node is skipped when its box is no
  // nearer than the best triangle so far, tested again when it is popped
  // because the best may have improved since it was pushed.
  struct Entry
  {
    int64_t Node;
    double Distance2;
  };
  Entry stack[128];
  int top = 0;
  stack[top++] = { 0, 0.0 };
  while (top > 0)
  {
    const Entry entry = stack[--top];
    if (entry.Distance2 >= best)
    {
      continue;
    }
    const Node& node = this->Nodes[entry.Node];
    if (node.Count > 0)
    {
      for (int64_t s = node.First; s < node.First + node.Count; ++s)
      {
        if (BoxDistance2(p.data(), &this->Boxes[6 * s], &this->Boxes[6 * s + 3]) >= best)
        {
          continue;
        }
        const double* c = &this->Corners[9 * s];
        const double d2 = PointTriangleDistance2(p.data(), c, c + 3, c + 6, nullptr);
        if (d2 < best)
        {
          best = d2;
          nearest = this->Order[s];
        }
      }
      continue;
    }
    const Node& l = this->Nodes[node.First];
    const Node& r = this->Nodes[node.First + 1];
    const double dl = BoxDistance2(p.data(), l.Min, l.Max);
    const double dr = BoxDistance2(p.data(), r.Min, r.Max);
    if (dl <= dr)
    {
      if (dr < best)
      {
        stack[top++] = { node.First + 1, dr };
      }
      if (dl < best)
      {
        stack[top++] = { node.First, dl };
      }
    }
    else
    {
      if (dl < best)
      {
        stack[top++] = { node.First, dl };
      }
      if (dr < best)
      {
        stack[top++] = { node.First + 1, dr };
      }
    }
  }
  return best;
}
