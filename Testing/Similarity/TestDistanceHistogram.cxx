// The histogram filter against fields whose histograms are known in closed
// form (concentric spheres) or by an independent count.
#include "vtkShapeSimDistanceHistogram.h"

#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkTable.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace
{
// A grid of n^3 points over [-1.5, 1.5]^3 with a signed distance from `sdf`.
template<typename ArrayType = vtkDoubleArray>
vtkSmartPointer<vtkImageData> Field(int n, const std::function<double(double, double, double)>& sdf)
{
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(n, n, n);
  const double h = 3.0 / (n - 1);
  image->SetSpacing(h, h, h);
  image->SetOrigin(-1.5, -1.5, -1.5);
  vtkNew<ArrayType> values;
  values->SetName("SignedDistance");
  values->SetNumberOfValues(vtkIdType(n) * n * n);
  vtkIdType id = 0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        values->SetValue(id++, sdf(-1.5 + i * h, -1.5 + j * h, -1.5 + k * h));
  image->GetPointData()->AddArray(values);
  return image;
}

auto Sphere(double radius, double cx = 0.0)
{
  return [=](double x, double y, double z)
  { return std::sqrt((x - cx) * (x - cx) + y * y + z * z) - radius; };
}
}

TEST(DistanceHistogram, IdenticalFieldsScoreZero)
{
  auto a = Field(41, Sphere(0.6));
  vtkNew<vtkShapeSimDistanceHistogram> histogram;
  histogram->SetFieldA(a);
  histogram->SetFieldB(a);
  histogram->Update();
  EXPECT_EQ(histogram->GetNormalizedVolumeError(), 0.0);
  EXPECT_EQ(histogram->GetVoxelsA(), histogram->GetVoxelsBoth());
  vtkTable* table = histogram->GetOutput();
  ASSERT_EQ(table->GetNumberOfRows(), 200);
  for (vtkIdType j = 0; j < 200; ++j)
  {
    EXPECT_EQ(table->GetValueByName(j, "h_A").ToDouble(), 1.0);
    EXPECT_EQ(table->GetValueByName(j, "h_B").ToDouble(), 1.0);
  }
  EXPECT_NEAR(table->GetValueByName(199, "offset").ToDouble(), 1.0, 1e-15);
}

TEST(DistanceHistogram, ConcentricSpheresFollowTheClosedForm)
{
  // A (radius r1) lies inside B (radius r2): all of A is in every hull of B,
  // and the part of B within t of A is the ball of radius r1 + t.
  const double r1 = 0.5, r2 = 0.9;
  vtkNew<vtkShapeSimDistanceHistogram> histogram;
  histogram->SetFieldA(Field(121, Sphere(r1)));
  histogram->SetFieldB(Field(121, Sphere(r2)));
  histogram->SetNumberOfBins(50);
  histogram->Update();
  EXPECT_EQ(histogram->GetNormalizedVolumeErrorAB(), 0.0);
  const auto& hA = histogram->GetHistogramA();
  for (int j = 0; j < 50; ++j)
  {
    const double t = (j + 1) / 50.0;
    const double expected = std::min(1.0, std::pow((r1 + t) / r2, 3));
    // Voxel counting of a ball at 40 voxels per radius: a few tenths of a percent,
    // plus up to one bin of blur at the shell edges.
    EXPECT_NEAR(hA[j], expected, 0.02) << "bin " << j;
  }
  // The first bin holds the overlap (here all of A) and B's voxels within one
  // bin width of A.
  EXPECT_EQ(histogram->GetVoxelsBoth(), histogram->GetVoxelsA());
  EXPECT_GE(std::llround(hA[0] * histogram->GetVoxelsB()), histogram->GetVoxelsBoth());
}

TEST(DistanceHistogram, HalvesEqualTheFlooredMeanDistance)
{
  // sum_j (1 - h(j)) = mean over the volume of min(n, floor(d n / d_max)),
  // counted independently here from the raw field values.
  auto a = Field(61, Sphere(0.5, -0.2));
  auto b = Field<vtkFloatArray>(61, Sphere(0.45, 0.25));
  const int bins = 200;
  vtkNew<vtkShapeSimDistanceHistogram> histogram;
  histogram->SetFieldA(a);
  histogram->SetFieldB(b);
  histogram->SetNumberOfBins(bins);
  histogram->SetDMaximum(0.8);
  histogram->Update();
  auto* va = vtkDataArray::SafeDownCast(a->GetPointData()->GetArray("SignedDistance"));
  auto* vb = vtkDataArray::SafeDownCast(b->GetPointData()->GetArray("SignedDistance"));
  double sumAB = 0.0, sumBA = 0.0, meanAB = 0.0;
  long long nA = 0, nB = 0;
  for (vtkIdType p = 0; p < va->GetNumberOfTuples(); ++p)
  {
    const double da = va->GetTuple1(p), db = vb->GetTuple1(p);
    if (da < 0.0)
    {
      ++nA;
      if (db >= 0.0)
      {
        sumAB += std::min<double>(bins, std::floor(db * bins / 0.8));
        meanAB += db;
      }
    }
    if (db < 0.0)
    {
      ++nB;
      if (da >= 0.0)
      {
        sumBA += std::min<double>(bins, std::floor(da * bins / 0.8));
      }
    }
  }
  EXPECT_NEAR(histogram->GetNormalizedVolumeErrorAB(), sumAB / nA, 1e-9);
  EXPECT_NEAR(histogram->GetNormalizedVolumeErrorBA(), sumBA / nB, 1e-9);
  EXPECT_NEAR(histogram->GetMeanExteriorDistanceAB(), meanAB / nA, 1e-9);
  EXPECT_GT(histogram->GetNormalizedVolumeError(), 1.0);
  // The field data carries the same numbers.
  auto* nve = histogram->GetOutput()->GetFieldData()->GetArray("nve");
  ASSERT_NE(nve, nullptr);
  EXPECT_EQ(nve->GetTuple1(0), histogram->GetNormalizedVolumeError());
}

TEST(DistanceHistogram, FartherApartScoresHigher)
{
  double previous = -1.0;
  for (double offset : { 0.0, 0.05, 0.1, 0.2, 0.4 })
  {
    vtkNew<vtkShapeSimDistanceHistogram> histogram;
    histogram->SetFieldA(Field(61, Sphere(0.5)));
    histogram->SetFieldB(Field(61, Sphere(0.5, offset)));
    histogram->Update();
    EXPECT_GT(histogram->GetNormalizedVolumeError(), previous) << "offset " << offset;
    previous = histogram->GetNormalizedVolumeError();
  }
}

TEST(DistanceHistogram, MismatchedGridsAndEmptyShapesFail)
{
  vtkNew<vtkShapeSimDistanceHistogram> histogram;
  histogram->SetFieldA(Field(21, Sphere(0.5)));
  histogram->SetFieldB(Field(23, Sphere(0.5)));
  vtkObject::GlobalWarningDisplayOff(); // the errors below are expected
  histogram->Update();
  EXPECT_EQ(histogram->GetErrorCode(), vtkShapeSimErrorCode::InternalFailure);

  histogram->SetFieldB(Field(21, [](double, double, double) { return 1.0; }));
  histogram->Update();
  EXPECT_EQ(histogram->GetErrorCode(), vtkShapeSimErrorCode::BadInput);
  vtkObject::GlobalWarningDisplayOn();
}
