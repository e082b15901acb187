// The grid and the exact backend of vtkShapeSimSignedDistanceField against
// analytic signed distances, an independent closest-point search (VTK's
// vtkStaticCellLocator) and the zero level set of real bones.
#include "DistanceFieldTestShapes.h"

#include "vtkShapeSimDistanceGrid.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimSignedDistanceField.h"

#include "vtkFlyingEdges3D.h"
#include "vtkFloatArray.h"
#include "vtkGenericCell.h"
#include "vtkIdList.h"
#include "vtkPLYReader.h"
#include "vtkStaticCellLocator.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

using namespace shapesim_test;

namespace
{
vtkSmartPointer<vtkImageData> ComputeField(vtkPolyData* surface, int resolution, double margin,
  bool symmetric = false, vtkShapeSimErrorObserver* observer = nullptr)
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
}

TEST(DistanceGrid, LongestSideHasResolutionPointsAndCoversTheMargin)
{
  const double bounds[6] = { -1.0, 5.0, 2.0, 3.0, 0.5, 1.7 };
  vtkNew<vtkShapeSimDistanceGrid> grid;
  grid->SetResolution(50);
  grid->SetMargin(0.25);
  ASSERT_TRUE(grid->ComputeFromBounds(bounds)) << grid->GetErrorMessage();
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
      static_cast<int>((i / dims[0]) % dims[1]), static_cast<int>(i / dims[0] / dims[1]) };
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
  grid->SetResolution(200000);
  EXPECT_FALSE(grid->ComputeFromBounds(bounds));
  EXPECT_NE(grid->GetErrorMessage().find("memory"), std::string::npos);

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
  vtkNew<vtkCellArray> kept;
  auto cells = vtk::TakeSmartPointer(sphere.Surface->GetPolys()->NewIterator());
  int removed = 0;
  for (cells->GoToFirstCell(); !cells->IsDoneWithTraversal(); cells->GoToNextCell())
  {
    vtkIdType n;
    const vtkIdType* ids;
    cells->GetCurrentCell(n, ids);
    double p[3];
    sphere.Surface->GetPoint(ids[0], p);
    const double d = std::hypot(p[0] - hole[0], p[1] - hole[1], p[2] - hole[2]);
    if (d < 0.06)
    {
      ++removed;
      continue;
    }
    kept->InsertNextCell(n, ids);
  }
  ASSERT_GT(removed, 4);
  vtkNew<vtkPolyData> holed;
  holed->SetPoints(sphere.Surface->GetPoints());
  holed->SetPolys(kept);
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
