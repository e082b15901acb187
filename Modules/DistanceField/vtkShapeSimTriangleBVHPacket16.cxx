// vtkShapeSimTriangleBVH::ClosestTriangles16: sixteen query points searched
// together, one AVX-512 lane each (compiled for AVX-512F per function, called
// only where the CPU has it). The search is ClosestTriangles8's
// (vtkShapeSimTriangleBVHPacket.cxx) with twice the lanes: a node is entered
// when any lane's box distance is below that lane's threshold, and a triangle
// gets the exact (double) test only for the lanes whose own single-precision
// bound does not rule it out, so every lane prunes exactly as ClosestTriangle
// does with its own best and the result is the same double-precision minimum.
// A 4 x 2 x 2 brick of grid points visits nearly the nodes a 2 x 2 x 2 one
// does, so each node and triangle test, loop step and branch serves sixteen
// queries instead of eight (MC22 femur at N = 128: 22 % less time than two
// eight-point searches; Documentation/distance-fields.md, "Session 12").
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

// The operations of the eight-lane and single-point code. AVX-512F has fused
// multiply-adds, which the compiler may use here: these single-precision
// lower bounds are then rounded less, still within their margins (see the
// header); the exact test, in double precision, is in another file and
// compiled without them.
SHAPESIM_AVX512 inline __m512 Dot(__m512 ax, __m512 ay, __m512 az, float vx, float vy, float vz)
{
  return _mm512_add_ps(
    _mm512_add_ps(_mm512_mul_ps(ax, _mm512_set1_ps(vx)), _mm512_mul_ps(ay, _mm512_set1_ps(vy))),
    _mm512_mul_ps(az, _mm512_set1_ps(vz)));
}

SHAPESIM_AVX512 inline __m512
Segment(__m512 ax, __m512 ay, __m512 az, float ex, float ey, float ez, float inv)
{
  const __m512 zero = _mm512_setzero_ps(), one = _mm512_set1_ps(1.0f);
  const __m512 t = _mm512_min_ps(
    one, _mm512_max_ps(zero, _mm512_mul_ps(Dot(ax, ay, az, ex, ey, ez), _mm512_set1_ps(inv))));
  const __m512 dx = _mm512_sub_ps(ax, _mm512_mul_ps(t, _mm512_set1_ps(ex)));
  const __m512 dy = _mm512_sub_ps(ay, _mm512_mul_ps(t, _mm512_set1_ps(ey)));
  const __m512 dz = _mm512_sub_ps(az, _mm512_mul_ps(t, _mm512_set1_ps(ez)));
  return _mm512_add_ps(
    _mm512_add_ps(_mm512_mul_ps(dx, dx), _mm512_mul_ps(dy, dy)), _mm512_mul_ps(dz, dz));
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
  return _mm512_add_ps(
    _mm512_add_ps(_mm512_mul_ps(dx, dx), _mm512_mul_ps(dy, dy)), _mm512_mul_ps(dz, dz));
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
  // A lane's accepted hint is not tested again when the search meets it: the
  // same test gives the same distance, which cannot improve on the best.
  int64_t hintStored[kLanes];
  for (int l = 0; l < kLanes; ++l)
  {
    hintStored[l] = -1;
    if (hintTriangles[l] >= 0)
    {
      const int64_t s = this->Stored[hintTriangles[l]];
      const double d2 = this->Distance2(p[l].data(), s);
      if (d2 <= maximumDistance2)
      {
        best[l] = d2;
        nearest[l] = this->Order[s];
        limit(l, d2);
        hintStored[l] = s;
      }
    }
  }
  const __m512 qx = _mm512_load_ps(q[0]), qy = _mm512_load_ps(q[1]), qz = _mm512_load_ps(q[2]);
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
    float key[4];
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
      // Ordered by the nearest lane among those that need the child.
      key[c] = _mm512_mask_reduce_min_ps(near, d2[c]);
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
        const int64_t s = leaf.First + t;
        bool improved = false;
        while (lanes != 0)
        {
          const int l = __builtin_ctz(lanes);
          lanes &= lanes - 1;
          if (s == hintStored[l])
          {
            continue;
          }
          const double d = this->Distance2(p[l].data(), s);
          if (d < best[l])
          {
            best[l] = d;
            nearest[l] = this->Order[s];
            limit(l, d);
            improved = true;
          }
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
