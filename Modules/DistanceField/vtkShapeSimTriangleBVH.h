// A bounding volume hierarchy over triangles for exact closest-point queries
// (private to the module). Four children a node, each an inner node or a leaf
// of up to four triangles, with the four boxes in single precision laid out
// for one SSE comparison. A leaf first bounds its triangles' distances from
// below in single precision, four at once; the exact distance (Ericson's
// closest point, double) is computed only for triangles the bound does not
// rule out. Built top-down by a binned surface-area heuristic: a node's range
// of triangles is split in two, then the largest part again, until it has four
// parts. Triangles are stored in the order of the tree.
//
// Every single-precision quantity is a lower bound with a margin far above
// its rounding error (boxes rounded outwards; the query point's rounding and
// the leaf bound's error, < 2^-16 of the coordinates' magnitude, are added to
// the pruning threshold), so pruning never loses the nearest triangle: the
// result is the double-precision minimum over all triangles.
#ifndef vtkShapeSimTriangleBVH_h
#define vtkShapeSimTriangleBVH_h

#include <array>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

class vtkShapeSimTriangleBVH
{
public:
  using Vec3 = std::array<double, 3>;

  // `points` are the mesh vertices, `triangles` index into them; both are
  // used by the queries and must outlive the tree (or the next Build()).
  void Build(const std::vector<Vec3>& points, const std::vector<std::array<int64_t, 3>>& triangles);

  // Squared distance from `p` to the nearest triangle, and that triangle
  // (index into the Build() list). `hintTriangle` (or -1) is a triangle
  // expected to be near: its distance bounds the search from the start, which
  // is what makes sweeping a grid row cheap.
  double ClosestTriangle(const Vec3& p, int64_t hintTriangle, int64_t& nearest) const;

  // The same, searching only within `maximumDistance2` (squared) of `p`:
  // subtrees farther away are pruned. Exact when the nearest triangle lies
  // within the cut-off; otherwise +inf with `nearest` = -1 (or, just beyond
  // it, the exact result).
  double ClosestTriangle(const Vec3& p,
    int64_t hintTriangle,
    double maximumDistance2,
    int64_t& nearest) const;

  // ClosestTriangle(p[l], hintTriangles[l], maximumDistance2, nearest[l])
  // for eight points at once (best[l] the squared distance), with the same
  // results; one AVX2 lane a point, so only where HasPacketQueries() (the
  // CPU has AVX2 and the compiler could target it). Nearby points share
  // most of their search (vtkShapeSimTriangleBVHPacket.cxx).
  void ClosestTriangles8(const Vec3* p,
    const int64_t* hintTriangles,
    double maximumDistance2,
    double* best,
    int64_t* nearest) const;
  static bool HasPacketQueries();

  // The same for sixteen points (a 1 x 4 x 4 brick of grid points), one
  // AVX-512 lane each, so only where HasWidePacketQueries() (the CPU has
  // AVX-512F and the compiler could target it): the same tests per node and
  // triangle as ClosestTriangles8, each serving twice the points, and the
  // same results (vtkShapeSimTriangleBVHPacket16.cxx).
  void ClosestTriangles16(const Vec3* p,
    const int64_t* hintTriangles,
    double maximumDistance2,
    double* best,
    int64_t* nearest) const;
  static bool HasWidePacketQueries();

  // Squared distance from p to triangle `t` and the closest point on it.
  double TriangleDistance2(const Vec3& p, int64_t t, Vec3* closest = nullptr) const;

  int64_t GetNumberOfTriangles() const { return static_cast<int64_t>(this->Order.size()); }

  // std::nextafter(f, +inf) by the bits (the libm call was 2 % of a field's
  // time): the next float up, +inf and NaN unchanged, +-0 to the smallest
  // subnormal.
  static float FloatAbove(float f)
  {
    if (!(f < std::numeric_limits<float>::infinity()))
    {
      return f;
    }
    if (f == 0.0f)
    {
      return std::numeric_limits<float>::denorm_min();
    }
    uint32_t bits;
    std::memcpy(&bits, &f, sizeof bits);
    bits = f > 0.0f ? bits + 1 : bits - 1;
    std::memcpy(&f, &bits, sizeof bits);
    return f;
  }

  // The searches' last-in-first-out stack of nodes to visit: a fixed array
  // (a depth <= 40 + log2(n) tree with at most three entries a node fits
  // it); should a degenerate tree need more, the rest goes to the heap, newer
  // entries on top, so the order stays last in, first out.
  template<typename Entry>
  class TraversalStack
  {
  public:
    explicit TraversalStack(const Entry& root) { this->Fixed[this->Top++] = root; }
    void Push(const Entry& entry)
    {
      if (this->Top < Size && this->Overflow.empty())
      {
        this->Fixed[this->Top++] = entry;
      }
      else
      {
        this->Overflow.push_back(entry);
      }
    }
    // The newest entry, false when none is left.
    bool Pop(Entry& entry)
    {
      if (!this->Overflow.empty())
      {
        entry = this->Overflow.back();
        this->Overflow.pop_back();
        return true;
      }
      if (this->Top == 0)
      {
        return false;
      }
      entry = this->Fixed[--this->Top];
      return true;
    }

  private:
    static constexpr int Size = 256;
    Entry Fixed[Size];
    int Top = 0;
    std::vector<Entry> Overflow;
  };

private:
  struct alignas(16) Node
  {
    // Boxes of the four children, [axis][child]; an unused slot has an empty
    // box (+inf .. -inf), whose distance is +inf.
    float Lo[3][4];
    float Hi[3][4];
    // >= 0: inner node index; < 0: leaf -1 - Child.
    int32_t Child[4];
  };

  // Up to four triangles, [axis][triangle], in single precision relative to
  // Centre, for a lower bound of their distances in one pass; the exact
  // distance is then computed in double only where the bound does not rule
  // a triangle out.
  struct alignas(16) Leaf
  {
    float A[3][4];
    float AB[3][4];
    float AC[3][4];
    float InvLength2[3][4]; // 1 / |edge|^2 of ab, ac, bc (0: degenerate)
    float N[3][4];          // unit normal; 0 for slivers (always tested exactly)
    float M[3][3][4];       // unit in-plane normals of ab, bc, ca, pointing inwards
    int32_t First;          // stored index of the first triangle
    int32_t Count;
  };

  struct Primitive;
  struct Range;
  void Split(Range& range, Range& left, Range& right, int depth);
  int32_t BuildNode(const Range& range, int depth);

  void FillLeaf(Leaf& leaf, const Range& range) const;
  double Distance2(const double* p, int64_t stored) const;

  std::vector<Node> Nodes;
  std::vector<Leaf> Leaves;
  // Order[s] is the Build() index of stored triangle s, Stored[t] the inverse.
  const std::vector<Vec3>* Points = nullptr;
  const std::vector<std::array<int64_t, 3>>* Triangles = nullptr;
  std::vector<int64_t> Order;
  std::vector<int64_t> Stored;
  // The corners of stored triangle s at 9 s (x y z of each, as in Points):
  // the exact tests read them in tree order, without going through Order,
  // Triangles and Points.
  std::vector<double> Corners;
  Primitive* Primitives = nullptr; // during Build() only
  // Local origin of the float data (centre of the mesh's bounds) and the
  // largest |coordinate| of the mesh relative to it.
  Vec3 Centre = { 0.0, 0.0, 0.0 };
  double Scale = 0.0;
};

#endif
