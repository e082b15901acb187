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
  const double sum = va + vb + vc;
  if (!(sum > 0.0))
  {
    // Degenerate (zero-area) triangle that fell through: it is its edges.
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
  const double denom = 1.0 / sum;
  const double v = vb * denom, w = vc * denom;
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
    this->BuildNode(0, 0, n, centroids);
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
}

void vtkShapeSimTriangleBVH::BuildNode(
  int64_t index, int64_t begin, int64_t end, const std::vector<Vec3>& centroids)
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
  if (end - begin <= 4)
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
  const int64_t mid = begin + (end - begin) / 2;
  std::nth_element(this->Order.begin() + begin, this->Order.begin() + mid,
    this->Order.begin() + end,
    [&](int64_t x, int64_t y) { return centroids[x][axis] < centroids[y][axis]; });
  // Children are adjacent so an inner node needs one index; write the node
  // before recursing, since the recursion grows (and may move) the vector.
  const int64_t left = static_cast<int64_t>(this->Nodes.size());
  node.First = left;
  node.Count = 0;
  this->Nodes[index] = node;
  this->Nodes.emplace_back();
  this->Nodes.emplace_back();
  this->BuildNode(left, begin, mid, centroids);
  this->BuildNode(left + 1, mid, end, centroids);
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
  // nearer than the best triangle so far.
  int64_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0)
  {
    const Node& node = this->Nodes[stack[--top]];
    if (node.Count > 0)
    {
      for (int64_t s = node.First; s < node.First + node.Count; ++s)
      {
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
        stack[top++] = node.First + 1;
      }
      if (dl < best)
      {
        stack[top++] = node.First;
      }
    }
    else
    {
      if (dl < best)
      {
        stack[top++] = node.First;
      }
      if (dr < best)
      {
        stack[top++] = node.First + 1;
      }
    }
  }
  return best;
}
