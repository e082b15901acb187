// Mass properties and canonical pose against exact references.
#include "GeometryTestShapes.h"

#include "vtkShapeSimCanonicalPose.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimMassProperties.h"

#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkMassProperties.h"
#include "vtkMatrix4x4.h"
#include "vtkTriangleFilter.h"

#include <gtest/gtest.h>

using namespace geometrytest;

namespace
{
constexpr double kRel = 1e-9;

void ExpectRelNear(double actual, double expected, double scale, const char* what)
{
  EXPECT_LE(std::abs(actual - expected), kRel * scale)
    << what << ": " << actual << " vs " << expected;
}

vtkSmartPointer<vtkShapeSimMassProperties> Compute(vtkPolyData* mesh)
{
  auto mass = vtkSmartPointer<vtkShapeSimMassProperties>::New();
  mass->SetInputData(mesh);
  mass->Update();
  return mass;
}

// Inertia of the box [0,a]x[0,b]x[0,c] about its centre, rotated by R.
Mat3 BoxInertia(double a, double b, double c, const Mat3& R)
{
  const double v = a * b * c;
  Mat3 d{};
  d[0][0] = v * (b * b + c * c) / 12;
  d[1][1] = v * (a * a + c * c) / 12;
  d[2][2] = v * (a * a + b * b) / 12;
  return Multiply(Multiply(R, d), Transpose(R));
}

void CheckBox(double a, double b, double c, const Mat3& R, const std::array<double, 3>& t)
{
  auto mesh = MakeBox(a, b, c, R, t);
  auto mass = Compute(mesh);
  ASSERT_EQ(mass->GetErrorCode(), 0u);
  const double v = a * b * c;
  ExpectRelNear(mass->GetVolume(), v, v, "volume");
  ExpectRelNear(mass->GetArea(), 2 * (a * b + b * c + a * c), 2 * (a * b + b * c + a * c), "area");
  // Centroid: the digits that matter are those relative to the box's size,
  // however far the box is from the origin.
  const double size = std::max({ a, b, c });
  for (int i = 0; i < 3; ++i)
  {
    const double expected = t[i] + R[i][0] * a / 2 + R[i][1] * b / 2 + R[i][2] * c / 2;
    ExpectRelNear(mass->GetCentroid()[i], expected, size, "centroid");
  }
  const Mat3 inertia = BoxInertia(a, b, c, R);
  const double scale = inertia[0][0] + inertia[1][1] + inertia[2][2];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      ExpectRelNear(mass->GetInertiaTensor()[3 * i + j], inertia[i][j], scale, "inertia");
  // Principal moments: the sorted analytic diagonal.
  std::array<double, 3> moments = {
    v * (b * b + c * c) / 12, v * (a * a + c * c) / 12, v * (a * a + b * b) / 12
  };
  std::sort(moments.begin(), moments.end());
  for (int k = 0; k < 3; ++k)
    ExpectRelNear(mass->GetPrincipalMoments()[k], moments[k], moments[k], "principal moment");
}
}

TEST(MassProperties, AxisAlignedBox)
{
  CheckBox(1.0, 2.0, 3.0, Identity3(), { 0, 0, 0 });
  CheckBox(0.25, 7.5, 1.5, Identity3(), { -3, 2, 11 });
}

TEST(MassProperties, RotatedBox)
{
  CheckBox(1.0, 2.0, 3.0, Rotation({ 1, 2, 3 }, 0.7), { 0.5, -0.25, 2 });
  CheckBox(3.0, 1.0, 0.5, Rotation({ -2, 1, 0.3 }, 2.1), { 0, 0, 0 });
}

TEST(MassProperties, FarFromOriginKeepsDigits)
{
  const Mat3 R = Rotation({ 0.3, -1, 0.2 }, 1.1);
  for (double offset : { 1e3, 1e4, 1e5, 1e6 })
  {
    SCOPED_TRACE(offset);
    CheckBox(1.0, 2.0, 3.0, R, { offset, -0.5 * offset, 0.75 * offset });
  }
}

TEST(MassProperties, PrincipalAxesOfRotatedBox)
{
  // Box extents 3 > 2 > 1: the smallest moment belongs to the longest edge.
  const Mat3 R = Rotation({ 1, 1, 0 }, 0.4);
  auto mass = Compute(MakeBox(3.0, 2.0, 1.0, R, { 5, 6, 7 }));
  ASSERT_EQ(mass->GetErrorCode(), 0u);
  double axes[9];
  mass->GetPrincipalAxes(axes);
  for (int k = 0; k < 3; ++k)
  {
    // Axis k is +-(column k of R).
    double dot = 0;
    for (int i = 0; i < 3; ++i)
      dot += axes[3 * k + i] * R[i][k];
    EXPECT_NEAR(std::abs(dot), 1.0, 1e-12) << "axis " << k;
  }
  // Right-handed: axis0 x axis1 = axis2.
  const double cross[3] = { axes[1] * axes[5] - axes[2] * axes[4],
    axes[2] * axes[3] - axes[0] * axes[5],
    axes[0] * axes[4] - axes[1] * axes[3] };
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(cross[i], axes[6 + i], 1e-12);
}

TEST(MassProperties, TononTetrahedron)
{
  // F. Tonon, "Explicit exact formulas for the 3-D tetrahedron inertia tensor
  // in terms of its vertex coordinates", J. Math. Stat. 1(1):8-11, 2004,
  // worked example.
  const std::vector<std::array<double, 3>> v = { { 8.33220, -11.86875, 0.93355 },
    { 0.75523, 5.00000, 16.37072 },
    { 52.61236, 5.00000, -5.38580 },
    { 2.00000, 5.00000, 3.00000 } };
  // Faces oriented outward: each face's normal points away from the fourth vertex.
  std::vector<std::array<vtkIdType, 3>> faces;
  for (const auto& f : std::vector<std::array<vtkIdType, 4>>{
         { 0, 1, 2, 3 }, { 0, 1, 3, 2 }, { 0, 2, 3, 1 }, { 1, 2, 3, 0 } })
  {
    double e1[3], e2[3], e3[3];
    for (int i = 0; i < 3; ++i)
    {
      e1[i] = v[f[1]][i] - v[f[0]][i];
      e2[i] = v[f[2]][i] - v[f[0]][i];
      e3[i] = v[f[3]][i] - v[f[0]][i];
    }
    const double det = e3[0] * (e1[1] * e2[2] - e1[2] * e2[1]) -
                       e3[1] * (e1[0] * e2[2] - e1[2] * e2[0]) +
                       e3[2] * (e1[0] * e2[1] - e1[1] * e2[0]);
    faces.push_back(det < 0 ? std::array<vtkIdType, 3>{ f[0], f[1], f[2] }
                            : std::array<vtkIdType, 3>{ f[0], f[2], f[1] });
  }
  auto mass = Compute(MakeMesh(v, faces));
  ASSERT_EQ(mass->GetErrorCode(), 0u);

  // (1) Published figures, given to 5 decimals. The paper's eq. 9e/9f give
  // b' = int xz and c' = int xy (its matrix E_Q swaps their places). They
  // were computed from vertex coordinates before these were rounded to the 5
  // printed decimals, so they match the printed vertices to ~1.7e-8 relative
  // (and the centroid's x is truncated, 2.7e-5 off); (2) below is the 1e-9
  // reference.
  const double published[6] = {
    43520.33257, 194711.28938, 191168.76173, 4417.66150, -46343.16662, 11996.20119
  };
  const double* I = mass->GetInertiaTensor();
  EXPECT_NEAR(mass->GetCentroid()[0], 15.92492, 3e-5);
  EXPECT_NEAR(mass->GetCentroid()[1], 0.78281, 1e-5);
  EXPECT_NEAR(mass->GetCentroid()[2], 3.72962, 1e-5);
  const double published_rel = 2e-8;
  EXPECT_NEAR(I[0], published[0], published_rel * published[0]);
  EXPECT_NEAR(I[4], published[1], published_rel * published[1]);
  EXPECT_NEAR(I[8], published[2], published_rel * published[2]);
  EXPECT_NEAR(-I[5], published[3], published_rel * std::abs(published[3])); // a' = int yz
  EXPECT_NEAR(-I[2], published[4], published_rel * std::abs(published[4])); // b' = int xz
  EXPECT_NEAR(-I[1], published[5], published_rel * std::abs(published[5])); // c' = int xy

  // (2) Full precision: Tonon's closed forms (eq. 9), evaluated here directly
  // on the vertices relative to the centroid, to 1e-9 relative.
  double c[3] = { 0, 0, 0 };
  for (const auto& p : v)
    for (int i = 0; i < 3; ++i)
      c[i] += p[i] / 4;
  double x[4], y[4], z[4];
  for (int k = 0; k < 4; ++k)
  {
    x[k] = v[k][0] - c[0];
    y[k] = v[k][1] - c[1];
    z[k] = v[k][2] - c[2];
  }
  const double detJ =
    std::abs((x[1] - x[0]) * ((y[2] - y[0]) * (z[3] - z[0]) - (z[2] - z[0]) * (y[3] - y[0])) -
             (y[1] - y[0]) * ((x[2] - x[0]) * (z[3] - z[0]) - (z[2] - z[0]) * (x[3] - x[0])) +
             (z[1] - z[0]) * ((x[2] - x[0]) * (y[3] - y[0]) - (y[2] - y[0]) * (x[3] - x[0])));
  auto square = [](const double* u)
  {
    double s = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = i; j < 4; ++j)
        s += u[i] * u[j];
    return s;
  };
  auto product = [](const double* u, const double* w)
  {
    double s = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        s += (i == j ? 2 : 1) * u[i] * w[j];
    return s;
  };
  const double a = detJ * (square(y) + square(z)) / 60;
  const double b = detJ * (square(x) + square(z)) / 60;
  const double cc = detJ * (square(x) + square(y)) / 60;
  const double ap = detJ * product(y, z) / 120;
  const double bp = detJ * product(x, z) / 120;
  const double cp = detJ * product(x, y) / 120;
  const double scale = a + b + cc;
  ExpectRelNear(mass->GetVolume(), detJ / 6, detJ / 6, "volume");
  for (int i = 0; i < 3; ++i)
    ExpectRelNear(mass->GetCentroid()[i], c[i], 50.0, "centroid");
  ExpectRelNear(I[0], a, scale, "a");
  ExpectRelNear(I[4], b, scale, "b");
  ExpectRelNear(I[8], cc, scale, "c");
  ExpectRelNear(-I[5], ap, scale, "a'");
  ExpectRelNear(-I[2], bp, scale, "b'");
  ExpectRelNear(-I[1], cp, scale, "c'");
}

TEST(MassProperties, FieldDataMatchesGetters)
{
  auto mass = Compute(MakeBox(1, 2, 3, Rotation({ 1, 0, 1 }, 0.3), { 1, 2, 3 }));
  vtkFieldData* fd = mass->GetOutput()->GetFieldData();
  auto* volume = vtkDoubleArray::SafeDownCast(fd->GetArray("Volume"));
  auto* inertia = vtkDoubleArray::SafeDownCast(fd->GetArray("InertiaTensor"));
  auto* axes = vtkDoubleArray::SafeDownCast(fd->GetArray("PrincipalAxes"));
  ASSERT_TRUE(volume && inertia && axes && fd->GetArray("Centroid") &&
              fd->GetArray("PrincipalMoments") && fd->GetArray("Area"));
  EXPECT_DOUBLE_EQ(volume->GetValue(0), mass->GetVolume());
  EXPECT_EQ(inertia->GetNumberOfComponents(), 9);
  for (int i = 0; i < 9; ++i)
    EXPECT_DOUBLE_EQ(inertia->GetComponent(0, i), mass->GetInertiaTensor()[i]);
  // Passthrough: same geometry as the input.
  EXPECT_EQ(mass->GetOutput()->GetNumberOfPolys(), 12);
}

TEST(MassProperties, RejectsEmptyAndInsideOut)
{
  vtkNew<vtkShapeSimErrorObserver> errors;
  {
    vtkNew<vtkPolyData> empty;
    vtkNew<vtkShapeSimMassProperties> mass;
    errors->ObserveErrorsOf(mass);
    mass->SetInputData(empty);
    mass->Update();
    EXPECT_EQ(mass->GetErrorCode(), vtkShapeSimErrorCode::BadInput);
    EXPECT_EQ(mass->GetVolume(), 0.0);
  }
  {
    // Inside-out box: negative volume.
    auto box = MakeBox(1, 2, 3);
    vtkNew<vtkReverseSense> reverse;
    reverse->SetInputData(box);
    reverse->ReverseCellsOn();
    reverse->Update();
    vtkNew<vtkShapeSimMassProperties> mass;
    errors->Clear();
    errors->ObserveErrorsOf(mass);
    mass->SetInputConnection(reverse->GetOutputPort());
    mass->Update();
    EXPECT_EQ(mass->GetErrorCode(), vtkShapeSimErrorCode::BadInput);
    EXPECT_NE(errors->GetFirstError().find("positive volume"), std::string::npos)
      << errors->GetFirstError();
  }
}

TEST(MassProperties, VolumeAgreesWithVtkMassPropertiesOnBones)
{
  if (!HaveBones())
    GTEST_SKIP() << "no shared bone data";
  // A few bones here (one per subject); the Data-labelled test does them all.
  int checked = 0;
  for (const std::string file :
    { "TLEM2_MRI/femur_r.ply", "MC22/patella_r.ply", "LHDL_CT/talus_r.ply", "JIA_MRI/toes_l.ply" })
  {
    SCOPED_TRACE(file);
    auto bone = ReadBone(file);
    auto mass = Compute(bone);
    ASSERT_EQ(mass->GetErrorCode(), 0u);
    vtkNew<vtkTriangleFilter> triangles;
    triangles->SetInputData(bone);
    vtkNew<vtkMassProperties> reference;
    reference->SetInputConnection(triangles->GetOutputPort());
    reference->Update();
    EXPECT_NEAR(mass->GetVolume(), reference->GetVolume(), 1e-9 * reference->GetVolume());
    EXPECT_NEAR(mass->GetArea(), reference->GetSurfaceArea(), 1e-9 * reference->GetSurfaceArea());
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

TEST(CanonicalPose, BoxIsDiagonalSortedRightHandedUnitVolume)
{
  const Mat3 R = Rotation({ 0.2, 1, -0.4 }, 2.5);
  auto box = MakeBox(1.0, 3.0, 2.0, R, { 1e4, -2e4, 3e4 });
  vtkNew<vtkShapeSimCanonicalPose> pose;
  pose->SetInputData(box);
  pose->Update();
  ASSERT_EQ(pose->GetErrorCode(), 0u);
  auto mass = Compute(pose->GetOutput());
  ASSERT_EQ(mass->GetErrorCode(), 0u);
  EXPECT_NEAR(mass->GetVolume(), 1.0, 1e-9);
  const double* I = mass->GetInertiaTensor();
  for (int i = 0; i < 3; ++i)
  {
    EXPECT_NEAR(mass->GetCentroid()[i], 0.0, 1e-9);
    for (int j = 0; j < 3; ++j)
    {
      if (i != j)
      {
        EXPECT_NEAR(I[3 * i + j], 0.0, 1e-9 * I[8]);
      }
    }
  }
  EXPECT_LT(I[0], I[4]);
  EXPECT_LT(I[4], I[8]);
  // The canonical diagonal is the input's principal moments / V^(5/3).
  double canonical[3];
  pose->GetCanonicalMoments(canonical);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(I[4 * k], canonical[k], 1e-9 * canonical[k]);
  // x carries the longest edge (3), z the shortest (1).
  double bounds[6];
  pose->GetOutput()->GetBounds(bounds);
  const double s = std::cbrt(1.0 / 6.0);
  EXPECT_NEAR(bounds[1] - bounds[0], 3 * s, 1e-9);
  EXPECT_NEAR(bounds[3] - bounds[2], 2 * s, 1e-9);
  EXPECT_NEAR(bounds[5] - bounds[4], 1 * s, 1e-9);
  // Proper (right-handed) similarity and its inverse.
  EXPECT_GT(pose->GetMatrix()->Determinant(), 0.0);
  EXPECT_NEAR(pose->GetMatrix()->Determinant(), 1.0 / 6.0, 1e-12);
  vtkNew<vtkMatrix4x4> product;
  vtkMatrix4x4::Multiply4x4(pose->GetMatrix(), pose->GetInverseMatrix(), product);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      EXPECT_NEAR(product->GetElement(i, j), i == j ? 1.0 : 0.0, 1e-9);
}

TEST(CanonicalPose, BoneMomentsDiagonalAndSorted)
{
  if (!HaveBones())
    GTEST_SKIP() << "no shared bone data";
  auto bone = ReadBone("TLEM2_MRI/femur_r.ply");
  vtkNew<vtkShapeSimCanonicalPose> pose;
  pose->SetInputData(bone);
  pose->Update();
  ASSERT_EQ(pose->GetErrorCode(), 0u);
  auto mass = Compute(pose->GetOutput());
  EXPECT_NEAR(mass->GetVolume(), 1.0, 1e-9);
  const double* I = mass->GetInertiaTensor();
  for (int i = 0; i < 3; ++i)
  {
    EXPECT_NEAR(mass->GetCentroid()[i], 0.0, 1e-9);
    for (int j = i + 1; j < 3; ++j)
      EXPECT_NEAR(I[3 * i + j], 0.0, 1e-9 * I[8]);
  }
  EXPECT_LE(I[0], I[4]);
  EXPECT_LE(I[4], I[8]);
  EXPECT_GT(pose->GetMatrix()->Determinant(), 0.0);
}

TEST(CanonicalPose, RejectsInsideOut)
{
  auto box = MakeBox(1, 2, 3);
  vtkNew<vtkReverseSense> reverse;
  reverse->SetInputData(box);
  reverse->ReverseCellsOn();
  vtkNew<vtkShapeSimCanonicalPose> pose;
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(pose);
  pose->SetInputConnection(reverse->GetOutputPort());
  pose->Update();
  EXPECT_EQ(pose->GetErrorCode(), vtkShapeSimErrorCode::BadInput);
  EXPECT_TRUE(errors->HasErrors());
}
