// Pose alignment: shapes moved by known similarities come back onto the
// original; near-symmetric and sphere-like shapes behave as documented.
#include "GeometryTestShapes.h"

#include "vtkShapeSimCanonicalPose.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimMassProperties.h"
#include "vtkShapeSimPoseAlignment.h"

#include "vtkDecimatePro.h"
#include "vtkMatrix4x4.h"
#include "vtkSphereSource.h"
#include "vtkTriangleFilter.h"

#include <gtest/gtest.h>

#include <map>

using namespace geometrytest;

namespace
{
struct Motion
{
  Mat3 R;
  double Scale;
  std::array<double, 3> T;
};

Motion RandomMotion(uint64_t seed, bool mirror = false)
{
  std::mt19937_64 rng(seed);
  Motion m;
  m.R = RandomRotation(rng);
  if (mirror)
  {
    // Compose with a reflection in the x = 0 plane.
    for (int i = 0; i < 3; ++i)
      m.R[i][0] = -m.R[i][0];
  }
  m.Scale = std::uniform_real_distribution<double>(0.5, 2.0)(rng);
  std::uniform_real_distribution<double> shift(-500.0, 500.0);
  m.T = { shift(rng), shift(rng), shift(rng) };
  return m;
}

struct Result
{
  double Rms = 0;       // aligned A vs B, vertex to vertex
  double Tolerance = 0; // 0.5% of cbrt(volume of B)
  std::string Case;
  double SymmetricDifference = 0;
  size_t Candidates = 0;
  bool Reflected = false;
  double ScaleError = 0;
};

// Moves `shape` by `motion`, aligns the copy back onto `shape`, measures.
Result RoundTrip(vtkPolyData* shape,
  const Motion& motion,
  bool allowReflection,
  int resolution = 64)
{
  auto moved = Transformed(shape, motion.R, motion.Scale, motion.T);
  vtkNew<vtkShapeSimPoseAlignment> align;
  align->SetMovingData(moved);
  align->SetFixedData(shape);
  align->SetAllowReflection(allowReflection);
  align->SetResolution(resolution);
  align->Update();
  Result r;
  EXPECT_EQ(align->GetErrorCode(), 0u);
  vtkNew<vtkShapeSimMassProperties> mass;
  mass->SetInputData(shape);
  mass->Update();
  r.Tolerance = 0.005 * std::cbrt(mass->GetVolume());
  r.Rms = VertexRms(align->GetOutput(), shape);
  r.Case = align->GetCaseName();
  r.SymmetricDifference = align->GetSymmetricDifference();
  r.Candidates = align->GetCandidates().size();
  r.Reflected = align->GetReflected();
  r.ScaleError = std::abs(align->GetScale() * motion.Scale - 1.0);
  return r;
}

// Angle (degrees) of the rotation R2^T R1 between two proper rotations.
double AngleBetween(const Mat3& a, const Mat3& b)
{
  const Mat3 d = Multiply(Transpose(a), b);
  const double c = (d[0][0] + d[1][1] + d[2][2] - 1) / 2;
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180 / M_PI;
}

Mat3 RotationPart(vtkMatrix4x4* m)
{
  // The linear part divided by its uniform scale.
  const double s = std::cbrt(std::abs(m->Determinant()));
  Mat3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      r[i][j] = m->GetElement(i, j) / s;
  return r;
}
}

TEST(PoseAlignment, AsymmetricTubeComesBack)
{
  // Tapered, bent, twisted, elliptical: all three moments distinct, no symmetry.
  auto tube = MakeTube(2.0, 0.8, 0.3, 0.3, 0.4, 0.5);
  for (uint64_t seed : { 1, 2, 3 })
  {
    SCOPED_TRACE(seed);
    const Motion motion = RandomMotion(seed);
    const Result r = RoundTrip(tube, motion, false);
    EXPECT_EQ(r.Case, "distinct");
    EXPECT_EQ(r.Candidates, 4u);
    EXPECT_LT(r.Rms, 1e-9);
    EXPECT_LT(r.ScaleError, 1e-12);
    EXPECT_LT(r.SymmetricDifference, 0.01);
  }
}

TEST(PoseAlignment, TransformMapsMovingOntoFixedFrame)
{
  auto tube = MakeTube(2.0, 0.8, 0.3, 0.3, 0.4, 0.5);
  const Motion motion = RandomMotion(7);
  auto moved = Transformed(tube, motion.R, motion.Scale, motion.T);
  vtkNew<vtkShapeSimPoseAlignment> align;
  align->SetMovingData(moved);
  align->SetFixedData(tube);
  align->Update();
  ASSERT_EQ(align->GetErrorCode(), 0u);
  // The matrix undoes the motion: rotation R^T, scale 1/s.
  vtkMatrix4x4* m = align->GetMatrix();
  EXPECT_NEAR(align->GetScale(), 1.0 / motion.Scale, 1e-12);
  EXPECT_NEAR(std::cbrt(m->Determinant()), 1.0 / motion.Scale, 1e-12);
  EXPECT_LT(AngleBetween(RotationPart(m), Transpose(motion.R)), 1e-4); // acos resolution
  // And it is what the output points went through.
  double p[4] = { 0, 0, 0, 1 }, q[4];
  moved->GetPoint(5, p);
  m->MultiplyPoint(p, q);
  double o[3];
  align->GetOutput()->GetPoint(5, o);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(q[i], o[i], 1e-9);
}

TEST(PoseAlignment, MirrorNeedsAllowReflection)
{
  auto tube = MakeTube(2.0, 0.8, 0.3, 0.3, 0.4, 0.5);
  const Motion motion = RandomMotion(11, /*mirror=*/true);
  const Result without = RoundTrip(tube, motion, false);
  EXPECT_FALSE(without.Reflected);
  EXPECT_GT(without.Rms, 0.05); // a mirror image cannot be rotated back
  const Result with = RoundTrip(tube, motion, true);
  EXPECT_TRUE(with.Reflected);
  EXPECT_EQ(with.Candidates, 8u);
  EXPECT_LT(with.Rms, 1e-9);
}

TEST(PoseAlignment, NearSymmetryAxisSweep)
{
  // B: bent, tapered round tube (transverse moments differ by < 5%; the taper
  // and the bend leave it no symmetry but a mirror). A: the same tube
  // with a slightly wider cross-section in y, enough to swap the order of the
  // two transverse moments, so its canonical frame is turned by 90 degrees
  // about the long axis relative to B's; flips alone cannot find it.
  auto fixed = MakeTube(6.0, 0.5, 0.5, 0.6, 0.3);
  auto movingShape = MakeTube(6.0, 0.64, 0.5, 0.6, 0.3);
  vtkNew<vtkShapeSimCanonicalPose> poseA, poseB;
  poseA->SetInputData(movingShape);
  poseB->SetInputData(fixed);
  poseA->Update();
  poseB->Update();
  // Precondition of the test: the transverse axes really are swapped.
  auto axis = [](vtkShapeSimCanonicalPose* p, int k)
  {
    return std::array<double, 3>{ p->GetMatrix()->GetElement(k, 0),
      p->GetMatrix()->GetElement(k, 1),
      p->GetMatrix()->GetElement(k, 2) };
  };
  const auto a1 = axis(poseA, 1), b1 = axis(poseB, 1);
  const double n = std::sqrt(a1[0] * a1[0] + a1[1] * a1[1] + a1[2] * a1[2]) *
                   std::sqrt(b1[0] * b1[0] + b1[1] * b1[1] + b1[2] * b1[2]);
  ASSERT_LT(std::abs(a1[0] * b1[0] + a1[1] * b1[1] + a1[2] * b1[2]) / n, 0.1);

  const double step = 5.0;
  for (uint64_t seed : { 21, 22 })
  {
    SCOPED_TRACE(seed);
    const Motion motion = RandomMotion(seed);
    auto moved = Transformed(movingShape, motion.R, motion.Scale, motion.T);
    vtkNew<vtkShapeSimPoseAlignment> align;
    align->SetMovingData(moved);
    align->SetFixedData(fixed);
    align->SetSweepStep(step);
    align->SetSymmetryTolerance(0.05);
    align->Update();
    ASSERT_EQ(align->GetErrorCode(), 0u);
    EXPECT_EQ(align->GetCaseName(), "cylindrical");
    EXPECT_GE(align->GetCandidates().size(), 2u * 360 / 5);
    // The true answer undoes the motion (the shapes share their frame).
    const double error = AngleBetween(RotationPart(align->GetMatrix()), Transpose(motion.R));
    std::cout << "[ sweep    ] angular error " << error << " degrees, step " << step
              << ", candidates " << align->GetCandidates().size() << std::endl;
    EXPECT_LE(error, step);
  }
}

TEST(PoseAlignment, SphereLikeGivesResultAndWarning)
{
  vtkNew<vtkSphereSource> sphere;
  sphere->SetThetaResolution(24);
  sphere->SetPhiResolution(16);
  sphere->Update();
  auto ellipsoid = Transformed(sphere->GetOutput(), Identity3(), 1.0, { 0, 0, 0 });
  // Slightly unequal axes (1, 1.01, 1.02): every moment within tolerance.
  for (vtkIdType i = 0; i < ellipsoid->GetNumberOfPoints(); ++i)
  {
    double p[3];
    ellipsoid->GetPoint(i, p);
    p[1] *= 1.01;
    p[2] *= 1.02;
    ellipsoid->GetPoints()->SetPoint(i, p);
  }
  const Motion motion = RandomMotion(31);
  auto moved = Transformed(ellipsoid, motion.R, motion.Scale, motion.T);
  vtkNew<vtkShapeSimPoseAlignment> align;
  vtkNew<vtkShapeSimErrorObserver> observer;
  observer->ObserveErrorsOf(align);
  align->SetMovingData(moved);
  align->SetFixedData(ellipsoid);
  align->SetSphericalSamples(64);
  align->SetResolution(32);
  align->Update();
  ASSERT_EQ(align->GetErrorCode(), 0u);
  EXPECT_EQ(align->GetCaseName(), "spherical");
  EXPECT_FALSE(align->GetWarnings().empty());
  EXPECT_FALSE(observer->GetWarnings().empty());
  EXPECT_EQ(align->GetOutput()->GetNumberOfPoints(), ellipsoid->GetNumberOfPoints());
  // 24 axis permutations + 64 samples, each with the 4 flips, less duplicates.
  EXPECT_GT(align->GetCandidates().size(), 64u * 4);
  // Whatever pose it picked, the solids nearly coincide.
  EXPECT_LT(align->GetSymmetricDifference(), 0.1);
}

TEST(PoseAlignment, BoxFlipsAreAmbiguous)
{
  // A box is symmetric under every flip: a result plus a warning.
  auto box = MakeBox(1, 2, 3);
  auto moved = Transformed(box, Rotation({ 1, 2, 3 }, 1.0), 1.5, { 10, 0, 0 });
  vtkNew<vtkShapeSimPoseAlignment> align;
  align->SetMovingData(moved);
  align->SetFixedData(box);
  align->Update();
  ASSERT_EQ(align->GetErrorCode(), 0u);
  EXPECT_EQ(align->GetCaseName(), "distinct");
  EXPECT_FALSE(align->GetWarnings().empty());
  EXPECT_LT(VertexRms(align->GetOutput(), box), 2.0); // some symmetric pose
  double bounds[6];
  align->GetOutput()->GetBounds(bounds);
  EXPECT_NEAR(bounds[1] - bounds[0], 1.0, 1e-9);
  EXPECT_NEAR(bounds[5] - bounds[4], 3.0, 1e-9);
}

TEST(PoseAlignment, RejectsInsideOutInput)
{
  auto tube = MakeTube(2.0, 0.8, 0.3, 0.3, 0.4, 0.5);
  vtkNew<vtkReverseSense> reverse;
  reverse->SetInputData(tube);
  reverse->ReverseCellsOn();
  reverse->Update();
  vtkNew<vtkShapeSimPoseAlignment> align;
  vtkNew<vtkShapeSimErrorObserver> observer;
  observer->ObserveErrorsOf(align);
  align->SetMovingData(reverse->GetOutput());
  align->SetFixedData(tube);
  align->Update();
  EXPECT_EQ(align->GetErrorCode(), vtkShapeSimErrorCode::BadInput);
  // Which input failed is structural (the port), not part of the message.
  EXPECT_EQ(align->GetFailedInputPort(), 0);
  EXPECT_NE(observer->GetFirstError().find("no canonical pose"), std::string::npos)
    << observer->GetFirstError();
}

TEST(PoseAlignment, OneBoneOfEveryClassComesBack)
{
  if (!HaveBones())
    GTEST_SKIP() << "no shared bone data";
  // The smallest file of every class keeps this quick; the Data-labelled
  // test runs every bone.
  std::map<std::string, BoneEntry> chosen;
  std::map<std::string, uintmax_t> sizes;
  for (const auto& e : ReadBoneLabels())
  {
    std::ifstream f(BonesDir() + "/" + e.File, std::ios::binary | std::ios::ate);
    const auto size = static_cast<uintmax_t>(f.tellg());
    if (!chosen.count(e.Class) || size < sizes[e.Class])
    {
      chosen[e.Class] = e;
      sizes[e.Class] = size;
    }
  }
  uint64_t seed = 100;
  for (const auto& [cls, e] : chosen)
  {
    SCOPED_TRACE(e.File);
    auto bone = ReadBone(e.File);
    const Result r = RoundTrip(bone, RandomMotion(++seed), false);
    EXPECT_LT(r.Rms, r.Tolerance) << cls << " case " << r.Case;
    std::cout << "[ bone     ] " << e.File << " case " << r.Case << " candidates " << r.Candidates
              << " dV " << r.SymmetricDifference << " rms/cbrt(V) " << r.Rms / (r.Tolerance / 0.005)
              << std::endl;
    if (cls == "femur")
    {
      const Result m = RoundTrip(bone, RandomMotion(++seed, true), true);
      EXPECT_TRUE(m.Reflected);
      EXPECT_LT(m.Rms, m.Tolerance) << "mirrored " << cls;
    }
  }
}

TEST(PoseAlignment, DecimatedCopyComesBack)
{
  // A is not an exact copy: the moved bone decimated to half its triangles,
  // so its canonical frame differs slightly from B's and the flips (and, for
  // the femur, the sweep) must be resolved by dV alone. The transform found
  // is checked on the full moved bone.
  if (!HaveBones())
    GTEST_SKIP() << "no shared bone data";
  uint64_t seed = 500;
  for (const std::string file :
    { "TLEM2_MRI/femur_r.ply", "TLEM2_MRI/calcn_l.ply", "TLEM2_MRI/patella_l.ply" })
  {
    SCOPED_TRACE(file);
    auto bone = ReadBone(file);
    const Motion motion = RandomMotion(++seed);
    auto moved = Transformed(bone, motion.R, motion.Scale, motion.T);
    // Topology-preserving, so every component (also tiny debris) survives:
    // the moments of a shape that lost a far piece are those of another shape.
    vtkNew<vtkDecimatePro> decimate;
    decimate->SetInputData(moved);
    decimate->SetTargetReduction(0.5);
    decimate->PreserveTopologyOn();
    decimate->Update();
    vtkNew<vtkShapeSimPoseAlignment> align;
    align->SetMovingConnection(decimate->GetOutputPort());
    align->SetFixedData(bone);
    align->Update();
    ASSERT_EQ(align->GetErrorCode(), 0u);
    vtkNew<vtkShapeSimMassProperties> mass;
    mass->SetInputData(bone);
    mass->Update();
    double sum = 0;
    for (vtkIdType i = 0; i < moved->GetNumberOfPoints(); ++i)
    {
      double p[4] = { 0, 0, 0, 1 }, q[4], o[3];
      moved->GetPoint(i, p);
      align->GetMatrix()->MultiplyPoint(p, q);
      bone->GetPoint(i, o);
      sum += (q[0] - o[0]) * (q[0] - o[0]) + (q[1] - o[1]) * (q[1] - o[1]) +
             (q[2] - o[2]) * (q[2] - o[2]);
    }
    const double rms = std::sqrt(sum / moved->GetNumberOfPoints()) / std::cbrt(mass->GetVolume());
    std::cout << "[ decimated] " << file << " case " << align->GetCaseName() << " dV "
              << align->GetSymmetricDifference() << " rms/cbrt(V) " << rms << std::endl;
    // The decimated copy's own principal axes differ slightly (measured up to
    // 0.4% of cbrt(V) here); a wrong flip or sweep angle costs >= 10%.
    EXPECT_LT(rms, 0.02);
  }
}
