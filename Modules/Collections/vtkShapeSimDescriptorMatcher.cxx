#include "vtkShapeSimDescriptorMatcher.h"

#include "vtkShapeSimDescriptorMatching.h"
#include "vtkShapeSimExteriorCodeCoding.h"
#include "vtkShapeSimShapeDescriptor.h"

#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkStringArray.h"
#include "vtkTable.h"
#include "vtkUnsignedCharArray.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>

#if defined(SHAPESIM_MATCHER_AVX2) || defined(SHAPESIM_MATCHER_AVX512)
#include <immintrin.h>
#endif

vtkStandardNewMacro(vtkShapeSimDescriptorMatcher);

namespace
{
using Rotation = Eigen::Matrix3d;

struct PassResult
{
  bool Aborted = false; // the budget ran out: the pose cannot win
  long long Voxels = 0;
  long long Inside = 0; // voxels of the moving shape inside the fixed one
  long long Bins = 0;   // sum of the fixed shape's codes over them
};

// A pose of A in B's canonical frame: q = R p + Shift (lattice units).
struct Pose
{
  Rotation R = Rotation::Identity();
  Eigen::Vector3d Shift = Eigen::Vector3d::Zero();
  Rotation InverseR() const { return this->R.transpose(); }
  Eigen::Vector3d InverseShift() const { return -(this->R.transpose() * this->Shift); }
};

// The state of one pass over voxels [begin, end) of a sample (the scalar
// loop, also the tail of the vector ones): the fixed box and the accumulated
// counts. Costs only grow along the pass, and the budget is checked (when
// `Bounded`) before voxel v for every v with v % 128 == 127, in voxels
// outside for dV, in bins for NVE: the schedule both loops keep, so that they
// abort at the same voxel.
struct PassState
{
  const unsigned char* Codes;
  int Nx, Ny, Nz;
  float M[9];
  float Hx, Hy, Hz;
  long long Saturated;
  bool Bounded;
  bool VolumeError; // the budget counts bins (NVE), else voxels outside
  double Budget;
  long long Inside = 0;
  long long Bins = 0;

  bool OverBudget(size_t v) const
  {
    const double cost = this->VolumeError
                          ? static_cast<double>(this->Bins)
                          : static_cast<double>(static_cast<long long>(v) - this->Inside);
    return cost > this->Budget;
  }
};

// Voxels [begin, end) of `points`; false when the budget ran out.
bool PassRange(const std::vector<float>& points, size_t begin, size_t end, PassState& s)
{
  const float* m = s.M;
  long long inside = s.Inside, bins = s.Bins;
  for (size_t v = begin; v < end; ++v)
  {
    if (s.Bounded && (v & 127) == 127)
    {
      s.Inside = inside;
      s.Bins = bins;
      if (s.OverBudget(v))
      {
        return false;
      }
    }
    const float x = points[3 * v], y = points[3 * v + 1], z = points[3 * v + 2];
    // For a signed permutation these are exact: (i + 1/2) -> +-(i' + 1/2).
    const float u = m[0] * x + m[1] * y + m[2] * z + s.Hx;
    const float w = m[3] * x + m[4] * y + m[5] * z + s.Hy;
    const float t = m[6] * x + m[7] * y + m[8] * z + s.Hz;
    if (u < 0.0f || w < 0.0f || t < 0.0f)
    {
      bins += s.Saturated;
      continue;
    }
    const int i = static_cast<int>(u), j = static_cast<int>(w), k = static_cast<int>(t);
    if (i >= s.Nx || j >= s.Ny || k >= s.Nz)
    {
      bins += s.Saturated;
      continue;
    }
    const unsigned char c = s.Codes[(static_cast<size_t>(k) * s.Ny + j) * s.Nx + i];
    if (c == vtkShapeSimShapeDescriptor::InsideCode)
    {
      ++inside;
    }
    else
    {
      bins += c;
    }
  }
  s.Inside = inside;
  s.Bins = bins;
  return true;
}

#if defined(SHAPESIM_MATCHER_AVX2)
#define SHAPESIM_AVX2 __attribute__((target("avx2")))

SHAPESIM_AVX2 inline long long Sum8(__m256i v)
{
  alignas(32) int lanes[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), v);
  long long sum = 0;
  for (int l = 0; l < 8; ++l)
  {
    sum += lanes[l];
  }
  return sum;
}

// Eight voxels at p (x y z interleaved) as three vectors x, y, z.
SHAPESIM_AVX2 inline void Load8(const float* p, __m256& x, __m256& y, __m256& z)
{
  const __m256 m03 =
    _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(p)), _mm_loadu_ps(p + 12), 1);
  const __m256 m14 =
    _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(p + 4)), _mm_loadu_ps(p + 16), 1);
  const __m256 m25 =
    _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(p + 8)), _mm_loadu_ps(p + 20), 1);
  const __m256 xy = _mm256_shuffle_ps(m14, m25, _MM_SHUFFLE(2, 1, 3, 2));
  const __m256 yz = _mm256_shuffle_ps(m03, m14, _MM_SHUFFLE(1, 0, 2, 1));
  x = _mm256_shuffle_ps(m03, xy, _MM_SHUFFLE(2, 0, 3, 0));
  y = _mm256_shuffle_ps(yz, xy, _MM_SHUFFLE(3, 1, 2, 0));
  z = _mm256_shuffle_ps(yz, m25, _MM_SHUFFLE(3, 0, 3, 1));
}

// One row of the rotation applied as the scalar loop does it, in the same
// order and without fused multiply-add (this file is not compiled with
// FMA): ((m0 x + m1 y) + m2 z) + h.
SHAPESIM_AVX2 inline __m256 Row(const float* m, float h, __m256 x, __m256 y, __m256 z)
{
  return _mm256_add_ps(_mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(m[0]), x),
                                       _mm256_mul_ps(_mm256_set1_ps(m[1]), y)),
                         _mm256_mul_ps(_mm256_set1_ps(m[2]), z)),
    _mm256_set1_ps(h));
}

// The pass eight voxels at a time: per lane the bins (the code, or the
// saturated count outside the box) and whether the voxel is inside. The
// same counts as PassRange, and the same budget checks: the one before
// voxel 128 g + 127 splits block 16 g + 15 after its seventh lane. False
// when the budget ran out.
SHAPESIM_AVX2 bool PassAVX2(const std::vector<float>& points, size_t count, PassState& s)
{
  const size_t blocks = count / 8;
  const __m256 zero = _mm256_setzero_ps();
  const __m256 nx = _mm256_set1_ps(static_cast<float>(s.Nx));
  const __m256 ny = _mm256_set1_ps(static_cast<float>(s.Ny));
  const __m256 nz = _mm256_set1_ps(static_cast<float>(s.Nz));
  const __m256i rowStride = _mm256_set1_epi32(s.Nx);
  const __m256i sliceStride = _mm256_set1_epi32(s.Ny);
  // A 32-bit gather at the code's byte offset would read up to three bytes
  // past the box: the last four codes are read as the word at size - 4,
  // shifted.
  const int last = s.Nx * s.Ny * s.Nz - 4;
  const __m256i lastWord = _mm256_set1_epi32(last);
  const __m256i saturated = _mm256_set1_epi32(static_cast<int>(s.Saturated));
  const __m256i byte = _mm256_set1_epi32(0xff);
  const __m256i insideCode = _mm256_set1_epi32(vtkShapeSimShapeDescriptor::InsideCode);
  const __m256i firstSeven = _mm256_setr_epi32(-1, -1, -1, -1, -1, -1, -1, 0);
  const int* base = reinterpret_cast<const int*>(s.Codes);
  __m256i bins = _mm256_setzero_si256(), inside = _mm256_setzero_si256();
  // Lane sums stay far below 2^31: flushed every 2^16 blocks (255 bins each).
  long long flushedBins = s.Bins, flushedInside = s.Inside;
  const float* p = points.data();
  for (size_t b = 0; b < blocks; ++b, p += 24)
  {
    __m256 x, y, z;
    Load8(p, x, y, z);
    const __m256 u = Row(s.M, s.Hx, x, y, z);
    const __m256 w = Row(s.M + 3, s.Hy, x, y, z);
    const __m256 t = Row(s.M + 6, s.Hz, x, y, z);
    // In the box: 0 <= u < nx (then int(u) < nx), and so for w and t.
    const __m256 in = _mm256_and_ps(
      _mm256_and_ps(
        _mm256_and_ps(_mm256_cmp_ps(u, zero, _CMP_GE_OQ), _mm256_cmp_ps(u, nx, _CMP_LT_OQ)),
        _mm256_and_ps(_mm256_cmp_ps(w, zero, _CMP_GE_OQ), _mm256_cmp_ps(w, ny, _CMP_LT_OQ))),
      _mm256_and_ps(_mm256_cmp_ps(t, zero, _CMP_GE_OQ), _mm256_cmp_ps(t, nz, _CMP_LT_OQ)));
    const __m256i mask = _mm256_castps_si256(in);
    const __m256i i = _mm256_cvttps_epi32(u), j = _mm256_cvttps_epi32(w),
                  k = _mm256_cvttps_epi32(t);
    const __m256i at = _mm256_and_si256(mask,
      _mm256_add_epi32(
        _mm256_mullo_epi32(_mm256_add_epi32(_mm256_mullo_epi32(k, sliceStride), j), rowStride), i));
    const __m256i word = _mm256_min_epi32(at, lastWord);
    const __m256i shift = _mm256_slli_epi32(_mm256_sub_epi32(at, word), 3);
    // Lanes outside the box keep `saturated`: no load.
    const __m256i gathered = _mm256_mask_i32gather_epi32(saturated, base, word, mask, 1);
    const __m256i code = _mm256_and_si256(_mm256_srlv_epi32(gathered, shift), byte);
    const __m256i isInside = _mm256_cmpeq_epi32(code, insideCode);
    const __m256i add = _mm256_andnot_si256(isInside, code);
    if (s.Bounded && (b & 15) == 15)
    {
      // The check before voxel 8 b + 7: the block's first seven lanes only.
      s.Bins = flushedBins + Sum8(bins) + Sum8(_mm256_and_si256(add, firstSeven));
      s.Inside = flushedInside + Sum8(inside) - Sum8(_mm256_and_si256(isInside, firstSeven));
      if (s.OverBudget(8 * b + 7))
      {
        return false;
      }
    }
    bins = _mm256_add_epi32(bins, add);
    inside = _mm256_sub_epi32(inside, isInside);
    if ((b & 0xffff) == 0xffff)
    {
      flushedBins += Sum8(bins);
      flushedInside += Sum8(inside);
      bins = _mm256_setzero_si256();
      inside = _mm256_setzero_si256();
    }
  }
  s.Bins = flushedBins + Sum8(bins);
  s.Inside = flushedInside + Sum8(inside);
  return PassRange(points, 8 * blocks, count, s);
}

#endif

#if defined(SHAPESIM_MATCHER_AVX512)
#define SHAPESIM_AVX512 __attribute__((target("avx512f")))
// GCC 12's AVX-512 intrinsics start from `__m512i __Y = __Y;` (the
// "undefined" source of unmasked operations), which -Wmaybe-uninitialized
// reports in every caller (GCC bug 105593, fixed in GCC 13): off for these
// functions only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

// Sixteen voxels at p (x y z interleaved): coordinate o of voxel l is float
// 3 l + o of the 48, taken from the first two vectors, then the third.
SHAPESIM_AVX512 inline __m512 Coordinate16(__m512 a, __m512 b, __m512 c, int o)
{
  alignas(64) int first[16], second[16];
  for (int l = 0; l < 16; ++l)
  {
    const int at = 3 * l + o;
    first[l] = at < 32 ? at : 0;
    second[l] = at < 32 ? l : 16 + at - 32;
  }
  const __m512 ab = _mm512_permutex2var_ps(a, _mm512_load_si512(first), b);
  return _mm512_permutex2var_ps(ab, _mm512_load_si512(second), c);
}

SHAPESIM_AVX512 inline __m512 Row16(const float* m, float h, __m512 x, __m512 y, __m512 z)
{
  return _mm512_add_ps(_mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(_mm512_set1_ps(m[0]), x),
                                       _mm512_mul_ps(_mm512_set1_ps(m[1]), y)),
                         _mm512_mul_ps(_mm512_set1_ps(m[2]), z)),
    _mm512_set1_ps(h));
}

// PassAVX2 with sixteen lanes (AVX-512F): the same operations, counts and
// budget checks (the one before voxel 128 g + 127 splits block 8 g + 7
// after its fifteenth lane).
SHAPESIM_AVX512 bool PassAVX512(const std::vector<float>& points, size_t count, PassState& s)
{
  const size_t blocks = count / 16;
  const __m512 zero = _mm512_setzero_ps();
  const __m512 nx = _mm512_set1_ps(static_cast<float>(s.Nx));
  const __m512 ny = _mm512_set1_ps(static_cast<float>(s.Ny));
  const __m512 nz = _mm512_set1_ps(static_cast<float>(s.Nz));
  const __m512i rowStride = _mm512_set1_epi32(s.Nx);
  const __m512i sliceStride = _mm512_set1_epi32(s.Ny);
  const __m512i lastWord = _mm512_set1_epi32(s.Nx * s.Ny * s.Nz - 4);
  const __m512i saturated = _mm512_set1_epi32(static_cast<int>(s.Saturated));
  const __m512i byte = _mm512_set1_epi32(0xff);
  const __m512i insideCode = _mm512_set1_epi32(vtkShapeSimShapeDescriptor::InsideCode);
  const __mmask16 firstFifteen = 0x7fff;
  __m512i bins = _mm512_setzero_si512();
  long long flushedBins = s.Bins, inside = s.Inside;
  const float* p = points.data();
  for (size_t b = 0; b < blocks; ++b, p += 48)
  {
    const __m512 va = _mm512_loadu_ps(p), vb = _mm512_loadu_ps(p + 16),
                 vc = _mm512_loadu_ps(p + 32);
    const __m512 x = Coordinate16(va, vb, vc, 0), y = Coordinate16(va, vb, vc, 1),
                 z = Coordinate16(va, vb, vc, 2);
    const __m512 u = Row16(s.M, s.Hx, x, y, z);
    const __m512 w = Row16(s.M + 3, s.Hy, x, y, z);
    const __m512 t = Row16(s.M + 6, s.Hz, x, y, z);
    const __mmask16 in =
      _mm512_cmp_ps_mask(u, zero, _CMP_GE_OQ) & _mm512_cmp_ps_mask(u, nx, _CMP_LT_OQ) &
      _mm512_cmp_ps_mask(w, zero, _CMP_GE_OQ) & _mm512_cmp_ps_mask(w, ny, _CMP_LT_OQ) &
      _mm512_cmp_ps_mask(t, zero, _CMP_GE_OQ) & _mm512_cmp_ps_mask(t, nz, _CMP_LT_OQ);
    const __m512i i = _mm512_cvttps_epi32(u), j = _mm512_cvttps_epi32(w),
                  k = _mm512_cvttps_epi32(t);
    const __m512i at = _mm512_maskz_mov_epi32(in,
      _mm512_add_epi32(
        _mm512_mullo_epi32(_mm512_add_epi32(_mm512_mullo_epi32(k, sliceStride), j), rowStride), i));
    const __m512i word = _mm512_min_epi32(at, lastWord);
    const __m512i shift = _mm512_slli_epi32(_mm512_sub_epi32(at, word), 3);
    const __m512i gathered = _mm512_mask_i32gather_epi32(saturated, in, word, s.Codes, 1);
    const __m512i code = _mm512_and_si512(_mm512_srlv_epi32(gathered, shift), byte);
    const __mmask16 isInside = _mm512_cmpeq_epi32_mask(code, insideCode);
    const __m512i add = _mm512_maskz_mov_epi32(static_cast<__mmask16>(~isInside), code);
    if (s.Bounded && (b & 7) == 7)
    {
      // The check before voxel 16 b + 15: the block's first fifteen lanes.
      s.Bins = flushedBins + _mm512_reduce_add_epi32(bins) +
               _mm512_reduce_add_epi32(_mm512_maskz_mov_epi32(firstFifteen, add));
      s.Inside = inside + __builtin_popcount(static_cast<unsigned>(isInside & firstFifteen));
      if (s.OverBudget(16 * b + 15))
      {
        return false;
      }
    }
    bins = _mm512_add_epi32(bins, add);
    inside += __builtin_popcount(static_cast<unsigned>(isInside));
    if ((b & 0xffff) == 0xffff)
    {
      flushedBins += _mm512_reduce_add_epi32(bins);
      bins = _mm512_setzero_si512();
    }
  }
  s.Bins = flushedBins + _mm512_reduce_add_epi32(bins);
  s.Inside = inside;
  return PassRange(points, 16 * blocks, count, s);
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#endif

// The widest vector loop this build and CPU have (1: the scalar loop).
int WidestPasses()
{
  static const int widest = []
  {
#if defined(SHAPESIM_MATCHER_AVX512)
    if (__builtin_cpu_supports("avx512f"))
    {
      return 16;
    }
#endif
#if defined(SHAPESIM_MATCHER_AVX2)
    if (__builtin_cpu_supports("avx2"))
    {
      return 8;
    }
#endif
    return 1;
  }();
  return widest;
}

std::atomic<int> PassWidth{ WidestPasses() };

// The pose and box of a pass over `fixed`.
PassState StartPass(const Rotation& r,
  const Eigen::Vector3d& shift,
  const vtkShapeSimPreparedShape& fixed)
{
  PassState s;
  for (int e = 0; e < 9; ++e)
  {
    s.M[e] = static_cast<float>(r(e / 3, e % 3));
  }
  s.Nx = 2 * fixed.Half[0];
  s.Ny = 2 * fixed.Half[1];
  s.Nz = 2 * fixed.Half[2];
  s.Hx = static_cast<float>(fixed.Half[0] + shift[0]);
  s.Hy = static_cast<float>(fixed.Half[1] + shift[1]);
  s.Hz = static_cast<float>(fixed.Half[2] + shift[2]);
  s.Codes = fixed.Codes.data();
  return s;
}

// Decodes the pending tiles of `fixed` that a pass of `points` in the pose
// (r, shift) reads: the voxel each point lands on as PassRange computes it
// (the same float operations, so the same voxel as every pass width).
void DecodeTilesRead(const std::vector<float>& points,
  const Rotation& r,
  const Eigen::Vector3d& shift,
  const vtkShapeSimPreparedShape& fixed)
{
  vtkShapeSimPendingCodes& pending = fixed.Pending;
  if (pending.Remaining == 0 || fixed.Codes.size() != static_cast<size_t>(pending.Dims[0]) *
                                                        pending.Dims[1] * pending.Dims[2])
  {
    return;
  }
  const PassState s = StartPass(r, shift, fixed);
  const float* m = s.M;
  const int tx = pending.Tiles[0], ty = pending.Tiles[1];
  const int sx = pending.Shift[0], sy = pending.Shift[1], sz = pending.Shift[2];
  const unsigned char* ready = pending.Ready.data();
  const size_t count = points.size() / 3;
  for (size_t v = 0; v < count; ++v)
  {
    const float x = points[3 * v], y = points[3 * v + 1], z = points[3 * v + 2];
    const float u = m[0] * x + m[1] * y + m[2] * z + s.Hx;
    const float w = m[3] * x + m[4] * y + m[5] * z + s.Hy;
    const float t = m[6] * x + m[7] * y + m[8] * z + s.Hz;
    if (u < 0.0f || w < 0.0f || t < 0.0f)
    {
      continue;
    }
    const int i = static_cast<int>(u), j = static_cast<int>(w), k = static_cast<int>(t);
    if (i >= s.Nx || j >= s.Ny || k >= s.Nz)
    {
      continue;
    }
    const size_t tile =
      (static_cast<size_t>(k >> sz) * ty + static_cast<size_t>(j >> sy)) * tx + (i >> sx);
    if (!ready[tile])
    {
      vtkShapeSimExteriorCodeCoding::DecodeTile(pending, tile, fixed.Codes.data());
      if (pending.Remaining == 0)
      {
        return;
      }
    }
  }
}

// One pass: the voxels `points` (lattice units) of a shape, moved by (r, shift),
// looked up in `fixed`'s codes. Outside the fixed box a voxel is farther than
// d_max from the fixed shape: in no hull. With a criterion and a finite
// budget (in voxels outside for dV, in bins for NVE) the pass stops as soon
// as its cost exceeds the budget.
PassResult Pass(const std::vector<float>& points,
  const Rotation& r,
  const Eigen::Vector3d& shift,
  const vtkShapeSimPreparedShape& fixed,
  int criterion = -1,
  double budget = std::numeric_limits<double>::infinity())
{
  PassResult result;
  PassState s = StartPass(r, shift, fixed);
  s.Saturated = fixed.NumberOfBins;
  s.Bounded = criterion >= 0 && budget < std::numeric_limits<double>::infinity();
  s.VolumeError = criterion == vtkShapeSimDescriptorMatcher::VolumeError;
  s.Budget = budget;
  const size_t count = points.size() / 3;
  bool finished = false;
  // The vector loops: 32-bit lane indices, so boxes below 2^31 codes (and
  // at least the four codes of the last word).
  const double box = static_cast<double>(s.Nx) * s.Ny * s.Nz;
  const bool vector =
    box >= 4.0 && box < 2147483647.0 && fixed.Codes.size() == static_cast<size_t>(box);
  const int width = vector ? PassWidth.load(std::memory_order_relaxed) : 1;
  switch (width)
  {
#if defined(SHAPESIM_MATCHER_AVX512)
    case 16:
      finished = PassAVX512(points, count, s);
      break;
#endif
#if defined(SHAPESIM_MATCHER_AVX2)
    case 8:
      finished = PassAVX2(points, count, s);
      break;
#endif
    default:
      finished = PassRange(points, 0, count, s);
  }
  if (!finished)
  {
    result.Aborted = true;
    return result;
  }
  result.Voxels = static_cast<long long>(count);
  result.Inside = s.Inside;
  result.Bins = s.Bins;
  return result;
}

// dV estimated on both samples: the choice of pose is symmetric in A and B.
// The criterion on the samples of both shapes, or infinity once it exceeds
// `bound` (the pose cannot beat the best so far).
double SampledCriterion(const vtkShapeSimPreparedShape& a,
  const vtkShapeSimPreparedShape& b,
  const Pose& pose,
  bool fine,
  int criterion,
  double bound = std::numeric_limits<double>::infinity())
{
  const auto& sampleA = fine ? a.FineSample : a.Sample;
  const auto& sampleB = fine ? b.FineSample : b.Sample;
  const double countA = static_cast<double>(sampleA.size() / 3);
  const double countB = static_cast<double>(sampleB.size() / 3);
  const bool nve = criterion == vtkShapeSimDescriptorMatcher::VolumeError;
  // Ranked by bins, every pass reads exact codes: the pending tiles this
  // pose's samples land on are decoded first (by voxels outside it needs
  // only which codes are inside, always exact).
  if (nve)
  {
    DecodeTilesRead(sampleA, pose.R, pose.Shift, b);
    DecodeTilesRead(sampleB, pose.InverseR(), pose.InverseShift(), a);
  }
  // Score = costA / countA + costB / countB, cost = bins (NVE) or voxels outside (dV).
  const PassResult ab = Pass(sampleA, pose.R, pose.Shift, b, criterion, bound * countA);
  if (ab.Aborted)
  {
    return std::numeric_limits<double>::infinity();
  }
  const double partA = (nve ? static_cast<double>(ab.Bins) : countA - ab.Inside) / countA;
  const PassResult ba =
    Pass(sampleB, pose.InverseR(), pose.InverseShift(), a, criterion, (bound - partA) * countB);
  if (ba.Aborted)
  {
    return std::numeric_limits<double>::infinity();
  }
  return partA + (nve ? static_cast<double>(ba.Bins) : countB - ba.Inside) / countB;
}

Rotation AxisRotation(int axis, double radians)
{
  return Eigen::AngleAxisd(radians, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}
}

//------------------------------------------------------------------------------
vtkShapeSimDescriptorMatcher::vtkShapeSimDescriptorMatcher()
{
  // The ranking on samples is followed by the refinement: see the header.
  this->PoseCandidates->SetOrder(vtkShapeSimPoseCandidates::SweepOutermost);
  this->PoseCandidates->SetSweepStep(30.0);
  this->PoseCandidates->SetSphericalSamples(0);
}
vtkShapeSimDescriptorMatcher::~vtkShapeSimDescriptorMatcher() = default;

//------------------------------------------------------------------------------
int vtkShapeSimDescriptorMatching::GetWidestPasses()
{
  return WidestPasses();
}

void vtkShapeSimDescriptorMatching::SetPassWidth(int lanes)
{
  // The widest loop the CPU has that is not wider than asked.
  int width = 1;
  for (int w : { 8, 16 })
  {
    if (w <= lanes && w <= WidestPasses())
    {
      width = w;
    }
  }
  PassWidth.store(width);
}

int vtkShapeSimDescriptorMatching::GetPassWidth()
{
  return PassWidth.load();
}

//------------------------------------------------------------------------------
std::shared_ptr<const vtkShapeSimPreparedShape> vtkShapeSimDescriptorMatching::Prepare(
  vtkImageData* descriptor,
  std::string* error,
  int sampleSize,
  int fineSampleSize)
{
  auto fail = [&](const std::string& message)
  {
    if (error)
    {
      *error = message;
    }
    return std::shared_ptr<const vtkShapeSimPreparedShape>();
  };
  if (!descriptor)
  {
    return fail("no descriptor");
  }
  auto* codes =
    vtkUnsignedCharArray::SafeDownCast(descriptor->GetPointData()->GetArray("ExteriorBin"));
  vtkFieldData* fd = descriptor->GetFieldData();
  vtkDataArray* matrix = fd->GetArray("CanonicalMatrix");
  vtkDataArray* volume = fd->GetArray("Volume");
  vtkDataArray* moments = fd->GetArray("CanonicalMoments");
  vtkDataArray* resolution = fd->GetArray("Resolution");
  vtkDataArray* bins = fd->GetArray("NumberOfBins");
  if (!codes || !matrix || matrix->GetNumberOfValues() != 16 || !volume || !moments ||
      moments->GetNumberOfValues() != 3 || !resolution || !bins)
  {
    return fail("not a shape descriptor (ExteriorBin or its field data missing)");
  }
  auto shape = std::make_shared<vtkShapeSimPreparedShape>();
  int dims[3];
  descriptor->GetDimensions(dims);
  for (int a = 0; a < 3; ++a)
  {
    if (dims[a] < 2 || dims[a] % 2 != 0)
    {
      return fail("descriptor box is not symmetric about the origin");
    }
    shape->Half[a] = dims[a] / 2;
  }
  const size_t count = static_cast<size_t>(dims[0]) * dims[1] * dims[2];
  if (static_cast<size_t>(codes->GetNumberOfValues()) != count)
  {
    return fail("descriptor codes do not fill its box");
  }
  shape->Codes.assign(codes->GetPointer(0), codes->GetPointer(0) + count);
  for (int i = 0; i < 16; ++i)
  {
    shape->CanonicalMatrix[i] = matrix->GetComponent(i, 0);
  }
  shape->Volume = volume->GetComponent(0, 0);
  for (int a = 0; a < 3; ++a)
  {
    shape->Moments[a] = moments->GetComponent(a, 0);
  }
  shape->Resolution = static_cast<int>(resolution->GetComponent(0, 0));
  shape->NumberOfBins = static_cast<int>(bins->GetComponent(0, 0));
  if (shape->NumberOfBins < 1 || shape->NumberOfBins > 254 || shape->Resolution < 1)
  {
    return fail("descriptor has an invalid resolution or number of bins");
  }

  if (!BuildVoxelLists(*shape, sampleSize, fineSampleSize))
  {
    return fail("descriptor has no occupied voxel");
  }
  return shape;
}

//------------------------------------------------------------------------------
bool vtkShapeSimDescriptorMatching::BuildVoxelLists(vtkShapeSimPreparedShape& shape,
  int sampleSize,
  int fineSampleSize,
  size_t from,
  size_t to)
{
  // Occupied voxel centres in lattice units: index i -> i - Half + 1/2. The
  // vectors keep their capacity, so a reused Shape allocates nothing.
  const int nx = 2 * shape.Half[0], ny = 2 * shape.Half[1], nz = 2 * shape.Half[2];
  shape.Voxels.clear();
  shape.Sample.clear();
  shape.FineSample.clear();
  if (shape.Codes.size() != static_cast<size_t>(nx) * ny * nz)
  {
    return false;
  }
  // In the box's order (x fastest): memchr jumps to each run of inside
  // codes, whose voxels follow one another along x (a run may go on into
  // the next row).
  const unsigned char* codes = shape.Codes.data();
  const unsigned char* const end = codes + std::min(to, shape.Codes.size());
  for (const unsigned char* p = codes + std::min(from, shape.Codes.size());
       p < end && (p = static_cast<const unsigned char*>(
                     std::memchr(p, vtkShapeSimShapeDescriptor::InsideCode, end - p))) != nullptr;)
  {
    const size_t at = static_cast<size_t>(p - codes);
    int i = static_cast<int>(at % nx);
    int j = static_cast<int>((at / nx) % ny);
    int k = static_cast<int>(at / (static_cast<size_t>(nx) * ny));
    for (; p < end && *p == vtkShapeSimShapeDescriptor::InsideCode; ++p)
    {
      shape.Voxels.push_back(static_cast<float>(i - shape.Half[0]) + 0.5f);
      shape.Voxels.push_back(static_cast<float>(j - shape.Half[1]) + 0.5f);
      shape.Voxels.push_back(static_cast<float>(k - shape.Half[2]) + 0.5f);
      if (++i == nx)
      {
        i = 0;
        if (++j == ny)
        {
          j = 0;
          ++k;
        }
      }
    }
  }
  const size_t occupied = shape.CountOccupied();
  if (occupied == 0)
  {
    return false;
  }
  auto subsample = [&](std::vector<float>& sample, int size)
  {
    const size_t stride = std::max<size_t>(1, occupied / static_cast<size_t>(std::max(1, size)));
    for (size_t v = 0; v < occupied; v += stride)
    {
      sample.insert(sample.end(), shape.Voxels.begin() + 3 * v, shape.Voxels.begin() + 3 * v + 3);
    }
  };
  subsample(shape.Sample, sampleSize);
  subsample(shape.FineSample, fineSampleSize);
  return true;
}

//------------------------------------------------------------------------------
bool vtkShapeSimDescriptorMatching::DecodePending(const vtkShapeSimPreparedShape& shape)
{
  vtkShapeSimPendingCodes& pending = shape.Pending;
  if (pending.Remaining > 0 && shape.Codes.size() == static_cast<size_t>(pending.Dims[0]) *
                                                       pending.Dims[1] * pending.Dims[2])
  {
    for (size_t t = 0; t < pending.Ready.size() && pending.Remaining > 0; ++t)
    {
      vtkShapeSimExteriorCodeCoding::DecodeTile(pending, t, shape.Codes.data());
    }
  }
  return pending.Error.empty();
}

//------------------------------------------------------------------------------
vtkShapeSimMatchResult vtkShapeSimDescriptorMatching::Score(const vtkShapeSimPreparedShape& a,
  const vtkShapeSimPreparedShape& b,
  const double rotation[9],
  const double translation[3])
{
  Pose pose;
  for (int i = 0; i < 9; ++i)
  {
    pose.R(i / 3, i % 3) = rotation[i];
  }
  for (int i = 0; i < 3 && translation; ++i)
  {
    pose.Shift[i] = translation[i] * a.Resolution; // canonical units -> lattice units
  }
  // The bins of this pose are exact: what it reads of pending codes first.
  DecodeTilesRead(a.Voxels, pose.R, pose.Shift, b);
  DecodeTilesRead(b.Voxels, pose.InverseR(), pose.InverseShift(), a);
  const PassResult ab = Pass(a.Voxels, pose.R, pose.Shift, b);
  const PassResult ba = Pass(b.Voxels, pose.InverseR(), pose.InverseShift(), a);
  vtkShapeSimMatchResult result;
  result.NVEAB = static_cast<double>(ab.Bins) / static_cast<double>(ab.Voxels);
  result.NVEBA = static_cast<double>(ba.Bins) / static_cast<double>(ba.Voxels);
  result.NVE = result.NVEAB + result.NVEBA;
  const double both = 0.5 * static_cast<double>(ab.Inside + ba.Inside);
  const double mean = 0.5 * static_cast<double>(ab.Voxels + ba.Voxels);
  result.SymmetricDifference = (static_cast<double>(ab.Voxels + ba.Voxels) - 2.0 * both) / mean;
  std::copy(rotation, rotation + 9, result.Rotation);
  for (int i = 0; i < 3; ++i)
  {
    result.Translation[i] = translation ? translation[i] : 0.0;
  }
  result.Reflected = pose.R.determinant() < 0.0;

  // A input -> B input: B's canonical inverse * (R, t) * A's canonical.
  vtkNew<vtkMatrix4x4> canonicalA, canonicalB, move, product, total;
  canonicalA->DeepCopy(a.CanonicalMatrix);
  canonicalB->DeepCopy(b.CanonicalMatrix);
  canonicalB->Invert();
  for (int i = 0; i < 3; ++i)
  {
    for (int j = 0; j < 3; ++j)
    {
      move->SetElement(i, j, pose.R(i, j));
    }
    move->SetElement(i, 3, result.Translation[i]);
  }
  vtkMatrix4x4::Multiply4x4(move, canonicalA, product);
  vtkMatrix4x4::Multiply4x4(canonicalB, product, total);
  for (int i = 0; i < 16; ++i)
  {
    result.Transform[i] = total->GetElement(i / 4, i % 4);
  }
  result.Scale = std::cbrt(b.Volume / a.Volume);
  return result;
}

//------------------------------------------------------------------------------
vtkShapeSimMatchResult vtkShapeSimDescriptorMatching::Compare(
  const vtkShapeSimDescriptorMatcher* matcher,
  const vtkShapeSimPreparedShape& a,
  const vtkShapeSimPreparedShape& b)
{
  std::vector<double> candidates;
  matcher->PoseCandidates->GenerateRotations(a.Moments, b.Moments, candidates);

  Pose best;
  double bestScore = std::numeric_limits<double>::infinity();
  const int count = static_cast<int>(candidates.size() / 9);
  for (int c = 0; c < count; ++c)
  {
    Pose pose;
    for (int i = 0; i < 9; ++i)
    {
      pose.R(i / 3, i % 3) = candidates[9 * c + i];
    }
    const double score = SampledCriterion(a, b, pose, false, matcher->PoseCriterion, bestScore);
    if (score < bestScore)
    {
      bestScore = score;
      best = pose;
    }
  }
  int tried = count;

  if (matcher->RefinePose)
  {
    // Coordinate descent over small rotations about B's canonical axes: the
    // coarse steps on the small sample, the last (1 degree) on the larger.
    bool fine = false;
    // The best candidate's score is already this one (the same pose and
    // sample, not cut short: it became the best), unless none was tried.
    if (count == 0 || !(bestScore < std::numeric_limits<double>::infinity()))
    {
      bestScore = SampledCriterion(a, b, best, fine, matcher->PoseCriterion);
    }
    for (double degrees : { 8.0, 4.0, 2.0, 1.0 })
    {
      if (degrees < 1.5 && !fine)
      {
        fine = true;
        bestScore = SampledCriterion(a, b, best, fine, matcher->PoseCriterion);
      }
      bool improved = true;
      // The move (2 move + side) that last improved the pose in this step
      // size's first round: the moves after it were tried from the pose
      // the second round starts from, so until the second round improves
      // it they would be the same poses with the same scores, not better.
      int lastImprovement = -1;
      for (int round = 0; improved && round < 2; ++round)
      {
        improved = false;
        const int knownAfter = round == 0 ? std::numeric_limits<int>::max() : lastImprovement;
        int slot = -1;
        // Three rotations about B's canonical axes (about the origin), and
        // with RefineTranslation three shifts of a voxel * degrees / 4.
        const int moves = matcher->RefineTranslation ? 6 : 3;
        for (int move = 0; move < moves; ++move)
        {
          for (double sign : { -1.0, 1.0 })
          {
            ++slot;
            if (!improved && slot > knownAfter)
            {
              ++tried; // counted as tried, as the pose search always did
              continue;
            }
            Pose pose = best;
            if (move < 3)
            {
              const Rotation turn = AxisRotation(move, sign * degrees * M_PI / 180.0);
              pose.R = turn * best.R;
              pose.Shift = turn * best.Shift;
            }
            else
            {
              pose.Shift[move - 3] += sign * degrees / 4.0;
            }
            const double score =
              SampledCriterion(a, b, pose, fine, matcher->PoseCriterion, bestScore);
            ++tried;
            if (score < bestScore - 1e-12)
            {
              bestScore = score;
              best = pose;
              improved = true;
              if (round == 0)
              {
                lastImprovement = slot;
              }
            }
          }
        }
      }
    }
  }

  double rotation[9], translation[3];
  for (int i = 0; i < 9; ++i)
  {
    rotation[i] = best.R(i / 3, i % 3);
  }
  for (int i = 0; i < 3; ++i)
  {
    translation[i] = best.Shift[i] / b.Resolution;
  }
  vtkShapeSimMatchResult result = Score(a, b, rotation, translation);
  result.CandidatesTried = tried;
  return result;
}

vtkMTimeType vtkShapeSimDescriptorMatcher::GetMTime()
{
  return std::max(this->Superclass::GetMTime(), this->PoseCandidates->GetMTime());
}

void vtkShapeSimDescriptorMatcher::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "PoseCandidates:\n";
  this->PoseCandidates->PrintSelf(os, indent.GetNextIndent());
  os << indent << "RefinePose: " << this->RefinePose << "\n";
  os << indent << "RefineTranslation: " << this->RefineTranslation << "\n";
  os << indent << "PoseCriterion: " << this->PoseCriterion << "\n";
}

//------------------------------------------------------------------------------
namespace
{
// Both descriptors prepared, or null after a VTK error of `matcher`.
bool PreparePair(vtkShapeSimDescriptorMatcher* matcher,
  vtkImageData* query,
  vtkImageData* candidate,
  std::shared_ptr<const vtkShapeSimPreparedShape>& a,
  std::shared_ptr<const vtkShapeSimPreparedShape>& b)
{
  std::string error;
  a = query ? vtkShapeSimDescriptorMatching::Prepare(query, &error) : nullptr;
  if (!a)
  {
    vtkErrorWithObjectMacro(
      matcher, << "query: " << (query ? error : std::string("no descriptor")));
    return false;
  }
  b = candidate ? vtkShapeSimDescriptorMatching::Prepare(candidate, &error) : nullptr;
  if (!b)
  {
    vtkErrorWithObjectMacro(
      matcher, << "candidate: " << (candidate ? error : std::string("no descriptor")));
    return false;
  }
  if (a->Resolution != b->Resolution || a->NumberOfBins != b->NumberOfBins)
  {
    vtkErrorWithObjectMacro(matcher,
      << "the descriptors are not on one lattice (resolution " << a->Resolution << " / "
      << b->Resolution << ", bins " << a->NumberOfBins << " / " << b->NumberOfBins << ")");
    return false;
  }
  return true;
}

double ReportResult(const vtkShapeSimMatchResult& score, vtkTable* result)
{
  if (result)
  {
    vtkShapeSimDescriptorMatching::InitializeResultTable(result);
    vtkShapeSimDescriptorMatching::AppendResult(result, score);
  }
  return score.NVE;
}
}

double vtkShapeSimDescriptorMatcher::CompareDescriptors(vtkImageData* query,
  vtkImageData* candidate,
  vtkTable* result)
{
  std::shared_ptr<const vtkShapeSimPreparedShape> a, b;
  if (!PreparePair(this, query, candidate, a, b))
  {
    return -1.0;
  }
  return ReportResult(vtkShapeSimDescriptorMatching::Compare(this, *a, *b), result);
}

double vtkShapeSimDescriptorMatcher::ScoreDescriptors(vtkImageData* query,
  vtkImageData* candidate,
  const double rotation[9],
  const double translation[3],
  vtkTable* result)
{
  std::shared_ptr<const vtkShapeSimPreparedShape> a, b;
  if (!PreparePair(this, query, candidate, a, b))
  {
    return -1.0;
  }
  return ReportResult(vtkShapeSimDescriptorMatching::Score(*a, *b, rotation, translation), result);
}

//------------------------------------------------------------------------------
void vtkShapeSimDescriptorMatching::InitializeResultTable(vtkTable* table,
  const std::vector<std::string>& leading)
{
  table->Initialize();
  for (const std::string& name : leading)
  {
    vtkNew<vtkStringArray> column;
    column->SetName(name.c_str());
    table->AddColumn(column);
  }
  for (const char* name : { "nve", "nve_ab", "nve_ba", "symmetric_difference", "scale" })
  {
    vtkNew<vtkDoubleArray> column;
    column->SetName(name);
    table->AddColumn(column);
  }
  for (const char* name : { "reflected", "candidates_tried" })
  {
    vtkNew<vtkIntArray> column;
    column->SetName(name);
    table->AddColumn(column);
  }
  vtkNew<vtkDoubleArray> transform;
  transform->SetName("transform");
  transform->SetNumberOfComponents(16);
  table->AddColumn(transform);
}

void vtkShapeSimDescriptorMatching::AppendResult(vtkTable* table,
  const vtkShapeSimMatchResult& result)
{
  const auto value = [table](const char* name)
  { return vtkDataArray::SafeDownCast(table->GetColumnByName(name)); };
  value("nve")->InsertNextTuple1(result.NVE);
  value("nve_ab")->InsertNextTuple1(result.NVEAB);
  value("nve_ba")->InsertNextTuple1(result.NVEBA);
  value("symmetric_difference")->InsertNextTuple1(result.SymmetricDifference);
  value("scale")->InsertNextTuple1(result.Scale);
  value("reflected")->InsertNextTuple1(result.Reflected ? 1 : 0);
  value("candidates_tried")->InsertNextTuple1(result.CandidatesTried);
  value("transform")->InsertNextTuple(result.Transform);
}
