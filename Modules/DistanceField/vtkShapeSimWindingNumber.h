// Generalised winding number of a triangle surface (Jacobson et al. 2013):
// w(q) = sum of the triangles' signed solid angles seen from q / 4 pi. About 1
// inside and 0 outside a closed, outward-wound surface; on a surface with
// holes, self-intersections, duplicated sheets or unmerged triangle soup it
// still varies smoothly away from the triangles and jumps by one across them,
// so w > 1/2 is a robust inside/outside test (it fills holes with a
// minimal-like surface). Orientation matters: a patch wound the wrong way
// counts negatively, so patches are expected to be oriented consistently
// (vtkShapeSimSurfaceValidator does that wherever a consistent choice exists).
//
// Evaluated fast as in Barill et al. 2018: a binary tree over the triangles
// (median splits of the longest axis, leaves of up to 8 triangles); a node
// seen from farther than Beta x its radius is replaced by the second-order
// Taylor expansion of its dipole field about its area-weighted centroid
// (moments of n, n (x - c)^T and n (x - c)(x - c)^T integrated exactly over
// the triangles), nearer nodes are opened and leaves summed exactly (van
// Oosterom & Strackee solid angles). Errors measured against the exact sum
// are in Testing/DistanceField/TestWindingNumber and
// Documentation/imperfect-meshes.md.
// Grid evaluations run multithreaded (vtkSMPTools).
//
// Surfaces whose inside/outside must come from the winding number carry the
// field-data flag GetFlagName() (vtkShapeSimSurfaceValidator sets it on
// surfaces it cannot certify closed); downstream filters test it with
// IsFlagged().
#ifndef vtkShapeSimWindingNumber_h
#define vtkShapeSimWindingNumber_h

#include "ShapeSimDistanceFieldModule.h"
#include "vtkObject.h"

#include <array>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <vector>

class vtkPolyData;

class SHAPESIMDISTANCEFIELD_EXPORT vtkShapeSimWindingNumber : public vtkObject
{
public:
  static vtkShapeSimWindingNumber* New();
  vtkTypeMacro(vtkShapeSimWindingNumber, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // Far-field criterion: a node is approximated by its dipole when the query
  // is farther than Beta x the node's radius from its centre. Default 2.
  vtkSetClampMacro(Beta, double, 1.0, 1000.0);
  vtkGetMacro(Beta, double);

  // Slivers longer than this fraction of the bounds' diagonal are bisected
  // for the tree (see BisectLongTriangles); default 1/128, the scale of the
  // grids the occupancy is usually evaluated on. Set it before the surface:
  // a coarser grid needs fewer pieces.
  vtkSetClampMacro(SliverLength, double, 1e-4, 1.0);
  vtkGetMacro(SliverLength, double);

  // The triangles of `surface` (polygons are fanned); the tree is built on
  // first use. False when there are no triangles.
  bool SetSurface(vtkPolyData* surface);
  // The same from plain arrays: `points` x, y, z per point, `triangles` three
  // point ids per triangle.
  bool SetTriangles(int64_t numberOfPoints,
    const double* points,
    int64_t numberOfTriangles,
    const int64_t* triangles);

  // Triangles in the tree (slivers bisected; builds it).
  int64_t GetNumberOfTriangles() const;

  // Fast (tree) and exact (every triangle) winding number at `q`.
  double Evaluate(const double q[3]) const;
  double EvaluateExact(const double q[3]) const;

  // values[i] = Evaluate(points + 3 i) for i < n, multithreaded.
  void EvaluatePoints(int64_t n, const double* points, double* values) const;

  // occupancy[i + dims[0] (j + dims[1] k)] = 1 where sign x w(origin +
  // (i, j, k) h) > 1/2, else 0; multithreaded over rows. `sign` -1 is for a
  // mirrored copy of the triangles (inside out). Returns the number inside.
  int64_t ComputeOccupancy(const int dims[3],
    const double origin[3],
    double h,
    unsigned char* occupancy,
    double sign = 1.0) const;

  // Points of the last ComputeOccupancy decided by its crossing walk rather
  // than evaluated (all of a closed surface's; for statistics and tests).
  int64_t GetNumberOfWalkedPoints() const { return this->WalkedPoints.load(); }
  // Volume, centroid and inertia tensor about the centroid (unit density,
  // row-major) of {w > 1/2}, by a midpoint sum over cubic cells of edge h
  // covering the surface's bounds with `resolution` cells along the longest
  // side. False when nothing is inside.
  bool ComputeOccupancyMoments(int resolution,
    double& volume,
    double centroid[3],
    double inertia[9]) const;

  // Largest winding number over probes placed on both sides of (up to
  // `samples`) triangles, at a small fraction of their size: below 1/2 means
  // the surface encloses nothing (an open sheet). Probes are evaluated in
  // batches, and the search stops after a batch whose largest value is at
  // least `enough` (the answer is then that value, not the maximum).
  double MaximumNearSurface(int64_t samples = 4096, double enough = 2.0) const;

  // ComputeOccupancyMoments' result kept in `surface`'s field data
  // (GetMomentsName(): resolution, volume, centroid, inertia and a digest of
  // the points and polygons), so the next filter (vtkShapeSimMassProperties
  // after vtkShapeSimSurfaceValidator) need not evaluate the grid again.
  // FindOccupancyMoments is false unless the resolution and the digest match:
  // a copy whose points or cells changed but kept the field data (a
  // transform, an edit) is computed afresh.
  static const char* GetMomentsName() { return "WindingNumberOccupancyMoments"; }
  static void StoreOccupancyMoments(vtkPolyData* surface,
    int resolution,
    double volume,
    const double centroid[3],
    const double inertia[9]);
  static bool FindOccupancyMoments(vtkPolyData* surface,
    int resolution,
    double& volume,
    double centroid[3],
    double inertia[9]);

  // Field-data flag "InsideOutsideByWindingNumber" (int array, 1).
  static const char* GetFlagName() { return "InsideOutsideByWindingNumber"; }
  static bool IsFlagged(vtkPolyData* surface);
  static void SetFlag(vtkPolyData* surface);

protected:
  vtkShapeSimWindingNumber() = default;
  ~vtkShapeSimWindingNumber() override = default;

private:
  vtkShapeSimWindingNumber(const vtkShapeSimWindingNumber&) = delete;
  void operator=(const vtkShapeSimWindingNumber&) = delete;
  void BisectLongTriangles();

  using Vec3 = std::array<double, 3>;
  struct Node
  {
    Vec3 Centre;          // area-weighted centroid of the node's triangles
    Vec3 Normal;          // sum of area x unit normal (half the cross products)
    double Moment1[3][3]; // sum of integral n_j (x - Centre)_k
    double Moment2[3]
                  [6]; // sum of integral n_j (x - Centre)_k (x - Centre)_l, kl in xx yy zz xy xz yz
    double Radius;     // largest distance from Centre to a corner
    double Area;       // of the node's triangles
    int32_t First, Count; // leaf: triangles [First, First + Count)
    int32_t Left, Right;  // children; -1 for a leaf
  };
  int32_t BuildNode(int32_t first, int32_t count, std::vector<int32_t>& order);
  void FindOpenEdges(int64_t numberOfPoints,
    const double* points,
    int64_t numberOfTriangles,
    const int64_t* triangles);
  int64_t WalkGridLines(const int dims[3],
    const double origin[3],
    double h,
    double sign,
    unsigned char* occupancy,
    unsigned char* decided) const;

  double Beta = 2.0;
  double SliverLength = 1.0 / 128.0;
  // Builds the tree (BuildTree) on first use; safe from several threads.
  void EnsureTree() const;
  void BuildTree();

  // The triangles as given (what the crossing walk counts).
  std::vector<Vec3> SurfaceA, SurfaceB, SurfaceC;
  // The tree: corners of the triangles, long slivers bisected, in tree order.
  std::vector<Vec3> A, B, C;
  std::vector<Node> Nodes;
  mutable std::mutex TreeMutex;
  mutable std::atomic<bool> TreeBuilt{ false };
  struct OpenEdge
  {
    Vec3 A, B;
    double Multiplicity; // |uses one way - uses the other way|
  };
  std::vector<OpenEdge> OpenEdges;
  mutable std::atomic<int64_t> WalkedPoints{ 0 };
  double BoundsMin[3] = { 0, 0, 0 };
  double BoundsMax[3] = { 0, 0, 0 };
};

#endif
