#include "vtkShapeSimWindingNumber.h"

#include "vtkShapeSimGridLineCrossings.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numeric>

vtkStandardNewMacro(vtkShapeSimWindingNumber);

namespace
{
using Vec3 = std::array<double, 3>;
constexpr int LeafSize = 8;
constexpr double InverseFourPi = 0.25 / M_PI;
// Longest edge^2 over twice the area above which a triangle counts as a
// sliver (an equilateral triangle has 1.15, half a square 2).
constexpr double SliverRatio = 8.0;

inline Vec3 Sub(const Vec3& a, const double* b)
{
  return { a[0] - b[0], a[1] - b[1], a[2] - b[2] };
}
inline double Dot(const Vec3& a, const Vec3& b)
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
inline Vec3 Cross(const Vec3& a, const Vec3& b)
{
  return { a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0] };
}
inline double Norm(const Vec3& a)
{
  return std::sqrt(Dot(a, a));
}

// Signed solid angle of triangle (a, b, c) seen from q (van Oosterom &
// Strackee 1983); positive when q sees the triangle wound counter-clockwise.
inline double SolidAngle(const Vec3& pa, const Vec3& pb, const Vec3& pc, const double* q)
{
  const Vec3 a = Sub(pa, q), b = Sub(pb, q), c = Sub(pc, q);
  const double la = Norm(a), lb = Norm(b), lc = Norm(c);
  const double numerator = Dot(a, Cross(b, c));
  const double denominator = la * lb * lc + Dot(a, b) * lc + Dot(a, c) * lb + Dot(b, c) * la;
  return 2.0 * std::atan2(numerator, denominator);
}
}

bool vtkShapeSimWindingNumber::SetSurface(vtkPolyData* surface)
{
  std::vector<int64_t> ids;
  vtkPoints* points = surface ? surface->GetPoints() : nullptr;
  if (!points || !surface->GetPolys())
  {
    return this->SetTriangles(0, nullptr, 0, nullptr);
  }
  std::vector<double> xyz(3 * static_cast<size_t>(points->GetNumberOfPoints()));
  for (vtkIdType i = 0; i < points->GetNumberOfPoints(); ++i)
  {
    points->GetPoint(i, xyz.data() + 3 * i);
  }
  auto cells = vtk::TakeSmartPointer(surface->GetPolys()->NewIterator());
  for (cells->GoToFirstCell(); !cells->IsDoneWithTraversal(); cells->GoToNextCell())
  {
    vtkIdType n;
    const vtkIdType* cell;
    cells->GetCurrentCell(n, cell);
    for (vtkIdType k = 1; k + 1 < n; ++k)
    {
      ids.insert(ids.end(), { cell[0], cell[k], cell[k + 1] });
    }
  }
  return this->SetTriangles(
    points->GetNumberOfPoints(), xyz.data(), static_cast<int64_t>(ids.size() / 3), ids.data());
}

bool vtkShapeSimWindingNumber::SetTriangles(int64_t numberOfPoints,
  const double* points,
  int64_t numberOfTriangles,
  const int64_t* triangles)
{
  this->SurfaceA.clear();
  this->SurfaceB.clear();
  this->SurfaceC.clear();
  this->A.clear();
  this->B.clear();
  this->C.clear();
  this->Nodes.clear();
  this->TreeBuilt.store(false);
  this->OpenEdges.clear();
  this->Modified();
  auto point = [&](int64_t id) {
    return Vec3{ points[3 * id], points[3 * id + 1], points[3 * id + 2] };
  };
  for (int64_t t = 0; t < numberOfTriangles; ++t)
  {
    const int64_t* ids = triangles + 3 * t;
    if (ids[0] < 0 || ids[1] < 0 || ids[2] < 0 || ids[0] >= numberOfPoints ||
        ids[1] >= numberOfPoints || ids[2] >= numberOfPoints)
    {
      continue;
    }
    this->SurfaceA.push_back(point(ids[0]));
    this->SurfaceB.push_back(point(ids[1]));
    this->SurfaceC.push_back(point(ids[2]));
  }
  if (this->SurfaceA.empty())
  {
    return false;
  }
  this->FindOpenEdges(numberOfPoints, points, numberOfTriangles, triangles);
  for (int d = 0; d < 3; ++d)
  {
    this->BoundsMin[d] = std::numeric_limits<double>::infinity();
    this->BoundsMax[d] = -std::numeric_limits<double>::infinity();
  }
  for (const auto* corners : { &this->SurfaceA, &this->SurfaceB, &this->SurfaceC })
  {
    for (const Vec3& p : *corners)
    {
      for (int d = 0; d < 3; ++d)
      {
        this->BoundsMin[d] = std::min(this->BoundsMin[d], p[d]);
        this->BoundsMax[d] = std::max(this->BoundsMax[d], p[d]);
      }
    }
  }
  return true;
}

void vtkShapeSimWindingNumber::EnsureTree() const
{
  if (this->TreeBuilt.load(std::memory_order_acquire))
  {
    return;
  }
  std::lock_guard<std::mutex> lock(this->TreeMutex);
  if (!this->TreeBuilt.load(std::memory_order_relaxed))
  {
    // The tree is a cache of the triangles SetTriangles stored: built on
    // first use, so a closed surface whose grid the crossing walk decides
    // whole never pays for it.
    const_cast<vtkShapeSimWindingNumber*>(this)->BuildTree();
    this->TreeBuilt.store(true, std::memory_order_release);
  }
}

int64_t vtkShapeSimWindingNumber::GetNumberOfTriangles() const
{
  this->EnsureTree();
  return static_cast<int64_t>(this->A.size());
}

void vtkShapeSimWindingNumber::BuildTree()
{
  this->Nodes.clear();
  if (this->SurfaceA.empty())
  {
    return;
  }
  this->A = this->SurfaceA;
  this->B = this->SurfaceB;
  this->C = this->SurfaceC;
  this->BisectLongTriangles();
  std::vector<int32_t> order(this->A.size());
  std::iota(order.begin(), order.end(), 0);
  this->Nodes.reserve(2 * this->A.size() / LeafSize + 2);
  this->BuildNode(0, static_cast<int32_t>(order.size()), order);
  // Corners in tree order, so a leaf reads contiguous memory.
  std::vector<Vec3> a(order.size()), b(order.size()), c(order.size());
  for (size_t s = 0; s < order.size(); ++s)
  {
    a[s] = this->A[order[s]];
    b[s] = this->B[order[s]];
    c[s] = this->C[order[s]];
  }
  this->A.swap(a);
  this->B.swap(b);
  this->C.swap(c);
}

// Edges whose two directions the triangles do not use equally often: a
// hole's rim, a seam between patches wound against each other, a
// non-manifold edge with an odd fan. Away from the triangles the gradient of
// w is the Biot-Savart field of these edges alone (the solid angle of a
// surface varies with its boundary only), so where there are none w is an
// integer that changes only across triangles. Ids are the caller's: points
// shared by position but not by id count as open (safe, only slower).
void vtkShapeSimWindingNumber::FindOpenEdges(int64_t numberOfPoints,
  const double* points,
  int64_t numberOfTriangles,
  const int64_t* triangles)
{
  struct Use
  {
    int64_t Low, High;
    int Direction; // +1 when used low -> high
  };
  std::vector<Use> uses;
  uses.reserve(3 * static_cast<size_t>(numberOfTriangles));
  for (int64_t t = 0; t < numberOfTriangles; ++t)
  {
    const int64_t* ids = triangles + 3 * t;
    if (ids[0] < 0 || ids[1] < 0 || ids[2] < 0 || ids[0] >= numberOfPoints ||
        ids[1] >= numberOfPoints || ids[2] >= numberOfPoints)
    {
      continue; // skipped by SetTriangles too
    }
    for (int k = 0; k < 3; ++k)
    {
      const int64_t a = ids[k], b = ids[(k + 1) % 3];
      if (a != b)
      {
        uses.push_back({ std::min(a, b), std::max(a, b), a < b ? 1 : -1 });
      }
    }
  }
  std::sort(uses.begin(),
    uses.end(),
    [](const Use& x, const Use& y) { return x.Low < y.Low || (x.Low == y.Low && x.High < y.High); });
  for (size_t i = 0; i < uses.size();)
  {
    size_t j = i;
    int net = 0;
    while (j < uses.size() && uses[j].Low == uses[i].Low && uses[j].High == uses[i].High)
    {
      net += uses[j++].Direction;
    }
    if (net != 0)
    {
      const double* a = points + 3 * uses[i].Low;
      const double* b = points + 3 * uses[i].High;
      this->OpenEdges.push_back(
        { Vec3{ a[0], a[1], a[2] }, Vec3{ b[0], b[1], b[2] }, std::abs(static_cast<double>(net)) });
    }
    i = j;
  }
}

// Long slivers (the fanned caps of a 1000-gon, CAD output) make every tree
// node as wide as the shape, so no query is ever far from a node and each
// one sums every triangle exactly (23 s of CPU for 3,900 triangles, found by
// fuzzing). Slivers (longest edge^2 above 8 x twice the area) whose longest
// edge exceeds SliverLength x the bounds' diagonal are bisected at its midpoint
// until no piece is both: solid angles add over the pieces, so w is unchanged
// up to rounding. Fat triangles are left whole whatever their size: few of
// them can crowd one place, and splitting the 12 of a box made 65,000.
// The pieces are capped at max(4 n, 2^18); past that the limit is doubled.
void vtkShapeSimWindingNumber::BisectLongTriangles()
{
  double diagonal2 = 0.0;
  for (int d = 0; d < 3; ++d)
  {
    diagonal2 +=
      (this->BoundsMax[d] - this->BoundsMin[d]) * (this->BoundsMax[d] - this->BoundsMin[d]);
  }
  if (!(diagonal2 > 0.0) || !std::isfinite(diagonal2))
  {
    return;
  }
  const size_t budget = std::max<size_t>(4 * this->A.size(), size_t(1) << 18);
  auto length2 = [](const Vec3& p, const Vec3& q)
  {
    const Vec3 e = Sub(p, q.data());
    return Dot(e, e);
  };
  for (double limit2 = diagonal2 * this->SliverLength * this->SliverLength;; limit2 *= 4.0)
  {
    std::vector<Vec3> a, b, c;
    std::vector<std::array<Vec3, 3>> work;
    bool fits = true;
    for (size_t t = 0; t < this->A.size() && fits; ++t)
    {
      work.push_back({ this->A[t], this->B[t], this->C[t] });
      while (!work.empty())
      {
        const std::array<Vec3, 3> v = work.back();
        work.pop_back();
        const double e[3] = { length2(v[0], v[1]), length2(v[1], v[2]), length2(v[2], v[0]) };
        const int longest = e[0] >= e[1] && e[0] >= e[2] ? 0 : (e[1] >= e[2] ? 1 : 2);
        const Vec3 n = Cross(Sub(v[1], v[0].data()), Sub(v[2], v[0].data()));
        const bool sliver = e[longest] > SliverRatio * Norm(n);
        if (!(e[longest] > limit2 && sliver)) // a NaN edge is never split
        {
          a.push_back(v[0]);
          b.push_back(v[1]);
          c.push_back(v[2]);
          if (a.size() + work.size() > budget)
          {
            fits = false;
            break;
          }
          continue;
        }
        // Split the edge (v[i], v[i+1]) at m: (v[i], m, v[i+2]) and
        // (m, v[i+1], v[i+2]) keep the winding.
        const int i = longest, j = (longest + 1) % 3;
        Vec3 m;
        for (int d = 0; d < 3; ++d)
        {
          m[d] = 0.5 * (v[i][d] + v[j][d]);
        }
        std::array<Vec3, 3> first = v, second = v;
        first[j] = m;
        second[i] = m;
        work.push_back(first);
        work.push_back(second);
      }
    }
    if (fits)
    {
      this->A.swap(a);
      this->B.swap(b);
      this->C.swap(c);
      return;
    }
  }
}

int32_t vtkShapeSimWindingNumber::BuildNode(int32_t first,
  int32_t count,
  std::vector<int32_t>& order)
{
  const int32_t index = static_cast<int32_t>(this->Nodes.size());
  this->Nodes.emplace_back();
  Node node{};
  node.First = first;
  node.Count = count;
  node.Left = node.Right = -1;
  // Bounds of the triangles' centroids: the split axis, and the centre of a
  // node without area.
  Vec3 lo, hi;
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  for (int32_t s = first; s < first + count; ++s)
  {
    const int32_t t = order[s];
    for (int d = 0; d < 3; ++d)
    {
      const double centroid = (this->A[t][d] + this->B[t][d] + this->C[t][d]) / 3.0;
      lo[d] = std::min(lo[d], centroid);
      hi[d] = std::max(hi[d], centroid);
    }
  }
  static const int K[6] = { 0, 1, 2, 0, 0, 1 }, L[6] = { 0, 1, 2, 1, 2, 2 };
  if (count > LeafSize)
  {
    // Children first; the node's dipole moments are theirs moved to its
    // centre (d = d' + delta), which is linear in the triangles instead of
    // a pass over them per level.
    int axis = 0;
    for (int d = 1; d < 3; ++d)
    {
      if (hi[d] - lo[d] > hi[axis] - lo[axis])
      {
        axis = d;
      }
    }
    auto centroid = [&](int32_t t)
    { return this->A[t][axis] + this->B[t][axis] + this->C[t][axis]; };
    const int32_t half = count / 2;
    std::nth_element(order.begin() + first,
      order.begin() + first + half,
      order.begin() + first + count,
      [&](int32_t x, int32_t y) { return centroid(x) < centroid(y); });
    node.Left = this->BuildNode(first, half, order);
    node.Right = this->BuildNode(first + half, count - half, order);
    const Node& left = this->Nodes[node.Left];
    const Node& right = this->Nodes[node.Right];
    node.Area = left.Area + right.Area;
    for (int d = 0; d < 3; ++d)
    {
      node.Normal[d] = left.Normal[d] + right.Normal[d];
      node.Centre[d] = node.Area > 0.0
                         ? (left.Area * left.Centre[d] + right.Area * right.Centre[d]) / node.Area
                         : 0.5 * (lo[d] + hi[d]);
    }
    for (const Node* child : { &left, &right })
    {
      const Vec3 delta = Sub(child->Centre, node.Centre.data());
      for (int j = 0; j < 3; ++j)
      {
        for (int k = 0; k < 3; ++k)
        {
          node.Moment1[j][k] += child->Moment1[j][k] + child->Normal[j] * delta[k];
        }
        for (int m = 0; m < 6; ++m)
        {
          node.Moment2[j][m] += child->Moment2[j][m] + child->Moment1[j][K[m]] * delta[L[m]] +
                                child->Moment1[j][L[m]] * delta[K[m]] +
                                child->Normal[j] * delta[K[m]] * delta[L[m]];
        }
      }
    }
  }
  else
  {
    // A leaf: vector area, area-weighted centroid, then the moments.
    Vec3 weighted = { 0, 0, 0 };
    for (int32_t s = first; s < first + count; ++s)
    {
      const int32_t t = order[s];
      const Vec3& a = this->A[t];
      const Vec3 n = Cross(Sub(this->B[t], a.data()), Sub(this->C[t], a.data()));
      const double triangleArea = 0.5 * Norm(n);
      node.Area += triangleArea;
      for (int d = 0; d < 3; ++d)
      {
        node.Normal[d] += 0.5 * n[d];
        weighted[d] += triangleArea * (a[d] + this->B[t][d] + this->C[t][d]) / 3.0;
      }
    }
    for (int d = 0; d < 3; ++d)
    {
      node.Centre[d] = node.Area > 0.0 ? weighted[d] / node.Area : 0.5 * (lo[d] + hi[d]);
    }
    for (int32_t s = first; s < first + count; ++s)
    {
      const int32_t t = order[s];
      // Corners relative to the centre; the triangle's integrals of x and
      // x x^T are a c and a / 12 (sum v v^T + s s^T).
      const Vec3 v[3] = { Sub(this->A[t], node.Centre.data()),
        Sub(this->B[t], node.Centre.data()),
        Sub(this->C[t], node.Centre.data()) };
      const Vec3 n = Cross(Sub(v[1], v[0].data()), Sub(v[2], v[0].data())); // 2 a n
      const Vec3 sum = {
        v[0][0] + v[1][0] + v[2][0], v[0][1] + v[1][1] + v[2][1], v[0][2] + v[1][2] + v[2][2]
      };
      double xx[6];
      for (int m = 0; m < 6; ++m)
      {
        xx[m] = (v[0][K[m]] * v[0][L[m]] + v[1][K[m]] * v[1][L[m]] + v[2][K[m]] * v[2][L[m]] +
                  sum[K[m]] * sum[L[m]]) /
                12.0;
      }
      for (int j = 0; j < 3; ++j)
      {
        for (int k = 0; k < 3; ++k)
        {
          node.Moment1[j][k] += 0.5 * n[j] * sum[k] / 3.0;
        }
        for (int m = 0; m < 6; ++m)
        {
          node.Moment2[j][m] += 0.5 * n[j] * xx[m];
        }
      }
    }
  }
  node.Radius = 0.0;
  for (int32_t s = first; s < first + count; ++s)
  {
    const int32_t t = order[s];
    for (const Vec3* p : { &this->A[t], &this->B[t], &this->C[t] })
    {
      node.Radius = std::max(node.Radius, Norm(Sub(*p, node.Centre.data())));
    }
  }
  this->Nodes[index] = node;
  return index;
}

double vtkShapeSimWindingNumber::Evaluate(const double q[3]) const
{
  if (this->SurfaceA.empty())
  {
    return 0.0;
  }
  this->EnsureTree();
  const double beta2 = this->Beta * this->Beta;
  double total = 0.0;
  int32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0)
  {
    const Node& node = this->Nodes[stack[--top]];
    const Vec3 r = Sub(node.Centre, q); // from q to the node
    const double r2 = Dot(r, r);
    if (r2 > beta2 * node.Radius * node.Radius)
    {
      // Far field: F(x - q) = (x - q) / |x - q|^3 expanded about the centre,
      // with r = centre - q and d = x - centre:
      // F + J d + 1/2 H[d, d], J = I / r^3 - 3 r r^T / r^5,
      // H_jkl = -3 (d_jk r_l + d_jl r_k + d_kl r_j) / r^5 + 15 r_j r_k r_l / r^7.
      const double inverse = 1.0 / std::sqrt(r2);
      const double i3 = inverse * inverse * inverse, i5 = i3 * inverse * inverse,
                   i7 = i5 * inverse * inverse;
      double value = Dot(node.Normal, r) * i3;
      const double(*M)[3] = node.Moment1;
      const double trace = M[0][0] + M[1][1] + M[2][2];
      double rMr = 0.0;
      for (int j = 0; j < 3; ++j)
      {
        for (int k = 0; k < 3; ++k)
        {
          rMr += r[j] * M[j][k] * r[k];
        }
      }
      value += trace * i3 - 3.0 * rMr * i5;
      // Second order: C_jkl = Moment2[j][kl].
      const double(*C)[6] = node.Moment2;
      double jjl = 0.0, jkk = 0.0, rrr = 0.0;
      for (int j = 0; j < 3; ++j)
      {
        // sum_l C_jjl r_l with C_jkl symmetric in k, l.
        const double* c = C[j];
        const double row[3][3] = {
          { c[0], c[3], c[4] }, { c[3], c[1], c[5] }, { c[4], c[5], c[2] }
        };
        for (int l = 0; l < 3; ++l)
        {
          jjl += row[j][l] * r[l];
        }
        jkk += r[j] * (c[0] + c[1] + c[2]);
        double quadratic = 0.0;
        for (int k = 0; k < 3; ++k)
        {
          for (int l = 0; l < 3; ++l)
          {
            quadratic += row[k][l] * r[k] * r[l];
          }
        }
        rrr += r[j] * quadratic;
      }
      value += 0.5 * (-3.0 * i5 * (2.0 * jjl + jkk) + 15.0 * i7 * rrr);
      total += value;
    }
    else if (node.Left < 0)
    {
      for (int32_t s = node.First; s < node.First + node.Count; ++s)
      {
        total += SolidAngle(this->A[s], this->B[s], this->C[s], q);
      }
    }
    else
    {
      stack[top++] = node.Left;
      stack[top++] = node.Right;
    }
  }
  return total * InverseFourPi;
}

double vtkShapeSimWindingNumber::EvaluateExact(const double q[3]) const
{
  double total = 0.0;
  for (size_t s = 0; s < this->SurfaceA.size(); ++s)
  {
    total += SolidAngle(this->SurfaceA[s], this->SurfaceB[s], this->SurfaceC[s], q);
  }
  return total * InverseFourPi;
}

void vtkShapeSimWindingNumber::EvaluatePoints(int64_t n, const double* points, double* values) const
{
  vtkSMPTools::For(0,
    n,
    [&](int64_t begin, int64_t end)
    {
      for (int64_t i = begin; i < end; ++i)
      {
        values[i] = this->Evaluate(points + 3 * i);
      }
    });
}

// The crossing walk. Along a grid line, w changes by -1 at each triangle
// crossed the way its normal points (+1 the other way) and in between only by
// the field of the open edges: |grad w| <= sum_e |m_e| int_e dl / (4 pi r^2)
// (Biot-Savart), so over a piece of line of length S that field changes w by
// at most sum_e |m_e| L_e / (4 pi) x min(pi / rho_e, S / d_e^2), rho_e the
// edge's distance from the line, d_e from the piece. Lines of the longest
// axis are walked in pieces (the whole line when there are no open edges;
// else pieces of SegmentPoints points); a piece whose bound is below
// MaximumBound takes w = w(its first point) - crossings at each of its points
// once the tree agrees at its last point, and a point is decided where that
// value is beyond bound + Tolerance from 1/2 (Tolerance covers the tree's
// error, below 0.01 in the tests). Closed surfaces have no open edges: w is
// then an integer, 0 far away, so each line takes w = -(crossings before its
// first point) with no evaluation at all, once its crossings sum to zero (as
// they do where every crossing is counted; a line where they do not is left
// to the evaluation). Crossings are those of the triangles as given (before
// BisectLongTriangles, whose T-junctions could let a line slip through).
int64_t vtkShapeSimWindingNumber::WalkGridLines(const int dims[3],
  const double origin[3],
  double h,
  double sign,
  unsigned char* occupancy,
  unsigned char* decided) const
{
  constexpr double MaximumBound = 0.2;
  constexpr double Tolerance = 0.05;
  constexpr int SegmentPoints = 16;
  int axis = 2;
  for (int d = 1; d >= 0; --d)
  {
    if (dims[d] > dims[axis])
    {
      axis = d;
    }
  }
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  const int nu = dims[u], nv = dims[v], na = dims[axis];
  const int64_t numberOfLines = static_cast<int64_t>(nu) * nv;
  const int pieceLength = this->OpenEdges.empty() ? na - 1 : SegmentPoints - 1; // in steps
  const int pieces = na < 2 ? 0 : (na - 2) / std::max(1, pieceLength) + 1;
  // Bounding every piece against every open edge costs pieces x edges: past
  // this the blocks alone are cheaper (triangle soup, fuzzed input).
  if (pieces == 0 ||
    static_cast<double>(numberOfLines) * pieces * this->OpenEdges.size() > 4e7)
  {
    return 0;
  }
  auto pieceEnd = [&](int p) { return std::min(na - 1, (p + 1) * pieceLength); };
  std::vector<double> bound(numberOfLines * pieces, 0.0);
  if (!this->OpenEdges.empty())
  {
    vtkSMPTools::For(0,
      numberOfLines,
      [&](int64_t begin, int64_t end)
      {
        for (int64_t line = begin; line < end; ++line)
        {
          const double q[2] = { origin[u] + (line % nu) * h, origin[v] + (line / nu) * h };
          double* lineBound = bound.data() + line * pieces;
          for (const OpenEdge& edge : this->OpenEdges)
          {
            // Distance from the line = distance in the (u, v) plane from q
            // to the edge's projection.
            const double a[2] = { edge.A[u] - q[0], edge.A[v] - q[1] };
            const double e[2] = { edge.B[u] - edge.A[u], edge.B[v] - edge.A[v] };
            const double e2 = e[0] * e[0] + e[1] * e[1];
            const double t =
              e2 > 0.0 ? std::clamp(-(a[0] * e[0] + a[1] * e[1]) / e2, 0.0, 1.0) : 0.0;
            const double rho = std::hypot(a[0] + t * e[0], a[1] + t * e[1]);
            const double weight = edge.Multiplicity * Norm(Sub(edge.B, edge.A.data())) * InverseFourPi;
            const double lo = std::min(edge.A[axis], edge.B[axis]);
            const double hi = std::max(edge.A[axis], edge.B[axis]);
            for (int p = 0; p < pieces; ++p)
            {
              if (!(lineBound[p] < MaximumBound))
              {
                continue; // also a NaN
              }
              const double x0 = origin[axis] + p * pieceLength * h;
              const double x1 = origin[axis] + pieceEnd(p) * h;
              const double gap = std::max({ 0.0, lo - x1, x0 - hi });
              const double d2 = rho * rho + gap * gap;
              lineBound[p] += weight * std::min(M_PI / rho, (x1 - x0) / d2);
            }
          }
        }
      });
  }
  const bool closed = this->OpenEdges.empty();
  vtkShapeSimGridLineCrossings lines;
  auto corner = [this](int64_t t, int k)
  {
    return (k == 0 ? this->SurfaceA[t] : (k == 1 ? this->SurfaceB[t] : this->SurfaceC[t])).data();
  };
  lines.Build(static_cast<int64_t>(this->SurfaceA.size()), corner, axis, dims, origin, h);
  const int64_t stride[3] = { 1, dims[0], static_cast<int64_t>(dims[0]) * dims[1] };
  std::atomic<int64_t> walked(0);
  vtkSMPTools::For(0,
    nv,
    [&](int vBegin, int vEnd)
    {
      std::vector<vtkShapeSimGridLineCrossings::Crossing> crossings;
      std::vector<double> ends(pieces + 1);
      for (int iv = vBegin; iv < vEnd; ++iv)
      {
        lines.Collect(iv, corner, crossings);
        size_t c = 0;
        for (int iu = 0; iu < nu; ++iu)
        {
          const size_t first = c;
          while (c < crossings.size() && crossings[c].Line == iu)
          {
            ++c;
          }
          const double* lineBound = bound.data() + (iu + static_cast<int64_t>(nu) * iv) * pieces;
          double q[3];
          q[u] = origin[u] + iu * h;
          q[v] = origin[v] + iv * h;
          // w at the pieces' ends, evaluated when a piece needs them.
          std::fill(ends.begin(), ends.end(), std::numeric_limits<double>::quiet_NaN());
          if (closed)
          {
            int before = 0, total = 0;
            for (size_t k = first; k < c; ++k)
            {
              total += crossings[k].Orientation;
              before += crossings[k].Position < origin[axis] ? crossings[k].Orientation : 0;
            }
            if (total != 0)
            {
              continue;
            }
            ends[0] = -before; // and no end to check: every crossing is there
          }
          auto wAt = [&](int p)
          {
            if (std::isnan(ends[p]))
            {
              q[axis] = origin[axis] + (p < pieces ? p * pieceLength : na - 1) * h;
              ends[p] = this->Evaluate(q);
            }
            return ends[p];
          };
          size_t next = first;
          for (int p = 0; p < pieces; ++p)
          {
            const double b = lineBound[p];
            const int ia0 = p * pieceLength, ia1 = pieceEnd(p);
            const double x0 = origin[axis] + ia0 * h, x1 = origin[axis] + ia1 * h;
            // Only crossings between the piece's first and last point count.
            while (next < c && crossings[next].Position < x0)
            {
              ++next;
            }
            if (!(b < MaximumBound))
            {
              continue;
            }
            int between = 0;
            for (size_t k = next; k < c && crossings[k].Position < x1; ++k)
            {
              between += crossings[k].Orientation;
            }
            const double start = wAt(p);
            if (!closed && !(std::abs(wAt(p + 1) - (start - between)) <= b + Tolerance))
            {
              continue; // a crossing miscounted (a line through a gap): evaluate
            }
            int64_t index = iu * stride[u] + iv * stride[v] + ia0 * stride[axis];
            int crossed = 0;
            size_t k = next;
            for (int ia = ia0; ia <= ia1; ++ia, index += stride[axis])
            {
              const double x = origin[axis] + ia * h;
              while (k < c && crossings[k].Position < x)
              {
                crossed += crossings[k++].Orientation;
              }
              const double value = sign * (start - crossed);
              if (std::abs(value - 0.5) > b + Tolerance)
              {
                occupancy[index] = value > 0.5 ? 1 : 0;
                decided[index] = 1;
                ++walked;
              }
            }
          }
        }
      }
    });
  return walked.load();
}

int64_t vtkShapeSimWindingNumber::ComputeOccupancy(const int dims[3],
  const double origin[3],
  double h,
  unsigned char* occupancy,
  double sign) const
{
  // First the crossing walk (WalkGridLines), which decides every point of a
  // closed surface and those of an open one far from its open edges. Then,
  // for what it left: w jumps only across triangles and is harmonic
  // elsewhere. Blocks of Block^3 points: w is evaluated at the blocks'
  // corners; a block that no triangle's bounding box (grown by h) touches
  // and whose corners are all clearly on one side (beyond 1/4 from the
  // threshold) takes that side, every other point is evaluated.
  const int64_t n = static_cast<int64_t>(dims[0]) * dims[1] * dims[2];
  std::vector<unsigned char> decided(n, 0);
  this->WalkGridLines(dims, origin, h, sign, occupancy, decided.data());
  this->WalkedPoints = std::count(decided.begin(), decided.end(), static_cast<unsigned char>(1));
  if (std::all_of(decided.begin(), decided.end(), [](unsigned char d) { return d != 0; }))
  {
    return std::count(occupancy, occupancy + n, static_cast<unsigned char>(1));
  }
  this->EnsureTree();
  constexpr int Block = 4;
  int blocks[3], corners[3];
  for (int d = 0; d < 3; ++d)
  {
    blocks[d] = (dims[d] + Block - 1) / Block;
    corners[d] = blocks[d] + 1;
  }
  const int64_t numberOfBlocks = static_cast<int64_t>(blocks[0]) * blocks[1] * blocks[2];
  std::vector<unsigned char> touched(numberOfBlocks, 0);
  for (size_t t = 0; t < this->A.size(); ++t)
  {
    int lo[3], hi[3];
    for (int d = 0; d < 3; ++d)
    {
      const double a = std::min({ this->A[t][d], this->B[t][d], this->C[t][d] }) - h;
      const double b = std::max({ this->A[t][d], this->B[t][d], this->C[t][d] }) + h;
      lo[d] = std::max(0, static_cast<int>(std::floor((a - origin[d]) / (h * Block))));
      hi[d] = std::min(blocks[d] - 1, static_cast<int>(std::floor((b - origin[d]) / (h * Block))));
    }
    // A large triangle's box covers far more blocks than the triangle comes
    // near (one far vertex of a mesh spans the whole grid): such blocks are
    // kept only when the triangle's plane passes within the block's
    // half-diagonal plus h of its centre (the plane is never farther than
    // the triangle, so no block the triangle touches is missed).
    const Vec3 normal =
      Cross(Sub(this->B[t], this->A[t].data()), Sub(this->C[t], this->A[t].data()));
    const double length = std::sqrt(Dot(normal, normal));
    const bool planeTest =
      length > 0.0 && std::isfinite(length) &&
      static_cast<int64_t>(hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1) * (hi[2] - lo[2] + 1) > 8;
    const double reach = (1.5 * std::sqrt(3.0) + 1.0) * h * length;
    for (int k = lo[2]; k <= hi[2]; ++k)
    {
      for (int j = lo[1]; j <= hi[1]; ++j)
      {
        for (int i = lo[0]; i <= hi[0]; ++i)
        {
          if (planeTest)
          {
            const Vec3 centre = { origin[0] + (i * Block + 0.5 * (Block - 1)) * h,
              origin[1] + (j * Block + 0.5 * (Block - 1)) * h,
              origin[2] + (k * Block + 0.5 * (Block - 1)) * h };
            if (std::abs(Dot(normal, Sub(centre, this->A[t].data()))) > reach)
            {
              continue;
            }
          }
          touched[i + static_cast<int64_t>(blocks[0]) * (j + static_cast<int64_t>(blocks[1]) * k)] =
            1;
        }
      }
    }
  }
  // Blocks with a point the walk left; their corners only where untouched.
  auto blockIndex = [&](int64_t b, int& bi, int& bj, int& bk)
  {
    bi = static_cast<int>(b % blocks[0]);
    bj = static_cast<int>((b / blocks[0]) % blocks[1]);
    bk = static_cast<int>(b / (static_cast<int64_t>(blocks[0]) * blocks[1]));
  };
  auto cornerIndex = [&](int i, int j, int k)
  { return i + static_cast<int64_t>(corners[0]) * (j + static_cast<int64_t>(corners[1]) * k); };
  std::vector<unsigned char> pending(numberOfBlocks, 0);
  const int64_t numberOfCorners = static_cast<int64_t>(corners[0]) * corners[1] * corners[2];
  std::vector<double> corner(numberOfCorners, 0.0);
  std::vector<unsigned char> cornerNeeded(numberOfCorners, 0);
  for (int64_t b = 0; b < numberOfBlocks; ++b)
  {
    int bi, bj, bk;
    blockIndex(b, bi, bj, bk);
    for (int k = bk * Block; k < std::min(dims[2], (bk + 1) * Block) && !pending[b]; ++k)
    {
      for (int j = bj * Block; j < std::min(dims[1], (bj + 1) * Block) && !pending[b]; ++j)
      {
        const unsigned char* row =
          decided.data() + static_cast<int64_t>(dims[0]) * (j + static_cast<int64_t>(dims[1]) * k);
        for (int i = bi * Block; i < std::min(dims[0], (bi + 1) * Block); ++i)
        {
          if (!row[i])
          {
            pending[b] = 1;
            break;
          }
        }
      }
    }
    if (pending[b] && !touched[b])
    {
      for (int c = 0; c < 8; ++c)
      {
        cornerNeeded[cornerIndex(bi + (c & 1), bj + ((c >> 1) & 1), bk + (c >> 2))] = 1;
      }
    }
  }
  vtkSMPTools::For(0,
    numberOfCorners,
    [&](int64_t begin, int64_t end)
    {
      for (int64_t c = begin; c < end; ++c)
      {
        if (!cornerNeeded[c])
        {
          continue;
        }
        const int64_t i = c % corners[0], j = (c / corners[0]) % corners[1],
                      k = c / (static_cast<int64_t>(corners[0]) * corners[1]);
        const double q[3] = {
          origin[0] + i * Block * h, origin[1] + j * Block * h, origin[2] + k * Block * h
        };
        corner[c] = sign * this->Evaluate(q);
      }
    });
  vtkSMPTools::For(0,
    numberOfBlocks,
    [&](int64_t begin, int64_t end)
    {
      for (int64_t b = begin; b < end; ++b)
      {
        if (!pending[b])
        {
          continue;
        }
        int bi, bj, bk;
        blockIndex(b, bi, bj, bk);
        int side = -1; // 0 or 1 when the whole block is on one side
        if (!touched[b])
        {
          double lo = 1e300, hi = -1e300;
          for (int c = 0; c < 8; ++c)
          {
            const double w = corner[cornerIndex(bi + (c & 1), bj + ((c >> 1) & 1), bk + (c >> 2))];
            lo = std::min(lo, w);
            hi = std::max(hi, w);
          }
          side = lo > 0.75 ? 1 : (hi < 0.25 ? 0 : -1);
        }
        for (int k = bk * Block; k < std::min(dims[2], (bk + 1) * Block); ++k)
        {
          for (int j = bj * Block; j < std::min(dims[1], (bj + 1) * Block); ++j)
          {
            const int64_t row = static_cast<int64_t>(dims[0]) * (j + static_cast<int64_t>(dims[1]) * k);
            unsigned char* out = occupancy + row;
            const unsigned char* known = decided.data() + row;
            for (int i = bi * Block; i < std::min(dims[0], (bi + 1) * Block); ++i)
            {
              if (known[i])
              {
                continue;
              }
              if (side >= 0)
              {
                out[i] = static_cast<unsigned char>(side);
                continue;
              }
              const double q[3] = { origin[0] + i * h, origin[1] + j * h, origin[2] + k * h };
              out[i] = sign * this->Evaluate(q) > 0.5 ? 1 : 0;
            }
          }
        }
      }
    });
  return std::count(occupancy, occupancy + n, static_cast<unsigned char>(1));
}

bool vtkShapeSimWindingNumber::ComputeOccupancyMoments(int resolution,
  double& volume,
  double centroid[3],
  double inertia[9]) const
{
  volume = 0.0;
  std::fill(centroid, centroid + 3, 0.0);
  std::fill(inertia, inertia + 9, 0.0);
  if (this->SurfaceA.empty() || resolution < 1)
  {
    return false;
  }
  double extent = 0.0;
  for (int d = 0; d < 3; ++d)
  {
    extent = std::max(extent, this->BoundsMax[d] - this->BoundsMin[d]);
  }
  if (!(extent > 0.0))
  {
    return false;
  }
  const double h = extent / resolution;
  int dims[3];
  double origin[3], centre[3];
  for (int d = 0; d < 3; ++d)
  {
    dims[d] =
      std::max(1, static_cast<int>(std::ceil((this->BoundsMax[d] - this->BoundsMin[d]) / h)));
    // Cells centred on the bounds' centre; points are cell centres.
    centre[d] = 0.5 * (this->BoundsMin[d] + this->BoundsMax[d]);
    origin[d] = centre[d] - 0.5 * (dims[d] - 1) * h;
  }
  std::vector<unsigned char> occupancy(static_cast<size_t>(dims[0]) * dims[1] * dims[2]);
  if (this->ComputeOccupancy(dims, origin, h, occupancy.data()) == 0)
  {
    return false;
  }
  // Sums relative to the bounds' centre (in cell units) lose no digits.
  double count = 0.0, first[3] = { 0, 0, 0 }, second[3][3] = { { 0 } };
  size_t index = 0;
  for (int k = 0; k < dims[2]; ++k)
  {
    for (int j = 0; j < dims[1]; ++j)
    {
      for (int i = 0; i < dims[0]; ++i, ++index)
      {
        if (!occupancy[index])
        {
          continue;
        }
        const double x[3] = {
          i - 0.5 * (dims[0] - 1), j - 0.5 * (dims[1] - 1), k - 0.5 * (dims[2] - 1)
        };
        count += 1.0;
        for (int a = 0; a < 3; ++a)
        {
          first[a] += x[a];
          for (int b = 0; b < 3; ++b)
          {
            second[a][b] += x[a] * x[b];
          }
        }
      }
    }
  }
  const double cell = h * h * h;
  volume = count * cell;
  double mean[3];
  for (int a = 0; a < 3; ++a)
  {
    mean[a] = first[a] / count;
    centroid[a] = centre[a] + mean[a] * h;
  }
  // Second moments about the centroid, plus each cube's own h^2 / 12.
  double s[3][3];
  for (int a = 0; a < 3; ++a)
  {
    for (int b = 0; b < 3; ++b)
    {
      s[a][b] =
        (second[a][b] - count * mean[a] * mean[b] + (a == b ? count / 12.0 : 0.0)) * cell * h * h;
    }
  }
  const double trace = s[0][0] + s[1][1] + s[2][2];
  for (int a = 0; a < 3; ++a)
  {
    for (int b = 0; b < 3; ++b)
    {
      inertia[3 * a + b] = (a == b ? trace : 0.0) - s[a][b];
    }
  }
  return true;
}

double vtkShapeSimWindingNumber::MaximumNearSurface(int64_t samples, double enough) const
{
  this->EnsureTree(); // probes the triangles in tree order
  const int64_t n = static_cast<int64_t>(this->A.size());
  if (n == 0)
  {
    return 0.0;
  }
  const int64_t stride = std::max<int64_t>(1, n / std::max<int64_t>(1, samples));
  std::vector<double> probes;
  for (int64_t s = 0; s < n; s += stride)
  {
    const Vec3 normal =
      Cross(Sub(this->B[s], this->A[s].data()), Sub(this->C[s], this->A[s].data()));
    const double length = Norm(normal);
    if (!(length > 0.0))
    {
      continue;
    }
    // 1e-3 of the triangle's size off its centroid, on both sides.
    const double offset = 1e-3 * std::sqrt(0.5 * length) / length;
    for (double side : { -1.0, 1.0 })
    {
      for (int d = 0; d < 3; ++d)
      {
        probes.push_back(
          (this->A[s][d] + this->B[s][d] + this->C[s][d]) / 3.0 + side * offset * normal[d]);
      }
    }
  }
  // Batches spread over the surface (every k-th probe), so that a solid is
  // usually recognised from the first one.
  const int64_t count = static_cast<int64_t>(probes.size() / 3);
  const int64_t batches = std::max<int64_t>(1, count / 256);
  double maximum = count > 0 ? -std::numeric_limits<double>::infinity() : 0.0;
  std::vector<double> batch, values;
  for (int64_t b = 0; b < batches && maximum < enough; ++b)
  {
    batch.clear();
    for (int64_t i = b; i < count; i += batches)
    {
      batch.insert(batch.end(), probes.begin() + 3 * i, probes.begin() + 3 * i + 3);
    }
    values.resize(batch.size() / 3);
    this->EvaluatePoints(static_cast<int64_t>(values.size()), batch.data(), values.data());
    for (double v : values)
    {
      maximum = std::max(maximum, v);
    }
  }
  return maximum;
}

bool vtkShapeSimWindingNumber::IsFlagged(vtkPolyData* surface)
{
  if (!surface || !surface->GetFieldData())
  {
    return false;
  }
  vtkDataArray* flag = surface->GetFieldData()->GetArray(GetFlagName());
  return flag && flag->GetNumberOfTuples() > 0 && flag->GetTuple1(0) != 0.0;
}

void vtkShapeSimWindingNumber::SetFlag(vtkPolyData* surface)
{
  vtkNew<vtkIntArray> flag;
  flag->SetName(GetFlagName());
  flag->InsertNextValue(1);
  surface->GetFieldData()->AddArray(flag);
}

namespace
{
// FNV-1a over the points (as doubles) and the polygons' point ids: equal
// digests mean, for this purpose, the same surface.
std::uint64_t SurfaceDigest(vtkPolyData* surface)
{
  std::uint64_t hash = 14695981039346656037ull;
  auto add = [&hash](const void* data, size_t bytes)
  {
    const unsigned char* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < bytes; ++i)
    {
      hash = (hash ^ p[i]) * 1099511628211ull;
    }
  };
  vtkPoints* points = surface->GetPoints();
  const vtkIdType numberOfPoints = points ? points->GetNumberOfPoints() : 0;
  add(&numberOfPoints, sizeof numberOfPoints);
  for (vtkIdType i = 0; i < numberOfPoints; ++i)
  {
    double x[3];
    points->GetPoint(i, x);
    add(x, sizeof x);
  }
  if (vtkCellArray* polys = surface->GetPolys())
  {
    auto cells = vtk::TakeSmartPointer(polys->NewIterator());
    for (cells->GoToFirstCell(); !cells->IsDoneWithTraversal(); cells->GoToNextCell())
    {
      vtkIdType n;
      const vtkIdType* ids;
      cells->GetCurrentCell(n, ids);
      add(&n, sizeof n);
      add(ids, sizeof(vtkIdType) * static_cast<size_t>(n));
    }
  }
  return hash;
}

// Layout of the moments array: resolution, volume, centroid (3), inertia (9),
// digest as two 32-bit halves (exact in doubles).
constexpr int MomentsSize = 16;
}

void vtkShapeSimWindingNumber::StoreOccupancyMoments(vtkPolyData* surface,
  int resolution,
  double volume,
  const double centroid[3],
  const double inertia[9])
{
  const std::uint64_t digest = SurfaceDigest(surface);
  vtkNew<vtkDoubleArray> moments;
  moments->SetName(GetMomentsName());
  moments->SetNumberOfValues(MomentsSize);
  moments->SetValue(0, resolution);
  moments->SetValue(1, volume);
  for (int i = 0; i < 3; ++i)
  {
    moments->SetValue(2 + i, centroid[i]);
  }
  for (int i = 0; i < 9; ++i)
  {
    moments->SetValue(5 + i, inertia[i]);
  }
  moments->SetValue(14, static_cast<double>(digest >> 32));
  moments->SetValue(15, static_cast<double>(digest & 0xffffffffu));
  surface->GetFieldData()->AddArray(moments);
}

bool vtkShapeSimWindingNumber::FindOccupancyMoments(vtkPolyData* surface,
  int resolution,
  double& volume,
  double centroid[3],
  double inertia[9])
{
  vtkDataArray* moments = surface && surface->GetFieldData()
                            ? surface->GetFieldData()->GetArray(GetMomentsName())
                            : nullptr;
  if (!moments || moments->GetNumberOfComponents() != 1 ||
      moments->GetNumberOfTuples() != MomentsSize || moments->GetTuple1(0) != resolution)
  {
    return false;
  }
  const std::uint64_t digest = SurfaceDigest(surface);
  if (moments->GetTuple1(14) != static_cast<double>(digest >> 32) ||
      moments->GetTuple1(15) != static_cast<double>(digest & 0xffffffffu))
  {
    return false;
  }
  volume = moments->GetTuple1(1);
  for (int i = 0; i < 3; ++i)
  {
    centroid[i] = moments->GetTuple1(2 + i);
  }
  for (int i = 0; i < 9; ++i)
  {
    inertia[i] = moments->GetTuple1(5 + i);
  }
  return true;
}

void vtkShapeSimWindingNumber::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Beta: " << this->Beta << "\n";
  os << indent << "SliverLength: " << this->SliverLength << "\n";
  os << indent << "Triangles: " << this->SurfaceA.size() << "\n";
  os << indent << "Nodes: " << this->Nodes.size() << "\n";
}
