// The tree's packet searches (eight points with AVX2, sixteen with AVX-512)
// against its one-point search: the same squared distance bit for bit and
// the same nearest triangle's distance, with and without hints and a
// cut-off. The field uses whichever the CPU has, so on a machine with
// AVX-512 the eight-point path would otherwise go untested (and the other
// way round).
#include "DistanceFieldTestShapes.h"

#include "vtkShapeSimTriangleBVH.h"

#include "vtkPoints.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

using namespace shapesim_test;

namespace
{
using Vec3 = vtkShapeSimTriangleBVH::Vec3;

struct Tree
{
  std::vector<Vec3> Points;
  std::vector<std::array<int64_t, 3>> Triangles;
  vtkShapeSimTriangleBVH BVH;
  double Lo[3], Hi[3];
};

void BuildTree(vtkPolyData* surface, Tree& tree)
{
  for (vtkIdType i = 0; i < surface->GetNumberOfPoints(); ++i)
  {
    double p[3];
    surface->GetPoint(i, p);
    tree.Points.push_back({ p[0], p[1], p[2] });
  }
  auto cells = vtk::TakeSmartPointer(surface->GetPolys()->NewIterator());
  for (cells->GoToFirstCell(); !cells->IsDoneWithTraversal(); cells->GoToNextCell())
  {
    vtkIdType n;
    const vtkIdType* ids;
    cells->GetCurrentCell(n, ids);
    ASSERT_EQ(n, 3);
    tree.Triangles.push_back({ ids[0], ids[1], ids[2] });
  }
  double bounds[6];
  surface->GetBounds(bounds);
  for (int d = 0; d < 3; ++d)
  {
    const double pad = 0.3 * (bounds[2 * d + 1] - bounds[2 * d]);
    tree.Lo[d] = bounds[2 * d] - pad;
    tree.Hi[d] = bounds[2 * d + 1] + pad;
  }
  tree.BVH.Build(tree.Points, tree.Triangles);
}

// Packets of `lanes` points as the field makes them (a small brick of
// neighbours, spacing `h`) and as ComputeAtPoints does (scattered points):
// each lane's result equals the one-point search of that lane.
// Returns how many lanes had no triangle within the cut-off.
int ExpectPacketsEqualSinglePoints(const Tree& tree, int lanes, double h, double cutOff2)
{
  int beyond = 0;
  std::mt19937_64 random(lanes * 7919 + static_cast<int>(h * 1000));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int64_t> anyTriangle(0, tree.BVH.GetNumberOfTriangles() - 1);
  int checked = 0;
  for (int packet = 0; packet < 400; ++packet)
  {
    const bool brick = packet % 2 == 0;
    Vec3 corner;
    for (int d = 0; d < 3; ++d)
    {
      corner[d] = tree.Lo[d] + unit(random) * (tree.Hi[d] - tree.Lo[d]);
    }
    Vec3 p[16];
    int64_t hints[16];
    const int64_t shared = anyTriangle(random);
    for (int l = 0; l < lanes; ++l)
    {
      for (int d = 0; d < 3; ++d)
      {
        p[l][d] = brick ? corner[d] + h * ((l >> d) & 1)
                        : tree.Lo[d] + unit(random) * (tree.Hi[d] - tree.Lo[d]);
      }
      // No hint, a random (far) one, or the same one for every lane.
      hints[l] = packet % 3 == 0 ? -1 : (packet % 3 == 1 ? anyTriangle(random) : shared);
    }
    double best[16];
    int64_t nearest[16];
    if (lanes == 16)
    {
      tree.BVH.ClosestTriangles16(p, hints, cutOff2, best, nearest);
    }
    else
    {
      tree.BVH.ClosestTriangles8(p, hints, cutOff2, best, nearest);
    }
    for (int l = 0; l < lanes; ++l)
    {
      int64_t single = -2;
      const double expected = tree.BVH.ClosestTriangle(p[l], hints[l], cutOff2, single);
      EXPECT_EQ(std::memcmp(&best[l], &expected, sizeof(double)), 0)
        << lanes << " lanes, packet " << packet << ", lane " << l << ": " << best[l] << " against "
        << expected;
      EXPECT_EQ(nearest[l] >= 0, single >= 0) << "packet " << packet << ", lane " << l;
      beyond += single < 0;
      if (nearest[l] >= 0)
      {
        // Equally near triangles may be found in another order: the
        // distance to the one returned is what must agree.
        const double own = tree.BVH.TriangleDistance2(p[l], nearest[l]);
        EXPECT_EQ(std::memcmp(&own, &expected, sizeof(double)), 0)
          << "packet " << packet << ", lane " << l;
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, 400 * lanes);
  return beyond;
}

void ExpectPacketsEqualSinglePoints(int lanes)
{
  for (const AnalyticShape& shape : { MakeTorus(120, 40), MakeBox() })
  {
    Tree tree;
    BuildTree(shape.Surface, tree);
    const double size = tree.Hi[0] - tree.Lo[0];
    for (const double h : { size / 128.0, size / 16.0 })
    {
      EXPECT_EQ(
        ExpectPacketsEqualSinglePoints(tree, lanes, h, std::numeric_limits<double>::infinity()), 0);
      // A cut-off that some lanes' nearest triangles lie beyond.
      const double cut = 0.05 * size;
      EXPECT_GT(ExpectPacketsEqualSinglePoints(tree, lanes, h, cut * cut), 0);
    }
  }
}
}

TEST(TriangleBVHPackets, EightPointsEqualOnePointSearches)
{
  if (!vtkShapeSimTriangleBVH::HasPacketQueries())
  {
    GTEST_SKIP() << "this CPU has no AVX2: the field searches one point at a time";
  }
  ExpectPacketsEqualSinglePoints(8);
}

TEST(TriangleBVHPackets, SixteenPointsEqualOnePointSearches)
{
  if (!vtkShapeSimTriangleBVH::HasWidePacketQueries())
  {
    GTEST_SKIP() << "this CPU has no AVX-512F: the field searches eight points at a time";
  }
  ExpectPacketsEqualSinglePoints(16);
}
