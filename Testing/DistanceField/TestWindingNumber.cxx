// vtkShapeSimWindingNumber: the tree against the exact sum, and inside/outside
// (w > 1/2) on surfaces the parity sign cannot handle.
#include "vtkShapeSimWindingNumber.h"

#include "vtkAppendPolyData.h"
#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkFieldData.h"
#include "vtkNew.h"
#include "vtkPLYReader.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkSphereSource.h"
#include "vtkStaticCellLocator.h"
#include "vtkTransform.h"
#include "vtkTransformPolyDataFilter.h"
#include "vtkTriangleFilter.h"

#include <gtest/gtest.h>

#include <fstream>

#include <array>
#include <cmath>
#include <iostream>
#include <map>
#include <random>
#include <string>
#include <vector>

namespace
{
vtkSmartPointer<vtkPolyData> Sphere(double radius = 1.0, const double* centre = nullptr)
{
  vtkNew<vtkSphereSource> sphere;
  sphere->SetRadius(radius);
  if (centre)
  {
    sphere->SetCenter(centre[0], centre[1], centre[2]);
  }
  sphere->SetThetaResolution(64);
  sphere->SetPhiResolution(64);
  vtkNew<vtkTriangleFilter> triangles;
  triangles->SetInputConnection(sphere->GetOutputPort());
  triangles->Update();
  return triangles->GetOutput();
}

// The triangles of `surface` for which keep(centroid) holds.
template<typename Keep>
vtkSmartPointer<vtkPolyData> Filter(vtkPolyData* surface, Keep keep)
{
  vtkNew<vtkCellArray> polys;
  auto it = vtk::TakeSmartPointer(surface->GetPolys()->NewIterator());
  for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
  {
    vtkIdType n;
    const vtkIdType* ids;
    it->GetCurrentCell(n, ids);
    double c[3] = { 0, 0, 0 }, p[3];
    for (int k = 0; k < 3; ++k)
    {
      surface->GetPoint(ids[k], p);
      for (int d = 0; d < 3; ++d)
      {
        c[d] += p[d] / 3.0;
      }
    }
    if (keep(c))
    {
      polys->InsertNextCell(3, ids);
    }
  }
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->SetPoints(surface->GetPoints());
  out->SetPolys(polys);
  return out;
}

// Every triangle with its own three points.
vtkSmartPointer<vtkPolyData> Soup(vtkPolyData* surface)
{
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> polys;
  auto it = vtk::TakeSmartPointer(surface->GetPolys()->NewIterator());
  for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
  {
    vtkIdType n;
    const vtkIdType* ids;
    it->GetCurrentCell(n, ids);
    vtkIdType fresh[3];
    for (int k = 0; k < 3; ++k)
    {
      fresh[k] = points->InsertNextPoint(surface->GetPoint(ids[k]));
    }
    polys->InsertNextCell(3, fresh);
  }
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->SetPoints(points);
  out->SetPolys(polys);
  return out;
}

vtkSmartPointer<vtkPolyData> Append(vtkPolyData* a, vtkPolyData* b)
{
  vtkNew<vtkAppendPolyData> append;
  append->AddInputData(a);
  append->AddInputData(b);
  append->Update();
  return append->GetOutput();
}

std::vector<std::array<double, 3>> RandomPoints(int n, double lo, double hi, unsigned seed)
{
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<std::array<double, 3>> points(n);
  for (auto& p : points)
  {
    p = { u(random), u(random), u(random) };
  }
  return points;
}

double Radius(const std::array<double, 3>& p)
{
  return std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
}

// Largest |fast - exact| over `points`.
double MaximumError(const vtkShapeSimWindingNumber* w,
  const std::vector<std::array<double, 3>>& points)
{
  double worst = 0.0;
  for (const auto& p : points)
  {
    worst = std::max(worst, std::abs(w->Evaluate(p.data()) - w->EvaluateExact(p.data())));
  }
  return worst;
}
}

TEST(WindingNumber, SphereInsideOneOutsideZero)
{
  vtkNew<vtkShapeSimWindingNumber> w;
  ASSERT_TRUE(w->SetSurface(Sphere()));
  const double inside[3] = { 0.1, -0.2, 0.3 }, outside[3] = { 1.5, 0.2, 0.0 };
  EXPECT_NEAR(w->EvaluateExact(inside), 1.0, 1e-12);
  EXPECT_NEAR(w->EvaluateExact(outside), 0.0, 1e-12);
  EXPECT_NEAR(w->Evaluate(inside), 1.0, 1e-2);
  EXPECT_NEAR(w->Evaluate(outside), 0.0, 1e-2);
}

TEST(WindingNumber, TreeMatchesExactSum)
{
  vtkNew<vtkShapeSimWindingNumber> w;
  ASSERT_TRUE(w->SetSurface(Sphere()));
  auto points = RandomPoints(2000, -2.0, 2.0, 1);
  // Also close to the surface, on both sides.
  for (const auto& p : RandomPoints(2000, -1.0, 1.0, 2))
  {
    const double r = Radius(p);
    if (r > 1e-3)
    {
      const double s = (points.size() % 2 ? 1.01 : 0.99) / r;
      points.push_back({ p[0] * s, p[1] * s, p[2] * s });
    }
  }
  // The far field's truncation error falls like Beta^-3 (second order).
  const double error = MaximumError(w, points);
  w->SetBeta(4.0);
  const double error4 = MaximumError(w, points);
  std::cout << "sphere, " << w->GetNumberOfTriangles()
            << " triangles: max |fast - exact| at Beta 2: " << error << ", Beta 4: " << error4
            << "\n";
  EXPECT_LT(error, 1e-2);
  EXPECT_LT(error4, 2e-3);
}

TEST(WindingNumber, TreeMatchesExactSumOnABone)
{
  const std::string file = std::string(SHAPESIM_SHARED_DATA) + "/bones/MC22/femur_r.ply";
  if (!std::ifstream(file))
  {
    GTEST_SKIP() << "shared data absent: " << file;
  }
  vtkNew<vtkPLYReader> reader;
  reader->SetFileName(file.c_str());
  reader->Update();
  vtkPolyData* bone = reader->GetOutput();
  ASSERT_GT(bone->GetNumberOfPolys(), 0) << file;
  vtkNew<vtkShapeSimWindingNumber> w;
  ASSERT_TRUE(w->SetSurface(bone));
  double b[6];
  bone->GetBounds(b);
  std::vector<std::array<double, 3>> points;
  std::mt19937 random(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 1000; ++i)
  {
    points.push_back({ b[0] + u(random) * (b[1] - b[0]),
      b[2] + u(random) * (b[3] - b[2]),
      b[4] + u(random) * (b[5] - b[4]) });
  }
  // And 1e-3 of the box off some vertices.
  const double offset = 1e-3 * (b[1] - b[0]);
  for (vtkIdType i = 0; i < bone->GetNumberOfPoints(); i += bone->GetNumberOfPoints() / 500)
  {
    const double* p = bone->GetPoint(i);
    points.push_back({ p[0] + offset, p[1] - offset, p[2] + offset });
  }
  const double error = MaximumError(w, points);
  w->SetBeta(4.0);
  const double error4 = MaximumError(w, points);
  std::cout << "femur, " << w->GetNumberOfTriangles()
            << " triangles: max |fast - exact| at Beta 2: " << error << ", Beta 4: " << error4
            << " over " << points.size() << " points\n";
  EXPECT_LT(error, 1e-2);
  EXPECT_LT(error4, 2e-3);
}

// Occupancy (w > 1/2) of `surface` at points clearly inside (r < 0.8) and
// outside (r > 1.2) of the unit sphere, which the defects leave unchanged
// (below `top`: a large hole is spanned near the plane of its rim).
void ExpectUnitSphereOccupancy(vtkPolyData* surface, const char* what, double top = 2.0)
{
  vtkNew<vtkShapeSimWindingNumber> w;
  ASSERT_TRUE(w->SetSurface(surface)) << what;
  int wrong = 0, tested = 0;
  for (const auto& p : RandomPoints(3000, -1.6, 1.6, 4))
  {
    const double r = Radius(p);
    if ((r < 0.8 && p[2] < top) || r > 1.2)
    {
      ++tested;
      wrong += (w->Evaluate(p.data()) > 0.5) != (r < 1.0) ? 1 : 0;
    }
  }
  EXPECT_EQ(wrong, 0) << what << " (" << tested << " points)";
}

TEST(WindingNumber, OccupancyOfDefectiveSpheres)
{
  auto sphere = Sphere();
  ExpectUnitSphereOccupancy(sphere, "closed");
  // Holes: caps of about 1 %, 10 % and 30 % of the area removed (z > 1 - 2f).
  for (double f : { 0.01, 0.1, 0.3 })
  {
    ExpectUnitSphereOccupancy(Filter(sphere, [f](const double* c) { return c[2] < 1.0 - 2.0 * f; }),
      ("hole " + std::to_string(f)).c_str(),
      1.0 - 2.0 * f - 0.1);
  }
  ExpectUnitSphereOccupancy(Soup(sphere), "unmerged soup");
  // A duplicated sheet: a patch of the surface twice.
  ExpectUnitSphereOccupancy(
    Append(sphere, Filter(sphere, [](const double* c) { return c[0] > 0.5; })), "duplicated sheet");
  // Two coincident copies as soup (w = 2 inside).
  ExpectUnitSphereOccupancy(Append(Soup(sphere), Soup(sphere)), "two copies");
  // A smaller shell nested inside, wound the same way (w = 2 inside it).
  ExpectUnitSphereOccupancy(Append(sphere, Sphere(0.5)), "nested shell");
}

TEST(WindingNumber, OverlappingShellsGiveTheUnion)
{
  const double c1[3] = { -0.4, 0, 0 }, c2[3] = { 0.4, 0, 0 };
  auto both = Append(Sphere(1.0, c1), Sphere(1.0, c2));
  vtkNew<vtkShapeSimWindingNumber> w;
  ASSERT_TRUE(w->SetSurface(both));
  int wrong = 0;
  for (const auto& p : RandomPoints(3000, -1.6, 1.6, 5))
  {
    const double d1 = std::hypot(p[0] - c1[0], p[1], p[2]);
    const double d2 = std::hypot(p[0] - c2[0], p[1], p[2]);
    if (std::abs(d1 - 1.0) > 0.1 && std::abs(d2 - 1.0) > 0.1)
    {
      wrong += (w->Evaluate(p.data()) > 0.5) != (d1 < 1.0 || d2 < 1.0) ? 1 : 0;
    }
  }
  EXPECT_EQ(wrong, 0);
}

TEST(WindingNumber, FlatSheetEnclosesNothing)
{
  // A flat disk (the sphere's faces flattened onto z = 0 from the lower half):
  // w stays below 1/2 on both sides.
  auto sphere = Sphere();
  auto lower = Filter(sphere, [](const double* c) { return c[2] < 0.0; });
  vtkNew<vtkPoints> flat;
  flat->DeepCopy(lower->GetPoints());
  for (vtkIdType i = 0; i < flat->GetNumberOfPoints(); ++i)
  {
    double p[3];
    flat->GetPoint(i, p);
    flat->SetPoint(i, p[0], p[1], 0.0);
  }
  lower->SetPoints(flat);
  vtkNew<vtkShapeSimWindingNumber> disk;
  ASSERT_TRUE(disk->SetSurface(lower));
  EXPECT_LT(disk->MaximumNearSurface(), 0.5);
  vtkNew<vtkShapeSimWindingNumber> closed;
  ASSERT_TRUE(closed->SetSurface(sphere));
  EXPECT_GT(closed->MaximumNearSurface(), 0.9);
  // A bowl (hemisphere) holds a volume: w > 1/2 below its rim's plane.
  vtkNew<vtkShapeSimWindingNumber> bowl;
  ASSERT_TRUE(bowl->SetSurface(Filter(sphere, [](const double* c) { return c[2] < 0.0; })));
  EXPECT_GT(bowl->MaximumNearSurface(), 0.8);
  const double below[3] = { 0, 0, -0.5 }, above[3] = { 0, 0, 0.5 };
  EXPECT_GT(bowl->Evaluate(below), 0.5);
  EXPECT_LT(bowl->Evaluate(above), 0.5);
}

TEST(WindingNumber, OccupancyMomentsOfASphere)
{
  vtkNew<vtkShapeSimWindingNumber> w;
  ASSERT_TRUE(w->SetSurface(Sphere()));
  double volume, centroid[3], inertia[9];
  ASSERT_TRUE(w->ComputeOccupancyMoments(64, volume, centroid, inertia));
  // The 64 x 64 tessellation's volume, about 4.18 (4/3 pi = 4.189).
  EXPECT_NEAR(volume, 4.0 / 3.0 * M_PI, 0.02);
  for (int d = 0; d < 3; ++d)
  {
    EXPECT_NEAR(centroid[d], 0.0, 1e-3);
  }
  // 2/5 m r^2 for a ball of unit radius.
  EXPECT_NEAR(inertia[0], 0.4 * 4.0 / 3.0 * M_PI, 0.02);
  EXPECT_NEAR(inertia[1], 0.0, 1e-3);
}

TEST(WindingNumber, BlockedOccupancyEqualsPointByPoint)
{
  // The block shortcut of ComputeOccupancy against Evaluate at every point,
  // on a sphere with a 10 % hole and its mirrored (inside-out) copy.
  auto holed = Filter(Sphere(), [](const double* c) { return c[2] < 0.8; });
  vtkNew<vtkShapeSimWindingNumber> w;
  ASSERT_TRUE(w->SetSurface(holed));
  const int dims[3] = { 37, 41, 43 };
  const double origin[3] = { -1.3, -1.4, -1.45 }, h = 0.07;
  std::vector<unsigned char> occupancy(dims[0] * dims[1] * dims[2]);
  for (double sign : { 1.0, -1.0 })
  {
    const int64_t inside = w->ComputeOccupancy(dims, origin, h, occupancy.data(), sign);
    int64_t different = 0, expected = 0;
    size_t index = 0;
    for (int k = 0; k < dims[2]; ++k)
    {
      for (int j = 0; j < dims[1]; ++j)
      {
        for (int i = 0; i < dims[0]; ++i, ++index)
        {
          const double q[3] = { origin[0] + i * h, origin[1] + j * h, origin[2] + k * h };
          const bool in = sign * w->Evaluate(q) > 0.5;
          expected += in ? 1 : 0;
          different += (occupancy[index] != 0) != in ? 1 : 0;
        }
      }
    }
    EXPECT_EQ(different, 0) << sign;
    EXPECT_EQ(inside, expected) << sign;
    EXPECT_GT(expected, sign > 0 ? 10000 : -1);
  }
}

// A closed axis-aligned cube [-1, 1]^3 of 12 triangles.
vtkSmartPointer<vtkPolyData> Cube()
{
  vtkNew<vtkPoints> points;
  for (int c = 0; c < 8; ++c)
  {
    points->InsertNextPoint(c & 1 ? 1.0 : -1.0, c & 2 ? 1.0 : -1.0, c & 4 ? 1.0 : -1.0);
  }
  const vtkIdType faces[12][3] = { { 0, 2, 1 }, { 1, 2, 3 }, { 4, 5, 6 }, { 5, 7, 6 }, { 0, 1, 4 },
    { 1, 5, 4 }, { 2, 6, 3 }, { 3, 6, 7 }, { 0, 4, 2 }, { 2, 4, 6 }, { 1, 3, 5 }, { 3, 7, 5 } };
  vtkNew<vtkCellArray> polys;
  for (const auto& f : faces)
  {
    polys->InsertNextCell(3, f);
  }
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->SetPoints(points);
  out->SetPolys(polys);
  return out;
}

TEST(WindingNumber, WalkedOccupancyEqualsPointByPoint)
{
  // ComputeOccupancy walks grid lines by their crossings where the surface's
  // open edges are far (every line of a closed surface): it must agree with
  // the tree at every point not within 0.02 of the threshold, on closed,
  // overlapping, nested, doubled, holed and mis-wound surfaces, and on a cube
  // whose faces, edges and corners lie exactly on grid points and lines.
  const double c1[3] = { -0.4, 0, 0 }, c2[3] = { 0.4, 0, 0 };
  auto sphere = Sphere();
  auto flipped = Filter(sphere, [](const double* c) { return c[0] <= 0.6; });
  {
    // The cap x > 0.6 wound the other way: seams of doubly used edges.
    auto cap = Filter(sphere, [](const double* c) { return c[0] > 0.6; });
    vtkNew<vtkCellArray> reversed;
    auto it = vtk::TakeSmartPointer(cap->GetPolys()->NewIterator());
    for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
    {
      vtkIdType n;
      const vtkIdType* ids;
      it->GetCurrentCell(n, ids);
      const vtkIdType back[3] = { ids[0], ids[2], ids[1] };
      reversed->InsertNextCell(3, back);
    }
    cap->SetPolys(reversed);
    flipped = Append(flipped, cap);
  }
  const std::vector<std::pair<std::string, vtkSmartPointer<vtkPolyData>>> surfaces = {
    { "closed sphere", sphere },
    { "cube on the grid", Cube() },
    { "overlapping spheres", Append(Sphere(1.0, c1), Sphere(1.0, c2)) },
    { "nested shell", Append(sphere, Sphere(0.5)) },
    { "two copies", Append(sphere, sphere) },
    { "1 % hole", Filter(sphere, [](const double* c) { return c[2] < 0.98; }) },
    { "mis-wound cap", flipped },
  };
  std::map<std::string, int64_t> walked;
  for (const auto& [name, surface] : surfaces)
  {
    // Lines through the cube's edges and the spheres' poles (x, y exact
    // multiples of h), points off their faces along the walked axis z.
    const int dims[3] = { 25, 25, 41 };
    const double origin[3] = { -1.5, -1.5, -2.0625 }, h = 0.125;
    std::vector<unsigned char> occupancy(dims[0] * dims[1] * dims[2]);
    vtkNew<vtkShapeSimWindingNumber> w;
    ASSERT_TRUE(w->SetSurface(surface)) << name;
    vtkNew<vtkStaticCellLocator> locator;
    locator->SetDataSet(surface);
    locator->BuildLocator();
    for (double sign : { 1.0, -1.0 })
    {
      w->ComputeOccupancy(dims, origin, h, occupancy.data(), sign);
      int64_t different = 0, compared = 0, inside = 0;
      size_t index = 0;
      for (int k = 0; k < dims[2]; ++k)
      {
        for (int j = 0; j < dims[1]; ++j)
        {
          for (int i = 0; i < dims[0]; ++i, ++index)
          {
            const double q[3] = { origin[0] + i * h, origin[1] + j * h, origin[2] + k * h };
            const double value = sign * w->Evaluate(q);
            if (std::abs(value - 0.5) < 0.02)
            {
              continue; // where the tree's error decides
            }
            if ((occupancy[index] != 0) != (value > 0.5))
            {
              double closest[3], distance2;
              vtkIdType cell;
              int subId;
              locator->FindClosestPoint(q, closest, cell, subId, distance2);
              different += distance2 < 1e-18 ? 0 : 1; // on the surface: either
            }
            ++compared;
            inside += value > 0.5 ? 1 : 0;

          }
        }
      }
      EXPECT_EQ(different, 0) << name << ", sign " << sign;
      walked[name] = std::max(walked[name], w->GetNumberOfWalkedPoints());
      EXPECT_GT(compared, 20000) << name;
      if (sign > 0)
      {
        EXPECT_GT(inside, 1000) << name;
      }
    }
  }
  // Closed surfaces are walked whole; on the open ones some lines are.
  const int64_t all = 25 * 25 * 41;
  for (const char* closed : { "closed sphere", "cube on the grid", "overlapping spheres",
         "nested shell", "two copies" })
  {
    EXPECT_EQ(walked[closed], all) << closed;
  }
  EXPECT_GT(walked["1 % hole"], all / 2);
  EXPECT_LT(walked["1 % hole"], all);
  // The mis-wound cap's seam (multiplicity 2) bends w everywhere: compared only.
}

TEST(WindingNumber, StoredMomentsAreFoundOnlyForTheSameSurface)
{
  auto holed = Filter(Sphere(), [](const double* c) { return c[2] < 0.8; });
  vtkNew<vtkShapeSimWindingNumber> w;
  ASSERT_TRUE(w->SetSurface(holed));
  double volume, centroid[3], inertia[9];
  ASSERT_TRUE(w->ComputeOccupancyMoments(48, volume, centroid, inertia));
  vtkShapeSimWindingNumber::StoreOccupancyMoments(holed, 48, volume, centroid, inertia);
  double v, c[3], t[9];
  ASSERT_TRUE(vtkShapeSimWindingNumber::FindOccupancyMoments(holed, 48, v, c, t));
  EXPECT_EQ(v, volume);
  EXPECT_EQ(c[2], centroid[2]);
  EXPECT_EQ(t[8], inertia[8]);
  // Another resolution, moved points, a cell less: not the same surface.
  EXPECT_FALSE(vtkShapeSimWindingNumber::FindOccupancyMoments(holed, 64, v, c, t));
  vtkNew<vtkTransform> shift;
  shift->Translate(0, 0, 1e-9);
  vtkNew<vtkTransformPolyDataFilter> moved;
  moved->SetTransform(shift);
  moved->SetInputData(holed);
  moved->Update();
  ASSERT_NE(
    moved->GetOutput()->GetFieldData()->GetArray(vtkShapeSimWindingNumber::GetMomentsName()),
    nullptr); // VTK passes field data on
  EXPECT_FALSE(vtkShapeSimWindingNumber::FindOccupancyMoments(moved->GetOutput(), 48, v, c, t));
  auto fewer = Filter(holed, [](const double* x) { return x[2] > -0.99; });
  fewer->GetFieldData()->ShallowCopy(holed->GetFieldData());
  EXPECT_FALSE(vtkShapeSimWindingNumber::FindOccupancyMoments(fewer, 48, v, c, t));
}

TEST(WindingNumber, SliverFanMatchesExactSum)
{
  // A 1000-gon fanned from one corner, closed by a flat copy below it into a
  // thin slab, and a prism wall: slivers everywhere (bisected for the tree).
  const int n = 1000;
  vtkNew<vtkPoints> points;
  for (int z = 0; z < 2; ++z)
  {
    for (int i = 0; i < n; ++i)
    {
      const double a = 2.0 * M_PI * i / n;
      points->InsertNextPoint(std::cos(a), std::sin(a), 0.5 * z);
    }
  }
  vtkNew<vtkCellArray> polys;
  for (int i = 1; i + 1 < n; ++i)
  {
    const vtkIdType bottom[3] = { 0, i + 1, i }, top[3] = { n, n + i, n + i + 1 };
    polys->InsertNextCell(3, bottom);
    polys->InsertNextCell(3, top);
  }
  for (int i = 0; i + 1 < n / 2; ++i) // half the wall: an open prism
  {
    const vtkIdType a[3] = { i, i + 1, n + i + 1 }, b[3] = { i, n + i + 1, n + i };
    polys->InsertNextCell(3, a);
    polys->InsertNextCell(3, b);
  }
  vtkNew<vtkPolyData> prism;
  prism->SetPoints(points);
  prism->SetPolys(polys);
  vtkNew<vtkShapeSimWindingNumber> w;
  ASSERT_TRUE(w->SetSurface(prism));
  EXPECT_GT(w->GetNumberOfTriangles(), prism->GetNumberOfCells()); // slivers were split
  const auto inside = RandomPoints(300, -0.7, 0.7, 7);
  std::vector<std::array<double, 3>> probes;
  for (auto p : inside)
  {
    p[2] = 0.25 + 0.3 * p[2];
    probes.push_back(p);
  }
  const auto around = RandomPoints(300, -1.5, 1.5, 8);
  probes.insert(probes.end(), around.begin(), around.end());
  EXPECT_LT(MaximumError(w, probes), 0.01);
}

TEST(WindingNumber, NoTriangles)
{
  vtkNew<vtkShapeSimWindingNumber> w;
  vtkNew<vtkPolyData> empty;
  EXPECT_FALSE(w->SetSurface(empty));
  const double q[3] = { 0, 0, 0 };
  EXPECT_EQ(w->Evaluate(q), 0.0);
  EXPECT_EQ(w->MaximumNearSurface(), 0.0);
}
