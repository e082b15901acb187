// The grid and the exact backend of vtkShapeSimSignedDistanceField against
// analytic signed distances, an independent closest-point search (VTK's
// vtkStaticCellLocator) and the zero level set of real bones.
#include "DistanceFieldTestShapes.h"

#include "vtkShapeSimDistanceGrid.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimExactDistance.h"
#include "vtkShapeSimSignedDistanceField.h"

#include "vtkDoubleArray.h"
#include "vtkFloatArray.h"
#include "vtkFlyingEdges3D.h"
#include "vtkGenericCell.h"
#include "vtkIdList.h"
#include "vtkMath.h"
#include "vtkPLYReader.h"
#include "vtkPoints.h"
#include "vtkStaticCellLocator.h"

#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <limits>
#include <random>

using namespace shapesim_test;

namespace
{
vtkSmartPointer<vtkImageData> ComputeField(vtkPolyData* surface,
  int resolution,
  double margin,
  bool symmetric = false,
  vtkShapeSimErrorObserver* observer = nullptr)
{
  vtkNew<vtkShapeSimSignedDistanceField> field;
  field->SetInputData(surface);
  field->SetBackendToExact();
  field->SetResolution(resolution);
  field->SetMargin(margin);
  field->SetSymmetricAboutOrigin(symmetric);
  if (observer)
  {
    observer->ObserveErrorsOf(field);
  }
  field->Update();
  return field->GetOutput();
}

vtkFloatArray* Distances(vtkImageData* image)
{
  return vtkFloatArray::SafeDownCast(image->GetPointData()->GetArray("SignedDistance"));
}

// Every grid point within 0.01 voxel (+ the tessellation's deviation) of the
// analytic distance, and every sign right where the analytic distance exceeds
// the deviation.
void ExpectExact(const AnalyticShape& shape, int resolution, double margin)
{
  vtkSmartPointer<vtkImageData> image = ComputeField(shape.Surface, resolution, margin);
  vtkFloatArray* values = Distances(image);
  ASSERT_NE(values, nullptr);
  const double h = image->GetSpacing()[0];
  const double tolerance = 0.01 * h + shape.Deviation;
  ASSERT_LT(shape.Deviation, 0.002 * h) << "tessellation too coarse for the test to mean much";
  double worst = 0.0;
  vtkIdType wrongSigns = 0;
  for (vtkIdType i = 0; i < image->GetNumberOfPoints(); ++i)
  {
    double p[3];
    image->GetPoint(i, p);
    const double truth = shape.Distance(p);
    const double value = values->GetValue(i);
    worst = std::max(worst, std::abs(value - truth));
    if (std::abs(truth) > shape.Deviation && (value < 0) != (truth < 0))
    {
      ++wrongSigns;
    }
  }
  std::cout << "largest error " << worst / h << " voxel (tessellation deviation "
            << shape.Deviation / h << " voxel), wrong signs " << wrongSigns << std::endl;
  EXPECT_LE(worst, tolerance) << "largest error " << worst / h << " voxel";
  EXPECT_EQ(wrongSigns, 0);
}

vtkSmartPointer<vtkPolyData> ReadBone(const std::string& relative)
{
  const std::string path = std::string(SHAPESIM_SHARED_DATA) + "/bones/" + relative;
  if (!std::filesystem::exists(path))
  {
    return nullptr;
  }
  vtkNew<vtkPLYReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  return reader->GetOutput();
}

// The surface without the triangles whose first vertex lies within `radius`
// of `centre` (a hole); `removed` counts them.
vtkSmartPointer<vtkPolyData> WithHole(vtkPolyData* surface,
  const double centre[3],
  double radius,
  int* removed = nullptr)
{
  vtkNew<vtkCellArray> kept;
  auto cells = vtk::TakeSmartPointer(surface->GetPolys()->NewIterator());
  int count = 0;
  for (cells->GoToFirstCell(); !cells->IsDoneWithTraversal(); cells->GoToNextCell())
  {
    vtkIdType n;
    const vtkIdType* ids;
    cells->GetCurrentCell(n, ids);
    double p[3];
    surface->GetPoint(ids[0], p);
    if (std::hypot(p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]) < radius)
    {
      ++count;
      continue;
    }
    kept->InsertNextCell(n, ids);
  }
  if (removed)
  {
    *removed = count;
  }
  auto holed = vtkSmartPointer<vtkPolyData>::New();
  holed->SetPoints(surface->GetPoints());
  holed->SetPolys(kept);
  return holed;
}

// A grid of spacing (longest side) / divisions over the surface's bounds,
// `pad` voxels wider on each side than the bounds' voxel count, starting
// `offset` voxels before them. Returns the spacing.
double GridAround(vtkPolyData* surface,
  double divisions,
  int pad,
  double offset,
  int dims[3],
  double origin[3])
{
  double bounds[6];
  surface->GetBounds(bounds);
  const double h =
    std::max({ bounds[1] - bounds[0], bounds[3] - bounds[2], bounds[5] - bounds[4] }) / divisions;
  for (int a = 0; a < 3; ++a)
  {
    dims[a] = static_cast<int>((bounds[2 * a + 1] - bounds[2 * a]) / h) + pad;
    origin[a] = bounds[2 * a] - offset * h;
  }
  return h;
}
}

TEST(DistanceGrid, LongestSideHasResolutionPointsAndCoversTheMargin)
{
  const double bounds[6] = { -1.0, 5.0, 2.0, 3.0, 0.5, 1.7 };
  vtkNew<vtkShapeSimDistanceGrid> grid;
  grid->SetResolution(50);
  grid->SetMargin(0.25);
  ASSERT_TRUE(grid->ComputeFromBounds(bounds));
  const int* dims = grid->GetDimensions();
  EXPECT_EQ(dims[0], 50);
  // The other sides follow the extents (1.5 and 1.7 with the margin), not a cube.
  EXPECT_LT(dims[1], dims[2]);
  EXPECT_LT(dims[2], dims[0]);
  const double h = grid->GetSpacing();
  EXPECT_NEAR(h, 6.5 / 49, 1e-12);
  for (int a = 0; a < 3; ++a)
  {
    const double lo = grid->GetOrigin()[a], hi = lo + (dims[a] - 1) * h;
    EXPECT_LE(lo, bounds[2 * a] - 0.25 + 1e-12);
    EXPECT_GE(hi, bounds[2 * a + 1] + 0.25 - 1e-12);
    EXPECT_LT(hi - lo, bounds[2 * a + 1] - bounds[2 * a] + 0.5 + h + 1e-12);
    // Centred on the bounds.
    EXPECT_NEAR(lo + hi, bounds[2 * a] + bounds[2 * a + 1], 1e-12);
  }
}

TEST(DistanceGrid, SymmetricAboutTheOriginInTheCanonicalFrame)
{
  const double bounds[6] = { -0.9, 1.3, -0.2, 0.35, -0.41, 0.1 };
  vtkNew<vtkShapeSimDistanceGrid> grid;
  grid->SetResolution(37);
  grid->SetMargin(1.0);
  grid->SymmetricAboutOriginOn();
  ASSERT_TRUE(grid->ComputeFromBounds(bounds));
  vtkNew<vtkImageData> image;
  grid->CopyGeometryTo(image);
  const int* dims = image->GetDimensions();
  const double h = image->GetSpacing()[0];
  for (int a = 0; a < 3; ++a)
  {
    EXPECT_EQ(image->GetSpacing()[a], h);
    EXPECT_EQ(image->GetOrigin()[a], -(dims[a] - 1) / 2.0 * h);
    EXPECT_GE(-image->GetOrigin()[a], std::max(-bounds[2 * a], bounds[2 * a + 1]) + 1.0 - 1e-12);
  }
  // Point k and point dims-1-k are mirror images: a flip is an index reversal.
  for (vtkIdType i = 0; i < image->GetNumberOfPoints(); i += 7)
  {
    int ijk[3];
    const int index[3] = { static_cast<int>(i % dims[0]),
      static_cast<int>((i / dims[0]) % dims[1]),
      static_cast<int>(i / dims[0] / dims[1]) };
    for (int a = 0; a < 3; ++a)
    {
      ijk[a] = dims[a] - 1 - index[a];
    }
    double p[3], q[3];
    image->GetPoint(i, p);
    image->GetPoint(image->ComputePointId(ijk), q);
    for (int a = 0; a < 3; ++a)
    {
      EXPECT_NEAR(p[a], -q[a], 1e-14);
    }
  }
}

TEST(DistanceGrid, RefusesGridsTheMachineCannotHoldBeforeAllocating)
{
  const double bounds[6] = { 0, 1, 0, 1, 0, 1 };
  vtkNew<vtkShapeSimDistanceGrid> grid;
  vtkNew<vtkShapeSimErrorObserver> gridErrors;
  gridErrors->ObserveErrorsOf(grid);
  grid->SetResolution(200000);
  EXPECT_FALSE(grid->ComputeFromBounds(bounds));
  // A helper reports through ErrorEvent, as algorithms do.
  ASSERT_EQ(gridErrors->GetErrors().size(), 1u);
  EXPECT_NE(gridErrors->GetFirstError().find("memory"), std::string::npos);

  const AnalyticShape box = MakeBox();
  vtkNew<vtkShapeSimSignedDistanceField> field;
  vtkNew<vtkShapeSimErrorObserver> observer;
  observer->ObserveErrorsOf(field);
  field->SetInputData(box.Surface);
  field->SetResolution(200000);
  field->Update();
  EXPECT_EQ(field->GetErrorCode(), static_cast<unsigned long>(vtkShapeSimErrorCode::BadInput));
  EXPECT_NE(observer->GetFirstError().find("memory"), std::string::npos);
}

TEST(ExactDistance, OutputHasTheGridAndTheArray)
{
  const AnalyticShape box = MakeBox();
  vtkSmartPointer<vtkImageData> image = ComputeField(box.Surface, 40, 0.3, true);
  vtkNew<vtkShapeSimDistanceGrid> grid;
  grid->SetResolution(40);
  grid->SetMargin(0.3);
  grid->SymmetricAboutOriginOn();
  double bounds[6];
  box.Surface->GetBounds(bounds);
  ASSERT_TRUE(grid->ComputeFromBounds(bounds));
  for (int a = 0; a < 3; ++a)
  {
    EXPECT_EQ(image->GetDimensions()[a], grid->GetDimensions()[a]);
    EXPECT_EQ(image->GetOrigin()[a], grid->GetOrigin()[a]);
    EXPECT_EQ(image->GetSpacing()[a], grid->GetSpacing());
  }
  vtkFloatArray* values = Distances(image);
  ASSERT_NE(values, nullptr);
  EXPECT_EQ(values->GetNumberOfTuples(), image->GetNumberOfPoints());
  EXPECT_EQ(image->GetPointData()->GetScalars(), values);
}

TEST(ExactDistance, BoxEverywhereWithinOneHundredthOfAVoxel)
{
  ExpectExact(MakeBox(), 48, 0.6);
}

TEST(ExactDistance, SphereEverywhereWithinOneHundredthOfAVoxel)
{
  ExpectExact(MakeSphere(), 40, 1.0);
}

TEST(ExactDistance, TorusEverywhereWithinOneHundredthOfAVoxel)
{
  ExpectExact(MakeTorus(), 48, 0.6);
}

TEST(ExactDistance, SameDistancesAsVtkStaticCellLocatorOnARealFemur)
{
  vtkSmartPointer<vtkPolyData> femur = ReadBone("MC22/femur_r.ply");
  if (!femur)
  {
    GTEST_SKIP() << "shared data absent";
  }
  vtkSmartPointer<vtkImageData> image = ComputeField(femur, 96, -1.0);
  vtkFloatArray* values = Distances(image);
  ASSERT_NE(values, nullptr);
  const double h = image->GetSpacing()[0];
  vtkNew<vtkStaticCellLocator> locator;
  locator->SetDataSet(femur);
  locator->BuildLocator();
  std::mt19937 random(4);
  std::uniform_int_distribution<vtkIdType> pick(0, image->GetNumberOfPoints() - 1);
  double worst = 0.0;
  for (int n = 0; n < 5000; ++n)
  {
    const vtkIdType i = pick(random);
    double p[3], closest[3], d2;
    vtkIdType cell;
    int sub;
    image->GetPoint(i, p);
    locator->FindClosestPoint(p, closest, cell, sub, d2);
    worst = std::max(worst, std::abs(std::abs(values->GetValue(i)) - std::sqrt(d2)));
  }
  EXPECT_LT(worst, 0.01 * h);
}

TEST(ExactDistance, SignsSurviveASmallHole)
{
  AnalyticShape sphere = MakeSphere(120, 60);
  // Remove the triangles around one point of the equator.
  const double hole[3] = { 1.0, 0.0, 0.0 };
  int removed = 0;
  vtkSmartPointer<vtkPolyData> holed = WithHole(sphere.Surface, hole, 0.06, &removed);
  ASSERT_GT(removed, 4);
  vtkNew<vtkShapeSimErrorObserver> observer;
  vtkSmartPointer<vtkImageData> image = ComputeField(holed, 48, 0.8, false, observer);
  ASSERT_FALSE(observer->GetWarnings().empty());
  EXPECT_NE(observer->GetWarnings()[0].find("not closed"), std::string::npos);
  vtkFloatArray* values = Distances(image);
  ASSERT_NE(values, nullptr);
  const double h = image->GetSpacing()[0];
  vtkIdType wrong = 0, checked = 0;
  for (vtkIdType i = 0; i < image->GetNumberOfPoints(); ++i)
  {
    double p[3];
    image->GetPoint(i, p);
    const double truth = sphere.Distance(p);
    const double fromHole = std::hypot(p[0] - hole[0], p[1] - hole[1], p[2] - hole[2]);
    // Only lines within the hole's width of it can pass through it.
    if (std::abs(truth) > 0.5 * h && fromHole > 0.1 + 2 * h)
    {
      ++checked;
      wrong += (values->GetValue(i) < 0) != (truth < 0);
    }
  }
  EXPECT_GT(checked, image->GetNumberOfPoints() / 2);
  EXPECT_EQ(wrong, 0);
}

// The zero level set of the field lies on the bone's surface: contour points
// (vtkFlyingEdges3D at 0) against the distance to the mesh.
TEST(ExactDistance, ZeroLevelSetOfRealBonesLiesOnTheSurface)
{
  const char* bones[] = {
    "MC22/femur_r.ply",    // two components (debris)
    "MC22/foot_l.ply",     // twenty bones
    "LHDL_CT/calcn_r.ply", // sixteen components, six open edges (holes)
    "TLEM2_MRI/patella_r.ply",
  };
  for (const char* name : bones)
  {
    SCOPED_TRACE(name);
    vtkSmartPointer<vtkPolyData> bone = ReadBone(name);
    if (!bone)
    {
      GTEST_SKIP() << "shared data absent";
    }
    vtkSmartPointer<vtkImageData> image = ComputeField(bone, 128, -1.0);
    const double h = image->GetSpacing()[0];
    vtkNew<vtkFlyingEdges3D> contour;
    contour->SetInputData(image);
    contour->SetValue(0, 0.0);
    contour->Update();
    vtkPolyData* level = contour->GetOutput();
    ASSERT_GT(level->GetNumberOfPoints(), 100);
    vtkNew<vtkStaticCellLocator> locator;
    locator->SetDataSet(bone);
    locator->BuildLocator();
    double sum = 0.0, worst = 0.0;
    for (vtkIdType i = 0; i < level->GetNumberOfPoints(); ++i)
    {
      double p[3], closest[3], d2;
      vtkIdType cell;
      int sub;
      level->GetPoint(i, p);
      locator->FindClosestPoint(p, closest, cell, sub, d2);
      sum += std::sqrt(d2);
      worst = std::max(worst, std::sqrt(d2));
    }
    const double mean = sum / level->GetNumberOfPoints();
    std::cout << name << ": h " << h << ", contour points " << level->GetNumberOfPoints()
              << ", mean " << mean / h << " voxel, max " << worst / h << " voxel" << std::endl;
    EXPECT_LT(mean, 0.05 * h);
    EXPECT_LT(worst, 0.5 * h);
  }
}

// Two shapes on one common grid: the field takes the reference grid's
// geometry (port 1), not one of its own.
TEST(ExactDistance, SamplesOnAGivenReferenceGrid)
{
  vtkNew<vtkImageData> reference;
  reference->SetDimensions(30, 21, 17);
  reference->SetSpacing(0.09, 0.09, 0.09);
  reference->SetOrigin(-1.2, -0.7, -1.1);
  const AnalyticShape box = MakeBox();
  vtkNew<vtkShapeSimSignedDistanceField> field;
  field->SetInputData(box.Surface);
  field->SetReferenceGridData(reference);
  field->SetResolution(100); // ignored with a reference grid
  field->Update();
  vtkImageData* image = field->GetOutput();
  for (int a = 0; a < 3; ++a)
  {
    EXPECT_EQ(image->GetDimensions()[a], reference->GetDimensions()[a]);
    EXPECT_EQ(image->GetSpacing()[a], reference->GetSpacing()[a]);
    EXPECT_EQ(image->GetOrigin()[a], reference->GetOrigin()[a]);
  }
  vtkFloatArray* values = Distances(image);
  ASSERT_NE(values, nullptr);
  double worst = 0.0;
  for (vtkIdType i = 0; i < image->GetNumberOfPoints(); ++i)
  {
    double p[3];
    image->GetPoint(i, p);
    worst = std::max(worst, std::abs(values->GetValue(i) - box.Distance(p)));
  }
  EXPECT_LT(worst, 0.01 * 0.09);

  // Non-cubic voxels are refused.
  reference->SetSpacing(0.09, 0.1, 0.09);
  vtkNew<vtkShapeSimErrorObserver> observer;
  observer->ObserveErrorsOf(field);
  field->Modified();
  field->Update();
  EXPECT_EQ(field->GetErrorCode(), static_cast<unsigned long>(vtkShapeSimErrorCode::BadInput));
  EXPECT_NE(observer->GetFirstError().find("cubic"), std::string::npos);
}

// The BVH's pruning (node boxes, per-triangle boxes, the previous point's
// nearest triangle as first bound) must never lose the nearest triangle: on a
// random triangle soup with degenerate triangles (repeated and collinear
// corners), every grid point's |value| equals a brute-force minimum over all
// triangles, computed independently (plane projection inside the triangle,
// else the nearest edge), up to the float rounding of the stored value.
namespace
{
// Every grid point of a random triangle soup (with repeated-corner and
// collinear triangles) placed at `offset`, `scale` times the unit size,
// against an independent brute-force minimum over all triangles; the grid
// around the soup, moved by `gridOffset`.
using P = std::array<double, 3>;

// 300 random triangles around `offset` (size `scale`), some with two equal
// corners, some collinear; `corners` gets their corners.
vtkSmartPointer<vtkPolyData> RandomTriangleSoup(const std::array<double, 3>& offset,
  double scale,
  std::vector<std::array<P, 3>>& corners)
{
  std::mt19937 random(11);
  std::uniform_real_distribution<double> coordinate(-1.0, 1.0);
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble(); // the brute force uses the same corners
  vtkNew<vtkCellArray> triangles;
  corners.clear();
  for (int t = 0; t < 300; ++t)
  {
    std::array<P, 3> c;
    const P centre = { coordinate(random), coordinate(random), coordinate(random) };
    for (P& x : c)
    {
      for (int a = 0; a < 3; ++a)
      {
        x[a] = offset[a] + scale * (centre[a] + 0.2 * coordinate(random));
      }
    }
    if (t % 30 == 1)
    {
      c[2] = c[1]; // two corners equal
    }
    if (t % 30 == 2)
    {
      for (int a = 0; a < 3; ++a)
      {
        c[2][a] = 0.5 * (c[0][a] + c[1][a]); // collinear
      }
    }
    corners.push_back(c);
    const vtkIdType ids[3] = { points->InsertNextPoint(c[0].data()),
      points->InsertNextPoint(c[1].data()),
      points->InsertNextPoint(c[2].data()) };
    triangles->InsertNextCell(3, ids);
  }
  auto soup = vtkSmartPointer<vtkPolyData>::New();
  soup->SetPoints(points);
  soup->SetPolys(triangles);
  return soup;
}

double SegmentDistance2(const P& p, const P& a, const P& b)
{
  double ab[3], ap[3], len2 = 0.0, dot = 0.0;
  for (int k = 0; k < 3; ++k)
  {
    ab[k] = b[k] - a[k];
    ap[k] = p[k] - a[k];
    len2 += ab[k] * ab[k];
    dot += ap[k] * ab[k];
  }
  const double t = len2 > 0.0 ? std::clamp(dot / len2, 0.0, 1.0) : 0.0;
  double d2 = 0.0;
  for (int k = 0; k < 3; ++k)
  {
    d2 += (ap[k] - t * ab[k]) * (ap[k] - t * ab[k]);
  }
  return d2;
}

// Distance from p to the triangle c, computed independently of the BVH's
// closest-point code (edges, then the projection if it falls inside).
double TriangleDistance(const P& p, const std::array<P, 3>& c)
{
  double best = std::min(
    { SegmentDistance2(p, c[0], c[1]), SegmentDistance2(p, c[1], c[2]), SegmentDistance2(p, c[2], c[0]) });
  double e1[3], e2[3], n[3];
  for (int k = 0; k < 3; ++k)
  {
    e1[k] = c[1][k] - c[0][k];
    e2[k] = c[2][k] - c[0][k];
  }
  vtkMath::Cross(e1, e2, n);
  const double n2 = vtkMath::Dot(n, n);
  if (n2 > 1e-20)
  {
    double q[3], w[3];
    for (int k = 0; k < 3; ++k)
    {
      w[k] = p[k] - c[0][k];
    }
    const double s = vtkMath::Dot(w, n) / n2;
    for (int k = 0; k < 3; ++k)
    {
      q[k] = w[k] - s * n[k]; // projection, relative to corner 0
    }
    // Barycentric coordinates of the projection.
    double c1[3], c2[3];
    vtkMath::Cross(q, e2, c1);
    vtkMath::Cross(e1, q, c2);
    const double u = vtkMath::Dot(c1, n) / n2, v = vtkMath::Dot(c2, n) / n2;
    if (u >= 0.0 && v >= 0.0 && u + v <= 1.0)
    {
      best = std::min(best, s * s * n2);
    }
  }
  return std::sqrt(best);
}

double BruteForceDistance(const P& p, const std::vector<std::array<P, 3>>& corners)
{
  double truth = std::numeric_limits<double>::infinity();
  for (const auto& c : corners)
  {
    truth = std::min(truth, TriangleDistance(p, c));
  }
  return truth;
}

void ExpectBruteForceOnARandomTriangleSoup(const std::array<double, 3>& offset,
  double scale,
  const std::array<double, 3>& gridOffset)
{
  std::vector<std::array<P, 3>> corners;
  vtkSmartPointer<vtkPolyData> soup = RandomTriangleSoup(offset, scale, corners);

  vtkNew<vtkShapeSimExactDistance> exact;
  exact->SetSurface(soup);
  const int dims[3] = { 23, 19, 21 };
  const double origin[3] = { gridOffset[0] + offset[0] - 1.5 * scale,
    gridOffset[1] + offset[1] - 1.4 * scale,
    gridOffset[2] + offset[2] - 1.45 * scale };
  const double h = 3.0 / 22 * scale;
  std::vector<float> values(dims[0] * dims[1] * dims[2]);
  ASSERT_TRUE(exact->Compute(dims, origin, h, values.data()));
  double worst = 0.0;
  for (int k = 0; k < dims[2]; ++k)
  {
    for (int j = 0; j < dims[1]; ++j)
    {
      for (int i = 0; i < dims[0]; ++i)
      {
        const P p = { origin[0] + i * h, origin[1] + j * h, origin[2] + k * h };
        const double truth = BruteForceDistance(p, corners);
        const double value = std::abs(values[i + dims[0] * (j + dims[1] * k)]);
        // Stored as float: relative rounding 2^-24 = 6e-8.
        worst = std::max(worst, std::abs(value - truth) / std::max(truth, 1e-3 * scale));
      }
    }
  }
  EXPECT_LT(worst, 1e-7) << "largest relative difference " << worst;
}
}

TEST(ExactDistance, EqualsBruteForceOnARandomTriangleSoup)
{
  ExpectBruteForceOnARandomTriangleSoup({ 0.0, 0.0, 0.0 }, 1.0, { 0.0, 0.0, 0.0 });
}

// The tree prunes with single-precision boxes and bounds, whose rounding
// grows with the coordinates: with the grid 3000 soup sizes away (the float
// rounding of a query point ~ 2e-4 of a triangle) or the soup 8000 sizes from
// the origin, or all of it a thousandth of the size, the margins must still
// never drop the nearest triangle.
TEST(ExactDistance, EqualsBruteForceFarAwayAndAtOtherScales)
{
  ExpectBruteForceOnARandomTriangleSoup({ 0.0, 0.0, 0.0 }, 1.0, { 3000.0, -1000.0, 2000.0 });
  ExpectBruteForceOnARandomTriangleSoup({ 8000.0, -12000.0, 5000.0 }, 1.0, { 0.0, 0.0, 0.0 });
  ExpectBruteForceOnARandomTriangleSoup({ 1e-3, 2e-3, -1e-3 }, 1e-3, { 0.0, 0.0, 0.0 });
}

// On a closed surface the sign comes from one direction of grid lines; it
// must equal the full vote of all six half-rays.
TEST(ExactDistance, OneDirectionOfLinesSignsAClosedSurfaceLikeAllSix)
{
  std::vector<std::pair<std::string, vtkSmartPointer<vtkPolyData>>> surfaces = {
    { "torus", MakeTorus(96, 48).Surface }, { "box", MakeBox().Surface }
  };
  if (vtkSmartPointer<vtkPolyData> femur = ReadBone("MC22/femur_r.ply"))
  {
    surfaces.emplace_back("femur", femur);
  }
  for (const auto& [name, surface] : surfaces)
  {
    int dims[3];
    double origin[3];
    const double h =
      GridAround(surface, 37.3, 7, 3.1, dims, origin); // not aligned with the shapes' faces
    const size_t n = static_cast<size_t>(dims[0]) * dims[1] * dims[2];
    std::vector<float> six(n), one(n);
    vtkNew<vtkShapeSimExactDistance> exact;
    exact->SetSurface(surface);
    exact->SurfaceClosedOff();
    ASSERT_TRUE(exact->Compute(dims, origin, h, six.data()));
    exact->SurfaceClosedOn();
    ASSERT_TRUE(exact->Compute(dims, origin, h, one.data()));
    EXPECT_EQ(exact->GetNumberOfInconsistentLines(), 0) << name;
    size_t different = 0, inside = 0;
    for (size_t i = 0; i < n; ++i)
    {
      different += one[i] != six[i];
      inside += one[i] < 0;
    }
    EXPECT_EQ(different, 0u) << name;
    EXPECT_GT(inside, n / 100) << name << ": the grid should reach inside";
  }
}

// A cut-off changes nothing nearer than it, clamps what lies beyond, keeps
// every sign, on a closed femur and on a sphere with a hole (where some
// points beyond the cut-off take their sign from the nearest triangle).
TEST(ExactDistance, CutOffLeavesNearerDistancesExactAndClampsFartherOnes)
{
  AnalyticShape sphere = MakeSphere(120, 60);
  std::vector<std::pair<std::string, vtkSmartPointer<vtkPolyData>>> surfaces = { { "sphere",
    sphere.Surface } };
  const double hole[3] = { 1.0, 0.0, 0.0 }; // open the sphere around a point of the equator
  surfaces.emplace_back("holed sphere", WithHole(sphere.Surface, hole, 0.06));
  if (vtkSmartPointer<vtkPolyData> femur = ReadBone("MC22/femur_r.ply"))
  {
    surfaces.emplace_back("femur", femur);
  }
  for (const auto& [name, surface] : surfaces)
  {
    int dims[3];
    double origin[3];
    const double h = GridAround(surface, 41.7, 21, 10.3, dims, origin);
    const size_t n = static_cast<size_t>(dims[0]) * dims[1] * dims[2];
    std::vector<float> full(n), cut(n);
    vtkNew<vtkShapeSimExactDistance> exact;
    exact->SetSurface(surface);
    exact->SetSurfaceClosed(name != "holed sphere");
    ASSERT_TRUE(exact->Compute(dims, origin, h, full.data()));
    const double cutOff = 4.5 * h;
    exact->SetMaximumDistance(cutOff);
    ASSERT_TRUE(exact->Compute(dims, origin, h, cut.data()));
    size_t beyond = 0, differentNear = 0, badFar = 0, signs = 0;
    for (size_t i = 0; i < n; ++i)
    {
      signs += (full[i] < 0) != (cut[i] < 0);
      if (std::abs(full[i]) < cutOff)
      {
        differentNear += full[i] != cut[i];
      }
      else
      {
        ++beyond;
        badFar += std::abs(cut[i]) != static_cast<float>(cutOff);
      }
    }
    EXPECT_GT(beyond, n / 4) << name << ": the cut-off should matter";
    EXPECT_EQ(differentNear, 0u) << name;
    EXPECT_EQ(badFar, 0u) << name;
    EXPECT_EQ(signs, 0u) << name;
  }
}

// Eight grid points a search (2 x 2 x 2 bricks, AVX2) give bit for bit the
// values of one point a search: the femur, a torus, the random triangle soup
// and the soup far from the grid, with and without a cut-off, odd and even
// sides, in pieces.
TEST(ExactDistance, BricksEqualOnePointASearch)
{
  std::vector<std::array<P, 3>> corners;
  std::vector<std::pair<std::string, vtkSmartPointer<vtkPolyData>>> surfaces = {
    { "torus", MakeTorus(96, 48).Surface },
    { "soup", RandomTriangleSoup({ 0.0, 0.0, 0.0 }, 1.0, corners) },
    { "far soup", RandomTriangleSoup({ 8000.0, -12000.0, 5000.0 }, 1.0, corners) }
  };
  if (vtkSmartPointer<vtkPolyData> femur = ReadBone("MC22/femur_r.ply"))
  {
    surfaces.emplace_back("femur", femur);
  }
  for (const auto& [name, surface] : surfaces)
  {
    for (const double resolution : { 33.0, 48.0 })
    {
      int dims[3];
      double origin[3];
      const double h = GridAround(surface, resolution, 7, 3.1, dims, origin);
      const size_t n = static_cast<size_t>(dims[0]) * dims[1] * dims[2];
      for (const double cutOff : { std::numeric_limits<double>::infinity(), 3.5 * h })
      {
        for (const int pieces : { 1, 3 })
        {
          std::vector<float> one(n, 7.0f), eight(n, 7.0f);
          vtkNew<vtkShapeSimExactDistance> exact;
          exact->SetSurface(surface);
          exact->SetSurfaceClosed(name == "torus" || name == "femur");
          exact->SetMaximumDistance(cutOff);
          exact->SetNumberOfPieces(pieces);
          exact->SetPiece(pieces - 1);
          exact->BricksOff();
          ASSERT_TRUE(exact->Compute(dims, origin, h, one.data()));
          exact->BricksOn();
          ASSERT_TRUE(exact->Compute(dims, origin, h, eight.data()));
          size_t different = 0;
          for (size_t i = 0; i < n; ++i)
          {
            different += !(one[i] == eight[i]);
          }
          EXPECT_EQ(different, 0u) << name << " N " << resolution << " cut-off " << cutOff
                                   << " pieces " << pieces << " dims " << dims[0] << " x "
                                   << dims[1] << " x " << dims[2];
        }
      }
    }
    // At arbitrary points (eight consecutive points a search): random points
    // over the bounds (a count that is no multiple of eight) and the surface's
    // own vertices.
    double bounds[6];
    surface->GetBounds(bounds);
    std::mt19937 random(11);
    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    for (int i = 0; i < 3001; ++i)
    {
      double x[3];
      for (int a = 0; a < 3; ++a)
      {
        const double e = bounds[2 * a + 1] - bounds[2 * a];
        x[a] = std::uniform_real_distribution<double>(
          bounds[2 * a] - 0.3 * e, bounds[2 * a + 1] + 0.3 * e)(random);
      }
      points->InsertNextPoint(x);
    }
    for (vtkIdType i = 0; i < surface->GetNumberOfPoints(); ++i)
    {
      points->InsertNextPoint(surface->GetPoint(i));
    }
    vtkNew<vtkShapeSimExactDistance> exact;
    exact->SetSurface(surface);
    exact->SetSurfaceClosed(name == "torus" || name == "femur");
    vtkNew<vtkDoubleArray> one, eight;
    exact->BricksOff();
    ASSERT_TRUE(exact->ComputeAtPoints(points, one));
    exact->BricksOn();
    ASSERT_TRUE(exact->ComputeAtPoints(points, eight));
    size_t different = 0;
    for (vtkIdType i = 0; i < points->GetNumberOfPoints(); ++i)
    {
      different += !(one->GetValue(i) == eight->GetValue(i));
    }
    EXPECT_EQ(different, 0u) << name << " at points";
  }
}

// Pieces of a field (z layers, one per process) joined are the whole field,
// bit for bit, and a piece writes nothing outside its layers.
TEST(ExactDistance, PiecesJoinedAreTheWholeField)
{
  std::vector<std::pair<std::string, vtkSmartPointer<vtkPolyData>>> surfaces = { { "torus",
    MakeTorus(96, 48).Surface } };
  if (vtkSmartPointer<vtkPolyData> femur = ReadBone("MC22/femur_r.ply"))
  {
    surfaces.emplace_back("femur", femur);
  }
  for (const auto& [name, surface] : surfaces)
  {
    int dims[3];
    double origin[3];
    const double h = GridAround(surface, 33.1, 9, 4.2, dims, origin);
    const size_t n = static_cast<size_t>(dims[0]) * dims[1] * dims[2];
    std::vector<float> whole(n), joined(n, std::numeric_limits<float>::quiet_NaN());
    vtkNew<vtkShapeSimExactDistance> exact;
    exact->SetSurface(surface);
    exact->SurfaceClosedOn();
    exact->SetMaximumDistance(6.0 * h);
    ASSERT_TRUE(exact->Compute(dims, origin, h, whole.data()));
    const int pieces = 3;
    exact->SetNumberOfPieces(pieces);
    for (int piece = 0; piece < pieces; ++piece)
    {
      std::vector<float> part(n, std::numeric_limits<float>::quiet_NaN());
      exact->SetPiece(piece);
      ASSERT_TRUE(exact->Compute(dims, origin, h, part.data()));
      int first, end;
      vtkShapeSimExactDistance::PieceLayers(dims[2], piece, pieces, first, end);
      const size_t layer = static_cast<size_t>(dims[0]) * dims[1];
      size_t written = 0;
      for (size_t i = 0; i < n; ++i)
      {
        written += !std::isnan(part[i]);
      }
      EXPECT_EQ(written, layer * (end - first)) << name << " piece " << piece;
      std::copy(
        part.begin() + layer * first, part.begin() + layer * end, joined.begin() + layer * first);
    }
    size_t different = 0;
    for (size_t i = 0; i < n; ++i)
    {
      different += !(joined[i] == whole[i]);
    }
    EXPECT_EQ(different, 0u) << name;
  }
}

// ComputeAtPoints (the deviation maps' distances): at random points around a
// triangle soup, the brute-force minimum over all triangles in double
// precision; at grid points, bitwise the grid's values and signs.
TEST(ExactDistance, AtPointsEqualsBruteForceAndTheGrid)
{
  std::vector<std::array<P, 3>> corners;
  vtkSmartPointer<vtkPolyData> soup = RandomTriangleSoup({ 0.0, 0.0, 0.0 }, 1.0, corners);
  std::mt19937 random(5);
  std::uniform_real_distribution<double> coordinate(-1.6, 1.6);
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  for (int i = 0; i < 3000; ++i)
  {
    points->InsertNextPoint(coordinate(random), coordinate(random), coordinate(random));
  }
  // And the soup's own corners (distance 0).
  for (const auto& c : corners)
  {
    points->InsertNextPoint(c[0].data());
  }
  vtkNew<vtkShapeSimExactDistance> exact;
  exact->SetSurface(soup);
  vtkNew<vtkDoubleArray> values;
  ASSERT_TRUE(exact->ComputeAtPoints(points, values));
  ASSERT_EQ(values->GetNumberOfTuples(), points->GetNumberOfPoints());
  double worst = 0.0;
  for (vtkIdType i = 0; i < points->GetNumberOfPoints(); ++i)
  {
    P p;
    points->GetPoint(i, p.data());
    const double truth = BruteForceDistance(p, corners);
    worst = std::max(worst, std::abs(std::abs(values->GetValue(i)) - truth) / std::max(truth, 1e-3));
  }
  EXPECT_LT(worst, 1e-12) << "largest relative difference " << worst;

  std::vector<std::pair<std::string, vtkSmartPointer<vtkPolyData>>> surfaces = {
    { "soup", soup }, { "torus", MakeTorus(96, 48).Surface }, { "box", MakeBox().Surface }
  };
  if (vtkSmartPointer<vtkPolyData> femur = ReadBone("MC22/femur_r.ply"))
  {
    surfaces.emplace_back("femur", femur);
  }
  for (const auto& [name, surface] : surfaces)
  {
    for (const bool closed : { false, true })
    {
      if (closed && name == "soup")
      {
        continue;
      }
      int dims[3];
      double origin[3];
      const double h = GridAround(surface, 23.3, 7, 3.1, dims, origin);
      std::vector<float> grid(static_cast<size_t>(dims[0]) * dims[1] * dims[2]);
      exact->SetSurface(surface);
      exact->SetSurfaceClosed(closed);
      ASSERT_TRUE(exact->Compute(dims, origin, h, grid.data()));
      vtkNew<vtkPoints> gridPoints;
      gridPoints->SetDataTypeToDouble();
      for (int k = 0; k < dims[2]; ++k)
      {
        for (int j = 0; j < dims[1]; ++j)
        {
          for (int i = 0; i < dims[0]; ++i)
          {
            gridPoints->InsertNextPoint(origin[0] + i * h, origin[1] + j * h, origin[2] + k * h);
          }
        }
      }
      ASSERT_TRUE(exact->ComputeAtPoints(gridPoints, values));
      size_t different = 0, inside = 0;
      for (size_t i = 0; i < grid.size(); ++i)
      {
        different += static_cast<float>(values->GetValue(i)) != grid[i];
        inside += grid[i] < 0;
      }
      EXPECT_EQ(different, 0u) << name << (closed ? " closed" : "");
      if (name != "soup")
      {
        EXPECT_GT(inside, grid.size() / 100) << name;
      }
    }
  }
}
