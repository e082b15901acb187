// vtkShapeSimMeshReader: every format reads a known cube; every bad input is a
// clean BadInput failure with a one-line message naming the file and defect.
#include "IOTestFiles.h"

#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimMeshReader.h"

#include "vtkCellArray.h"
#include "vtkMassProperties.h"
#include "vtkNew.h"
#include "vtkPLYWriter.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkPolyDataWriter.h"
#include "vtkStripper.h"
#include "vtkXMLPolyDataWriter.h"

#include <gtest/gtest.h>

#include <chrono>

using namespace iotest;

namespace
{
vtkSmartPointer<vtkPolyData> CubePolyData()
{
  vtkNew<vtkPoints> points;
  for (const auto& p : CubePoints())
  {
    points->InsertNextPoint(p.data());
  }
  vtkNew<vtkCellArray> polys;
  for (const auto& t : CubeTriangles())
  {
    polys->InsertNextCell({ t[0], t[1], t[2] });
  }
  auto mesh = vtkSmartPointer<vtkPolyData>::New();
  mesh->SetPoints(points);
  mesh->SetPolys(polys);
  return mesh;
}

struct ReadResult
{
  vtkSmartPointer<vtkPolyData> Mesh;
  unsigned long ErrorCode;
  std::string Message;
  std::string Format;
  double Seconds;
};

ReadResult Read(const std::string& path)
{
  vtkNew<vtkShapeSimMeshReader> reader;
  reader->SetFileName(path.c_str());
  reader->GlobalWarningDisplayOff();
  const auto start = std::chrono::steady_clock::now();
  reader->Update();
  const double seconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  vtkObject::GlobalWarningDisplayOn();
  auto mesh = vtkSmartPointer<vtkPolyData>::New();
  mesh->ShallowCopy(reader->GetOutput());
  return { mesh, reader->GetErrorCode(), reader->GetErrorMessage(), reader->GetFormat(), seconds };
}

double Volume(vtkPolyData* mesh)
{
  vtkNew<vtkMassProperties> mass;
  mass->SetInputData(mesh);
  mass->Update();
  return mass->GetVolume();
}

void ExpectCube(const std::string& path, const std::string& format, vtkIdType points = 8)
{
  SCOPED_TRACE(path);
  const auto r = Read(path);
  ASSERT_EQ(r.ErrorCode, 0u) << r.Message;
  EXPECT_EQ(r.Format, format);
  EXPECT_EQ(r.Mesh->GetNumberOfPoints(), points);
  EXPECT_EQ(r.Mesh->GetNumberOfPolys(), 12);
  EXPECT_EQ(r.Mesh->GetNumberOfLines() + r.Mesh->GetNumberOfStrips(), 0);
  EXPECT_EQ(r.Mesh->GetPoints()->GetDataType(), VTK_DOUBLE);
  EXPECT_NEAR(Volume(r.Mesh), 1.0, 1e-12);
}

void ExpectBadInput(const std::string& path, const std::string& defectWord)
{
  SCOPED_TRACE(path);
  const auto r = Read(path);
  EXPECT_EQ(r.ErrorCode, vtkShapeSimErrorCode::BadInput);
  EXPECT_EQ(r.Mesh->GetNumberOfPoints(), 0);
  EXPECT_NE(r.Message.find(path), std::string::npos) << r.Message;
  EXPECT_NE(r.Message.find(defectWord), std::string::npos) << r.Message;
  EXPECT_EQ(r.Message.find('\n'), std::string::npos) << r.Message;
  EXPECT_LT(r.Seconds, 1.0);
}
}

TEST(MeshReader, ReadsEveryFormat)
{
  const std::string dir = OutputDir("formats");
  ExpectCube(WriteText(dir + "/cube_ascii.stl", AsciiStl()), "stl-ascii");
  ExpectCube(WriteBinaryStl(dir + "/cube_binary.stl"), "stl-binary");
  // A binary STL whose header starts with "solid" is sniffed by its size.
  ExpectCube(
    WriteBinaryStl(dir + "/cube_solid_header.STL", "solid cube exported as binary"), "stl-binary");
  ExpectCube(WriteText(dir + "/cube.obj", Obj()), "obj");
  ExpectCube(WriteText(dir + "/cube_relative.OBJ", Obj(true)), "obj");
  ExpectCube(WriteText(dir + "/cube.off", Off()), "off");
  ExpectCube(WriteText(dir + "/cube_ascii.ply", AsciiPly()), "ply");

  vtkNew<vtkPLYWriter> ply;
  ply->SetInputData(CubePolyData());
  ply->SetFileName((dir + "/cube_binary.ply").c_str());
  ply->SetFileTypeToBinary();
  ASSERT_EQ(ply->Write(), 1);
  ExpectCube(dir + "/cube_binary.ply", "ply");

  // Triangle strips must come back as triangles.
  vtkNew<vtkStripper> stripper;
  stripper->SetInputData(CubePolyData());
  stripper->Update();
  ASSERT_GT(stripper->GetOutput()->GetNumberOfStrips(), 0);
  vtkNew<vtkXMLPolyDataWriter> vtp;
  vtp->SetInputConnection(stripper->GetOutputPort());
  vtp->SetFileName((dir + "/cube_strips.vtp").c_str());
  ASSERT_EQ(vtp->Write(), 1);
  ExpectCube(dir + "/cube_strips.vtp", "vtp");

  vtkNew<vtkPolyDataWriter> legacy;
  legacy->SetInputData(CubePolyData());
  legacy->SetFileName((dir + "/cube.vtk").c_str());
  ASSERT_EQ(legacy->Write(), 1);
  ExpectCube(dir + "/cube.vtk", "vtk");
}

TEST(MeshReader, KeepsDoublePrecision)
{
  const std::string dir = OutputDir("precision");
  std::string obj =
    "v 0.1234567890123 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
  const auto r = Read(WriteText(dir + "/tetra.obj", obj));
  ASSERT_EQ(r.ErrorCode, 0u) << r.Message;
  double p[3];
  r.Mesh->GetPoint(0, p);
  EXPECT_EQ(p[0], 0.1234567890123);

  // vtkPLYReader stores float points; declared doubles are kept (ascii and binary).
  const std::string plyHeader = "ply\nformat %s 1.0\nelement vertex 4\nproperty double x\n"
                                "property double y\nproperty double z\nelement face 4\n"
                                "property list uchar int vertex_indices\nend_header\n";
  const double corners[4][3] = { { 0.1234567890123, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };
  const int faces[4][3] = { { 0, 2, 1 }, { 0, 1, 3 }, { 0, 3, 2 }, { 1, 2, 3 } };
  std::string ascii = plyHeader;
  ascii.replace(ascii.find("%s"), 2, "ascii");
  ascii += "0.1234567890123 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  std::string binary = plyHeader;
  binary.replace(binary.find("%s"), 2, "binary_little_endian");
  binary.append(reinterpret_cast<const char*>(corners), sizeof corners);
  for (const auto& f : faces)
  {
    binary.push_back(3);
    binary.append(reinterpret_cast<const char*>(f), sizeof f);
  }
  for (const auto& [name, text] :
    { std::make_pair("tetra_ascii.ply", ascii), std::make_pair("tetra_binary.ply", binary) })
  {
    const auto y = Read(WriteText(dir + "/" + name, text));
    ASSERT_EQ(y.ErrorCode, 0u) << y.Message;
    ASSERT_EQ(y.Mesh->GetNumberOfPolys(), 4) << name;
    y.Mesh->GetPoint(0, p);
    EXPECT_EQ(p[0], 0.1234567890123) << name;
    y.Mesh->GetPoint(3, p);
    EXPECT_EQ(p[2], 1.0) << name;
  }

  // OpenMesh reads OFF coordinates as float; the reader keeps its own doubles.
  const std::string off =
    "OFF\n4 4 0\n0.1234567890123 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  const auto o = Read(WriteText(dir + "/tetra.off", off));
  ASSERT_EQ(o.ErrorCode, 0u) << o.Message;
  o.Mesh->GetPoint(0, p);
  EXPECT_EQ(p[0], 0.1234567890123);
}

TEST(MeshReader, MissingDirectoryAndExtension)
{
  const std::string dir = OutputDir("bad");
  ExpectBadInput(dir + "/does_not_exist.stl", "no such file");
  std::filesystem::create_directories(dir + "/folder.stl");
  ExpectBadInput(dir + "/folder.stl", "directory");
  ExpectBadInput(WriteText(dir + "/cube.xyz", "1 2 3\n"), "unknown extension");
}

TEST(MeshReader, EmptyFiles)
{
  const std::string dir = OutputDir("bad");
  for (const char* name :
    { "empty.stl", "empty.ply", "empty.obj", "empty.off", "empty.vtp", "empty.vtk" })
  {
    ExpectBadInput(WriteText(dir + "/" + name, ""), "empty");
  }
  ExpectBadInput(WriteText(dir + "/no_facets.stl", "solid x\nendsolid x\n"), "no faces");
  ExpectBadInput(WriteBinaryStl(dir + "/zero_triangles.stl", "bin", 0, 0), "no faces");
}

TEST(MeshReader, PointsOrLinesButNoFaces)
{
  const std::string dir = OutputDir("bad");
  ExpectBadInput(WriteText(dir + "/points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"), "no faces");
  ExpectBadInput(WriteText(dir + "/wire.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\n"),
    "lines but no faces");
  ExpectBadInput(WriteText(dir + "/points.ply",
                   "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                   "property float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n"),
    "no faces");
  ExpectBadInput(WriteText(dir + "/points.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n"), "no faces");
}

TEST(MeshReader, TruncatedAndLyingBinaryStl)
{
  const std::string dir = OutputDir("bad");
  ExpectBadInput(WriteBinaryStl(dir + "/truncated.stl", "bin", -1, 7), "truncated");
  ExpectBadInput(WriteText(dir + "/short.stl", std::string(40, '\0')), "truncated");
  // 4e9 triangles claimed in a file of a few hundred bytes: refused from the
  // size check, before anything is allocated.
  const std::string lying = WriteBinaryStl(dir + "/billions.stl", "bin", 4000000000LL, 12);
  ExpectBadInput(lying, "4000000000 triangles");
  EXPECT_LT(Read(lying).Seconds, 1.0);
}

TEST(MeshReader, TruncatedBinaryPly)
{
  const std::string dir = OutputDir("bad");
  const std::string path = dir + "/truncated.ply";
  vtkNew<vtkPLYWriter> ply;
  ply->SetInputData(CubePolyData());
  ply->SetFileName(path.c_str());
  ply->SetFileTypeToBinary();
  ASSERT_EQ(ply->Write(), 1);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 40);
  ExpectBadInput(path, "truncated PLY");
}

TEST(MeshReader, NonNumericAndNonFiniteCoordinates)
{
  const std::string dir = OutputDir("bad");
  ExpectBadInput(WriteText(dir + "/text.obj", Obj(false, "", "1 abc 0")), "non-numeric");
  ExpectBadInput(WriteText(dir + "/nan.obj", Obj(false, "", "1 nan 0")), "non-finite");
  ExpectBadInput(WriteText(dir + "/inf.obj", Obj(false, "", "1 1 inf")), "non-finite");
  ExpectBadInput(WriteText(dir + "/text.stl", AsciiStl("1 x 0")), "non-numeric");
  ExpectBadInput(WriteText(dir + "/nan.stl", AsciiStl("1 NaN 0")), "non-finite");
  ExpectBadInput(WriteBinaryStl(dir + "/nan_binary.stl", "bin", -1, -1, NAN, true), "non-finite");
  ExpectBadInput(
    WriteBinaryStl(dir + "/inf_binary.stl", "bin", -1, -1, INFINITY, true), "non-finite");
  ExpectBadInput(WriteText(dir + "/text.ply", AsciiPly("0 one 0")), "non-numeric");
  ExpectBadInput(WriteText(dir + "/nan.ply", AsciiPly("0 nan 0")), "non-finite");
  std::string off = Off();
  off.replace(off.find("1.000000 0.000000 0.000000"), 8, "1.0e+x00");
  ExpectBadInput(WriteText(dir + "/text.off", off), "non-numeric");
}

TEST(MeshReader, FaceIndices)
{
  const std::string dir = OutputDir("bad");
  ExpectBadInput(WriteText(dir + "/index_high.obj", Obj(false, "f 1 2 9\n")), "out of range");
  ExpectBadInput(
    WriteText(dir + "/index_low.obj", Obj(false, "f -1 -2 -9\n")), "before the first vertex");
  ExpectBadInput(WriteText(dir + "/index_zero.obj", Obj(false, "f 0 1 2\n")), "index 0");
  ExpectBadInput(WriteText(dir + "/index.ply", AsciiPly("", 8)), "out of range");
  ExpectBadInput(WriteText(dir + "/index.off", Off("3 0 1 8\n", 7)), "out of range");
  ExpectBadInput(WriteText(dir + "/two_corners.obj", Obj(false, "f 1 2\n")), "fewer than 3");

  // A legacy file whose polygon refers to a point that does not exist.
  ExpectBadInput(WriteText(dir + "/index.vtk",
                   "# vtk DataFile Version 3.0\ncube\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n"
                   "0 0 0 1 0 0 0 1 0\nPOLYGONS 1 4\n3 0 1 7\n"),
    "out of range");
}

TEST(MeshReader, HeaderCountsBeyondFileSize)
{
  const std::string dir = OutputDir("bad");
  ExpectBadInput(WriteText(dir + "/huge.ply", AsciiPly("", -1, 1000000000LL)), "truncated");
  ExpectBadInput(
    WriteText(dir + "/huge.off", "OFF\n1000000000 2000000000 0\n0 0 0\n"), "truncated");
  ExpectBadInput(
    WriteText(dir + "/huge.vtk",
      "# vtk DataFile Version 3.0\nx\nASCII\nDATASET POLYDATA\nPOINTS 4000000000 float\n"
      "0 0 0\n"),
    "POINTS");
  ExpectBadInput(
    WriteText(dir + "/huge.vtp",
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\">\n<PolyData>\n"
      "<Piece NumberOfPoints=\"4000000000\" NumberOfPolys=\"1\">\n</Piece>\n</PolyData>\n"
      "</VTKFile>\n"),
    "NumberOfPoints");
}

TEST(MeshReader, NotTheFormatItsNameSays)
{
  const std::string dir = OutputDir("bad");
  ExpectBadInput(WriteText(dir + "/words.ply", "hello world\n"), "not a PLY file");
  ExpectBadInput(WriteText(dir + "/words.off", "hello world\n"), "not an OFF file");
  ExpectBadInput(WriteText(dir + "/text.vtk", "hello world\n"), "not a legacy VTK file");
  ExpectBadInput(WriteText(dir + "/text.vtp", "hello world\n"), "not a VTK XML");
  ExpectBadInput(WriteText(dir + "/garbage.stl", "solid but then\nsomething else\n"), "unexpected");
}
