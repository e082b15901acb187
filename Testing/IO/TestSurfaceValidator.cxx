// vtkShapeSimSurfaceValidator on surfaces with known defects.
#include "IOTestFiles.h"

#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimSurfaceValidator.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkCellData.h"
#include "vtkDoubleArray.h"
#include "vtkExecutive.h"
#include "vtkFieldData.h"
#include "vtkIntArray.h"
#include "vtkMassProperties.h"
#include "vtkNew.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSphereSource.h"
#include "vtkStringArray.h"

#include <gtest/gtest.h>

#include <algorithm>

using namespace iotest;

namespace
{
using Triangle = std::array<vtkIdType, 3>;

struct Mesh
{
  std::vector<std::array<double, 3>> Points;
  std::vector<Triangle> Triangles;

  void AddCube(double x, double y, double z, double size, bool reversed = false)
  {
    const vtkIdType base = static_cast<vtkIdType>(this->Points.size());
    for (const auto& p : CubePoints())
    {
      this->Points.push_back({ x + size * p[0], y + size * p[1], z + size * p[2] });
    }
    for (const auto& t : CubeTriangles())
    {
      if (reversed)
      {
        this->Triangles.push_back({ base + t[0], base + t[2], base + t[1] });
      }
      else
      {
        this->Triangles.push_back({ base + t[0], base + t[1], base + t[2] });
      }
    }
  }

  vtkSmartPointer<vtkPolyData> PolyData() const
  {
    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    for (const auto& p : this->Points)
    {
      points->InsertNextPoint(p.data());
    }
    vtkNew<vtkCellArray> polys;
    for (const auto& t : this->Triangles)
    {
      polys->InsertNextCell({ t[0], t[1], t[2] });
    }
    auto mesh = vtkSmartPointer<vtkPolyData>::New();
    mesh->SetPoints(points);
    mesh->SetPolys(polys);
    return mesh;
  }
};

struct Result
{
  vtkSmartPointer<vtkPolyData> Output;
  vtkShapeSimSurfaceReport Report;
  unsigned long ErrorCode;
  std::string Message;
};

Result Validate(vtkPolyData* input)
{
  vtkNew<vtkShapeSimSurfaceValidator> validator;
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(validator);
  validator->SetInputData(input);
  validator->Update();
  auto output = vtkSmartPointer<vtkPolyData>::New();
  output->DeepCopy(validator->GetOutput());
  // One VTK error exactly when there is an error code.
  EXPECT_EQ(errors->GetErrors().size(), validator->GetErrorCode() != 0 ? 1u : 0u);
  return { output, validator->GetReport(), validator->GetErrorCode(), errors->GetFirstError() };
}

const vtkShapeSimSurfaceReport::Defect* FindDefect(const vtkShapeSimSurfaceReport& report,
  const std::string& kind)
{
  for (const auto& d : report.Defects)
  {
    if (d.Kind == kind)
    {
      return &d;
    }
  }
  return nullptr;
}

double MassVolume(vtkPolyData* mesh)
{
  vtkNew<vtkMassProperties> mass;
  mass->SetInputData(mesh);
  mass->Update();
  return mass->GetVolume();
}
}

TEST(SurfaceValidator, ClosedCubeIsWatertight)
{
  Mesh cube;
  cube.AddCube(0, 0, 0, 1);
  const auto r = Validate(cube.PolyData());
  ASSERT_EQ(r.ErrorCode, 0u) << r.Message;
  EXPECT_TRUE(r.Report.Watertight);
  EXPECT_FALSE(r.Report.Reoriented);
  EXPECT_TRUE(r.Report.Defects.empty());
  EXPECT_NEAR(r.Report.Volume, 1.0, 1e-14);
  EXPECT_NEAR(r.Report.Area, 6.0, 1e-14);
  ASSERT_EQ(r.Report.Components.size(), 1u);
  EXPECT_EQ(r.Report.Components[0].Faces, 12);
  EXPECT_EQ(r.Output->GetNumberOfPolys(), 12);
  // The report is also in the output's field data.
  auto* volume = vtkDoubleArray::SafeDownCast(r.Output->GetFieldData()->GetArray("Volume"));
  ASSERT_NE(volume, nullptr);
  EXPECT_EQ(volume->GetValue(0), r.Report.Volume);
  auto* watertight = vtkIntArray::SafeDownCast(r.Output->GetFieldData()->GetArray("Watertight"));
  ASSERT_NE(watertight, nullptr);
  EXPECT_EQ(watertight->GetValue(0), 1);
  EXPECT_NE(r.Output->GetCellData()->GetArray("ComponentId"), nullptr);
}

TEST(SurfaceValidator, ReversedCubeIsReoriented)
{
  Mesh cube;
  cube.AddCube(0, 0, 0, 1, true);
  const auto r = Validate(cube.PolyData());
  ASSERT_EQ(r.ErrorCode, 0u) << r.Message;
  EXPECT_TRUE(r.Report.Watertight); // consistently wound, only inside out
  EXPECT_TRUE(r.Report.Reoriented);
  EXPECT_NEAR(r.Report.Volume, 1.0, 1e-14);
  const auto* defect = FindDefect(r.Report, "inverted_components");
  ASSERT_NE(defect, nullptr);
  EXPECT_EQ(defect->Count, 1);
  EXPECT_NE(defect->Action.find("reversed"), std::string::npos);
  EXPECT_NEAR(MassVolume(r.Output), 1.0, 1e-12);
}

TEST(SurfaceValidator, OneFlippedFaceIsFixed)
{
  Mesh cube;
  cube.AddCube(0, 0, 0, 1);
  std::swap(cube.Triangles[4][1], cube.Triangles[4][2]);
  // The divergence-theorem volume of the broken input depends on the origin:
  // the quick test from the data README.
  const auto r = Validate(cube.PolyData());
  ASSERT_EQ(r.ErrorCode, 0u) << r.Message;
  EXPECT_FALSE(r.Report.Watertight);
  EXPECT_TRUE(r.Report.Reoriented);
  const auto* defect = FindDefect(r.Report, "inconsistent_orientation");
  ASSERT_NE(defect, nullptr);
  EXPECT_EQ(defect->Count, 1);
  EXPECT_NEAR(r.Report.Volume, 1.0, 1e-14);
  EXPECT_NEAR(r.Report.Area, 6.0, 1e-14);
}

TEST(SurfaceValidator, PatchWoundTheWrongWayOnTranslatedCube)
{
  // A whole patch (two faces) flipped, far from the origin.
  Mesh cube;
  cube.AddCube(1000, 1000, 1000, 1);
  std::swap(cube.Triangles[0][1], cube.Triangles[0][2]);
  std::swap(cube.Triangles[1][1], cube.Triangles[1][2]);
  const auto r = Validate(cube.PolyData());
  ASSERT_EQ(r.ErrorCode, 0u) << r.Message;
  ASSERT_NE(FindDefect(r.Report, "inconsistent_orientation"), nullptr);
  EXPECT_EQ(FindDefect(r.Report, "inconsistent_orientation")->Count, 2);
  EXPECT_NEAR(r.Report.Volume, 1.0, 1e-9);
}

TEST(SurfaceValidator, CubeWithAMissingFaceIsRefused)
{
  // A whole side missing: the hole is as large as the cube; no fill would be
  // an unambiguous repair.
  Mesh cube;
  cube.AddCube(0, 0, 0, 1);
  cube.Triangles.erase(cube.Triangles.begin(), cube.Triangles.begin() + 2);
  const auto r = Validate(cube.PolyData());
  EXPECT_EQ(r.ErrorCode, vtkShapeSimErrorCode::BadInput);
  EXPECT_NE(r.Message.find("open surface"), std::string::npos) << r.Message;
  EXPECT_EQ(r.Output->GetNumberOfPolys(), 0);
  ASSERT_NE(FindDefect(r.Report, "boundary_edges"), nullptr);
  EXPECT_EQ(FindDefect(r.Report, "boundary_edges")->Count, 4);
}

TEST(SurfaceValidator, SmallHolesAreFilled)
{
  vtkNew<vtkSphereSource> sphere;
  sphere->SetThetaResolution(64);
  sphere->SetPhiResolution(64);
  sphere->SetRadius(10.0);
  sphere->Update();
  const auto whole = Validate(sphere->GetOutput());
  ASSERT_EQ(whole.ErrorCode, 0u) << whole.Message;

  // One triangle missing (filled by one triangle: same volume), and a quad
  // (two neighbouring triangles) missing elsewhere (filled by a fan).
  vtkNew<vtkPolyData> holed;
  holed->SetPoints(sphere->GetOutput()->GetPoints());
  vtkNew<vtkCellArray> polys;
  vtkIdType cell = 0;
  const vtkIdType skipped[] = { 500, 1500, 1501 };
  auto it = vtk::TakeSmartPointer(sphere->GetOutput()->GetPolys()->NewIterator());
  for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell(), ++cell)
  {
    if (std::find(std::begin(skipped), std::end(skipped), cell) == std::end(skipped))
    {
      vtkIdType size;
      const vtkIdType* ids;
      it->GetCurrentCell(size, ids);
      polys->InsertNextCell(size, ids);
    }
  }
  holed->SetPolys(polys);
  const auto r = Validate(holed);
  ASSERT_EQ(r.ErrorCode, 0u) << r.Message;
  EXPECT_FALSE(r.Report.Watertight);
  const auto* holes = FindDefect(r.Report, "holes");
  ASSERT_NE(holes, nullptr);
  EXPECT_EQ(holes->Count, 2);
  EXPECT_NE(holes->Action.find("filled"), std::string::npos);
  EXPECT_NEAR(r.Report.Volume, whole.Report.Volume, 1e-3 * whole.Report.Volume);
  EXPECT_LT(r.Report.Volume, whole.Report.Volume);
  EXPECT_NEAR(MassVolume(r.Output), r.Report.Volume, 1e-9 * r.Report.Volume);
}

TEST(SurfaceValidator, TwoCubesAreTwoComponents)
{
  Mesh cubes;
  cubes.AddCube(0, 0, 0, 1);
  cubes.AddCube(5, 0, 0, 2);
  const auto r = Validate(cubes.PolyData());
  ASSERT_EQ(r.ErrorCode, 0u) << r.Message;
  ASSERT_EQ(r.Report.Components.size(), 2u);
  EXPECT_NEAR(r.Report.Volume, 9.0, 1e-12);
  // Largest first.
  EXPECT_NEAR(r.Report.Components[0].Volume, 8.0, 1e-12);
  EXPECT_NEAR(r.Report.Components[0].VolumeShare, 8.0 / 9.0, 1e-12);
  EXPECT_NEAR(r.Report.Components[1].VolumeShare, 1.0 / 9.0, 1e-12);
  EXPECT_EQ(r.Report.Components[1].Faces, 12);
}

TEST(SurfaceValidator, CavityStaysInwardFacing)
{
  Mesh shell;
  shell.AddCube(0, 0, 0, 3);
  shell.AddCube(1, 1, 1, 1, true);
  const auto r = Validate(shell.PolyData());
  ASSERT_EQ(r.ErrorCode, 0u) << r.Message;
  EXPECT_NEAR(r.Report.Volume, 26.0, 1e-12);
  ASSERT_EQ(r.Report.Components.size(), 2u);
  EXPECT_TRUE(r.Report.Components[1].Cavity);
  EXPECT_NE(FindDefect(r.Report, "cavities"), nullptr);
  EXPECT_EQ(FindDefect(r.Report, "inverted_components"), nullptr);
}

TEST(SurfaceValidator, ThreeFacesOnAnEdgeAreReported)
{
  // A fin: one extra triangle on the cube's edge 0-1.
  Mesh cube;
  cube.AddCube(0, 0, 0, 1);
  cube.Points.push_back({ 0.5, -1.0, -1.0 });
  cube.Triangles.push_back({ 1, 0, 8 });
  const auto r = Validate(cube.PolyData());
  EXPECT_EQ(r.ErrorCode, vtkShapeSimErrorCode::BadInput);
  EXPECT_NE(r.Message.find("non-manifold"), std::string::npos) << r.Message;
  const auto* defect = FindDefect(r.Report, "non_manifold_edges");
  ASSERT_NE(defect, nullptr);
  EXPECT_EQ(defect->Count, 1);
}

TEST(SurfaceValidator, CubesSharingAnEdgeKeepTheirVolume)
{
  // Four faces on one edge, pairing up: a closed (non-manifold) surface.
  Mesh cubes;
  cubes.AddCube(0, 0, 0, 1);
  cubes.AddCube(1, 1, 0, 1);
  const auto r = Validate(cubes.PolyData());
  ASSERT_EQ(r.ErrorCode, 0u) << r.Message;
  const auto* edges = FindDefect(r.Report, "non_manifold_edges");
  ASSERT_NE(edges, nullptr);
  EXPECT_EQ(edges->Count, 1);
  const auto* vertices = FindDefect(r.Report, "non_manifold_vertices");
  ASSERT_NE(vertices, nullptr);
  EXPECT_EQ(vertices->Count, 2);
  EXPECT_NEAR(r.Report.Volume, 2.0, 1e-12);
}

TEST(SurfaceValidator, DuplicateAndDegenerateFacesAreRemoved)
{
  Mesh cube;
  cube.AddCube(0, 0, 0, 1);
  cube.Triangles.push_back(cube.Triangles[3]);
  cube.Triangles.push_back({ 0, 0, 1 });
  const auto r = Validate(cube.PolyData());
  ASSERT_EQ(r.ErrorCode, 0u) << r.Message;
  EXPECT_FALSE(r.Report.Watertight);
  ASSERT_NE(FindDefect(r.Report, "duplicate_faces"), nullptr);
  EXPECT_EQ(FindDefect(r.Report, "duplicate_faces")->Count, 1);
  ASSERT_NE(FindDefect(r.Report, "degenerate_faces"), nullptr);
  EXPECT_EQ(FindDefect(r.Report, "degenerate_faces")->Count, 1);
  EXPECT_EQ(r.Output->GetNumberOfPolys(), 12);
  EXPECT_NEAR(r.Report.Volume, 1.0, 1e-14);
}

TEST(SurfaceValidator, CoincidentPointsAreMerged)
{
  // Triangle soup (every corner its own point, as in STL), jittered far
  // below the merge tolerance.
  Mesh cube;
  cube.AddCube(0, 0, 0, 1);
  Mesh soup;
  for (const auto& t : cube.Triangles)
  {
    Triangle ids;
    for (int k = 0; k < 3; ++k)
    {
      auto p = cube.Points[t[k]];
      p[0] += 1e-12 * static_cast<double>(soup.Points.size() % 3);
      ids[k] = static_cast<vtkIdType>(soup.Points.size());
      soup.Points.push_back(p);
    }
    soup.Triangles.push_back(ids);
  }
  const auto r = Validate(soup.PolyData());
  ASSERT_EQ(r.ErrorCode, 0u) << r.Message;
  EXPECT_FALSE(r.Report.Watertight);
  ASSERT_NE(FindDefect(r.Report, "coincident_points"), nullptr);
  EXPECT_EQ(FindDefect(r.Report, "coincident_points")->Count, 36 - 8);
  EXPECT_EQ(r.Output->GetNumberOfPoints(), 8);
  EXPECT_NEAR(r.Report.Volume, 1.0, 1e-9);
}

TEST(SurfaceValidator, OpenSheetsAndEmptyInputAreRefused)
{
  Mesh sheet;
  sheet.Points = { { 0, 0, 0 }, { 1, 0, 0 }, { 1, 1, 0 }, { 0, 1, 0 } };
  sheet.Triangles = { { 0, 1, 2 }, { 0, 2, 3 } };
  auto r = Validate(sheet.PolyData());
  EXPECT_EQ(r.Output->GetNumberOfPoints(), 0);
  {
    // The failure is the request's too: RequestData returns 0.
    vtkNew<vtkShapeSimSurfaceValidator> validator;
    vtkNew<vtkShapeSimErrorObserver> errors;
    errors->ObserveErrorsOf(validator);
    validator->SetInputData(sheet.PolyData());
    EXPECT_EQ(validator->GetExecutive()->Update(), 0);
    EXPECT_EQ(validator->GetErrorCode(), vtkShapeSimErrorCode::BadInput);
  }
  EXPECT_EQ(r.ErrorCode, vtkShapeSimErrorCode::BadInput);
  EXPECT_NE(r.Message.find("open surface"), std::string::npos) << r.Message;

  // A double-sided sheet: every face cancelled by its reverse, no volume.
  sheet.Triangles = { { 0, 1, 2 }, { 0, 2, 3 }, { 0, 2, 1 }, { 0, 3, 2 } };
  r = Validate(sheet.PolyData());
  EXPECT_EQ(r.ErrorCode, vtkShapeSimErrorCode::BadInput);
  EXPECT_NE(r.Message.find("no volume"), std::string::npos) << r.Message;

  vtkNew<vtkPolyData> empty;
  r = Validate(empty);
  EXPECT_EQ(r.ErrorCode, vtkShapeSimErrorCode::BadInput);
  EXPECT_NE(r.Message.find("no faces"), std::string::npos) << r.Message;
}

TEST(SurfaceValidator, MoebiusStripIsRefused)
{
  // A closed-up band with a half twist cannot be oriented.
  Mesh band;
  const int n = 24;
  for (int i = 0; i < n; ++i)
  {
    const double a = 2.0 * M_PI * i / n;
    for (int s : { -1, 1 })
    {
      const double w = 0.3 * s;
      band.Points.push_back({ (1 + w * std::cos(a / 2)) * std::cos(a),
        (1 + w * std::cos(a / 2)) * std::sin(a),
        w * std::sin(a / 2) });
    }
  }
  for (int i = 0; i < n; ++i)
  {
    const vtkIdType a0 = 2 * i, a1 = 2 * i + 1;
    // The last quad joins the twisted ends crosswise.
    const vtkIdType b0 = i + 1 < n ? 2 * (i + 1) : 1, b1 = i + 1 < n ? 2 * (i + 1) + 1 : 0;
    band.Triangles.push_back({ a0, b0, b1 });
    band.Triangles.push_back({ a0, b1, a1 });
  }
  const auto r = Validate(band.PolyData());
  EXPECT_EQ(r.ErrorCode, vtkShapeSimErrorCode::BadInput);
  EXPECT_NE(r.Message.find("non-orientable"), std::string::npos) << r.Message;
}

TEST(SurfaceValidator, SmallOpenDebrisIsRemovedLargeOpenPiecesAreNot)
{
  // A closed cube with a stray triangle far away: debris under 1 % of the area.
  Mesh mesh;
  mesh.AddCube(0, 0, 0, 10);
  const vtkIdType base = static_cast<vtkIdType>(mesh.Points.size());
  mesh.Points.push_back({ 50, 50, 50 });
  mesh.Points.push_back({ 51, 50, 50 });
  mesh.Points.push_back({ 50, 51, 50 });
  mesh.Triangles.push_back({ base, base + 1, base + 2 });
  auto r = Validate(mesh.PolyData());
  ASSERT_EQ(r.ErrorCode, 0u) << r.Message;
  ASSERT_NE(FindDefect(r.Report, "open_debris_components"), nullptr);
  EXPECT_EQ(FindDefect(r.Report, "open_debris_components")->Count, 1);
  EXPECT_EQ(r.Report.Components.size(), 1u);
  EXPECT_EQ(r.Output->GetNumberOfPolys(), 12);
  EXPECT_NEAR(r.Report.Volume, 1000.0, 1e-9);

  // The same stray piece, now large (an open 20 x 20 sheet): refused.
  mesh.Points[base + 1] = { 70, 50, 50 };
  mesh.Points[base + 2] = { 50, 70, 50 };
  r = Validate(mesh.PolyData());
  EXPECT_EQ(r.ErrorCode, vtkShapeSimErrorCode::BadInput);
  EXPECT_NE(r.Message.find("open surface"), std::string::npos) << r.Message;
}

TEST(SurfaceValidator, InvertedCubeTouchingAnotherAlongAnEdgeIsReversed)
{
  // Two solids glued along one (non-manifold) edge; only the second is inside out.
  Mesh cubes;
  cubes.AddCube(0, 0, 0, 1);
  cubes.AddCube(1, 1, 0, 1, true);
  const auto r = Validate(cubes.PolyData());
  ASSERT_EQ(r.ErrorCode, 0u) << r.Message;
  ASSERT_EQ(r.Report.Components.size(), 1u);
  ASSERT_NE(FindDefect(r.Report, "inverted_components"), nullptr);
  EXPECT_EQ(FindDefect(r.Report, "inverted_components")->Count, 1);
  EXPECT_NEAR(r.Report.Volume, 2.0, 1e-12);
}
