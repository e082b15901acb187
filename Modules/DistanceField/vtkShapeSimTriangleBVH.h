// A bounding volume hierarchy over triangles for exact closest-point queries
// (private to the module). Binned surface-area-heuristic split along the
// longest axis of the centroids (median when that fails), leaves of at
// most eight triangles stored contiguously so a query walks memory in order,
// each with its own bounding box as a cheap pre-test before the exact one.
#ifndef vtkShapeSimTriangleBVH_h
#define vtkShapeSimTriangleBVH_h

#include <array>
#include <cstdint>
#include <vector>

class vtkShapeSimTriangleBVH
{
public:
  using Vec3 = std::array<double, 3>;

  // `points` are the mesh vertices, `triangles` index into them.
  void Build(const std::vector<Vec3>& points, const std::vector<std::array<int64_t, 3>>& triangles);

  // Squared distance from `p` to the nearest triangle, and that triangle
  // (index into the Build() list). `hintTriangle` (or -1) is a triangle
  // expected to be near: its distance bounds the search from the start, which
  // is what makes sweeping a grid row cheap.
  double ClosestTriangle(const Vec3& p, int64_t hintTriangle, int64_t& nearest) const;

  // Squared distance from p to triangle `t` and the closest point on it.
  double TriangleDistance2(const Vec3& p, int64_t t, Vec3* closest = nullptr) const;

  int64_t GetNumberOfTriangles() const { return static_cast<int64_t>(this->Order.size()); }

private:
  struct Node
  {
    double Min[3];
    double Max[3];
    // Leaf: First = first stored triangle, Count > 0. Inner: First = left
    // child (right child is First + 1), Count = 0.
    int64_t First;
    int32_t Count;
  };

  // Beyond `depth` 32 the split is the median, which halves, so the depth
  // stays within the queries' fixed stacks.
  void BuildNode(
    int64_t index, int64_t begin, int64_t end, const std::vector<Vec3>& centroids, int depth);

  std::vector<Node> Nodes;
  // Stored triangle s has vertices Corners[9s .. 9s+8]; Order[s] is its index
  // in the Build() list, Stored[t] the inverse.
  std::vector<double> Corners;
  std::vector<int64_t> Order;
  std::vector<int64_t> Stored;
  // Bounding box of stored triangle s: Boxes[6s .. 6s+2] min, [6s+3 .. 6s+5] max.
  std::vector<double> Boxes;
};

#endif
