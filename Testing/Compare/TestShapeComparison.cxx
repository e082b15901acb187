// The comparison filter on generated families of shapes: zero for a shape
// against itself, near zero against a re-tessellated copy in a random pose,
// growing with the size of a controlled deformation, and smaller within a
// family than between families.
#include "vtkShapeSimShapeComparison.h"
#include "vtkShapeSimShapeSource.h"

#include "vtkDoubleArray.h"
#include "vtkGenericCell.h"
#include "vtkImageData.h"
#include "vtkImplicitPolyDataDistance.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkTable.h"
#include "vtkTransform.h"
#include "vtkTransformPolyDataFilter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace
{
struct Shape
{
  int Type;
  double Radius = 0.3, Length = 2.0, Bend = 1.2, Taper = 0.4, Dimple = 0.2;
  double Size[3] = { 1.0, 0.6, 0.4 };
  int Segments = 48;
};

vtkSmartPointer<vtkPolyData> Make(const Shape& shape)
{
  vtkNew<vtkShapeSimShapeSource> source;
  source->SetShape(shape.Type);
  source->SetRadius(shape.Type == vtkShapeSimShapeSource::Apple ? 1.0 : shape.Radius);
  source->SetLength(shape.Length);
  source->SetBendAngle(shape.Bend);
  source->SetTaper(shape.Taper);
  source->SetDimpleDepth(shape.Dimple);
  source->SetSize(const_cast<double*>(shape.Size));
  source->SetResolution(shape.Segments);
  source->Update();
  return source->GetOutput();
}

vtkSmartPointer<vtkPolyData> Posed(vtkPolyData* surface, double angle, double scale)
{
  vtkNew<vtkTransform> pose;
  pose->Translate(12.0, -40.0, 7.0);
  pose->RotateWXYZ(angle, 0.3, -0.5, 0.8);
  pose->Scale(scale, scale, scale);
  vtkNew<vtkTransformPolyDataFilter> move;
  move->SetInputData(surface);
  move->SetTransform(pose);
  move->Update();
  return move->GetOutput();
}

double Nve(vtkPolyData* a, vtkPolyData* b, int resolution = 64)
{
  vtkNew<vtkShapeSimShapeComparison> comparison;
  comparison->SetMovingData(a);
  comparison->SetFixedData(b);
  comparison->SetResolution(resolution);
  comparison->Update();
  EXPECT_EQ(comparison->GetErrorCode(), 0UL);
  return comparison->GetNormalizedVolumeError();
}

Shape Banana(double bend)
{
  Shape s{ vtkShapeSimShapeSource::Banana };
  s.Bend = bend;
  return s;
}
Shape Apple(double dimple)
{
  Shape s{ vtkShapeSimShapeSource::Apple };
  s.Dimple = dimple;
  return s;
}
Shape Ellipsoid(double b, double c)
{
  Shape s{ vtkShapeSimShapeSource::Ellipsoid };
  s.Size[1] = b;
  s.Size[2] = c;
  return s;
}
}

TEST(ShapeComparison, AShapeAgainstItselfScoresZero)
{
  for (const Shape& shape : { Banana(1.2), Apple(0.2), Ellipsoid(0.6, 0.4) })
  {
    auto surface = Make(shape);
    EXPECT_EQ(Nve(surface, surface), 0.0);
  }
}

TEST(ShapeComparison, RetessellatedCopyInRandomPoseStaysBelowOne)
{
  // A copy with other triangles, rotated, moved and scaled by 1.7, at the
  // command line's default resolution (128).
  for (Shape shape : { Banana(1.2), Apple(0.2), Ellipsoid(0.6, 0.4) })
  {
    auto original = Make(shape);
    shape.Segments = 36;
    auto copy = Posed(Make(shape), 73.0, 1.7);
    vtkNew<vtkShapeSimShapeComparison> comparison;
    comparison->SetMovingData(copy);
    comparison->SetFixedData(original);
    comparison->SetResolution(128);
    comparison->Update();
    EXPECT_LT(comparison->GetNormalizedVolumeError(), 1.0);
    // The coarser copy is about 0.6% smaller in volume: the scale is cbrt of it.
    EXPECT_NEAR(comparison->GetScale() * 1.7, 1.0, 4e-3);
    EXPECT_LT(comparison->GetSymmetricDifference(), 0.05);
  }
}

TEST(ShapeComparison, GrowsWithTheDeformation)
{
  auto reference = Make(Banana(0.2));
  double previous = -1.0;
  for (double bend : { 0.2, 0.6, 1.0, 1.4, 1.8 })
  {
    const double nve = Nve(Make(Banana(bend)), reference);
    EXPECT_GT(nve, previous) << "bend " << bend;
    previous = nve;
  }
  auto round = Make(Apple(0.0));
  previous = -1.0;
  for (double dimple : { 0.0, 0.1, 0.2, 0.3, 0.4 })
  {
    const double nve = Nve(Make(Apple(dimple)), round);
    EXPECT_GE(nve, previous) << "dimple " << dimple;
    if (dimple >= 0.2)
    {
      EXPECT_GT(nve, previous) << "dimple " << dimple;
    }
    previous = nve;
  }
}

TEST(ShapeComparison, WithinFamilyIsNearerThanBetweenFamilies)
{
  const std::vector<std::vector<Shape>> families = {
    { Banana(1.0), Banana(1.3) },
    { Apple(0.15), Apple(0.25) },
    { Ellipsoid(0.6, 0.4), Ellipsoid(0.55, 0.45) },
  };
  std::vector<std::vector<vtkSmartPointer<vtkPolyData>>> surfaces;
  for (const auto& family : families)
  {
    surfaces.emplace_back();
    for (const Shape& shape : family)
    {
      surfaces.back().push_back(Make(shape));
    }
  }
  double within = 0.0, between = 1e300;
  for (size_t f = 0; f < surfaces.size(); ++f)
  {
    for (size_t i = 0; i < surfaces[f].size(); ++i)
    {
      for (size_t g = 0; g < surfaces.size(); ++g)
      {
        for (size_t j = 0; j < surfaces[g].size(); ++j)
        {
          // Each unordered pair once: NVE is asymmetric only through the
          // pose search, which moves the first onto the second.
          if (f * 10 + i >= g * 10 + j)
          {
            continue;
          }
          const double nve = Nve(surfaces[f][i], surfaces[g][j], 40);
          (f == g ? within : between) = f == g ? std::max(within, nve) : std::min(between, nve);
        }
      }
    }
  }
  EXPECT_LT(within, between);
}

TEST(ShapeComparison, OutputsAreInBsFrame)
{
  auto b = Make(Banana(1.2));
  auto a = Posed(b, 120.0, 0.6);
  vtkNew<vtkShapeSimShapeComparison> comparison;
  comparison->SetMovingData(a);
  comparison->SetFixedData(b);
  comparison->SetResolution(48);
  comparison->Update();
  // A mapped back lies on B: the banana has a two-fold symmetry, so points
  // need not land on their own twins, but every one lands on B's surface.
  auto* aligned = vtkPolyData::SafeDownCast(comparison->GetOutput(0));
  ASSERT_NE(aligned, nullptr);
  auto* deviation = aligned->GetPointData()->GetArray("SignedDistance");
  ASSERT_NE(deviation, nullptr);
  EXPECT_LT(std::max(-deviation->GetRange()[0], deviation->GetRange()[1]), 1e-6);
  // The fields' grid, mapped by its direction matrix, covers B.
  auto* fields = vtkImageData::SafeDownCast(comparison->GetOutput(2));
  ASSERT_NE(fields, nullptr);
  for (const char* name : { "SignedDistanceA", "SignedDistanceB", "OccupancyA", "OccupancyB" })
  {
    EXPECT_NE(fields->GetPointData()->GetArray(name), nullptr) << name;
  }
  double bounds[6], fieldBounds[6];
  b->GetBounds(bounds);
  fields->GetBounds(fieldBounds); // VTK 9.1 includes the direction matrix
  for (int k = 0; k < 3; ++k)
  {
    EXPECT_LE(fieldBounds[2 * k], bounds[2 * k]);
    EXPECT_GE(fieldBounds[2 * k + 1], bounds[2 * k + 1]);
  }
  // B's voxel count is its volume in B's units.
  auto* occupancy = fields->GetPointData()->GetArray("OccupancyB");
  double inside = 0.0;
  for (vtkIdType i = 0; i < occupancy->GetNumberOfTuples(); ++i)
  {
    inside += occupancy->GetComponent(i, 0);
  }
  const double h = fields->GetSpacing()[0];
  vtkTable* table = vtkTable::SafeDownCast(comparison->GetOutput(3));
  ASSERT_NE(table, nullptr);
  EXPECT_EQ(table->GetNumberOfRows(), 200);
  // The banana's volume: bent tube + caps (Pappus), less the taper; compare
  // the voxel count with the exact polyhedral volume instead.
  double volume = 0.0;
  {
    vtkIdType n;
    const vtkIdType* ids;
    auto polys = b->GetPolys();
    for (polys->InitTraversal(); polys->GetNextCell(n, ids);)
    {
      double p0[3], p1[3], p2[3], c[3];
      b->GetPoint(ids[0], p0);
      b->GetPoint(ids[1], p1);
      b->GetPoint(ids[2], p2);
      vtkMath::Cross(p1, p2, c);
      volume += vtkMath::Dot(p0, c) / 6.0;
    }
  }
  EXPECT_NEAR(inside * h * h * h / volume, 1.0, 0.03);
}

// The deviation maps: exact point-to-surface distances (a brute-force minimum
// over all of the other surface's triangles), the sign of a well-wound
// surface's normals; none without ComputeDeviationMaps, and the score the same.
TEST(ShapeComparison, DeviationMapsAreExactDistancesAndOptional)
{
  auto b = Make(Banana(1.2));
  auto a = Posed(Make(Banana(0.9)), 70.0, 1.3);
  vtkNew<vtkShapeSimShapeComparison> comparison;
  comparison->SetMovingData(a);
  comparison->SetFixedData(b);
  comparison->SetResolution(32);
  comparison->Update();
  ASSERT_EQ(comparison->GetErrorCode(), 0UL);
  const double nve = comparison->GetNormalizedVolumeError();
  vtkNew<vtkPolyData> alignedA, mapB;
  alignedA->DeepCopy(vtkPolyData::SafeDownCast(comparison->GetOutput(0)));
  mapB->DeepCopy(vtkPolyData::SafeDownCast(comparison->GetOutput(1)));
  struct Map
  {
    vtkPolyData* Points;
    vtkPolyData* To;
  };
  for (const Map& map : { Map{ alignedA, b }, Map{ mapB, alignedA } })
  {
    auto* values = vtkDoubleArray::SafeDownCast(map.Points->GetPointData()->GetArray("SignedDistance"));
    ASSERT_NE(values, nullptr);
    ASSERT_EQ(values->GetNumberOfTuples(), map.Points->GetNumberOfPoints());
    vtkNew<vtkImplicitPolyDataDistance> normals; // sign reference
    normals->SetInput(map.To);
    vtkNew<vtkGenericCell> cell;
    double worst = 0.0;
    int wrongSigns = 0;
    const vtkIdType step = std::max<vtkIdType>(1, map.Points->GetNumberOfPoints() / 300);
    for (vtkIdType i = 0; i < map.Points->GetNumberOfPoints(); i += step)
    {
      double p[3], closest[3], pcoords[3], weights[3], d2, best = VTK_DOUBLE_MAX;
      int subId;
      map.Points->GetPoint(i, p);
      for (vtkIdType c = 0; c < map.To->GetNumberOfCells(); ++c)
      {
        map.To->GetCell(c, cell);
        cell->EvaluatePosition(p, closest, subId, pcoords, d2, weights);
        best = std::min(best, d2);
      }
      const double truth = std::sqrt(best), value = values->GetValue(i);
      worst = std::max(worst, std::abs(std::abs(value) - truth) / std::max(truth, 1e-6));
      if (truth > 1e-6 && (value < 0) != (normals->EvaluateFunction(p) < 0))
      {
        ++wrongSigns;
      }
    }
    EXPECT_LT(worst, 1e-9);
    EXPECT_EQ(wrongSigns, 0);
  }

  comparison->ComputeDeviationMapsOff();
  comparison->Update();
  EXPECT_EQ(comparison->GetNormalizedVolumeError(), nve);
  for (int port : { 0, 1 })
  {
    auto* surface = vtkPolyData::SafeDownCast(comparison->GetOutput(port));
    ASSERT_NE(surface, nullptr);
    EXPECT_GT(surface->GetNumberOfPoints(), 0);
    EXPECT_EQ(surface->GetPointData()->GetArray("SignedDistance"), nullptr);
  }
  auto* aligned = vtkPolyData::SafeDownCast(comparison->GetOutput(0));
  double p[3], q[3];
  aligned->GetPoint(17, p);
  alignedA->GetPoint(17, q);
  EXPECT_EQ(std::vector<double>(p, p + 3), std::vector<double>(q, q + 3));
}
