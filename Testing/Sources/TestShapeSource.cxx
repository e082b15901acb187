// The generated shapes are closed, 2-manifold, outward oriented and have the
// volume their geometry says (exactly for the box, to the tessellation's order
// for the curved ones).
#include "vtkShapeSimShapeSource.h"

#include "vtkFeatureEdges.h"
#include "vtkMath.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkTransform.h"
#include "vtkXMLPolyDataReader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

namespace
{
// Signed enclosed volume by the divergence theorem (positive when outward).
double SignedVolume(vtkPolyData* mesh)
{
  double volume = 0.0;
  vtkIdType n;
  const vtkIdType* ids;
  auto polys = mesh->GetPolys();
  for (polys->InitTraversal(); polys->GetNextCell(n, ids);)
  {
    double a[3], b[3], c[3];
    mesh->GetPoint(ids[0], a);
    mesh->GetPoint(ids[1], b);
    mesh->GetPoint(ids[2], c);
    double bxc[3];
    vtkMath::Cross(b, c, bxc);
    volume += vtkMath::Dot(a, bxc) / 6.0;
  }
  return volume;
}

vtkIdType OpenOrNonManifoldEdges(vtkPolyData* mesh)
{
  vtkNew<vtkFeatureEdges> edges;
  edges->SetInputData(mesh);
  edges->BoundaryEdgesOn();
  edges->NonManifoldEdgesOn();
  edges->FeatureEdgesOff();
  edges->ManifoldEdgesOff();
  edges->Update();
  return edges->GetOutput()->GetNumberOfCells();
}

vtkSmartPointer<vtkPolyData> Make(const char* name, int resolution = 256)
{
  vtkNew<vtkShapeSimShapeSource> source;
  EXPECT_TRUE(source->SetShapeByName(name));
  source->SetResolution(resolution);
  source->SetRadius(0.5);
  source->SetLength(1.5);
  source->SetSize(1.0, 2.0, 3.0);
  source->Update();
  return source->GetOutput();
}
}

TEST(ShapeSource, EveryShapeIsClosedManifoldAndOutward)
{
  for (const char* name : { "box", "sphere", "ellipsoid", "torus", "capsule", "banana", "apple" })
  {
    SCOPED_TRACE(name);
    auto mesh = Make(name, 64);
    EXPECT_GT(mesh->GetNumberOfCells(), 0);
    EXPECT_EQ(OpenOrNonManifoldEdges(mesh), 0);
    EXPECT_GT(SignedVolume(mesh), 0.0);
  }
}

TEST(ShapeSource, VolumesMatchGeometry)
{
  const double pi = vtkMath::Pi();
  EXPECT_NEAR(SignedVolume(Make("box")), 6.0, 1e-12);
  // An inscribed polyhedron loses O(h^2) of the volume: at 256 segments the
  // relative loss is about (2 pi / 256)^2 / 6 ~ 1e-4.
  EXPECT_NEAR(SignedVolume(Make("sphere")) / (4.0 / 3.0 * pi * 0.125), 1.0, 3e-4);
  EXPECT_NEAR(SignedVolume(Make("ellipsoid")) / (4.0 / 3.0 * pi * 6.0), 1.0, 3e-4);
  // The torus has 256 segments along its centre circle and 128 around the tube:
  // losses of about 1e-4 + 4e-4.
  EXPECT_NEAR(SignedVolume(Make("torus")) / (2.0 * pi * pi * 1.5 * 0.25), 1.0, 7e-4);
  const double capsule = pi * 0.25 * 1.5 + 4.0 / 3.0 * pi * 0.125;
  EXPECT_NEAR(SignedVolume(Make("capsule")) / capsule, 1.0, 3e-4);
  // Bending a tube of radius r about a centre line keeps its volume (Pappus)
  // as long as r is below the bend radius: with no taper the banana's volume
  // is the capsule's.
  vtkNew<vtkShapeSimShapeSource> banana;
  banana->SetShape(vtkShapeSimShapeSource::Banana);
  banana->SetResolution(256);
  banana->SetRadius(0.5);
  banana->SetLength(1.5);
  banana->SetTaper(0.0);
  banana->SetBendAngle(1.0);
  banana->Update();
  EXPECT_NEAR(SignedVolume(banana->GetOutput()) / capsule, 1.0, 3e-4);
}

TEST(ShapeSource, UnknownNameIsRejected)
{
  vtkNew<vtkShapeSimShapeSource> source;
  source->SetShape(vtkShapeSimShapeSource::Torus);
  EXPECT_FALSE(source->SetShapeByName("pear"));
  EXPECT_EQ(source->GetShape(), vtkShapeSimShapeSource::Torus);
}

TEST(ShapeSource, RandomPoseIsASimilarityFixedByTheSeed)
{
  vtkNew<vtkTransform> first, again, other;
  vtkShapeSimShapeSource::RandomPose(7, first);
  vtkShapeSimShapeSource::RandomPose(7, again);
  vtkShapeSimShapeSource::RandomPose(8, other);
  double m[16], n[16], o[16];
  vtkMatrix4x4::DeepCopy(m, first->GetMatrix());
  vtkMatrix4x4::DeepCopy(n, again->GetMatrix());
  vtkMatrix4x4::DeepCopy(o, other->GetMatrix());
  bool same = true, differs = false;
  for (int i = 0; i < 16; ++i)
  {
    same = same && m[i] == n[i];
    differs = differs || m[i] != o[i];
  }
  EXPECT_TRUE(same);
  EXPECT_TRUE(differs);
  // The linear part is s R: its columns are orthogonal, of length s in
  // [0.5, 2], with a positive determinant; the translation is within 100.
  const double scale = std::sqrt(m[0] * m[0] + m[4] * m[4] + m[8] * m[8]);
  EXPECT_GE(scale, 0.5);
  EXPECT_LE(scale, 2.0);
  for (int a = 0; a < 3; ++a)
  {
    for (int b = 0; b < 3; ++b)
    {
      const double dot = m[a] * m[b] + m[4 + a] * m[4 + b] + m[8 + a] * m[8 + b];
      EXPECT_NEAR(dot, a == b ? scale * scale : 0.0, 1e-12);
    }
    EXPECT_LE(std::abs(m[4 * a + 3]), 100.0);
  }
  EXPECT_GT(first->GetMatrix()->Determinant(), 0.0);
}

TEST(GenerateCommand, RandomPoseKeepsClosednessAndScalesVolume)
{
  const std::string plain = std::string(SHAPESIM_TEST_OUTPUT) + "/generate_plain.vtp";
  const std::string posed = std::string(SHAPESIM_TEST_OUTPUT) + "/generate_posed.vtp";
  const std::string exe = SHAPESIM_EXECUTABLE;
  ASSERT_EQ(std::system((exe + " generate banana -q -o " + plain).c_str()), 0);
  ASSERT_EQ(std::system((exe + " generate banana -q --random-pose 3 -o " + posed).c_str()), 0);
  auto read = [](const std::string& path)
  {
    vtkNew<vtkXMLPolyDataReader> reader;
    reader->SetFileName(path.c_str());
    reader->Update();
    return vtkSmartPointer<vtkPolyData>(reader->GetOutput());
  };
  auto a = read(plain);
  auto b = read(posed);
  ASSERT_EQ(a->GetNumberOfPoints(), b->GetNumberOfPoints());
  EXPECT_EQ(OpenOrNonManifoldEdges(b), 0);
  // The pose is a similarity: the volume ratio is the cube of the scale, which
  // the edge-length ratio measures independently.
  double p0[3], p1[3], q0[3], q1[3];
  a->GetPoint(0, p0);
  a->GetPoint(a->GetNumberOfPoints() - 1, p1);
  b->GetPoint(0, q0);
  b->GetPoint(b->GetNumberOfPoints() - 1, q1);
  const double scale =
    std::sqrt(vtkMath::Distance2BetweenPoints(q0, q1) / vtkMath::Distance2BetweenPoints(p0, p1));
  EXPECT_GE(scale, 0.5);
  EXPECT_LE(scale, 2.0);
  EXPECT_NEAR(SignedVolume(b) / SignedVolume(a), scale * scale * scale, 1e-9);
}

TEST(GenerateCommand, BadUsageExitsWithTwo)
{
  const std::string exe = SHAPESIM_EXECUTABLE;
  const std::string out = std::string(SHAPESIM_TEST_OUTPUT) + "/generate_bad.vtp";
  auto code = [](const std::string& command)
  {
    const int status = std::system((command + " 2>/dev/null").c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  EXPECT_EQ(code(exe + " generate pear -o " + out), 2);
  EXPECT_EQ(code(exe + " generate box -o " + out + ".xyz"), 2);
  EXPECT_EQ(code(exe + " generate box -o /nonexistent/dir/x.vtp"), 2);
  EXPECT_EQ(code(exe + " generate torus --radius 2 --length 1 -o " + out), 2);
  EXPECT_EQ(code(exe + " generate"), 2);
  EXPECT_EQ(code(exe + " generate --help >/dev/null"), 0);
}
