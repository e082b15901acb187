// Surfaces the validator cannot certify closed, with the winding-number
// fallback (what shapesim does unless --strict): each defect is reported with
// its repair, inside/outside comes from the winding number, and downstream
// (mass properties, exact distance field, comparison) agrees with the clean
// original. Hostile soups that enclose nothing are refused with a clear
// message.
#include "CorruptedMeshes.h"

#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimMassProperties.h"
#include "vtkShapeSimShapeComparison.h"
#include "vtkShapeSimSignedDistanceField.h"
#include "vtkShapeSimSurfaceLoader.h"
#include "vtkShapeSimSurfaceValidator.h"
#include "vtkShapeSimWindingNumber.h"

#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkSphereSource.h"
#include "vtkTriangleFilter.h"

#include <gtest/gtest.h>

#include <fstream>

#include <cmath>
#include <string>

using namespace shapesim_test;

namespace
{
struct Result
{
  vtkSmartPointer<vtkPolyData> Output;
  vtkShapeSimSurfaceReport Report;
  std::string Message;
};

Result Validate(const TriangleMesh& mesh, bool fallback = true, bool fill = true)
{
  vtkNew<vtkShapeSimSurfaceValidator> validator;
  validator->SetWindingNumberFallback(fallback);
  validator->SetFillLargeHoles(fill);
  validator->SetInputData(ToPolyData(mesh));
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(validator);
  validator->Update();
  Result r;
  r.Report = validator->GetReport();
  r.Message = errors->GetFirstError();
  if (validator->GetErrorCode() == 0)
  {
    r.Output = vtkSmartPointer<vtkPolyData>::New();
    r.Output->DeepCopy(validator->GetOutput());
  }
  return r;
}

// A defect of this kind whose action names `repair`.
bool HasDefect(const vtkShapeSimSurfaceReport& report,
  const std::string& kind,
  const std::string& repair = "winding number")
{
  for (const auto& d : report.Defects)
  {
    if (d.Kind == kind)
    {
      return d.Action.find(repair) != std::string::npos;
    }
  }
  return false;
}

TriangleMesh UnitSphere(double radius = 1.0, double x = 0.0)
{
  vtkNew<vtkSphereSource> sphere;
  sphere->SetRadius(radius);
  sphere->SetCenter(x, 0, 0);
  sphere->SetThetaResolution(48);
  sphere->SetPhiResolution(48);
  vtkNew<vtkTriangleFilter> triangles;
  triangles->SetInputConnection(sphere->GetOutputPort());
  triangles->Update();
  return FromPolyData(triangles->GetOutput());
}

double ClosedVolume(const TriangleMesh& mesh)
{
  vtkNew<vtkShapeSimMassProperties> mass;
  mass->SetInputData(ToPolyData(mesh));
  mass->Update();
  return mass->GetVolume();
}

TriangleMesh Append(TriangleMesh a, const TriangleMesh& b)
{
  const vtkIdType base = static_cast<vtkIdType>(a.Points.size());
  a.Points.insert(a.Points.end(), b.Points.begin(), b.Points.end());
  for (auto t : b.Triangles)
  {
    a.Triangles.push_back({ t[0] + base, t[1] + base, t[2] + base });
  }
  return a;
}

// A band with a half twist (radius r, half width w) at height z.
TriangleMesh Moebius(double r, double w)
{
  TriangleMesh band;
  const int n = 48;
  for (int i = 0; i < n; ++i)
  {
    const double a = 2.0 * M_PI * i / n;
    for (int s : { -1, 1 })
    {
      const double h = w * s;
      band.Points.push_back({ (r + h * std::cos(a / 2)) * std::cos(a),
        (r + h * std::cos(a / 2)) * std::sin(a),
        h * std::sin(a / 2) });
    }
  }
  for (int i = 0; i < n; ++i)
  {
    const vtkIdType a0 = 2 * i, a1 = 2 * i + 1;
    const vtkIdType b0 = i + 1 < n ? 2 * (i + 1) : 1, b1 = i + 1 < n ? 2 * (i + 1) + 1 : 0;
    band.Triangles.push_back({ a0, b0, b1 });
    band.Triangles.push_back({ a0, b1, a1 });
  }
  return band;
}
}

TEST(ImperfectMeshes, BigHolesAreFilledWithAFairedPatch)
{
  const TriangleMesh sphere = UnitSphere();
  const double volume = ClosedVolume(sphere);
  for (double f : { 0.05, 0.1, 0.2 })
  {
    const auto r = Validate(PunchHoles(sphere, f));
    ASSERT_TRUE(r.Output) << f << ": " << r.Message;
    // Every hole closed by a patch that continues the sphere: certified
    // closed again, exact volume (a planar fill of a 20 % cap loses a tenth).
    EXPECT_FALSE(r.Report.InsideOutsideByWindingNumber) << f;
    EXPECT_FALSE(vtkShapeSimWindingNumber::IsFlagged(r.Output)) << f;
    EXPECT_TRUE(HasDefect(r.Report, "faired_holes", "faired patch")) << f;
    EXPECT_FALSE(HasDefect(r.Report, "open_holes")) << f;
    EXPECT_NEAR(r.Report.Volume / volume, 1.0, 0.005) << f;
    // --strict: refused as before.
    EXPECT_NE(
      Validate(PunchHoles(sphere, f), false).Message.find("open surface"), std::string::npos);
  }
}

TEST(ImperfectMeshes, BigHolesAreKeptWithWindingNumberWithoutFills)
{
  const TriangleMesh sphere = UnitSphere();
  const double volume = ClosedVolume(sphere);
  // The winding number spans a hole close to the plane of its rim: a 20 %
  // cap (a tenth of the ball's volume) is filled only in part.
  for (double f : { 0.05, 0.1, 0.2 })
  {
    const auto r = Validate(PunchHoles(sphere, f), true, false);
    ASSERT_TRUE(r.Output) << f << ": " << r.Message;
    EXPECT_TRUE(r.Report.InsideOutsideByWindingNumber) << f;
    EXPECT_TRUE(HasDefect(r.Report, "open_holes")) << f;
    EXPECT_FALSE(HasDefect(r.Report, "faired_holes", "")) << f;
    EXPECT_TRUE(vtkShapeSimWindingNumber::IsFlagged(r.Output)) << f;
    EXPECT_NEAR(r.Report.Volume / volume, 1.0, f <= 0.1 ? 0.01 : 0.05) << f;
  }
}

TEST(ImperfectMeshes, AHoleThatIsMostOfItsPieceStaysOpen)
{
  // A bowl (the lower 45 % of a sphere): its rim is not a hole in a solid,
  // the patch would be as large as the bowl. Left open, winding number.
  TriangleMesh sphere = UnitSphere();
  std::vector<char> drop(sphere.Triangles.size(), 0);
  for (size_t f = 0; f < sphere.Triangles.size(); ++f)
  {
    double z = 0.0;
    for (vtkIdType id : sphere.Triangles[f])
    {
      z += sphere.Points[id][2] / 3.0;
    }
    drop[f] = z > -0.1 ? 1 : 0;
  }
  const auto r = Validate(WithoutFaces(sphere, drop));
  ASSERT_TRUE(r.Output) << r.Message;
  EXPECT_TRUE(r.Report.InsideOutsideByWindingNumber);
  EXPECT_TRUE(HasDefect(r.Report, "open_holes", "cover most of the component"));
  EXPECT_FALSE(HasDefect(r.Report, "faired_holes", ""));
}

TEST(ImperfectMeshes, CleanSurfacesKeepTheExactPath)
{
  const TriangleMesh sphere = UnitSphere();
  // (Random deletions are in the bone suite: on this coarse sphere one missing
  // face is already a hole above 10 % of the diagonal.)
  for (const TriangleMesh& m : { sphere, Soup(sphere), FlipPatches(sphere, 0.05) })
  {
    const auto r = Validate(m);
    ASSERT_TRUE(r.Output) << r.Message;
    std::string defects;
    for (const auto& d : r.Report.Defects)
    {
      defects += d.Kind + ": " + d.Action + "\n";
    }
    EXPECT_FALSE(r.Report.InsideOutsideByWindingNumber) << defects;
    EXPECT_FALSE(vtkShapeSimWindingNumber::IsFlagged(r.Output));
  }
}

TEST(ImperfectMeshes, NonOrientablePatchInsideASphere)
{
  const TriangleMesh sphere = UnitSphere();
  const auto r = Validate(Append(sphere, Moebius(0.5, 0.3)));
  ASSERT_TRUE(r.Output) << r.Message;
  EXPECT_TRUE(HasDefect(r.Report, "non_orientable_edges"));
  EXPECT_TRUE(r.Report.InsideOutsideByWindingNumber);
  EXPECT_NEAR(r.Report.Volume / ClosedVolume(sphere), 1.0, 0.01);
}

TEST(ImperfectMeshes, OverlappingShellsCountTheirUnion)
{
  // Two unit spheres 0.2 apart, as soup: union volume 2 x 4/3 pi - lens
  // (pi/12 (4 + d)(2 - d)^2 for distance d).
  const auto r = Validate(Soup(Append(UnitSphere(1.0, -0.1), UnitSphere(1.0, 0.1))));
  ASSERT_TRUE(r.Output) << r.Message;
  EXPECT_TRUE(HasDefect(r.Report, "overlapping_shells"));
  // Watertight as read, the same two shells are certified closed and keep the
  // exact path: their volumes add up (as before).
  const auto closed = Validate(Append(UnitSphere(1.0, -0.1), UnitSphere(1.0, 0.1)));
  ASSERT_TRUE(closed.Output) << closed.Message;
  EXPECT_FALSE(closed.Report.InsideOutsideByWindingNumber);
  const double one = ClosedVolume(UnitSphere());
  const double exact = 2.0 * 4.0 / 3.0 * M_PI - M_PI / 12.0 * 4.2 * 1.8 * 1.8;
  EXPECT_NEAR(r.Report.Volume / (exact * one / (4.0 / 3.0 * M_PI)), 1.0, 0.01);
}

TEST(ImperfectMeshes, DuplicatedSheetInside)
{
  const TriangleMesh sphere = UnitSphere();
  const auto r = Validate(DuplicateSheet(sphere, 0.05, -0.01));
  ASSERT_TRUE(r.Output) << r.Message;
  EXPECT_TRUE(r.Report.InsideOutsideByWindingNumber);
  EXPECT_NEAR(r.Report.Volume / ClosedVolume(sphere), 1.0, 0.01);
}

TEST(ImperfectMeshes, HostileSoupsAreRefusedClearly)
{
  TriangleMesh triangle;
  triangle.Points = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 } };
  triangle.Triangles = { { 0, 1, 2 } };
  auto r = Validate(triangle);
  EXPECT_FALSE(r.Output);
  EXPECT_NE(r.Message.find("encloses nothing"), std::string::npos) << r.Message;

  TriangleMesh plane;
  plane.Points = { { 0, 0, 0 }, { 1, 0, 0 }, { 1, 1, 0 }, { 0, 1, 0 } };
  plane.Triangles = { { 0, 1, 2 }, { 0, 2, 3 } };
  r = Validate(plane);
  EXPECT_NE(r.Message.find("encloses nothing"), std::string::npos) << r.Message;

  // Two coincident sheets, as soup: same winding, and opposite windings.
  r = Validate(Append(Soup(plane), Soup(plane)));
  EXPECT_NE(r.Message.find("encloses nothing"), std::string::npos) << r.Message;
  TriangleMesh reversed = plane;
  for (auto& t : reversed.Triangles)
  {
    std::swap(t[1], t[2]);
  }
  r = Validate(Append(plane, reversed));
  EXPECT_FALSE(r.Output);
  EXPECT_NE(r.Message.find("no volume"), std::string::npos) << r.Message;
}

TEST(ImperfectMeshes, DownstreamUsesTheWindingNumber)
{
  const TriangleMesh sphere = UnitSphere();
  // Holes left open (no fills), so the winding number is what signs.
  const auto r = Validate(PunchHoles(sphere, 0.1), true, false);
  ASSERT_TRUE(r.Output) << r.Message;
  // Mass properties of {w > 1/2}.
  vtkNew<vtkShapeSimMassProperties> mass;
  mass->SetInputData(r.Output);
  mass->Update();
  EXPECT_NEAR(mass->GetVolume() / ClosedVolume(sphere), 1.0, 0.01);
  EXPECT_NEAR(mass->GetCentroid()[0], 0.0, 0.01);
  EXPECT_NEAR(mass->GetPrincipalMoments()[0] / (0.4 * ClosedVolume(sphere)), 1.0, 0.03);

  // The exact field's sign: inside where the unit ball is, away from the hole.
  vtkNew<vtkShapeSimSignedDistanceField> field;
  field->SetInputData(r.Output);
  field->SetResolution(32);
  vtkObject::GlobalWarningDisplayOff();
  field->Update();
  vtkObject::GlobalWarningDisplayOn();
  ASSERT_EQ(field->GetErrorCode(), 0u);
  vtkImageData* image = field->GetOutput();
  auto* values = vtkFloatArray::SafeDownCast(image->GetPointData()->GetArray("SignedDistance"));
  ASSERT_TRUE(values);
  int wrong = 0;
  for (vtkIdType i = 0; i < image->GetNumberOfPoints(); ++i)
  {
    double p[3];
    image->GetPoint(i, p);
    const double radius = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    if (std::abs(radius - 1.0) > 0.1)
    {
      wrong += (values->GetValue(i) < 0) != (radius < 1.0) ? 1 : 0;
    }
  }
  EXPECT_EQ(wrong, 0);
}

// The corruption suite's target (Documentation/imperfect-meshes.md): volume
// within 1 % with 10 % of the area in holes. Left open for the winding number
// (before the faired fills) this femur lost 2.3 % (NVE 0.26).
TEST(ImperfectMeshes, FairedFillsKeepAHoledFemursVolume)
{
  if (!std::ifstream(std::string(SHAPESIM_SHARED_DATA) + "/bones/MC22/femur_r.ply"))
  {
    GTEST_SKIP() << "shared data absent";
  }
  vtkNew<vtkShapeSimSurfaceLoader> loader;
  auto clean = loader->Load(std::string(SHAPESIM_SHARED_DATA) + "/bones/MC22/femur_r.ply");
  ASSERT_TRUE(clean) << "error code " << loader->GetErrorCode();
  const double volume = loader->GetReport().Volume;
  const TriangleMesh holed = PunchHoles(FromPolyData(clean), 0.10);
  const auto r = Validate(holed);
  ASSERT_TRUE(r.Output) << r.Message;
  EXPECT_TRUE(HasDefect(r.Report, "faired_holes", "faired patch"));
  EXPECT_FALSE(r.Report.InsideOutsideByWindingNumber);
  EXPECT_NEAR(r.Report.Volume / volume, 1.0, 0.01);
  vtkNew<vtkShapeSimShapeComparison> comparison;
  comparison->SetMovingData(r.Output);
  comparison->SetFixedData(clean);
  comparison->SetResolution(64);
  comparison->Update();
  EXPECT_LT(comparison->GetNormalizedVolumeError(), 0.1);

  const auto open = Validate(holed, true, false);
  ASSERT_TRUE(open.Output) << open.Message;
  EXPECT_TRUE(open.Report.InsideOutsideByWindingNumber);
  EXPECT_LT(open.Report.Volume / volume, 0.985); // what the fills repair
}

TEST(ImperfectMeshes, SmallCorruptionSuiteOnAPatella)
{
  if (!std::ifstream(std::string(SHAPESIM_SHARED_DATA) + "/bones/JIA_MRI/patella_r.ply"))
  {
    GTEST_SKIP() << "shared data absent";
  }
  vtkNew<vtkShapeSimSurfaceLoader> loader;
  auto clean = loader->Load(std::string(SHAPESIM_SHARED_DATA) + "/bones/JIA_MRI/patella_r.ply");
  ASSERT_TRUE(clean) << "error code " << loader->GetErrorCode();
  const double volume = loader->GetReport().Volume;
  const TriangleMesh mesh = FromPolyData(clean);
  for (const auto& [name, corrupted] : { std::make_pair("holes 10 %", PunchHoles(mesh, 0.10)),
         std::make_pair("overlapping copies", OverlappingCopies(mesh, 0.5)) })
  {
    const auto r = Validate(corrupted);
    ASSERT_TRUE(r.Output) << name << ": " << r.Message;
    // The holes are filled (closed again); the copies overlap (winding number).
    EXPECT_EQ(r.Report.InsideOutsideByWindingNumber, name[0] == 'o') << name;
    EXPECT_NEAR(r.Report.Volume / volume, 1.0, name[0] == 'o' ? 0.01 : 0.003) << name;
    vtkNew<vtkShapeSimShapeComparison> comparison;
    comparison->SetMovingData(r.Output);
    comparison->SetFixedData(clean);
    comparison->SetResolution(64);
    comparison->Update();
    EXPECT_LT(comparison->GetNormalizedVolumeError(), 1.0) << name;
  }
}
