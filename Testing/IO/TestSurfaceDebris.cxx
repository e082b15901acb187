// Closed far debris: vtkShapeSimSurfaceValidator removes small closed pieces far
// from the body and keeps small pieces near it and large parts anywhere.
#include "IOTestFiles.h"

#include "vtkShapeSimShapeSource.h"
#include "vtkShapeSimSurfaceLoader.h"
#include "vtkShapeSimSurfaceValidator.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkCellData.h"
#include "vtkIdTypeArray.h"
#include "vtkNew.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

using namespace iotest;

namespace
{
const std::string SharedData = SHAPESIM_SHARED_DATA;

// A sphere of radius 10 at the origin (bounding-box diagonal 34.6) to which
// boxes and copies are appended.
class Scene
{
public:
  Scene()
  {
    this->Points->SetDataTypeToDouble();
    this->AddSphere(0.0);
  }

  void AddSphere(double x)
  {
    vtkNew<vtkShapeSimShapeSource> source;
    source->SetShape(vtkShapeSimShapeSource::Sphere);
    source->SetRadius(10.0);
    source->SetResolution(32);
    source->Update();
    vtkPolyData* sphere = source->GetOutput();
    const vtkIdType base = this->Points->GetNumberOfPoints();
    for (vtkIdType i = 0; i < sphere->GetNumberOfPoints(); ++i)
    {
      double p[3];
      sphere->GetPoint(i, p);
      this->Points->InsertNextPoint(p[0] + x, p[1], p[2]);
    }
    auto it = vtk::TakeSmartPointer(sphere->GetPolys()->NewIterator());
    for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
    {
      vtkIdType n;
      const vtkIdType* ids;
      it->GetCurrentCell(n, ids);
      this->Polys->InsertNextCell({ base + ids[0], base + ids[1], base + ids[2] });
    }
  }

  // A closed cube with its lowest corner at (x, y, z); `reversed` winds it inside out.
  void AddCube(double x, double y, double z, double size, bool reversed = false)
  {
    const vtkIdType base = this->Points->GetNumberOfPoints();
    for (const auto& p : CubePoints())
    {
      this->Points->InsertNextPoint(x + size * p[0], y + size * p[1], z + size * p[2]);
    }
    for (const auto& t : CubeTriangles())
    {
      if (reversed)
      {
        this->Polys->InsertNextCell({ base + t[0], base + t[2], base + t[1] });
      }
      else
      {
        this->Polys->InsertNextCell({ base + t[0], base + t[1], base + t[2] });
      }
    }
  }

  vtkSmartPointer<vtkPolyData> PolyData() const
  {
    auto mesh = vtkSmartPointer<vtkPolyData>::New();
    mesh->SetPoints(this->Points);
    mesh->SetPolys(this->Polys);
    return mesh;
  }

private:
  vtkNew<vtkPoints> Points;
  vtkNew<vtkCellArray> Polys;
};

struct Result
{
  vtkSmartPointer<vtkPolyData> Output;
  vtkShapeSimSurfaceReport Report;
  bool Ok = false;
};

Result Validate(vtkPolyData* input, double volumeFraction = 0.01, double distanceFraction = 0.5)
{
  vtkNew<vtkShapeSimSurfaceValidator> validator;
  validator->SetInputData(input);
  validator->SetMaxDebrisVolumeFraction(volumeFraction);
  validator->SetMinDebrisDistanceFraction(distanceFraction);
  validator->Update();
  Result result;
  result.Ok = validator->GetErrorCode() == 0;
  result.Output = validator->GetOutput();
  result.Report = validator->GetReport();
  return result;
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

double SphereVolume()
{
  Scene sphere;
  return Validate(sphere.PolyData()).Report.Volume;
}
}

TEST(SurfaceDebris, FarTinyClosedBoxIsRemoved)
{
  Scene scene;
  scene.AddCube(110.0, 0.0, 0.0, 1.0); // 100 from the sphere's box: 2.9 x its diagonal
  const Result r = Validate(scene.PolyData());
  ASSERT_TRUE(r.Ok);
  EXPECT_EQ(r.Report.Components.size(), 1u);
  EXPECT_NEAR(r.Report.Volume, SphereVolume(), 1e-9 * SphereVolume());
  const auto* defect = FindDefect(r.Report, "closed_debris_components");
  ASSERT_NE(defect, nullptr);
  EXPECT_EQ(defect->Count, 1);
  EXPECT_NE(defect->Action.find("12 faces"), std::string::npos) << defect->Action;
  ASSERT_EQ(r.Report.Removed.size(), 1u);
  EXPECT_EQ(r.Report.Removed[0].Faces, 12);
  EXPECT_NEAR(r.Report.Removed[0].Volume, 1.0, 1e-12);
  EXPECT_NEAR(r.Report.Removed[0].Distance, 100.0, 1e-9);
  // Nothing of the box is left in the output.
  EXPECT_EQ(r.Output->GetNumberOfPolys(), r.Report.Components[0].Faces);
  double bounds[6];
  r.Output->GetBounds(bounds);
  EXPECT_LT(bounds[1], 10.0 + 1e-9);
}

TEST(SurfaceDebris, TinyBoxNearTheBodyIsKept)
{
  Scene scene;
  scene.AddCube(12.0, 0.0, 0.0, 1.0); // 2 from the sphere's box: 0.06 x its diagonal
  const Result r = Validate(scene.PolyData());
  ASSERT_TRUE(r.Ok);
  EXPECT_EQ(r.Report.Components.size(), 2u);
  EXPECT_EQ(FindDefect(r.Report, "closed_debris_components"), nullptr);
  EXPECT_TRUE(r.Report.Removed.empty());
  EXPECT_NEAR(r.Report.Volume, SphereVolume() + 1.0, 1e-9 * SphereVolume());
}

TEST(SurfaceDebris, TwoEqualFarPartsAreBothKept)
{
  Scene scene;
  scene.AddSphere(300.0);
  const Result r = Validate(scene.PolyData());
  ASSERT_TRUE(r.Ok);
  ASSERT_EQ(r.Report.Components.size(), 2u);
  EXPECT_NEAR(r.Report.Components[0].VolumeShare, 0.5, 1e-9);
  EXPECT_NEAR(r.Report.Components[1].VolumeShare, 0.5, 1e-9);
  EXPECT_TRUE(r.Report.Removed.empty());
}

TEST(SurfaceDebris, SettersKeepFarDebris)
{
  Scene scene;
  scene.AddCube(110.0, 0.0, 0.0, 1.0);
  // Off.
  const Result off = Validate(scene.PolyData(), 0.0);
  ASSERT_TRUE(off.Ok);
  EXPECT_EQ(off.Report.Components.size(), 2u);
  EXPECT_TRUE(off.Report.Removed.empty());
  // Far only beyond 5 body diagonals (the box is at 2.9).
  const Result near = Validate(scene.PolyData(), 0.01, 5.0);
  ASSERT_TRUE(near.Ok);
  EXPECT_EQ(near.Report.Components.size(), 2u);
  // Smaller than the box's share (1 / 4190 = 2.4e-4).
  const Result tiny = Validate(scene.PolyData(), 1e-4);
  ASSERT_TRUE(tiny.Ok);
  EXPECT_EQ(tiny.Report.Components.size(), 2u);
}

TEST(SurfaceDebris, ManySmallFarPiecesThatTogetherAreNotSmallAreKept)
{
  // Six boxes of volume 8 (0.19% each, 1.1% together) far from the sphere.
  Scene scene;
  for (int k = 0; k < 6; ++k)
  {
    scene.AddCube(100.0 + 10.0 * k, 0.0, 0.0, 2.0);
  }
  const Result r = Validate(scene.PolyData());
  ASSERT_TRUE(r.Ok);
  EXPECT_EQ(r.Report.Components.size(), 7u);
  EXPECT_TRUE(r.Report.Removed.empty());
  // Five of them (0.95%) are debris.
  Scene fewer;
  for (int k = 0; k < 5; ++k)
  {
    fewer.AddCube(100.0 + 10.0 * k, 0.0, 0.0, 2.0);
  }
  const Result f = Validate(fewer.PolyData());
  ASSERT_TRUE(f.Ok);
  EXPECT_EQ(f.Report.Components.size(), 1u);
  EXPECT_EQ(f.Report.Removed.size(), 5u);
}

TEST(SurfaceDebris, InvertedFarPieceAndTheCavityInsideAFarPieceGoToo)
{
  Scene scene;
  scene.AddCube(110.0, 0.0, 0.0, 1.0, true); // inside out
  scene.AddCube(0.0, 120.0, 0.0, 3.0);       // far box ...
  scene.AddCube(1.0, 121.0, 1.0, 1.0, true); // ... with a cavity in it
  const Result r = Validate(scene.PolyData());
  ASSERT_TRUE(r.Ok);
  EXPECT_EQ(r.Report.Components.size(), 1u);
  EXPECT_EQ(r.Report.Removed.size(), 3u);
  // Removed before orientation: nothing reversed, no cavity reported.
  EXPECT_FALSE(r.Report.Reoriented);
  EXPECT_EQ(FindDefect(r.Report, "inverted_components"), nullptr);
  EXPECT_EQ(FindDefect(r.Report, "cavities"), nullptr);
  EXPECT_NEAR(r.Report.Volume, SphereVolume(), 1e-9 * SphereVolume());
}

TEST(SurfaceDebris, Mc22PatellaLosesItsTwoFarPieces)
{
  const std::string path = SharedData + "/bones/MC22/patella_r.ply";
  if (!std::filesystem::exists(path))
  {
    GTEST_SKIP() << "no shared data at " << path;
  }
  vtkNew<vtkShapeSimSurfaceLoader> kept;
  kept->GetValidator()->SetMaxDebrisVolumeFraction(0.0);
  ASSERT_NE(kept->Load(path), nullptr) << "error code " << kept->GetErrorCode();
  ASSERT_EQ(kept->GetReport().Components.size(), 3u);

  vtkNew<vtkShapeSimSurfaceLoader> loader;
  auto surface = loader->Load(path);
  ASSERT_NE(surface, nullptr) << "error code " << loader->GetErrorCode();
  const auto& report = loader->GetReport();
  ASSERT_EQ(report.Components.size(), 1u);
  EXPECT_EQ(report.Components[0].Faces, kept->GetReport().Components[0].Faces);
  ASSERT_EQ(report.Removed.size(), 2u);
  double removed = 0.0;
  for (const auto& piece : report.Removed)
  {
    EXPECT_EQ(piece.Faces, 8);
    EXPECT_GT(piece.Distance, 200.0); // mm, from the patella's box
    EXPECT_LT(piece.VolumeShare, 1e-4);
    removed += piece.Volume;
  }
  EXPECT_NEAR(report.Volume, kept->GetReport().Volume - removed, 1e-9 * report.Volume);
  const auto* defect = FindDefect(report, "closed_debris_components");
  ASSERT_NE(defect, nullptr);
  EXPECT_EQ(defect->Count, 2);
  // The two pieces were inside out; removed first, they are no longer reversed.
  EXPECT_FALSE(report.Reoriented);
  // The kept surface spans the patella only (about 50 mm), not the 300 mm before.
  double bounds[6];
  surface->GetBounds(bounds);
  EXPECT_LT(std::hypot(bounds[1] - bounds[0], bounds[3] - bounds[2], bounds[5] - bounds[4]), 70.0);
}

// Measured on the shared data (Documentation/validation.md): MC22/patella_r is
// the only file that has closed far debris.
TEST(SurfaceDebris, OnlyMc22PatellaChangesInTheSharedData)
{
  if (!std::filesystem::is_directory(SharedData + "/bones"))
  {
    GTEST_SKIP() << "no shared data at " << SharedData;
  }
  std::vector<std::string> files;
  std::ifstream labels(SharedData + "/bones/labels.csv");
  std::string line;
  std::getline(labels, line);
  while (std::getline(labels, line))
  {
    if (!line.empty())
    {
      files.push_back("bones/" + line.substr(0, line.find(',')));
    }
  }
  EXPECT_EQ(files.size(), 45u);
  for (const auto& entry : std::filesystem::directory_iterator(SharedData + "/meshes"))
  {
    files.push_back("meshes/" + entry.path().filename().string());
  }
  std::set<std::string> changed;
  for (const auto& file : files)
  {
    vtkNew<vtkShapeSimSurfaceLoader> loader;
    if (!loader->Load(SharedData + "/" + file))
    {
      continue; // refused files are TestPropsCli's
    }
    if (!loader->GetReport().Removed.empty())
    {
      changed.insert(file);
    }
  }
  EXPECT_EQ(changed, std::set<std::string>{ "bones/MC22/patella_r.ply" });
}
