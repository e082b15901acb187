// The collection classes: the descriptor's lattice and codes, the matcher's
// scores against the histogram filter on one grid (they must agree to the
// voxel), its pose search, the SQLite index round trip and refusals, and the
// retrieval metrics and grouping on matrices worked out by hand.
#include "vtkErrorCode.h"
#include "vtkShapeSimCanonicalPose.h"
#include "vtkShapeSimDescriptorMatcher.h"
#include "vtkShapeSimDescriptorMatching.h"
#include "vtkShapeSimDistanceHistogram.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimExteriorCodeCoding.h"
#include "vtkShapeSimIndexScan.h"
#include "vtkShapeSimIndexScanHits.h"
#include "vtkShapeSimRetrievalMetrics.h"
#include "vtkShapeSimShapeDescriptor.h"
#include "vtkShapeSimShapeGrouping.h"
#include "vtkShapeSimShapeIndex.h"
#include "vtkShapeSimShapeIndexRows.h"
#include "vtkShapeSimShapeSource.h"
#include "vtkShapeSimSignedDistanceField.h"

#include "vtkAppendPolyData.h"
#include "vtkCallbackCommand.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkLZ4DataCompressor.h"
#include "vtkMatrix4x4.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkReverseSense.h"
#include "vtkStringArray.h"
#include "vtkTable.h"
#include "vtkTransform.h"
#include "vtkTransformPolyDataFilter.h"
#include "vtkUnsignedCharArray.h"

#include <sqlite3.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

namespace fs = std::filesystem;

namespace
{
const fs::path Out = fs::path(SHAPESIM_TEST_OUTPUT) / "collections";

vtkSmartPointer<vtkPolyData> MakeShape(int shape, double bend = 1.2)
{
  vtkNew<vtkShapeSimShapeSource> source;
  source->SetShape(shape);
  source->SetRadius(0.3);
  source->SetLength(1.5);
  source->SetBendAngle(bend);
  source->SetSize(1.0, 0.7, 0.4);
  source->Update();
  return source->GetOutput();
}

vtkSmartPointer<vtkPolyData> Moved(vtkPolyData* surface, vtkTransform* transform)
{
  vtkNew<vtkTransformPolyDataFilter> mover;
  mover->SetInputData(surface);
  mover->SetTransform(transform);
  mover->Update();
  return mover->GetOutput();
}

vtkSmartPointer<vtkImageData> Describe(vtkPolyData* surface, int resolution = 24)
{
  vtkNew<vtkShapeSimShapeDescriptor> descriptor;
  descriptor->SetInputData(surface);
  descriptor->SetResolution(resolution);
  descriptor->Update();
  EXPECT_EQ(descriptor->GetErrorCode(), 0u);
  return descriptor->GetOutput();
}

std::shared_ptr<const vtkShapeSimPreparedShape> Prepared(vtkImageData* descriptor)
{
  std::string error;
  auto shape = vtkShapeSimDescriptorMatching::Prepare(descriptor, &error);
  EXPECT_TRUE(shape) << error;
  return shape;
}

const double Identity[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
}

TEST(ShapeDescriptor, LatticeIsSymmetricAndCoversTheShapePlusDMax)
{
  auto banana = MakeShape(vtkShapeSimShapeSource::Banana);
  vtkSmartPointer<vtkImageData> d = Describe(banana, 24);
  int dims[3];
  d->GetDimensions(dims);
  double origin[3], spacing[3];
  d->GetOrigin(origin);
  d->GetSpacing(spacing);
  vtkNew<vtkShapeSimCanonicalPose> pose;
  pose->SetInputData(banana);
  pose->Update();
  double bounds[6];
  pose->GetOutput()->GetBounds(bounds);
  for (int a = 0; a < 3; ++a)
  {
    EXPECT_EQ(dims[a] % 2, 0);
    EXPECT_DOUBLE_EQ(spacing[a], 1.0 / 24);
    // Voxel centres at (i + 1/2) h, symmetric about the origin.
    EXPECT_NEAR(origin[a], -(dims[a] / 2 - 0.5) / 24.0, 1e-12);
    const double reach = std::max(-bounds[2 * a], bounds[2 * a + 1]) + 1.0;
    EXPECT_GE(-origin[a] + 0.5 / 24 + 1e-12, reach - 0.5 / 24);
  }
  auto* codes = vtkUnsignedCharArray::SafeDownCast(d->GetPointData()->GetArray("ExteriorBin"));
  ASSERT_NE(codes, nullptr);
  // The unit-volume shape occupies about Resolution^3 voxels.
  const double occupied = d->GetFieldData()->GetArray("OccupiedVoxels")->GetComponent(0, 0);
  EXPECT_NEAR(occupied / std::pow(24.0, 3), 1.0, 0.05);
  // The box's corner is farther than d_max from the shape: in no hull.
  EXPECT_EQ(codes->GetValue(0), 200);
  EXPECT_DOUBLE_EQ(d->GetFieldData()->GetArray("Volume")->GetComponent(0, 0), pose->GetVolume());
}

// The codes are the quantised exact distances on the lattice: the
// descriptor's cut-off beyond d_max must not change one of them.
TEST(ShapeDescriptor, CodesAreTheQuantisedExactDistances)
{
  for (int shape : { vtkShapeSimShapeSource::Banana, vtkShapeSimShapeSource::Apple })
  {
    auto surface = MakeShape(shape);
    vtkSmartPointer<vtkImageData> d = Describe(surface, 20);
    auto* codes = vtkUnsignedCharArray::SafeDownCast(d->GetPointData()->GetArray("ExteriorBin"));
    ASSERT_NE(codes, nullptr);
    vtkNew<vtkShapeSimCanonicalPose> pose;
    pose->SetInputData(surface);
    vtkNew<vtkShapeSimSignedDistanceField> field;
    field->SetInputConnection(pose->GetOutputPort());
    field->SetReferenceGridData(d);
    field->SetBackendToExact();
    field->Update();
    vtkDataArray* distances = field->GetOutput()->GetPointData()->GetArray("SignedDistance");
    ASSERT_NE(distances, nullptr);
    ASSERT_EQ(distances->GetNumberOfTuples(), codes->GetNumberOfTuples());
    const int n = 200;
    vtkIdType different = 0, far = 0;
    for (vtkIdType i = 0; i < codes->GetNumberOfTuples(); ++i)
    {
      const double v = distances->GetComponent(i, 0);
      const int expected = v < 0
                             ? vtkShapeSimShapeDescriptor::InsideCode
                             : static_cast<int>(std::clamp(std::ceil(v * n) - 1.0, 0.0, double(n)));
      different += codes->GetValue(i) != expected;
      far += expected == n;
    }
    EXPECT_EQ(different, 0) << shape;
    EXPECT_GT(far, codes->GetNumberOfTuples() / 10) << shape << ": the box should reach past d_max";
  }
}

// Pieces of a descriptor joined layer by layer are the whole descriptor.
TEST(ShapeDescriptor, PiecesJoinedAreTheWholeDescriptor)
{
  auto banana = MakeShape(vtkShapeSimShapeSource::Banana);
  vtkSmartPointer<vtkImageData> whole = Describe(banana, 20);
  auto* codes = vtkUnsignedCharArray::SafeDownCast(whole->GetPointData()->GetArray("ExteriorBin"));
  ASSERT_NE(codes, nullptr);
  int dims[3];
  whole->GetDimensions(dims);
  const vtkIdType layer = static_cast<vtkIdType>(dims[0]) * dims[1];
  std::vector<unsigned char> joined;
  double occupied = 0.0;
  const int pieces = 3;
  for (int piece = 0; piece < pieces; ++piece)
  {
    vtkNew<vtkShapeSimShapeDescriptor> descriptor;
    descriptor->SetInputData(banana);
    descriptor->SetResolution(20);
    descriptor->SetPiece(piece);
    descriptor->SetNumberOfPieces(pieces);
    descriptor->Update();
    ASSERT_EQ(descriptor->GetErrorCode(), 0u);
    auto* part = vtkUnsignedCharArray::SafeDownCast(
      descriptor->GetOutput()->GetPointData()->GetArray("ExteriorBin"));
    ASSERT_NE(part, nullptr);
    ASSERT_EQ(part->GetNumberOfValues(), codes->GetNumberOfValues());
    const vtkIdType first = layer * (dims[2] * piece / pieces);
    const vtkIdType end = layer * (dims[2] * (piece + 1) / pieces);
    joined.insert(joined.end(), part->GetPointer(first), part->GetPointer(0) + end);
    occupied +=
      descriptor->GetOutput()->GetFieldData()->GetArray("OccupiedVoxels")->GetComponent(0, 0);
  }
  ASSERT_EQ(static_cast<vtkIdType>(joined.size()), codes->GetNumberOfValues());
  EXPECT_TRUE(std::equal(joined.begin(), joined.end(), codes->GetPointer(0)));
  EXPECT_EQ(occupied, whole->GetFieldData()->GetArray("OccupiedVoxels")->GetComponent(0, 0));
}

TEST(DescriptorMatcher, AgreesWithTheHistogramFilterOnOneGrid)
{
  // Two different shapes, each in its canonical pose, sampled on one grid of
  // the same lattice: the histogram filter's NVE must be the matcher's.
  const int resolution = 20;
  auto a = MakeShape(vtkShapeSimShapeSource::Banana);
  auto b = MakeShape(vtkShapeSimShapeSource::Ellipsoid);
  auto da = Describe(a, resolution), db = Describe(b, resolution);
  vtkNew<vtkShapeSimDescriptorMatcher> matcher;
  const auto result = vtkShapeSimDescriptorMatching::Score(*Prepared(da), *Prepared(db), Identity);

  int dimsA[3], dimsB[3], dims[3];
  da->GetDimensions(dimsA);
  db->GetDimensions(dimsB);
  double origin[3];
  const double h = 1.0 / resolution;
  for (int i = 0; i < 3; ++i)
  {
    dims[i] = std::max(dimsA[i], dimsB[i]);
    origin[i] = (-dims[i] / 2 + 0.5) * h;
  }
  vtkNew<vtkImageData> grid;
  grid->SetDimensions(dims);
  grid->SetOrigin(origin);
  grid->SetSpacing(h, h, h);
  vtkSmartPointer<vtkImageData> fields[2];
  vtkPolyData* surfaces[2] = { a, b };
  for (int s = 0; s < 2; ++s)
  {
    vtkNew<vtkShapeSimCanonicalPose> pose;
    pose->SetInputData(surfaces[s]);
    vtkNew<vtkShapeSimSignedDistanceField> field;
    field->SetInputConnection(pose->GetOutputPort());
    field->SetReferenceGridData(grid);
    field->SetBackendToExact();
    field->Update();
    fields[s] = field->GetOutput();
  }
  vtkNew<vtkShapeSimDistanceHistogram> histogram;
  histogram->SetFieldA(fields[0]);
  histogram->SetFieldB(fields[1]);
  histogram->SetNumberOfBins(200);
  histogram->SetDMaximum(1.0);
  histogram->Update();
  EXPECT_GT(result.NVE, 5.0);
  EXPECT_NEAR(result.NVEAB, histogram->GetNormalizedVolumeErrorAB(), 1e-3);
  EXPECT_NEAR(result.NVEBA, histogram->GetNormalizedVolumeErrorBA(), 1e-3);
  EXPECT_NEAR(result.NVE, histogram->GetNormalizedVolumeError(), 2e-3);
}

TEST(DescriptorMatcher, SelfIsZeroAndAMovedCopyIsFoundAgain)
{
  auto banana = MakeShape(vtkShapeSimShapeSource::Banana);
  vtkNew<vtkTransform> move;
  move->Translate(30, -4, 7);
  move->RotateWXYZ(73, 0.2, 0.9, -0.4);
  move->Scale(2.5, 2.5, 2.5);
  auto moved = Moved(banana, move);
  auto a = Prepared(Describe(moved)), b = Prepared(Describe(banana));
  vtkNew<vtkShapeSimDescriptorMatcher> matcher;
  EXPECT_EQ(vtkShapeSimDescriptorMatching::Compare(matcher, *b, *b).NVE, 0.0);
  const auto result = vtkShapeSimDescriptorMatching::Compare(matcher, *a, *b);
  EXPECT_LT(result.NVE, 0.05);
  EXPECT_LT(result.SymmetricDifference, 0.01);
  EXPECT_NEAR(result.Scale, 1.0 / 2.5, 1e-9);
  // The transform maps the moved copy back onto the original (up to the
  // banana's own symmetries, so compare bounds).
  vtkNew<vtkTransform> found;
  found->SetMatrix(result.Transform);
  double expected[6], back[6];
  banana->GetBounds(expected);
  Moved(moved, found)->GetBounds(back);
  for (int i = 0; i < 6; ++i)
  {
    EXPECT_NEAR(back[i], expected[i], 0.02) << "bound " << i;
  }
}

TEST(DescriptorMatcher, ReflectionsOnlyWhenAllowed)
{
  // Four disjoint boxes of different sizes on three orthogonal arms: the
  // arms' handedness makes the set chiral.
  vtkNew<vtkAppendPolyData> parts;
  const double boxes[4][4] = {
    { 0, 0, 0, 1.0 }, { 1.6, 0, 0, 0.6 }, { 0, 1.3, 0, 0.45 }, { 0, 0, 1.1, 0.3 }
  };
  for (const auto& box : boxes)
  {
    vtkNew<vtkShapeSimShapeSource> source;
    source->SetShape(vtkShapeSimShapeSource::Box);
    source->SetSize(box[3], box[3], box[3]);
    vtkNew<vtkTransform> place;
    place->Translate(box[0], box[1], box[2]);
    vtkNew<vtkTransformPolyDataFilter> mover;
    mover->SetInputConnection(source->GetOutputPort());
    mover->SetTransform(place);
    parts->AddInputConnection(mover->GetOutputPort());
  }
  parts->Update();
  vtkPolyData* chiral = parts->GetOutput();
  vtkNew<vtkTransform> mirror;
  mirror->Scale(-1, 1, 1);
  // A mirror turns the surface inside out: turn it back.
  vtkNew<vtkReverseSense> outward;
  outward->SetInputData(Moved(chiral, mirror));
  outward->Update();
  auto a = Prepared(Describe(outward->GetOutput())), b = Prepared(Describe(chiral));
  ASSERT_TRUE(a && b);
  vtkNew<vtkShapeSimDescriptorMatcher> matcher;
  const auto proper = vtkShapeSimDescriptorMatching::Compare(matcher, *a, *b);
  matcher->AllowReflectionOn();
  const auto any = vtkShapeSimDescriptorMatching::Compare(matcher, *a, *b);
  EXPECT_FALSE(proper.Reflected);
  EXPECT_TRUE(any.Reflected);
  EXPECT_LT(any.NVE, 0.05);
  EXPECT_GT(proper.NVE, any.NVE + 1.0);
}

namespace
{
bool SameBits(double a, double b)
{
  return std::memcmp(&a, &b, sizeof(double)) == 0;
}

// Every field of two results, bit for bit.
void ExpectSameResult(const vtkShapeSimMatchResult& a,
  const vtkShapeSimMatchResult& b,
  const std::string& what)
{
  EXPECT_TRUE(SameBits(a.NVE, b.NVE)) << what << ": " << a.NVE << " / " << b.NVE;
  EXPECT_TRUE(SameBits(a.NVEAB, b.NVEAB)) << what;
  EXPECT_TRUE(SameBits(a.NVEBA, b.NVEBA)) << what;
  EXPECT_TRUE(SameBits(a.SymmetricDifference, b.SymmetricDifference)) << what;
  EXPECT_TRUE(SameBits(a.Scale, b.Scale)) << what;
  EXPECT_EQ(a.Reflected, b.Reflected) << what;
  EXPECT_EQ(a.CandidatesTried, b.CandidatesTried) << what;
  for (int i = 0; i < 16; ++i)
  {
    EXPECT_TRUE(SameBits(a.Transform[i], b.Transform[i])) << what << ": transform " << i;
  }
}

// Restores the process-wide pass width whatever a test does.
struct PassWidthRestored
{
  const int Was = vtkShapeSimDescriptorMatching::GetPassWidth();
  ~PassWidthRestored() { vtkShapeSimDescriptorMatching::SetPassWidth(this->Was); }
};

// The pass widths this CPU has: 1 (scalar), then 8 and 16 where available.
std::vector<int> PassWidths()
{
  std::vector<int> widths{ 1 };
  for (int w : { 8, 16 })
  {
    if (w <= vtkShapeSimDescriptorMatching::GetWidestPasses())
    {
      widths.push_back(w);
    }
  }
  return widths;
}
}

// The voxel passes eight (AVX2) or sixteen (AVX-512F) voxels at a time,
// where the CPU has them, give the scalar loop's counts, so every pose
// search takes the same path: the whole Compare bit for bit, in every
// setting of the knobs that change the passes (the criterion and its budget
// checks, refinement, reflections).
TEST(DescriptorMatcher, VectorPassesGiveTheScalarResultsBitForBit)
{
  const std::vector<int> widths = PassWidths();
  if (widths.size() < 2)
  {
    GTEST_SKIP() << "neither AVX2 nor AVX-512F on this CPU (or in this build): only the scalar "
                    "loop runs";
  }
  const PassWidthRestored restored;
  std::vector<std::shared_ptr<const vtkShapeSimPreparedShape>> shapes;
  const int kinds[] = {
    vtkShapeSimShapeSource::Banana, vtkShapeSimShapeSource::Box, vtkShapeSimShapeSource::Torus
  };
  for (int resolution : { 12, 20 })
  {
    for (int kind : kinds)
    {
      vtkNew<vtkTransform> move;
      move->RotateWXYZ(37.0 * kind + resolution, 0.3, -0.8, 0.5);
      move->Scale(1.0 + 0.1 * kind, 1.0, 0.9);
      shapes.push_back(Prepared(Describe(Moved(MakeShape(kind), move), resolution)));
    }
  }
  vtkNew<vtkShapeSimDescriptorMatcher> matcher;
  int compared = 0;
  for (int criterion :
    { vtkShapeSimDescriptorMatcher::OutsideFractions, vtkShapeSimDescriptorMatcher::VolumeError })
  {
    for (int refine = 0; refine < 3; ++refine)
    {
      for (bool mirrors : { false, true })
      {
        matcher->SetPoseCriterion(criterion);
        matcher->SetRefinePose(refine > 0);
        matcher->SetRefineTranslation(refine > 1);
        matcher->SetAllowReflection(mirrors);
        for (size_t a = 0; a < shapes.size(); ++a)
        {
          for (size_t b = 0; b < shapes.size(); ++b)
          {
            if (shapes[a]->Resolution != shapes[b]->Resolution)
            {
              continue;
            }
            vtkShapeSimDescriptorMatching::SetPassWidth(1);
            const auto scalar =
              vtkShapeSimDescriptorMatching::Compare(matcher, *shapes[a], *shapes[b]);
            for (size_t w = 1; w < widths.size(); ++w)
            {
              vtkShapeSimDescriptorMatching::SetPassWidth(widths[w]);
              ASSERT_EQ(vtkShapeSimDescriptorMatching::GetPassWidth(), widths[w]);
              const auto vector =
                vtkShapeSimDescriptorMatching::Compare(matcher, *shapes[a], *shapes[b]);
              ExpectSameResult(scalar,
                vector,
                std::to_string(widths[w]) + " lanes, pair " + std::to_string(a) + "-" +
                  std::to_string(b) + ", criterion " + std::to_string(criterion) + ", refine " +
                  std::to_string(refine) + (mirrors ? ", mirrors" : ""));
            }
            ++compared;
          }
        }
      }
    }
  }
  EXPECT_EQ(compared, 2 * 3 * 2 * 18);
}

// Each lane rounds as the scalar loop does (no fused multiply-add: AVX-512F
// implies FMA, which the compiler would otherwise use): one pass over every
// voxel of a resolution-32 shape in 300 arbitrary poses, each width's
// counts equal to the scalar ones. A fused rounding moves a voxel to the
// next code about once per 10^5 look-ups at this size.
TEST(DescriptorMatcher, VectorPassesRoundAsTheScalarLoop)
{
  const std::vector<int> widths = PassWidths();
  if (widths.size() < 2)
  {
    GTEST_SKIP() << "only the scalar loop in this build or on this CPU";
  }
  const PassWidthRestored restored;
  vtkNew<vtkTransform> turn;
  turn->RotateWXYZ(23.0, 0.4, 0.1, -0.9);
  const auto a = Prepared(Describe(Moved(MakeShape(vtkShapeSimShapeSource::Banana), turn), 32));
  const auto b = Prepared(Describe(MakeShape(vtkShapeSimShapeSource::Torus), 32));
  ASSERT_TRUE(a && b);
  std::mt19937 random(5);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> shift(-0.2, 0.2);
  int poses = 0;
  for (; poses < 300; ++poses)
  {
    // A uniform random rotation: a normalised Gaussian quaternion.
    double w = normal(random), x = normal(random), y = normal(random), z = normal(random);
    const double norm = std::sqrt(w * w + x * x + y * y + z * z);
    w /= norm;
    x /= norm;
    y /= norm;
    z /= norm;
    const double rotation[9] = { 1 - 2 * (y * y + z * z),
      2 * (x * y - w * z),
      2 * (x * z + w * y),
      2 * (x * y + w * z),
      1 - 2 * (x * x + z * z),
      2 * (y * z - w * x),
      2 * (x * z - w * y),
      2 * (y * z + w * x),
      1 - 2 * (x * x + y * y) };
    const double translation[3] = { shift(random), shift(random), shift(random) };
    vtkShapeSimDescriptorMatching::SetPassWidth(1);
    const auto scalar = vtkShapeSimDescriptorMatching::Score(*a, *b, rotation, translation);
    for (size_t w = 1; w < widths.size(); ++w)
    {
      vtkShapeSimDescriptorMatching::SetPassWidth(widths[w]);
      const auto vector = vtkShapeSimDescriptorMatching::Score(*a, *b, rotation, translation);
      ASSERT_TRUE(SameBits(scalar.NVEAB, vector.NVEAB) && SameBits(scalar.NVEBA, vector.NVEBA) &&
                  SameBits(scalar.SymmetricDifference, vector.SymmetricDifference))
        << widths[w] << " lanes, pose " << poses << ": " << scalar.NVEAB << " / " << vector.NVEAB;
    }
  }
  EXPECT_EQ(poses, 300);
}

// The vector pass reads a code as the 32-bit word at its offset, except the
// box's last three codes (the word would end past the box): those come from
// the last word, shifted. Voxels outside the box count the saturated bins.
TEST(DescriptorMatcher, VectorPassesReadTheBoxEndAndOutside)
{
  const PassWidthRestored restored;
  // A: a 2 x 2 x 4 box, all inside (16 voxels: two blocks of eight, one of
  // sixteen). B: a
  // 2 x 2 x 2 box, two voxels inside and six codes.
  vtkShapeSimPreparedShape a, b;
  a.Half[0] = a.Half[1] = 1;
  a.Half[2] = 2;
  a.Codes.assign(16, vtkShapeSimShapeDescriptor::InsideCode);
  b.Half[0] = b.Half[1] = b.Half[2] = 1;
  b.Codes = { vtkShapeSimShapeDescriptor::InsideCode,
    3,
    5,
    7,
    11,
    13,
    17,
    vtkShapeSimShapeDescriptor::InsideCode };
  for (auto* shape : { &a, &b })
  {
    shape->Resolution = 1;
    shape->NumberOfBins = 200;
    shape->Volume = 1.0;
    for (int i = 0; i < 16; ++i)
    {
      shape->CanonicalMatrix[i] = i % 5 == 0 ? 1.0 : 0.0;
    }
    ASSERT_TRUE(vtkShapeSimDescriptorMatching::BuildVoxelLists(*shape));
  }
  ASSERT_EQ(a.CountOccupied(), 16u);
  ASSERT_EQ(b.CountOccupied(), 2u);
  for (int vector : PassWidths())
  {
    vtkShapeSimDescriptorMatching::SetPassWidth(vector);
    // In place: A's two middle layers (z = -0.5, 0.5) are B's box (6 codes,
    // the last three through the shifted word, and 2 inside), its outer
    // two outside it (8 x 200 bins); B's two voxels are inside A.
    const auto inPlace = vtkShapeSimDescriptorMatching::Score(a, b, Identity);
    EXPECT_EQ(inPlace.NVEAB, (3 + 5 + 7 + 11 + 13 + 17 + 8 * 200) / 16.0) << vector;
    EXPECT_EQ(inPlace.NVEBA, 0.0) << vector;
    // One voxel along +x: only A's voxels at x = -0.5 of those two layers
    // stay in B's box, on its codes at i = 1 (3, 7, 13 and the inside code
    // at the box's end); 12 voxels outside.
    const double right[3] = { 1.0, 0.0, 0.0 };
    const auto moved = vtkShapeSimDescriptorMatching::Score(a, b, Identity, right);
    EXPECT_EQ(moved.NVEAB, (3 + 7 + 13 + 12 * 200) / 16.0) << vector;
    EXPECT_NEAR(moved.SymmetricDifference, (16 + 2 - 2 * 0.5 * (1 + 1)) / 9.0, 1e-12) << vector;
  }
}

TEST(DescriptorMatcher, RefusesWhatIsNotADescriptor)
{
  vtkNew<vtkImageData> image;
  image->SetDimensions(4, 4, 4);
  std::string error;
  EXPECT_FALSE(vtkShapeSimDescriptorMatching::Prepare(image, &error));
  EXPECT_NE(error.find("not a shape descriptor"), std::string::npos) << error;
}

TEST(ShapeIndex, RoundTripAndRefusals)
{
  fs::create_directories(Out);
  const fs::path path = Out / "index.db";
  fs::remove(path);
  auto descriptor = Describe(MakeShape(vtkShapeSimShapeSource::Apple), 16);
  {
    vtkNew<vtkShapeSimShapeIndex> index;
    vtkNew<vtkShapeSimErrorObserver> indexErrors;
    indexErrors->ObserveErrorsOf(index);
    ASSERT_TRUE(index->Create(path.string(), 16, 200)) << indexErrors->GetLastError();
    ASSERT_TRUE(index->Begin());
    ASSERT_TRUE(
      vtkShapeSimShapeIndexRows::Put(index, { "apple.ply", "/x/apple.ply", "abc", descriptor }));
    ASSERT_TRUE(index->Commit());
    // A rolled-back write leaves nothing.
    ASSERT_TRUE(index->Begin());
    ASSERT_TRUE(
      vtkShapeSimShapeIndexRows::Put(index, { "pear.ply", "/x/pear.ply", "def", descriptor }));
    index->Rollback();
    EXPECT_EQ(index->GetNumberOfEntries(), 1);
  }
  vtkNew<vtkShapeSimShapeIndex> index;
  vtkNew<vtkShapeSimErrorObserver> indexErrors;
  indexErrors->ObserveErrorsOf(index);
  ASSERT_TRUE(index->Open(path.string(), false)) << indexErrors->GetLastError();
  EXPECT_EQ(index->GetResolution(), 16);
  EXPECT_EQ(index->FindHash("/x/apple.ply"), "abc");
  EXPECT_EQ(index->FindHash("/x/pear.ply"), "");
  // The public (wrapped) view: a table of paths, keys and hashes, and the
  // descriptors as blocks.
  vtkNew<vtkTable> table;
  vtkNew<vtkMultiBlockDataSet> blocks;
  ASSERT_TRUE(index->ReadEntries(table, blocks)) << indexErrors->GetLastError();
  ASSERT_EQ(table->GetNumberOfRows(), 1);
  EXPECT_EQ(table->GetValueByName(0, "path").ToString(), "apple.ply");
  EXPECT_EQ(table->GetValueByName(0, "key").ToString(), "/x/apple.ply");
  EXPECT_EQ(table->GetValueByName(0, "hash").ToString(), "abc");
  ASSERT_EQ(blocks->GetNumberOfBlocks(), 1u);
  vtkNew<vtkTable> namesOnly;
  ASSERT_TRUE(index->ReadEntries(namesOnly));
  EXPECT_EQ(namesOnly->GetNumberOfRows(), 1);
  std::vector<vtkShapeSimIndexEntry> entries;
  ASSERT_TRUE(vtkShapeSimShapeIndexRows::ReadEntries(index, entries));
  ASSERT_EQ(entries.size(), 1u);
  auto* stored = vtkUnsignedCharArray::SafeDownCast(
    vtkImageData::SafeDownCast(blocks->GetBlock(0))->GetPointData()->GetArray("ExteriorBin"));
  auto* storedRow = vtkUnsignedCharArray::SafeDownCast(
    entries[0].Descriptor->GetPointData()->GetArray("ExteriorBin"));
  ASSERT_EQ(storedRow->GetNumberOfValues(), stored->GetNumberOfValues());
  EXPECT_TRUE(std::equal(stored->GetPointer(0),
    stored->GetPointer(0) + stored->GetNumberOfValues(),
    storedRow->GetPointer(0)));
  auto* original =
    vtkUnsignedCharArray::SafeDownCast(descriptor->GetPointData()->GetArray("ExteriorBin"));
  ASSERT_EQ(stored->GetNumberOfValues(), original->GetNumberOfValues());
  EXPECT_TRUE(std::equal(original->GetPointer(0),
    original->GetPointer(0) + original->GetNumberOfValues(),
    stored->GetPointer(0)));
  vtkNew<vtkShapeSimDescriptorMatcher> matcher;
  EXPECT_EQ(vtkShapeSimDescriptorMatching::Compare(
              matcher, *Prepared(entries[0].Descriptor), *Prepared(descriptor))
              .NVE,
    0.0);
  index->Close();

  // Not SQLite at all.
  const fs::path junk = Out / "junk.db";
  std::ofstream(junk) << "this is not a database, just some text that is long enough to matter\n";
  EXPECT_FALSE(index->Open(junk.string(), false));
  EXPECT_NE(indexErrors->GetLastError().find("not a ShapeSim index"), std::string::npos);
  EXPECT_EQ(index->GetErrorCode(), static_cast<unsigned long>(vtkErrorCode::FileFormatError));
  // No file: its own code, one error per failed call.
  const size_t before = indexErrors->GetErrors().size();
  EXPECT_FALSE(index->Open((Out / "no-such.db").string(), false));
  EXPECT_EQ(index->GetErrorCode(), static_cast<unsigned long>(vtkErrorCode::FileNotFoundError));
  EXPECT_EQ(indexErrors->GetErrors().size(), before + 1);
  EXPECT_EQ(indexErrors->GetLastError(), "no such index file");
  // Another program's SQLite database.
  const fs::path foreign = Out / "foreign.db";
  fs::remove(foreign);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(foreign.string().c_str(), &db), SQLITE_OK);
  sqlite3_exec(
    db, "CREATE TABLE t(x); CREATE TABLE meta(key TEXT, value TEXT);", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  EXPECT_FALSE(index->Open(foreign.string(), false));
  EXPECT_NE(indexErrors->GetLastError().find("another kind"), std::string::npos)
    << indexErrors->GetLastError();
  // Another format version.
  const fs::path old = Out / "old.db";
  fs::copy_file(path, old, fs::copy_options::overwrite_existing);
  ASSERT_EQ(sqlite3_open(old.string().c_str(), &db), SQLITE_OK);
  sqlite3_exec(db, "UPDATE meta SET value='0' WHERE key='version'", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  EXPECT_FALSE(index->Open(old.string(), false));
  EXPECT_NE(indexErrors->GetLastError().find("version 0"), std::string::npos)
    << indexErrors->GetLastError();
  EXPECT_FALSE(index->Create(path.string(), 16, 200)); // exists already
}

TEST(ShapeIndex, CreationIsAtomicAndEntriesAreValidatedBeforeDecoding)
{
  fs::create_directories(Out);
  const fs::path path = Out / "atomic.db";
  fs::remove(path);
  auto temporaries = [&]
  {
    int count = 0;
    for (const auto& item : fs::directory_iterator(Out))
      count += item.path().filename().string().rfind("atomic.db.new-", 0) == 0;
    return count;
  };
  auto descriptor = Describe(MakeShape(vtkShapeSimShapeSource::Box), 16);
  {
    // Until Commit() the index exists only as a temporary file beside it;
    // closing before removes that.
    vtkNew<vtkShapeSimShapeIndex> index;
    vtkNew<vtkShapeSimErrorObserver> indexErrors;
    indexErrors->ObserveErrorsOf(index);
    EXPECT_FALSE(index->Create(path.string(), 0, 200));
    EXPECT_FALSE(index->Create(path.string(), 16, 255));
    ASSERT_TRUE(index->Create(path.string(), 16, 200)) << indexErrors->GetLastError();
    ASSERT_TRUE(index->Begin());
    ASSERT_TRUE(
      vtkShapeSimShapeIndexRows::Put(index, { "box.obj", "/x/box.obj", "abc", descriptor }));
    EXPECT_FALSE(fs::exists(path));
    EXPECT_EQ(temporaries(), 1);
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(temporaries(), 0);
  {
    vtkNew<vtkShapeSimShapeIndex> index;
    vtkNew<vtkShapeSimErrorObserver> indexErrors;
    indexErrors->ObserveErrorsOf(index);
    ASSERT_TRUE(index->Create(path.string(), 16, 200));
    ASSERT_TRUE(index->Begin());
    ASSERT_TRUE(
      vtkShapeSimShapeIndexRows::Put(index, { "box.obj", "/x/box.obj", "abc", descriptor }));
    ASSERT_TRUE(index->Commit()) << indexErrors->GetLastError();
    EXPECT_TRUE(fs::exists(path));
    EXPECT_EQ(temporaries(), 0);
    EXPECT_EQ(index->GetNumberOfEntries(), 1); // still open, on the published file
  }
  // An empty index is published by Commit() alone.
  const fs::path empty = Out / "atomic-empty.db";
  fs::remove(empty);
  {
    vtkNew<vtkShapeSimShapeIndex> index;
    vtkNew<vtkShapeSimErrorObserver> indexErrors;
    indexErrors->ObserveErrorsOf(index);
    ASSERT_TRUE(index->Create(empty.string(), 16, 200));
    ASSERT_TRUE(index->Commit()) << indexErrors->GetLastError();
  }
  vtkNew<vtkShapeSimShapeIndex> index;
  vtkNew<vtkShapeSimErrorObserver> indexErrors;
  indexErrors->ObserveErrorsOf(index);
  ASSERT_TRUE(index->Open(empty.string(), false)) << indexErrors->GetLastError();
  EXPECT_EQ(index->GetNumberOfEntries(), 0);

  // Unpack refuses a damaged entry before it decodes or allocates anything.
  ASSERT_TRUE(index->Open(path.string(), false)) << indexErrors->GetLastError();
  std::vector<vtkShapeSimPackedEntry> packed;
  ASSERT_TRUE(vtkShapeSimShapeIndexRows::ReadPacked(index,
    8,
    [&](std::vector<vtkShapeSimPackedEntry>& batch)
    {
      packed = batch;
      return true;
    }));
  ASSERT_EQ(packed.size(), 1u);
  vtkShapeSimPreparedShape shape;
  std::string error;
  ASSERT_TRUE(vtkShapeSimShapeIndexRows::Unpack(index, packed[0], shape, &error)) << error;
  auto damaged = packed[0];
  damaged.Volume = std::nan("");
  EXPECT_FALSE(vtkShapeSimShapeIndexRows::Unpack(index, damaged, shape, &error));
  EXPECT_EQ(error, "corrupt entry box.obj: volume nan is not a finite positive number");
  damaged = packed[0];
  damaged.Dims[0] = damaged.Dims[1] = damaged.Dims[2] = 1 << 20;
  damaged.CodesSize = 1LL << 60;
  EXPECT_FALSE(vtkShapeSimShapeIndexRows::Unpack(index, damaged, shape, &error));
  EXPECT_NE(error.find("more than a descriptor can have"), std::string::npos) << error;
  damaged = packed[0];
  damaged.Occupied += 1;
  EXPECT_FALSE(vtkShapeSimShapeIndexRows::Unpack(index, damaged, shape, &error));
  EXPECT_NE(error.find("not the stored"), std::string::npos) << error;
}

TEST(IndexScan, ScoresEveryEntryAsTheMatcherDoes)
{
  fs::create_directories(Out);
  const fs::path path = Out / "scan.db";
  fs::remove(path);
  std::vector<vtkSmartPointer<vtkImageData>> descriptors;
  vtkNew<vtkShapeSimShapeIndex> index;
  vtkNew<vtkShapeSimErrorObserver> indexErrors;
  indexErrors->ObserveErrorsOf(index);
  ASSERT_TRUE(index->Create(path.string(), 16, 200));
  ASSERT_TRUE(index->Begin());
  const int shapes[] = { vtkShapeSimShapeSource::Banana,
    vtkShapeSimShapeSource::Apple,
    vtkShapeSimShapeSource::Torus,
    vtkShapeSimShapeSource::Box,
    vtkShapeSimShapeSource::Capsule };
  for (int s : shapes)
  {
    descriptors.push_back(Describe(MakeShape(s), 16));
    const std::string name = "shape" + std::to_string(s);
    ASSERT_TRUE(
      vtkShapeSimShapeIndexRows::Put(index, { name, "/" + name, "h", descriptors.back() }));
  }
  ASSERT_TRUE(index->Commit());
  const auto ellipsoid = Describe(MakeShape(vtkShapeSimShapeSource::Ellipsoid), 16);
  auto query = Prepared(ellipsoid);
  vtkNew<vtkShapeSimDescriptorMatcher> matcher;
  // The module's streaming scan (private C++ view)...
  std::vector<vtkShapeSimIndexHit> hits;
  size_t reported = 0;
  ASSERT_TRUE(
    vtkShapeSimScanIndex(index, matcher, *query, 2, hits, [&](size_t done) { reported = done; }))
    << indexErrors->GetLastError();
  ASSERT_EQ(hits.size(), descriptors.size());
  EXPECT_EQ(reported, descriptors.size());
  // ... and the public one: a table, ProgressEvent per batch (2, 2 and 1).
  vtkNew<vtkShapeSimIndexScan> scan;
  vtkNew<vtkShapeSimErrorObserver> scanErrors;
  scanErrors->ObserveErrorsOf(scan);
  scan->SetBatchSize(2);
  std::vector<double> fractions;
  vtkNew<vtkCallbackCommand> progress;
  progress->SetClientData(&fractions);
  progress->SetCallback([](vtkObject*, unsigned long, void* list, void* data)
    { static_cast<std::vector<double>*>(list)->push_back(*static_cast<double*>(data)); });
  scan->AddObserver(vtkCommand::ProgressEvent, progress);
  vtkNew<vtkTable> table;
  ASSERT_EQ(scan->ScanDescriptor(index, matcher, ellipsoid, table), 1)
    << scanErrors->GetLastError();
  ASSERT_EQ(table->GetNumberOfRows(), static_cast<vtkIdType>(descriptors.size()));
  EXPECT_EQ(fractions, (std::vector<double>{ 0.4, 0.8, 1.0 }));
  for (size_t e = 0; e < hits.size(); ++e)
  {
    const auto expected =
      vtkShapeSimDescriptorMatching::Compare(matcher, *query, *Prepared(descriptors[e]));
    EXPECT_EQ(hits[e].Key, "/shape" + std::to_string(shapes[e]));
    EXPECT_EQ(hits[e].Result.NVE, expected.NVE) << e;
    EXPECT_GT(hits[e].Result.NVE, 0.0);
    const auto row = static_cast<vtkIdType>(e);
    EXPECT_EQ(table->GetValueByName(row, "key").ToString(), hits[e].Key);
    EXPECT_EQ(table->GetValueByName(row, "nve").ToDouble(), expected.NVE) << e;
  }
  // A query at another resolution is refused.
  auto coarse = Prepared(Describe(MakeShape(vtkShapeSimShapeSource::Ellipsoid), 12));
  EXPECT_FALSE(vtkShapeSimScanIndex(index, matcher, *coarse, 2, hits, nullptr));
  EXPECT_NE(indexErrors->GetLastError().find("another resolution"), std::string::npos);
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(scan);
  EXPECT_EQ(scan->ScanDescriptor(
              index, matcher, Describe(MakeShape(vtkShapeSimShapeSource::Ellipsoid), 12), table),
    0);
  EXPECT_TRUE(errors->HasErrors());
}

namespace
{
std::vector<unsigned char> CodesOf(vtkImageData* descriptor)
{
  auto* codes =
    vtkUnsignedCharArray::SafeDownCast(descriptor->GetPointData()->GetArray("ExteriorBin"));
  return std::vector<unsigned char>(
    codes->GetPointer(0), codes->GetPointer(0) + codes->GetNumberOfValues());
}

std::string FileBytes(const fs::path& path)
{
  std::ifstream file(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
}
}

TEST(ShapeIndex, CodesCodingIsExactAndRefusesWhatLies)
{
  for (int s : { vtkShapeSimShapeSource::Banana, vtkShapeSimShapeSource::Torus })
  {
    const auto descriptor = Describe(MakeShape(s), 16);
    const std::vector<unsigned char> codes = CodesOf(descriptor);
    int dims[3];
    descriptor->GetDimensions(dims);
    std::string blob;
    ASSERT_TRUE(vtkShapeSimExteriorCodeCoding::Encode(codes.data(), dims, blob));
    EXPECT_EQ(blob.compare(0, 4, "SXC1"), 0);
    EXPECT_LT(blob.size(), codes.size() / 4);
    EXPECT_EQ(vtkShapeSimExteriorCodeCoding::CheckBlob(blob, codes.size()), "");
    std::vector<unsigned char> decoded(codes.size(), 7);
    EXPECT_EQ(vtkShapeSimExteriorCodeCoding::Decode(blob, dims, decoded.data()), "");
    EXPECT_TRUE(decoded == codes);
    // A size the frame does not say, a cut or lengthened frame, a damaged
    // payload or checksum: refused, nothing written past the box.
    EXPECT_NE(vtkShapeSimExteriorCodeCoding::CheckBlob(blob, codes.size() + 1), "");
    EXPECT_NE(
      vtkShapeSimExteriorCodeCoding::CheckBlob(blob.substr(0, blob.size() - 1), codes.size()), "");
    EXPECT_NE(vtkShapeSimExteriorCodeCoding::CheckBlob(blob + '\0', codes.size()), "");
    EXPECT_NE(vtkShapeSimExteriorCodeCoding::CheckBlob("SXC1", codes.size()), "");
    EXPECT_NE(vtkShapeSimExteriorCodeCoding::CheckBlob(std::string(), codes.size()), "");
    for (size_t at : { blob.size() / 2, blob.size() - 1 })
    {
      std::string damaged = blob;
      damaged[at] = static_cast<char>(damaged[at] ^ 0x5a);
      EXPECT_NE(vtkShapeSimExteriorCodeCoding::Decode(damaged, dims, decoded.data()), "") << at;
    }
    const int wrongDims[3] = { dims[0], dims[1], dims[2] + 2 };
    EXPECT_NE(vtkShapeSimExteriorCodeCoding::Decode(blob, wrongDims, decoded.data()), "");
  }
}

TEST(ShapeIndex, TileCodingIsExactAndRefusesWhatLies)
{
  for (int resolution : { 12, 20 })
  {
    for (int s : { vtkShapeSimShapeSource::Banana, vtkShapeSimShapeSource::Torus })
    {
      SCOPED_TRACE(std::to_string(resolution) + " " + std::to_string(s));
      const auto descriptor = Describe(MakeShape(s), resolution);
      const std::vector<unsigned char> codes = CodesOf(descriptor);
      int dims[3];
      descriptor->GetDimensions(dims);
      std::string blob;
      ASSERT_TRUE(vtkShapeSimExteriorCodeCoding::EncodeTiles(codes.data(), dims, blob));
      EXPECT_EQ(blob.compare(0, 4, "SXC2"), 0);
      EXPECT_LT(blob.size(), codes.size() / 4);
      std::vector<unsigned char> decoded(codes.size(), 7);
      EXPECT_EQ(vtkShapeSimExteriorCodeCoding::DecodeTiles(blob, dims, decoded.data()), "");
      EXPECT_TRUE(decoded == codes);
      // Tiles of other sizes (the box's far faces cut them), the same codes.
      const int shifts[3] = { 2, 3, 1 };
      std::string other;
      ASSERT_TRUE(vtkShapeSimExteriorCodeCoding::EncodeTiles(codes.data(), dims, other, 3, shifts));
      std::fill(decoded.begin(), decoded.end(), 7);
      EXPECT_EQ(vtkShapeSimExteriorCodeCoding::DecodeTiles(other, dims, decoded.data()), "");
      EXPECT_TRUE(decoded == codes);
      // Tile by tile, in any order, into a box that held anything.
      vtkShapeSimPendingCodes pending;
      pending.Blob = blob;
      std::copy(dims, dims + 3, pending.Dims);
      ASSERT_EQ(vtkShapeSimExteriorCodeCoding::ParseTiles(pending), "");
      std::fill(decoded.begin(), decoded.end(), 255);
      for (size_t t = pending.Kind.size(); t-- > 0;)
      {
        EXPECT_TRUE(vtkShapeSimExteriorCodeCoding::DecodeTile(pending, t, decoded.data()));
      }
      EXPECT_EQ(pending.Remaining, 0u);
      EXPECT_TRUE(decoded == codes);

      // Cut, lengthened, wrongly sized or damaged: refused before decoding,
      // or by the frame's checksum, nothing written outside the box.
      const int wrongDims[3] = { dims[0], dims[1], dims[2] + 2 };
      EXPECT_NE(vtkShapeSimExteriorCodeCoding::DecodeTiles(blob, wrongDims, decoded.data()), "");
      for (const std::string& bad : { blob.substr(0, blob.size() - 1),
             blob + '\0',
             blob.substr(0, 6),
             std::string("SXC1") + blob.substr(4),
             std::string() })
      {
        EXPECT_NE(vtkShapeSimExteriorCodeCoding::DecodeTiles(bad, dims, decoded.data()), "");
      }
      for (size_t at = 0; at < pending.Kind.size(); ++at)
      {
        if (pending.Kind[at] == vtkShapeSimExteriorCodeCoding::TileConstant)
        {
          continue;
        }
        for (size_t offset :
          { size_t(0), size_t(pending.Size[at] / 2), size_t(pending.Size[at] - 1) })
        {
          std::string damaged = blob;
          damaged[pending.Start[at] + offset] ^= 0x21;
          EXPECT_NE(vtkShapeSimExteriorCodeCoding::DecodeTiles(damaged, dims, decoded.data()), "")
            << at << " " << offset;
        }
        break;
      }
      // A tile's inside codes not as the directory says: refused when decoded.
      for (size_t at = 0; at < pending.Kind.size(); ++at)
      {
        if (pending.Kind[at] == vtkShapeSimExteriorCodeCoding::TileConstant)
        {
          continue;
        }
        std::string lying = blob;
        size_t directory = 7;
        for (size_t t = 0; t < at; ++t)
        {
          directory += 2;
          if (pending.Kind[t] != vtkShapeSimExteriorCodeCoding::TileConstant)
          {
            for (uint32_t n = pending.Size[t]; n >= 0x80; n >>= 7)
            {
              ++directory;
            }
          }
        }
        ASSERT_EQ(static_cast<unsigned char>(lying[directory]), pending.Kind[at]);
        lying[directory] =
          static_cast<char>(pending.Kind[at] == vtkShapeSimExteriorCodeCoding::TileInside
                              ? vtkShapeSimExteriorCodeCoding::TileCoded
                              : vtkShapeSimExteriorCodeCoding::TileInside);
        const std::string wrong =
          vtkShapeSimExteriorCodeCoding::DecodeTiles(lying, dims, decoded.data());
        EXPECT_NE(wrong.find("inside code"), std::string::npos) << wrong;
        break;
      }
    }
  }
}

TEST(ShapeIndex, PendingTilesScoreAsTheDecodedEntry)
{
  // Entries of a version-4 index unpacked as the scans do (only the tiles
  // with inside codes; the rest decoded where the score reads them) score
  // bit for bit as the whole descriptors, with both criteria, mirrors or
  // not, and whatever the reused buffer held before.
  fs::create_directories(Out);
  const fs::path path = Out / "pending.db";
  fs::remove(path);
  const int shapes[] = { vtkShapeSimShapeSource::Banana,
    vtkShapeSimShapeSource::Apple,
    vtkShapeSimShapeSource::Torus,
    vtkShapeSimShapeSource::Box,
    vtkShapeSimShapeSource::Capsule };
  std::vector<vtkSmartPointer<vtkImageData>> descriptors;
  vtkNew<vtkShapeSimShapeIndex> index;
  ASSERT_TRUE(index->Create(path.string(), 20, 200));
  ASSERT_TRUE(index->Begin());
  for (int s : shapes)
  {
    descriptors.push_back(Describe(MakeShape(s), 20));
    const std::string name = "shape" + std::to_string(s);
    ASSERT_TRUE(
      vtkShapeSimShapeIndexRows::Put(index, { name, "/" + name, "h", descriptors.back() }));
  }
  ASSERT_TRUE(index->Commit());
  std::vector<vtkShapeSimPackedEntry> packed;
  ASSERT_TRUE(vtkShapeSimShapeIndexRows::ReadPacked(index,
    64,
    [&](std::vector<vtkShapeSimPackedEntry>& batch)
    {
      packed = batch;
      return true;
    }));
  ASSERT_EQ(packed.size(), descriptors.size());
  vtkShapeSimPreparedShape buffer;
  for (int criterion :
    { vtkShapeSimDescriptorMatcher::OutsideFractions, vtkShapeSimDescriptorMatcher::VolumeError })
  {
    for (bool mirrors : { false, true })
    {
      vtkNew<vtkShapeSimDescriptorMatcher> matcher;
      matcher->SetPoseCriterion(criterion);
      matcher->SetAllowReflection(mirrors);
      for (size_t q = 0; q < descriptors.size(); q += 2)
      {
        const auto query = Prepared(descriptors[q]);
        for (size_t e = 0; e < packed.size(); ++e)
        {
          SCOPED_TRACE(std::to_string(criterion) + " " + std::to_string(mirrors) + " " +
                       std::to_string(q) + " " + std::to_string(e));
          std::string error;
          ASSERT_TRUE(vtkShapeSimShapeIndexRows::Unpack(index, packed[e], buffer, &error)) << error;
          EXPECT_GT(buffer.Pending.Remaining, 0u);
          const auto lazy = vtkShapeSimDescriptorMatching::Compare(matcher, *query, buffer);
          EXPECT_TRUE(vtkShapeSimShapeIndexRows::CheckPending(packed[e], buffer, &error)) << error;
          const auto whole =
            vtkShapeSimDescriptorMatching::Compare(matcher, *query, *Prepared(descriptors[e]));
          EXPECT_EQ(std::memcmp(&lazy.NVE, &whole.NVE, sizeof(double)), 0);
          EXPECT_EQ(std::memcmp(&lazy.NVEAB, &whole.NVEAB, sizeof(double)), 0);
          EXPECT_EQ(std::memcmp(&lazy.NVEBA, &whole.NVEBA, sizeof(double)), 0);
          EXPECT_EQ(std::memcmp(lazy.Transform, whole.Transform, sizeof(whole.Transform)), 0);
          EXPECT_EQ(lazy.CandidatesTried, whole.CandidatesTried);
          EXPECT_EQ(lazy.Reflected, whole.Reflected);
          // The entry as the query (its pending codes read by the other's voxels).
          const auto swapped = vtkShapeSimDescriptorMatching::Compare(matcher, buffer, *query);
          const auto expected =
            vtkShapeSimDescriptorMatching::Compare(matcher, *Prepared(descriptors[e]), *query);
          EXPECT_EQ(std::memcmp(&swapped.NVE, &expected.NVE, sizeof(double)), 0);
          // All decoded: the descriptor's codes.
          EXPECT_TRUE(vtkShapeSimDescriptorMatching::DecodePending(buffer));
          EXPECT_TRUE(buffer.Codes == CodesOf(descriptors[e]));
        }
      }
    }
  }
  // A damaged frame of a tile that Unpack does not decode: found when it is
  // decoded, and reported as a corrupt entry.
  auto damaged = packed[0];
  vtkShapeSimPendingCodes parsed;
  parsed.Blob = damaged.Codes;
  std::copy(damaged.Dims, damaged.Dims + 3, parsed.Dims);
  ASSERT_EQ(vtkShapeSimExteriorCodeCoding::ParseTiles(parsed), "");
  size_t tile = 0;
  while (tile < parsed.Kind.size() && parsed.Kind[tile] != vtkShapeSimExteriorCodeCoding::TileCoded)
  {
    ++tile;
  }
  ASSERT_LT(tile, parsed.Kind.size());
  damaged.Codes[parsed.Start[tile] + parsed.Size[tile] / 2] ^= 0x33;
  std::string error;
  ASSERT_TRUE(vtkShapeSimShapeIndexRows::Unpack(index, damaged, buffer, &error)) << error;
  EXPECT_FALSE(vtkShapeSimDescriptorMatching::DecodePending(buffer));
  EXPECT_FALSE(vtkShapeSimShapeIndexRows::CheckPending(damaged, buffer, &error));
  EXPECT_NE(error.find("corrupt entry shape" + std::to_string(shapes[0]) + ": the codes' tile " +
                       std::to_string(tile) + " does not decompress"),
    std::string::npos)
    << error;
  // The next entry into the same buffer is whole again.
  ASSERT_TRUE(vtkShapeSimShapeIndexRows::Unpack(index, packed[1], buffer, &error)) << error;
  EXPECT_TRUE(buffer.Pending.Error.empty());
  EXPECT_TRUE(vtkShapeSimDescriptorMatching::DecodePending(buffer));
  EXPECT_TRUE(buffer.Codes == CodesOf(descriptors[1]));
}

TEST(ShapeIndex, VersionOneIsReadAndRecodedByAWriter)
{
  fs::create_directories(Out);
  const fs::path path = Out / "v1.db";
  fs::remove(path);
  const int shapes[] = { vtkShapeSimShapeSource::Banana,
    vtkShapeSimShapeSource::Apple,
    vtkShapeSimShapeSource::Torus,
    vtkShapeSimShapeSource::Box };
  std::vector<vtkSmartPointer<vtkImageData>> descriptors;
  for (int s : shapes)
  {
    descriptors.push_back(Describe(MakeShape(s), 16));
  }
  {
    vtkNew<vtkShapeSimShapeIndex> index;
    ASSERT_TRUE(index->Create(path.string(), 16, 200));
    ASSERT_TRUE(index->Begin());
    for (size_t e = 0; e < 3; ++e)
    {
      const std::string name = "shape" + std::to_string(e);
      ASSERT_TRUE(vtkShapeSimShapeIndexRows::Put(index, { name, "/" + name, "h", descriptors[e] }));
    }
    ASSERT_TRUE(index->Commit());
    EXPECT_EQ(index->GetFileFormatVersion(), 4);
  }
  const auto query = Prepared(Describe(MakeShape(vtkShapeSimShapeSource::Ellipsoid), 16));
  vtkNew<vtkShapeSimDescriptorMatcher> matcher;
  auto scan = [&](const fs::path& file, int version)
  {
    vtkNew<vtkShapeSimShapeIndex> index;
    vtkNew<vtkShapeSimErrorObserver> errors;
    errors->ObserveErrorsOf(index);
    EXPECT_TRUE(index->Open(file.string(), false)) << errors->GetLastError();
    EXPECT_EQ(index->GetFileFormatVersion(), version);
    std::vector<vtkShapeSimIndexEntry> entries;
    EXPECT_TRUE(vtkShapeSimShapeIndexRows::ReadEntries(index, entries)) << errors->GetLastError();
    for (size_t e = 0; e < entries.size(); ++e)
    {
      EXPECT_TRUE(CodesOf(entries[e].Descriptor) == CodesOf(descriptors[e])) << e;
    }
    std::vector<vtkShapeSimIndexHit> hits;
    EXPECT_TRUE(vtkShapeSimScanIndex(index, matcher, *query, 2, hits, nullptr))
      << errors->GetLastError();
    std::vector<double> nve;
    for (const auto& hit : hits)
    {
      nve.push_back(hit.Result.NVE);
    }
    EXPECT_EQ(nve.size(), entries.size());
    return nve;
  };
  const std::vector<double> expected = scan(path, 4);

  // The same index as format version 1 wrote it: LZ4 blocks of the codes.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.string().c_str(), &db), SQLITE_OK);
  vtkNew<vtkLZ4DataCompressor> lz4;
  for (int id = 1; id <= 3; ++id)
  {
    const std::vector<unsigned char> codes = CodesOf(descriptors[id - 1]);
    std::string packed(lz4->GetMaximumCompressionSpace(codes.size()), '\0');
    packed.resize(lz4->Compress(
      codes.data(), codes.size(), reinterpret_cast<unsigned char*>(&packed[0]), packed.size()));
    sqlite3_stmt* update = nullptr;
    ASSERT_EQ(
      sqlite3_prepare_v2(db, "UPDATE shapes SET codes = ? WHERE id = ?", -1, &update, nullptr),
      SQLITE_OK);
    sqlite3_bind_blob(update, 1, packed.data(), static_cast<int>(packed.size()), SQLITE_STATIC);
    sqlite3_bind_int(update, 2, id);
    EXPECT_EQ(sqlite3_step(update), SQLITE_DONE);
    sqlite3_finalize(update);
  }
  ASSERT_EQ(sqlite3_exec(
              db, "UPDATE meta SET value = '1' WHERE key = 'version'", nullptr, nullptr, nullptr),
    SQLITE_OK);
  sqlite3_close(db);
  EXPECT_EQ(scan(path, 1), expected);

  // A writer that rolls back leaves it as it was, byte for byte.
  const std::string before = FileBytes(path);
  {
    vtkNew<vtkShapeSimShapeIndex> index;
    ASSERT_TRUE(index->Open(path.string(), true));
    ASSERT_TRUE(index->Begin());
    EXPECT_EQ(index->GetFileFormatVersion(), 4);
    ASSERT_TRUE(
      vtkShapeSimShapeIndexRows::Put(index, { "shape3", "/shape3", "h", descriptors[3] }));
    index->Rollback();
    EXPECT_EQ(index->GetFileFormatVersion(), 1);
  }
  EXPECT_TRUE(FileBytes(path) == before);
  // One that commits re-codes every row in its transaction: version 4.
  {
    vtkNew<vtkShapeSimShapeIndex> index;
    ASSERT_TRUE(index->Open(path.string(), true));
    ASSERT_TRUE(index->Begin());
    ASSERT_TRUE(
      vtkShapeSimShapeIndexRows::Put(index, { "shape3", "/shape3", "h", descriptors[3] }));
    ASSERT_TRUE(index->Commit());
  }
  std::vector<double> after = scan(path, 4);
  ASSERT_EQ(after.size(), 4u);
  after.pop_back();
  EXPECT_EQ(after, expected);
  ASSERT_EQ(sqlite3_open(path.string().c_str(), &db), SQLITE_OK);
  sqlite3_stmt* tags = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db,
              "SELECT count(*) FROM shapes WHERE hex(substr(codes, 1, 4)) = '53584332'",
              -1,
              &tags,
              nullptr),
    SQLITE_OK);
  ASSERT_EQ(sqlite3_step(tags), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(tags, 0), 4);
  sqlite3_finalize(tags);
  sqlite3_close(db);
}

namespace
{
// The public forms of a score matrix and of labels.
vtkSmartPointer<vtkDoubleArray> Scores(const std::vector<double>& values)
{
  vtkNew<vtkDoubleArray> scores;
  for (double v : values)
  {
    scores->InsertNextValue(v);
  }
  return scores.Get();
}

vtkSmartPointer<vtkTable> ScoreTable(const std::vector<double>& values, size_t n)
{
  vtkNew<vtkTable> table;
  for (size_t j = 0; j < n; ++j)
  {
    vtkNew<vtkDoubleArray> column;
    column->SetName(std::to_string(j).c_str());
    for (size_t i = 0; i < n; ++i)
    {
      column->InsertNextValue(values[i * n + j]);
    }
    table->AddColumn(column);
  }
  return table.Get();
}

vtkSmartPointer<vtkStringArray> Strings(const std::vector<std::string>& values)
{
  vtkNew<vtkStringArray> strings;
  for (const std::string& v : values)
  {
    strings->InsertNextValue(v);
  }
  return strings.Get();
}

std::vector<int> Values(vtkIntArray* array)
{
  return std::vector<int>(array->GetPointer(0), array->GetPointer(0) + array->GetNumberOfValues());
}
}

TEST(RetrievalMetrics, HandWorkedExample)
{
  // Labels a a b b c; rows are queries.
  const std::vector<std::string> labels = { "a", "a", "b", "b", "c" };
  const std::vector<double> m = {
    0,
    1,
    2,
    3,
    4, //
    1,
    0,
    0.5,
    3,
    4, // nearest of 1 is 2 (b): a miss
    2,
    3,
    0,
    1,
    4, //
    5,
    3,
    1,
    0,
    4, //
    1,
    2,
    3,
    4,
    0, // a singleton: left out
  };
  vtkNew<vtkShapeSimRetrievalMetrics> metrics;
  ASSERT_TRUE(metrics->Compute(Scores(m), Strings(labels)));
  EXPECT_EQ(metrics->GetNumberOfQueries(), 4);
  EXPECT_EQ(metrics->GetNumberOfSingletons(), 1);
  EXPECT_DOUBLE_EQ(metrics->GetNearestNeighbourAccuracy(), 0.75);
  // AP: query 0: 1.0; query 1: relevant 0 at rank 2 -> 0.5; queries 2, 3: 1.0.
  EXPECT_DOUBLE_EQ(metrics->GetMeanAveragePrecision(), (1.0 + 0.5 + 1.0 + 1.0) / 4);
  EXPECT_DOUBLE_EQ(metrics->GetFirstTier(), 0.75);
  vtkNew<vtkTable> confusion;
  metrics->GetConfusionTable(confusion);
  ASSERT_EQ(confusion->GetNumberOfRows(), 3); // a->a, a->b, b->b (twice)
  EXPECT_EQ(confusion->GetValueByName(1, "label").ToString(), "a");
  EXPECT_EQ(confusion->GetValueByName(1, "nearest_label").ToString(), "b");
  EXPECT_EQ(confusion->GetValueByName(1, "count").ToInt(), 1);
  EXPECT_EQ(metrics->GetNearest(1), 2);
  EXPECT_EQ(metrics->GetNearest(7), -1);
  EXPECT_DOUBLE_EQ(metrics->GetAveragePrecision(1), 0.5);
  EXPECT_EQ(metrics->GetAveragePrecision(4), -1.0);
  vtkNew<vtkTable> queries;
  metrics->GetQueryTable(queries);
  ASSERT_EQ(queries->GetNumberOfRows(), 5);
  EXPECT_EQ(queries->GetValueByName(1, "nearest").ToInt(), 2);
  EXPECT_DOUBLE_EQ(queries->GetValueByName(1, "average_precision").ToDouble(), 0.5);
  // The matrix as vtkShapeSimScoreMatrix gives it: the same numbers.
  vtkNew<vtkShapeSimRetrievalMetrics> fromTable;
  ASSERT_TRUE(fromTable->Compute(ScoreTable(m, 5), Strings(labels)));
  EXPECT_EQ(fromTable->GetMeanAveragePrecision(), metrics->GetMeanAveragePrecision());
  EXPECT_EQ(fromTable->GetFirstTier(), metrics->GetFirstTier());

  // Sources: shapes 0 and 2 come from subject s, 1 and 3 from t, 4 from u.
  // Query 0 sees 1, 3, 4: nearest 1 (a, right); query 1 sees 0, 2, 4:
  // nearest 2 (b, wrong); query 2 sees 1, 3, 4: 3 (right); query 3 sees 0,
  // 2, 4: 2 (right).
  ASSERT_TRUE(metrics->Compute(Scores(m), Strings(labels), Strings({ "s", "t", "s", "t", "u" })));
  EXPECT_EQ(metrics->GetNumberOfQueries(), 4);
  EXPECT_DOUBLE_EQ(metrics->GetNearestNeighbourAccuracy(), 0.75);
  EXPECT_EQ(metrics->GetNearest(0), 1);
  EXPECT_EQ(metrics->GetNearest(3), 2);
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(metrics);
  EXPECT_FALSE(metrics->Compute(Scores(m), Strings(labels), Strings({ "s" })));
  EXPECT_FALSE(metrics->Compute(Scores({ 0, 1, 2 }), Strings(labels)));
  EXPECT_TRUE(errors->HasErrors());
}

TEST(ShapeGrouping, SingleLinkageAtTheThreshold)
{
  const std::vector<double> m = {
    0,
    1,
    9,
    9, //
    1,
    0,
    2.9,
    9, //
    9,
    3.1,
    0,
    9, // mean of 2.9 and 3.1 is 3: linked at threshold 3
    9,
    9,
    9,
    0,
  };
  vtkNew<vtkShapeSimShapeGrouping> grouping;
  grouping->SetThreshold(3.0);
  ASSERT_TRUE(grouping->Compute(Scores(m)));
  EXPECT_EQ(grouping->GetNumberOfGroups(), 2);
  vtkNew<vtkIntArray> groups, order;
  grouping->GetGroups(groups);
  EXPECT_EQ(Values(groups), (std::vector<int>{ 0, 0, 0, 1 }));
  EXPECT_EQ(grouping->GetGroup(3), 1);
  EXPECT_EQ(grouping->GetGroup(4), -1);
  grouping->SetThreshold(2.5);
  ASSERT_TRUE(grouping->Compute(ScoreTable(m, 4)));
  grouping->GetGroups(groups);
  EXPECT_EQ(Values(groups), (std::vector<int>{ 0, 0, 1, 2 }));
  grouping->GetOrder(order);
  EXPECT_EQ(Values(order), (std::vector<int>{ 0, 1, 2, 3 }));
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(grouping);
  EXPECT_FALSE(grouping->Compute(Scores({ 0, 1, 2 })));
  EXPECT_TRUE(errors->HasErrors());
}
