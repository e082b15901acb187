// The paper's z-buffer backend through both off-screen GL backends (OSMesa
// and EGL, no DISPLAY) against analytic signed distances.
#include "DistanceFieldTestShapes.h"
#include "ShapeSimTestGLBackends.h"

#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimSignedDistanceField.h"
#include "vtkShapeSimSliceDepthRenderer.h"

#include "vtkCleanPolyData.h"
#include "vtkFloatArray.h"
#include "vtkFlyingEdges3D.h"
#include "vtkPLYReader.h"
#include "vtkStaticCellLocator.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <vector>

using namespace shapesim_test;

namespace
{
struct ZBufferRun
{
  vtkSmartPointer<vtkImageData> Field;
  unsigned long ErrorCode = 0;
  std::string Error;
};

ZBufferRun ComputeZBuffer(vtkPolyData* surface,
  const std::string& gl,
  int resolution,
  double margin,
  int slicesPerRender = 0,
  int propagation = vtkShapeSimSignedDistanceField::PaperD3D)
{
  vtkNew<vtkShapeSimSignedDistanceField> field;
  vtkNew<vtkShapeSimErrorObserver> observer;
  observer->ObserveErrorsOf(field);
  field->SetInputData(surface);
  field->SetBackendToZBuffer();
  field->SetRenderBackend(gl.c_str());
  field->SetResolution(resolution);
  field->SetMargin(margin);
  field->SetSlicesPerRender(slicesPerRender);
  field->SetPropagation(propagation);
  field->Update();
  ZBufferRun run;
  run.Field = field->GetOutput();
  run.ErrorCode = field->GetErrorCode();
  run.Error = observer->GetFirstError();
  return run;
}

// The acceptance numbers, against the analytic distance (the
// tessellation's deviation is far below the tolerances, see ExpectExact).
struct Accuracy
{
  double MaxNear = 0.0;  // |error| in voxels where |truth| <= 2 voxels
  double MaxBelow = 0.0; // largest (truth - value) magnitude shortfall in voxels
  double MeanFar = 0.0;  // mean |error| in voxels where |truth| > 2 voxels
  double MaxFar = 0.0;
  double SignsRight = 0.0; // fraction right where |truth| > 0.5 voxel
  double WorstNear[3] = { 0, 0, 0 };
  double WorstNearTruth = 0.0, WorstNearValue = 0.0;
};

Accuracy Measure(const AnalyticShape& shape, vtkImageData* image)
{
  Accuracy a;
  auto* values = vtkFloatArray::SafeDownCast(image->GetPointData()->GetArray("SignedDistance"));
  EXPECT_NE(values, nullptr);
  if (!values)
  {
    return a;
  }
  const double h = image->GetSpacing()[0];
  double farSum = 0.0;
  vtkIdType farCount = 0, signCount = 0, signRight = 0;
  for (vtkIdType i = 0; i < image->GetNumberOfPoints(); ++i)
  {
    double p[3];
    image->GetPoint(i, p);
    const double truth = shape.Distance(p), value = values->GetValue(i);
    const double error = std::abs(value - truth) / h;
    if (std::abs(truth) <= 2 * h)
    {
      if (error > a.MaxNear)
      {
        a.MaxNear = error;
        std::copy_n(p, 3, a.WorstNear);
        a.WorstNearTruth = truth / h;
        a.WorstNearValue = value / h;
      }
    }
    else
    {
      farSum += error;
      ++farCount;
      a.MaxFar = std::max(a.MaxFar, error);
    }
    a.MaxBelow = std::max(a.MaxBelow, (std::abs(truth) - std::abs(value)) / h);
    if (std::abs(truth) > 0.5 * h)
    {
      ++signCount;
      signRight += (value < 0) == (truth < 0);
    }
  }
  a.MeanFar = farSum / std::max<vtkIdType>(1, farCount);
  a.SignsRight = static_cast<double>(signRight) / std::max<vtkIdType>(1, signCount);
  return a;
}

class ZBufferDistance : public ::testing::TestWithParam<std::string>
{
protected:
  void SetUp() override
  {
    // The tests must not depend on an X display.
    unsetenv("DISPLAY");
  }
  void ExpectPaperAccuracy(const AnalyticShape& shape, int resolution, double margin)
  {
    const ZBufferRun run = ComputeZBuffer(shape.Surface, GetParam(), resolution, margin);
    ASSERT_EQ(run.ErrorCode, 0u) << run.Error;
    const Accuracy a = Measure(shape, run.Field);
    std::cout << GetParam() << ": max near " << a.MaxNear << ", max below " << a.MaxBelow
              << ", mean far " << a.MeanFar << ", max far " << a.MaxFar << " voxel, signs "
              << 100 * a.SignsRight << "%; worst near at (" << a.WorstNear[0] << ", "
              << a.WorstNear[1] << ", " << a.WorstNear[2] << "): " << a.WorstNearValue << " for "
              << a.WorstNearTruth << std::endl;
    EXPECT_LE(a.MaxNear, 1.0);
    EXPECT_LE(a.MaxBelow, 0.75);
    EXPECT_GE(a.SignsRight, 0.999);
  }
};
}

// The box's faces parallel to the slices fall between two slices. The
// crossings of the grid columns with the surface put them where they are
// (before: Fig. 5's rule inferred them, 0.41 voxel off on the face interiors)
// and the in-slice spread of those bounds reaches the voxels beside the
// edges; what remains is D3D's own excess at edges and corners,
// d_xy + |dz| - sqrt(d_xy^2 + dz^2) <= (sqrt(2) - 1) * 2 = 0.83 voxel within
// 2 voxels (measured 0.84 at N = 48; 1.59 before the crossings).
TEST_P(ZBufferDistance, Box)
{
  const AnalyticShape box = MakeBox();
  const ZBufferRun run = ComputeZBuffer(box.Surface, GetParam(), 48, 0.6);
  ASSERT_EQ(run.ErrorCode, 0u) << run.Error;
  const Accuracy a = Measure(box, run.Field);
  std::cout << GetParam() << " box: max near " << a.MaxNear << ", max below " << a.MaxBelow
            << ", mean far " << a.MeanFar << ", max far " << a.MaxFar << "; worst near at ("
            << a.WorstNear[0] << ", " << a.WorstNear[1] << ", " << a.WorstNear[2]
            << "): " << a.WorstNearValue << " for " << a.WorstNearTruth << std::endl;
  EXPECT_LE(a.MaxBelow, 0.75);
  EXPECT_GE(a.SignsRight, 0.999);
  EXPECT_LE(a.MaxNear, 1.0);

  auto* values = vtkFloatArray::SafeDownCast(run.Field->GetPointData()->GetArray("SignedDistance"));
  const double h = run.Field->GetSpacing()[0];
  const double centre[3] = { 0.1, 0.2, -0.3 }, half[3] = { 0.5, 0.3, 0.4 };
  double worstFace = 0.0;
  vtkIdType faceVoxels = 0;
  for (vtkIdType i = 0; i < run.Field->GetNumberOfPoints(); ++i)
  {
    double p[3];
    run.Field->GetPoint(i, p);
    const double truth = box.Distance(p);
    if (std::abs(truth) > 2 * h)
    {
      continue;
    }
    // Nearest point inside a face: at most one coordinate beyond the box's
    // face planes, and only one face plane within three voxels.
    int beyond = 0, closePlanes = 0;
    for (int k = 0; k < 3; ++k)
    {
      const double q = std::abs(p[k] - centre[k]) - half[k];
      beyond += q > 0;
      closePlanes += std::abs(q) < 3 * h;
    }
    const bool awayFromEdges = beyond <= 1 && closePlanes <= 1;
    if (awayFromEdges)
    {
      ++faceVoxels;
      worstFace = std::max(worstFace, std::abs(values->GetValue(i) - truth) / h);
    }
  }
  std::cout << "box: " << faceVoxels << " voxels near face interiors, max error " << worstFace
            << " voxel" << std::endl;
  EXPECT_GT(faceVoxels, 1000);
  EXPECT_LE(worstFace, 1.0);
}

TEST_P(ZBufferDistance, Sphere)
{
  ExpectPaperAccuracy(MakeSphere(), 48, 1.0);
}

TEST_P(ZBufferDistance, Torus)
{
  ExpectPaperAccuracy(MakeTorus(), 64, 0.6);
}

// The Euclidean combination of the same slice distances against the analytic
// distance (within 0.002 voxel of the exact distance to the tessellation, see
// TestExactDistance) everywhere on the grid: within 0.5 voxel (measured
// 0.24 / 0.31 / 0.19 for sphere / torus / box; what is left is the sampling
// of the surface by slices and columns). The paper's D3D is never below it
// (it overestimates by construction), up to float rounding.
void ExpectEuclidean(const AnalyticShape& shape,
  const std::string& gl,
  int resolution,
  double margin,
  double tolerance)
{
  const ZBufferRun euclid = ComputeZBuffer(
    shape.Surface, gl, resolution, margin, 0, vtkShapeSimSignedDistanceField::Euclidean);
  const ZBufferRun d3d = ComputeZBuffer(
    shape.Surface, gl, resolution, margin, 0, vtkShapeSimSignedDistanceField::PaperD3D);
  ASSERT_EQ(euclid.ErrorCode, 0u) << euclid.Error;
  ASSERT_EQ(d3d.ErrorCode, 0u) << d3d.Error;
  const Accuracy a = Measure(shape, euclid.Field);
  const Accuracy b = Measure(shape, d3d.Field);
  auto* e = vtkFloatArray::SafeDownCast(euclid.Field->GetPointData()->GetArray("SignedDistance"));
  auto* p = vtkFloatArray::SafeDownCast(d3d.Field->GetPointData()->GetArray("SignedDistance"));
  ASSERT_EQ(e->GetNumberOfTuples(), p->GetNumberOfTuples());
  const double h = euclid.Field->GetSpacing()[0];
  double worst = 0.0, meanError = 0.0, d3dBelow = 0.0;
  for (vtkIdType i = 0; i < e->GetNumberOfTuples(); ++i)
  {
    double x[3];
    euclid.Field->GetPoint(i, x);
    const double error = std::abs(e->GetValue(i) - shape.Distance(x)) / h;
    worst = std::max(worst, error);
    meanError += error;
    d3dBelow = std::max(d3dBelow, (std::abs(e->GetValue(i)) - std::abs(p->GetValue(i))) / h);
  }
  meanError /= e->GetNumberOfTuples();
  std::cout << gl << " euclidean: max " << worst << ", mean " << meanError << ", max near "
            << a.MaxNear << ", max below " << a.MaxBelow << ", mean far " << a.MeanFar
            << ", max far " << a.MaxFar << " voxel, signs " << 100 * a.SignsRight
            << "%; d3d: max near " << b.MaxNear << ", mean far " << b.MeanFar << ", max far "
            << b.MaxFar << "; d3d below euclidean by at most " << d3dBelow << std::endl;
  EXPECT_LE(worst, tolerance);
  EXPECT_LE(a.MaxNear, 1.0);
  EXPECT_LE(a.MaxBelow, 0.75);
  EXPECT_GE(a.SignsRight, 0.999);
  EXPECT_LE(d3dBelow, 0.01);
}

TEST_P(ZBufferDistance, EuclideanPropagationSphere)
{
  ExpectEuclidean(MakeSphere(), GetParam(), 48, 1.0, 0.5);
}

TEST_P(ZBufferDistance, EuclideanPropagationTorus)
{
  ExpectEuclidean(MakeTorus(), GetParam(), 64, 0.6, 0.5);
}

TEST_P(ZBufferDistance, EuclideanPropagationBox)
{
  ExpectEuclidean(MakeBox(), GetParam(), 48, 0.6, 0.5);
}

INSTANTIATE_TEST_SUITE_P(GL,
  ZBufferDistance,
  ::testing::ValuesIn(shapesim_testing::BuiltGLBackends()));

// Slices side by side in one window give the same field as one slice a render.
TEST_P(ZBufferDistance, BatchedSlicesMatchOneSliceARender)
{
  const AnalyticShape torus = MakeTorus(240, 80);
  const ZBufferRun single = ComputeZBuffer(torus.Surface, GetParam(), 40, 0.5, 1);
  const ZBufferRun batched = ComputeZBuffer(torus.Surface, GetParam(), 40, 0.5, 0);
  ASSERT_EQ(single.ErrorCode, 0u) << single.Error;
  ASSERT_EQ(batched.ErrorCode, 0u) << batched.Error;
  auto* a = vtkFloatArray::SafeDownCast(single.Field->GetPointData()->GetArray("SignedDistance"));
  auto* b = vtkFloatArray::SafeDownCast(batched.Field->GetPointData()->GetArray("SignedDistance"));
  ASSERT_EQ(a->GetNumberOfTuples(), b->GetNumberOfTuples());
  const double h = single.Field->GetSpacing()[0];
  double worst = 0.0;
  for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i)
  {
    worst = std::max(worst, std::abs(static_cast<double>(a->GetValue(i)) - b->GetValue(i)));
  }
  // Depth rounding differs with the window size: a few thousandths of a voxel.
  EXPECT_LT(worst, 0.01 * h);
}

// The zero level set of a real bone's field lies near its surface.
TEST_P(ZBufferDistance, ZeroLevelSetOfARealFemurLiesOnTheSurface)
{
  const std::string path = std::string(SHAPESIM_SHARED_DATA) + "/bones/MC22/femur_r.ply";
  if (!std::filesystem::exists(path))
  {
    GTEST_SKIP() << "shared data absent";
  }
  vtkNew<vtkPLYReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  const ZBufferRun run = ComputeZBuffer(reader->GetOutput(), GetParam(), 128, -1.0);
  ASSERT_EQ(run.ErrorCode, 0u) << run.Error;
  const double h = run.Field->GetSpacing()[0];
  vtkNew<vtkFlyingEdges3D> contour;
  contour->SetInputData(run.Field);
  contour->SetValue(0, 0.0);
  contour->Update();
  vtkPolyData* level = contour->GetOutput();
  ASSERT_GT(level->GetNumberOfPoints(), 100);
  vtkNew<vtkStaticCellLocator> locator;
  locator->SetDataSet(reader->GetOutput());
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
  std::cout << GetParam() << " femur: mean " << mean / h << " voxel, max " << worst / h << " voxel"
            << std::endl;
  EXPECT_LT(mean, 0.1 * h);
  EXPECT_LT(worst, 1.0 * h);
}

// On a real femur both propagations against the exact backend on the same
// grid (N = 128, margin d_max): the Euclidean one stays within a voxel
// everywhere, D3D overestimates away from the surface and is never below it.
TEST_P(ZBufferDistance, PropagationsAgainstTheExactBackendOnARealFemur)
{
  const std::string path = std::string(SHAPESIM_SHARED_DATA) + "/bones/MC22/femur_r.ply";
  if (!std::filesystem::exists(path))
  {
    GTEST_SKIP() << "shared data absent";
  }
  vtkNew<vtkPLYReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkNew<vtkShapeSimSignedDistanceField> exact;
  exact->SetInputData(reader->GetOutput());
  exact->SetResolution(128);
  exact->Update();
  auto* truth =
    vtkFloatArray::SafeDownCast(exact->GetOutput()->GetPointData()->GetArray("SignedDistance"));
  ASSERT_NE(truth, nullptr);
  const double h = exact->GetOutput()->GetSpacing()[0];
  std::vector<float> euclidean;
  for (const int propagation :
    { vtkShapeSimSignedDistanceField::Euclidean, vtkShapeSimSignedDistanceField::PaperD3D })
  {
    const ZBufferRun run =
      ComputeZBuffer(reader->GetOutput(), GetParam(), 128, -1.0, 1, propagation);
    ASSERT_EQ(run.ErrorCode, 0u) << run.Error;
    auto* values =
      vtkFloatArray::SafeDownCast(run.Field->GetPointData()->GetArray("SignedDistance"));
    ASSERT_EQ(values->GetNumberOfTuples(), truth->GetNumberOfTuples());
    double maxNear = 0, sumNear = 0, maxFar = 0, sumFar = 0, below = 0, belowEuclidean = 0;
    vtkIdType nNear = 0, nFar = 0, signs = 0, signsRight = 0;
    for (vtkIdType i = 0; i < values->GetNumberOfTuples(); ++i)
    {
      const double t = truth->GetValue(i), v = values->GetValue(i), e = std::abs(v - t) / h;
      if (std::abs(t) <= 2 * h)
      {
        maxNear = std::max(maxNear, e);
        sumNear += e;
        ++nNear;
      }
      else
      {
        maxFar = std::max(maxFar, e);
        sumFar += e;
        ++nFar;
      }
      below = std::max(below, (std::abs(t) - std::abs(v)) / h);
      if (std::abs(t) > 0.5 * h)
      {
        ++signs;
        signsRight += (v < 0) == (t < 0);
      }
      if (!euclidean.empty())
      {
        belowEuclidean = std::max(belowEuclidean, (std::abs(euclidean[i]) - std::abs(v)) / h);
      }
    }
    const double right = static_cast<double>(signsRight) / std::max<vtkIdType>(1, signs);
    std::cout << GetParam() << " femur "
              << vtkShapeSimSignedDistanceField::GetPropagationName(propagation)
              << " vs exact: near max " << maxNear << " mean "
              << sumNear / std::max<vtkIdType>(1, nNear) << ", far max " << maxFar << " mean "
              << sumFar / std::max<vtkIdType>(1, nFar) << ", below " << below << " voxel, signs "
              << 100 * right << "%" << std::endl;
    EXPECT_GE(right, 0.999);
    EXPECT_LE(below, 0.75);
    if (propagation == vtkShapeSimSignedDistanceField::Euclidean)
    {
      EXPECT_LE(maxNear, 1.0);
      EXPECT_LE(maxFar, 1.0);
      euclidean.assign(values->GetPointer(0), values->GetPointer(0) + values->GetNumberOfTuples());
    }
    else
    {
      EXPECT_LE(belowEuclidean, 0.01);
    }
  }
}

TEST(ZBufferDistanceInput, RefusesASurfaceWithHoles)
{
  AnalyticShape sphere = MakeSphere(60, 30);
  vtkNew<vtkCellArray> kept;
  auto cells = vtk::TakeSmartPointer(sphere.Surface->GetPolys()->NewIterator());
  vtkIdType index = 0;
  for (cells->GoToFirstCell(); !cells->IsDoneWithTraversal(); cells->GoToNextCell(), ++index)
  {
    vtkIdType n;
    const vtkIdType* ids;
    cells->GetCurrentCell(n, ids);
    if (index != 500)
    {
      kept->InsertNextCell(n, ids);
    }
  }
  vtkNew<vtkPolyData> holed;
  holed->SetPoints(sphere.Surface->GetPoints());
  holed->SetPolys(kept);
  const ZBufferRun run = ComputeZBuffer(holed, "auto", 32, 0.5);
  EXPECT_EQ(run.ErrorCode, static_cast<unsigned long>(vtkShapeSimErrorCode::BadInput));
  EXPECT_NE(run.Error.find("not closed"), std::string::npos) << run.Error;
}

TEST(ZBufferDistanceInput, UnknownGLBackendIsAClearGraphicsError)
{
  const ZBufferRun run = ComputeZBuffer(MakeBox().Surface, "glide", 32, 0.5);
  EXPECT_EQ(run.ErrorCode, static_cast<unsigned long>(vtkShapeSimErrorCode::NoGraphicsContext));
  EXPECT_NE(run.Error.find("no OpenGL context"), std::string::npos) << run.Error;
  EXPECT_NE(run.Error.find("glide"), std::string::npos) << run.Error;
}

// This test links ShapeSim::DistanceFieldOpenGL: its override is registered.
TEST(ZBufferDistanceInput, TheOpenGLRendererIsRegistered)
{
  EXPECT_TRUE(vtkShapeSimSliceDepthRenderer::HasImplementation());
  auto renderer = vtk::TakeSmartPointer(vtkShapeSimSliceDepthRenderer::New());
  ASSERT_NE(renderer, nullptr);
  EXPECT_STREQ(renderer->GetClassName(), "vtkShapeSimOpenGLSliceDepthRenderer");
}

// Without OSMesa in the build, asking for it is the same clean graphics error.
TEST(ZBufferDistanceInput, OSMesaNotBuiltIsAClearGraphicsError)
{
  if (shapesim_testing::OSMesaBuilt())
  {
    GTEST_SKIP() << "OSMesa is built";
  }
  const ZBufferRun run = ComputeZBuffer(MakeBox().Surface, "osmesa", 32, 0.5);
  EXPECT_EQ(run.ErrorCode, static_cast<unsigned long>(vtkShapeSimErrorCode::NoGraphicsContext));
  EXPECT_NE(run.Error.find("OSMesa: not built"), std::string::npos) << run.Error;
}
