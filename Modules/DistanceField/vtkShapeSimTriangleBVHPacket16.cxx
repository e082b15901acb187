// vtkShapeSimTriangleBVH::ClosestTriangles16: sixteen query points searched
// together, one AVX-512 lane each (compiled for AVX-512F per function, called
// only where the CPU has it). The search is ClosestTriangles8's
// (vtkShapeSimTriangleBVHPacket.cxx) with twice the lanes: a node is entered
// when any lane's box distance is below that lane's threshold, and a triangle
// gets the exact (double) test only for the lanes whose own single-precision
// bound does not rule it out, so every lane prunes exactly as ClosestTriangle
// does with its own best and the result is the same double-precision minimum.
// A brick of sixteen grid points (1 x 4 x 4 in the field) visits nearly the
// nodes a 2 x 2 x 2 one does, so each node and triangle test, loop step and
// branch serves sixteen queries instead of eight (MC22 femur at N = 128: 22 %
// less time than two eight-point searches; Documentation/distance-fields.md,
// "Session 12"). The exact tests of a triangle run eight lanes at once in
// double precision, bit for bit the scalar test ("Session 13").
#include "vtkShapeSimTriangleBVH.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#if defined(SHAPESIM_BVH_AVX512)
// GCC 12's _mm512_undefined_ps() (inside _mm512_min_ps, _mm512_max_ps and the
// reductions) is `__m512 __Y = __Y;`, which -Wmaybe-uninitialized reports
// wherever those are inlined (GCC bug 105593, fixed in GCC 13).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>

#define SHAPESIM_AVX512 __attribute__((target("avx512f")))

namespace
{
constexpr int kLanes = 16;

// The float after x (std::nextafter towards +inf, without the libm call).
inline float Above(double x)
{
  return vtkShapeSimTriangleBVH::FloatAbove(static_cast<float>(x));
}

// The single-precision lower bounds of the eight-lane and single-point code,
// with fused multiply-adds where they save an instruction: rounded less, so
// still within their margins (see the header). This file is compiled with
// -ffp-contract=off, so the compiler fuses nothing by itself: the exact test
// below, in double precision, must round every product and sum as the scalar
// test does (vtkShapeSimTriangleBVH.cxx, compiled without FMA).
SHAPESIM_AVX512 inline __m512 Dot(__m512 ax, __m512 ay, __m512 az, float vx, float vy, float vz)
{
  return _mm512_fmadd_ps(az,
    _mm512_set1_ps(vz),
    _mm512_fmadd_ps(ay, _mm512_set1_ps(vy), _mm512_mul_ps(ax, _mm512_set1_ps(vx))));
}

SHAPESIM_AVX512 inline __m512
Segment(__m512 ax, __m512 ay, __m512 az, float ex, float ey, float ez, float inv)
{
  const __m512 zero = _mm512_setzero_ps(), one = _mm512_set1_ps(1.0f);
  const __m512 t = _mm512_min_ps(
    one, _mm512_max_ps(zero, _mm512_mul_ps(Dot(ax, ay, az, ex, ey, ez), _mm512_set1_ps(inv))));
  const __m512 dx = _mm512_fnmadd_ps(t, _mm512_set1_ps(ex), ax);
  const __m512 dy = _mm512_fnmadd_ps(t, _mm512_set1_ps(ey), ay);
  const __m512 dz = _mm512_fnmadd_ps(t, _mm512_set1_ps(ez), az);
  return _mm512_fmadd_ps(dz, dz, _mm512_fmadd_ps(dy, dy, _mm512_mul_ps(dx, dx)));
}

SHAPESIM_AVX512 inline __m512 BoxDistance2(__m512 qx,
  __m512 qy,
  __m512 qz,
  const float* lo,
  const float* hi)
{
  const __m512 zero = _mm512_setzero_ps();
  const __m512 dx = _mm512_max_ps(_mm512_max_ps(_mm512_sub_ps(_mm512_set1_ps(lo[0]), qx),
                                    _mm512_sub_ps(qx, _mm512_set1_ps(hi[0]))),
    zero);
  const __m512 dy = _mm512_max_ps(_mm512_max_ps(_mm512_sub_ps(_mm512_set1_ps(lo[1]), qy),
                                    _mm512_sub_ps(qy, _mm512_set1_ps(hi[1]))),
    zero);
  const __m512 dz = _mm512_max_ps(_mm512_max_ps(_mm512_sub_ps(_mm512_set1_ps(lo[2]), qz),
                                    _mm512_sub_ps(qz, _mm512_set1_ps(hi[2]))),
    zero);
  return _mm512_fmadd_ps(dz, dz, _mm512_fmadd_ps(dy, dy, _mm512_mul_ps(dx, dx)));
}

// Double-precision operations of the scalar exact test (PointTriangleDistance2
// in vtkShapeSimTriangleBVH.cxx), eight lanes at once, each rounded as there:
// a dot product is (x0 y0 + x1 y1) + x2 y2, no fused multiply-add.
struct D3
{
  __m512d X, Y, Z;
};

SHAPESIM_AVX512 inline __m512d Dot(const D3& a, const D3& b)
{
  return _mm512_add_pd(
    _mm512_add_pd(_mm512_mul_pd(a.X, b.X), _mm512_mul_pd(a.Y, b.Y)), _mm512_mul_pd(a.Z, b.Z));
}

SHAPESIM_AVX512 inline __m512d Dot(const D3& a, const double* b)
{
  return _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(a.X, _mm512_set1_pd(b[0])),
                         _mm512_mul_pd(a.Y, _mm512_set1_pd(b[1]))),
    _mm512_mul_pd(a.Z, _mm512_set1_pd(b[2])));
}

SHAPESIM_AVX512 inline D3 Minus(const D3& p, const double* x)
{
  return { _mm512_sub_pd(p.X, _mm512_set1_pd(x[0])),
    _mm512_sub_pd(p.Y, _mm512_set1_pd(x[1])),
    _mm512_sub_pd(p.Z, _mm512_set1_pd(x[2])) };
}

// |p - (x + t e)|^2 per lane, the point x + t e rounded first, as `finish`
// of the scalar test does with its closest point.
SHAPESIM_AVX512 inline __m512d ToPointOnEdge(const D3& p,
  const double* x,
  __m512d t,
  const double* e)
{
  const D3 q = { _mm512_add_pd(_mm512_set1_pd(x[0]), _mm512_mul_pd(t, _mm512_set1_pd(e[0]))),
    _mm512_add_pd(_mm512_set1_pd(x[1]), _mm512_mul_pd(t, _mm512_set1_pd(e[1]))),
    _mm512_add_pd(_mm512_set1_pd(x[2]), _mm512_mul_pd(t, _mm512_set1_pd(e[2]))) };
  const D3 d = { _mm512_sub_pd(p.X, q.X), _mm512_sub_pd(p.Y, q.Y), _mm512_sub_pd(p.Z, q.Z) };
  return Dot(d, d);
}

// PointTriangleDistance2(p, a, b, c) for the lanes of `lanes` (eight points,
// coordinates in `p`), bit for bit: the same Voronoi-region tests and the same
// rounded operations per lane, each region computed only when a lane is in it.
// Returns false (nothing computed) for a sliver, whose lanes take the scalar
// test.
SHAPESIM_AVX512 inline bool ExactDistances8(const D3& p,
  const double* a,
  const double* b,
  const double* c,
  __mmask8 lanes,
  __m512d& result)
{
  const double ab[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
  const double ac[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
  const __m512d zero = _mm512_setzero_pd();
  const D3 ap = Minus(p, a);
  const __m512d d1 = Dot(ap, ab), d2 = Dot(ap, ac);
  // Region a.
  __mmask8 region =
    _mm512_mask_cmp_pd_mask(_mm512_cmp_pd_mask(d1, zero, _CMP_LE_OQ), d2, zero, _CMP_LE_OQ);
  result = Dot(ap, ap);
  __mmask8 left = lanes & ~region;
  if (left == 0)
  {
    return true;
  }
  // Region b.
  const D3 bp = Minus(p, b);
  const __m512d d3 = Dot(bp, ab), d4 = Dot(bp, ac);
  region =
    left & _mm512_mask_cmp_pd_mask(_mm512_cmp_pd_mask(d3, zero, _CMP_GE_OQ), d4, d3, _CMP_LE_OQ);
  result = _mm512_mask_mov_pd(result, region, Dot(bp, bp));
  left &= ~region;
  if (left == 0)
  {
    return true;
  }
  // Edge ab.
  const __m512d vc = _mm512_sub_pd(_mm512_mul_pd(d1, d4), _mm512_mul_pd(d3, d2));
  region = left & _mm512_cmp_pd_mask(vc, zero, _CMP_LE_OQ) &
           _mm512_cmp_pd_mask(d1, zero, _CMP_GE_OQ) & _mm512_cmp_pd_mask(d3, zero, _CMP_LE_OQ);
  if (region != 0)
  {
    const __m512d den = _mm512_sub_pd(d1, d3);
    const __m512d v =
      _mm512_maskz_div_pd(region & _mm512_cmp_pd_mask(den, zero, _CMP_GT_OQ), d1, den);
    result = _mm512_mask_mov_pd(result, region, ToPointOnEdge(p, a, v, ab));
    left &= ~region;
    if (left == 0)
    {
      return true;
    }
  }
  // Region c.
  const D3 cp = Minus(p, c);
  const __m512d d5 = Dot(cp, ab), d6 = Dot(cp, ac);
  region =
    left & _mm512_mask_cmp_pd_mask(_mm512_cmp_pd_mask(d6, zero, _CMP_GE_OQ), d5, d6, _CMP_LE_OQ);
  result = _mm512_mask_mov_pd(result, region, Dot(cp, cp));
  left &= ~region;
  if (left == 0)
  {
    return true;
  }
  // Edge ac.
  const __m512d vb = _mm512_sub_pd(_mm512_mul_pd(d5, d2), _mm512_mul_pd(d1, d6));
  region = left & _mm512_cmp_pd_mask(vb, zero, _CMP_LE_OQ) &
           _mm512_cmp_pd_mask(d2, zero, _CMP_GE_OQ) & _mm512_cmp_pd_mask(d6, zero, _CMP_LE_OQ);
  if (region != 0)
  {
    const __m512d den = _mm512_sub_pd(d2, d6);
    const __m512d w =
      _mm512_maskz_div_pd(region & _mm512_cmp_pd_mask(den, zero, _CMP_GT_OQ), d2, den);
    result = _mm512_mask_mov_pd(result, region, ToPointOnEdge(p, a, w, ac));
    left &= ~region;
    if (left == 0)
    {
      return true;
    }
  }
  // Edge bc.
  const __m512d va = _mm512_sub_pd(_mm512_mul_pd(d3, d6), _mm512_mul_pd(d5, d4));
  const __m512d d43 = _mm512_sub_pd(d4, d3), d56 = _mm512_sub_pd(d5, d6);
  region = left & _mm512_cmp_pd_mask(va, zero, _CMP_LE_OQ) &
           _mm512_cmp_pd_mask(d43, zero, _CMP_GE_OQ) & _mm512_cmp_pd_mask(d56, zero, _CMP_GE_OQ);
  if (region != 0)
  {
    const double bc[3] = { c[0] - b[0], c[1] - b[1], c[2] - b[2] };
    const __m512d edge = _mm512_add_pd(d43, d56);
    const __m512d w =
      _mm512_maskz_div_pd(region & _mm512_cmp_pd_mask(edge, zero, _CMP_GT_OQ), d43, edge);
    result = _mm512_mask_mov_pd(result, region, ToPointOnEdge(p, b, w, bc));
    left &= ~region;
    if (left == 0)
    {
      return true;
    }
  }
  // Inside: weights from cross products with the normal.
  const double n[3] = {
    ab[1] * ac[2] - ab[2] * ac[1], ab[2] * ac[0] - ab[0] * ac[2], ab[0] * ac[1] - ab[1] * ac[0]
  };
  const double nn = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
  if (!(nn > 1e-12 * (ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2]) *
               (ac[0] * ac[0] + ac[1] * ac[1] + ac[2] * ac[2])))
  {
    return false;
  }
  const __m512d ac0 = _mm512_set1_pd(ac[0]), ac1 = _mm512_set1_pd(ac[1]),
                ac2 = _mm512_set1_pd(ac[2]);
  const __m512d ab0 = _mm512_set1_pd(ab[0]), ab1 = _mm512_set1_pd(ab[1]),
                ab2 = _mm512_set1_pd(ab[2]);
  const D3 apac = { _mm512_sub_pd(_mm512_mul_pd(ap.Y, ac2), _mm512_mul_pd(ap.Z, ac1)),
    _mm512_sub_pd(_mm512_mul_pd(ap.Z, ac0), _mm512_mul_pd(ap.X, ac2)),
    _mm512_sub_pd(_mm512_mul_pd(ap.X, ac1), _mm512_mul_pd(ap.Y, ac0)) };
  const D3 abap = { _mm512_sub_pd(_mm512_mul_pd(ab1, ap.Z), _mm512_mul_pd(ab2, ap.Y)),
    _mm512_sub_pd(_mm512_mul_pd(ab2, ap.X), _mm512_mul_pd(ab0, ap.Z)),
    _mm512_sub_pd(_mm512_mul_pd(ab0, ap.Y), _mm512_mul_pd(ab1, ap.X)) };
  const __m512d nnv = _mm512_set1_pd(nn);
  const __m512d v = _mm512_div_pd(Dot(apac, n), nnv), w = _mm512_div_pd(Dot(abap, n), nnv);
  const D3 q = { _mm512_add_pd(_mm512_add_pd(_mm512_set1_pd(a[0]), _mm512_mul_pd(ab0, v)),
                   _mm512_mul_pd(ac0, w)),
    _mm512_add_pd(
      _mm512_add_pd(_mm512_set1_pd(a[1]), _mm512_mul_pd(ab1, v)), _mm512_mul_pd(ac1, w)),
    _mm512_add_pd(
      _mm512_add_pd(_mm512_set1_pd(a[2]), _mm512_mul_pd(ab2, v)), _mm512_mul_pd(ac2, w)) };
  const D3 d = { _mm512_sub_pd(p.X, q.X), _mm512_sub_pd(p.Y, q.Y), _mm512_sub_pd(p.Z, q.Z) };
  result = _mm512_mask_mov_pd(result, left, Dot(d, d));
  return true;
}
}

bool vtkShapeSimTriangleBVH::HasWidePacketQueries()
{
  static const bool avx512 = __builtin_cpu_supports("avx512f");
  return avx512;
}

SHAPESIM_AVX512 void vtkShapeSimTriangleBVH::ClosestTriangles16(const Vec3* p,
  const int64_t* hintTriangles,
  double maximumDistance2,
  double* best,
  int64_t* nearest) const
{
  const double inf = std::numeric_limits<double>::infinity();
  for (int l = 0; l < kLanes; ++l)
  {
    best[l] = inf;
    nearest[l] = -1;
  }
  if (this->Nodes.empty())
  {
    return;
  }
  // Per lane exactly the single-point query's quantities (see there).
  alignas(64) float q[3][kLanes];
  alignas(64) float threshold[kLanes];
  alignas(64) float leafThreshold[kLanes];
  alignas(64) float inside[kLanes];
  double slack[kLanes], leafSlack[kLanes];
  for (int l = 0; l < kLanes; ++l)
  {
    const double local[3] = {
      p[l][0] - this->Centre[0], p[l][1] - this->Centre[1], p[l][2] - this->Centre[2]
    };
    for (int a = 0; a < 3; ++a)
    {
      q[a][l] = static_cast<float>(local[a]);
    }
    const double magnitude =
      std::max({ std::abs(local[0]), std::abs(local[1]), std::abs(local[2]) });
    slack[l] = 1.7320508075688772 * std::ldexp(1.0, -23) * magnitude;
    leafSlack[l] = slack[l] + std::ldexp(1.0, -16) * (magnitude + this->Scale);
    inside[l] = -static_cast<float>(std::ldexp(1.0, -18) * (magnitude + this->Scale));
    threshold[l] = leafThreshold[l] = std::numeric_limits<float>::infinity();
  }
  auto limit = [&](int l, double d2)
  {
    const double d = std::sqrt(d2);
    const double bound = (d + slack[l]) * (d + slack[l]) * (1.0 + 1e-6);
    const double leafBound = (d + leafSlack[l]) * (d + leafSlack[l]) * (1.0 + 1e-5);
    threshold[l] = bound < 1e38 ? Above(bound) : std::numeric_limits<float>::infinity();
    leafThreshold[l] = leafBound < 1e38 ? Above(leafBound) : std::numeric_limits<float>::infinity();
  };
  if (maximumDistance2 < inf)
  {
    for (int l = 0; l < kLanes; ++l)
    {
      limit(l, maximumDistance2);
    }
  }
  // The points in double precision for the exact tests, eight lanes a vector.
  D3 pd[2];
  for (int half = 0; half < 2; ++half)
  {
    alignas(64) double c[3][8];
    for (int l = 0; l < 8; ++l)
    {
      for (int a = 0; a < 3; ++a)
      {
        c[a][l] = p[8 * half + l][a];
      }
    }
    pd[half] = { _mm512_load_pd(c[0]), _mm512_load_pd(c[1]), _mm512_load_pd(c[2]) };
  }
  // Each lane's hint bounds its search from the start; lanes with the same
  // hint (neighbours often have the same nearest triangle) are tested
  // together.
  unsigned pending = 0;
  for (int l = 0; l < kLanes; ++l)
  {
    pending |= hintTriangles[l] >= 0 ? 1u << l : 0u;
  }
  while (pending != 0)
  {
    const int64_t hint = hintTriangles[__builtin_ctz(pending)];
    unsigned group = 0;
    for (int l = 0; l < kLanes; ++l)
    {
      group |= hintTriangles[l] == hint ? 1u << l : 0u;
    }
    pending &= ~group;
    const int64_t s = this->Stored[hint];
    const double* corners = &this->Corners[9 * s];
    for (int half = 0; half < 2; ++half)
    {
      const __mmask8 active = static_cast<__mmask8>(group >> (8 * half));
      if (active == 0)
      {
        continue;
      }
      __m512d d;
      alignas(64) double value[8];
      if (ExactDistances8(pd[half], corners, corners + 3, corners + 6, active, d))
      {
        _mm512_store_pd(value, d);
      }
      else
      {
        for (int l = 0; l < 8; ++l)
        {
          value[l] = (active >> l) & 1 ? this->Distance2(p[8 * half + l].data(), s) : 0.0;
        }
      }
      for (unsigned left = active; left != 0; left &= left - 1)
      {
        const int k = __builtin_ctz(left);
        const int l = 8 * half + k;
        if (value[k] <= maximumDistance2)
        {
          best[l] = value[k];
          nearest[l] = this->Order[s];
          limit(l, value[k]);
        }
      }
    }
  }
  const __m512 qx = _mm512_load_ps(q[0]), qy = _mm512_load_ps(q[1]), qz = _mm512_load_ps(q[2]);
  // The children a packet enters are visited in the order of their box
  // distances from the middle of the packet's box (four children, one SSE
  // test): the order decides only how soon the thresholds fall, not the
  // minimum each lane ends with.
  const __m128 mx = _mm_set1_ps(0.5f * (_mm512_reduce_min_ps(qx) + _mm512_reduce_max_ps(qx)));
  const __m128 my = _mm_set1_ps(0.5f * (_mm512_reduce_min_ps(qy) + _mm512_reduce_max_ps(qy)));
  const __m128 mz = _mm_set1_ps(0.5f * (_mm512_reduce_min_ps(qz) + _mm512_reduce_max_ps(qz)));
  const __m512 insideLimit = _mm512_load_ps(inside);
  __m512 thresholds = _mm512_load_ps(threshold);
  __m512 leafThresholds = _mm512_load_ps(leafThreshold);

  struct alignas(64) Entry
  {
    float Distance2[kLanes];
    int32_t Node;
  };
  // As in the other searches: a fixed stack, the heap beyond it.
  Entry root;
  _mm512_store_ps(root.Distance2, _mm512_setzero_ps());
  root.Node = 0;
  TraversalStack<Entry> stack(root);
  Entry entry;
  while (stack.Pop(entry))
  {
    if (_mm512_cmp_ps_mask(_mm512_load_ps(entry.Distance2), thresholds, _CMP_LT_OQ) == 0)
    {
      continue;
    }
    const Node& node = this->Nodes[entry.Node];
    __m512 d2[4];
    alignas(16) float key[4];
    {
      const __m128 zero = _mm_setzero_ps();
      const __m128 dx = _mm_max_ps(_mm_max_ps(_mm_sub_ps(_mm_load_ps(node.Lo[0]), mx),
                                     _mm_sub_ps(mx, _mm_load_ps(node.Hi[0]))),
        zero);
      const __m128 dy = _mm_max_ps(_mm_max_ps(_mm_sub_ps(_mm_load_ps(node.Lo[1]), my),
                                     _mm_sub_ps(my, _mm_load_ps(node.Hi[1]))),
        zero);
      const __m128 dz = _mm_max_ps(_mm_max_ps(_mm_sub_ps(_mm_load_ps(node.Lo[2]), mz),
                                     _mm_sub_ps(mz, _mm_load_ps(node.Hi[2]))),
        zero);
      _mm_store_ps(
        key, _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz)));
    }
    int hit[4], hits = 0;
    for (int c = 0; c < 4; ++c)
    {
      const float lo[3] = { node.Lo[0][c], node.Lo[1][c], node.Lo[2][c] };
      const float hi[3] = { node.Hi[0][c], node.Hi[1][c], node.Hi[2][c] };
      d2[c] = BoxDistance2(qx, qy, qz, lo, hi);
      const __mmask16 near = _mm512_cmp_ps_mask(d2[c], thresholds, _CMP_LT_OQ);
      if (near == 0)
      {
        continue;
      }
      int k = hits++;
      for (; k > 0 && key[hit[k - 1]] > key[c]; --k)
      {
        hit[k] = hit[k - 1];
      }
      hit[k] = c;
    }
    // Leaves first, nearest first; inner nodes pushed farthest first.
    for (int k = 0; k < hits; ++k)
    {
      const int c = hit[k];
      if (node.Child[c] >= 0)
      {
        continue;
      }
      if (_mm512_cmp_ps_mask(d2[c], thresholds, _CMP_LT_OQ) == 0)
      {
        continue;
      }
      const Leaf& leaf = this->Leaves[-1 - static_cast<int64_t>(node.Child[c])];
      for (int t = 0; t < leaf.Count; ++t)
      {
        const __m512 px = _mm512_sub_ps(qx, _mm512_set1_ps(leaf.A[0][t]));
        const __m512 py = _mm512_sub_ps(qy, _mm512_set1_ps(leaf.A[1][t]));
        const __m512 pz = _mm512_sub_ps(qz, _mm512_set1_ps(leaf.A[2][t]));
        const __m512 rx = _mm512_sub_ps(px, _mm512_set1_ps(leaf.AB[0][t]));
        const __m512 ry = _mm512_sub_ps(py, _mm512_set1_ps(leaf.AB[1][t]));
        const __m512 rz = _mm512_sub_ps(pz, _mm512_set1_ps(leaf.AB[2][t]));
        const float bc[3] = { leaf.AC[0][t] - leaf.AB[0][t],
          leaf.AC[1][t] - leaf.AB[1][t],
          leaf.AC[2][t] - leaf.AB[2][t] };
        const __m512 edges = _mm512_min_ps(
          _mm512_min_ps(
            Segment(px, py, pz, leaf.AB[0][t], leaf.AB[1][t], leaf.AB[2][t], leaf.InvLength2[0][t]),
            Segment(
              px, py, pz, leaf.AC[0][t], leaf.AC[1][t], leaf.AC[2][t], leaf.InvLength2[1][t])),
          Segment(rx, ry, rz, bc[0], bc[1], bc[2], leaf.InvLength2[2][t]));
        const __m512 plane = Dot(px, py, pz, leaf.N[0][t], leaf.N[1][t], leaf.N[2][t]);
        const __mmask16 in =
          _mm512_cmp_ps_mask(Dot(px, py, pz, leaf.M[0][0][t], leaf.M[0][1][t], leaf.M[0][2][t]),
            insideLimit,
            _CMP_GE_OQ) &
          _mm512_cmp_ps_mask(Dot(rx, ry, rz, leaf.M[1][0][t], leaf.M[1][1][t], leaf.M[1][2][t]),
            insideLimit,
            _CMP_GE_OQ) &
          _mm512_cmp_ps_mask(Dot(px, py, pz, leaf.M[2][0][t], leaf.M[2][1][t], leaf.M[2][2][t]),
            insideLimit,
            _CMP_GE_OQ);
        const __m512 bound = _mm512_mask_blend_ps(in, edges, _mm512_mul_ps(plane, plane));
        unsigned lanes =
          static_cast<unsigned>(_mm512_cmp_ps_mask(bound, leafThresholds, _CMP_LT_OQ));
        if (lanes == 0)
        {
          continue;
        }
        // The exact test, eight lanes at once (the scalar test for a
        // sliver's). A lane's hint is tested again: the same distance, which
        // does not improve on the best.
        const int64_t s = leaf.First + t;
        const double* corners = &this->Corners[9 * s];
        bool improved = false;
        for (int half = 0; half < 2; ++half)
        {
          const __mmask8 active = static_cast<__mmask8>(lanes >> (8 * half));
          if (active == 0)
          {
            continue;
          }
          __m512d d;
          if (!ExactDistances8(pd[half], corners, corners + 3, corners + 6, active, d))
          {
            alignas(64) double exact[8];
            for (int l = 0; l < 8; ++l)
            {
              exact[l] = (active >> l) & 1 ? this->Distance2(p[8 * half + l].data(), s) : 0.0;
            }
            d = _mm512_load_pd(exact);
          }
          unsigned better =
            _mm512_mask_cmp_pd_mask(active, d, _mm512_loadu_pd(best + 8 * half), _CMP_LT_OQ);
          if (better == 0)
          {
            continue;
          }
          alignas(64) double value[8];
          _mm512_store_pd(value, d);
          while (better != 0)
          {
            const int k = __builtin_ctz(better);
            better &= better - 1;
            const int l = 8 * half + k;
            best[l] = value[k];
            nearest[l] = this->Order[s];
            limit(l, value[k]);
          }
          improved = true;
        }
        if (improved)
        {
          thresholds = _mm512_load_ps(threshold);
          leafThresholds = _mm512_load_ps(leafThreshold);
        }
      }
    }
    for (int k = hits - 1; k >= 0; --k)
    {
      const int c = hit[k];
      if (node.Child[c] < 0 || _mm512_cmp_ps_mask(d2[c], thresholds, _CMP_LT_OQ) == 0)
      {
        continue;
      }
      Entry next;
      _mm512_store_ps(next.Distance2, d2[c]);
      next.Node = node.Child[c];
      stack.Push(next);
    }
  }
}

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#else

bool vtkShapeSimTriangleBVH::HasWidePacketQueries()
{
  return false;
}

void vtkShapeSimTriangleBVH::ClosestTriangles16(const Vec3* p,
  const int64_t* hintTriangles,
  double maximumDistance2,
  double* best,
  int64_t* nearest) const
{
  // Without AVX-512 in the compiler: one point at a time (callers check
  // HasWidePacketQueries() and do not get here).
  for (int l = 0; l < 16; ++l)
  {
    best[l] = this->ClosestTriangle(p[l], hintTriangles[l], maximumDistance2, nearest[l]);
  }
}

#endif
