// vtkShapeSimMeshReader: every format reads a known cube; every bad input is a
// clean failure: a one-line VTK error naming the defect, an input-defect error
// code (VTK's file codes or BadInput), RequestData returning 0.
#include "IOTestFiles.h"

#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimMeshReader.h"

#include "vtkCellArray.h"
#include "vtkErrorCode.h"
#include "vtkExecutive.h"
#include "vtkIdList.h"
#include "vtkMassProperties.h"
#include "vtkNew.h"
#include "vtkPLYWriter.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkPolyDataWriter.h"
#include "vtkSphereSource.h"
#include "vtkStripper.h"
#include "vtkTriangleFilter.h"
#include "vtkXMLPolyDataReader.h"
#include "vtkXMLPolyDataWriter.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <vector>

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
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(reader);
  reader->SetFileName(path.c_str());
  const auto start = std::chrono::steady_clock::now();
  reader->Update();
  const double seconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  auto mesh = vtkSmartPointer<vtkPolyData>::New();
  mesh->ShallowCopy(reader->GetOutput());
  EXPECT_EQ(errors->HasErrors(), reader->GetErrorCode() != 0) << errors->GetFirstError();
  return { mesh, reader->GetErrorCode(), errors->GetFirstError(), reader->GetFormat(), seconds };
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
  EXPECT_TRUE(vtkShapeSimErrorCode::IsInputDefect(r.ErrorCode)) << r.ErrorCode;
  EXPECT_EQ(r.Mesh->GetNumberOfPoints(), 0);
  EXPECT_FALSE(r.Message.empty());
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

// Each kind of failure has its code: VTK's for what is wrong with the file,
// ShapeSim's BadInput for a well-formed file without a surface.
TEST(MeshReader, ErrorCodesAndMessages)
{
  const std::string dir = OutputDir("codes");
  std::filesystem::create_directories(dir + "/folder.stl");
  struct Case
  {
    std::string Path;
    unsigned long Code;
    std::string Message;
  };
  const std::vector<Case> cases = {
    { "", vtkErrorCode::NoFileNameError, "no file name given" },
    { dir + "/missing.stl", vtkErrorCode::FileNotFoundError, "no such file" },
    { dir + "/folder.stl", vtkErrorCode::CannotOpenFileError, "is a directory, not a mesh file" },
    { WriteText(dir + "/cube.xyz", "1 2 3\n"),
      vtkErrorCode::UnrecognizedFileTypeError,
      "unknown extension '.xyz' (supported: .stl .ply .obj .off .vtp .vtk, any case)" },
    { WriteText(dir + "/empty.ply", ""),
      vtkErrorCode::PrematureEndOfFileError,
      "empty file (0 bytes)" },
    { WriteBinaryStl(dir + "/truncated.stl", "bin", -1, 7),
      vtkErrorCode::PrematureEndOfFileError,
      "truncated binary STL" },
    { WriteText(dir + "/words.ply", "hello world\n"),
      vtkErrorCode::FileFormatError,
      "not a PLY file" },
    { WriteText(dir + "/points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"),
      vtkShapeSimErrorCode::BadInput,
      "no faces" },
  };
  for (const Case& c : cases)
  {
    SCOPED_TRACE(c.Path);
    vtkNew<vtkShapeSimMeshReader> reader;
    vtkNew<vtkShapeSimErrorObserver> errors;
    errors->ObserveErrorsOf(reader);
    reader->SetFileName(c.Path.empty() ? nullptr : c.Path.c_str());
    // RequestData fails (0), which the executive's Update returns.
    EXPECT_EQ(reader->GetExecutive()->Update(), 0);
    EXPECT_EQ(reader->GetErrorCode(), c.Code);
    ASSERT_EQ(errors->GetErrors().size(), 1u);
    // The message names the defect; the file is the reader's FileName.
    EXPECT_NE(errors->GetFirstError().find(c.Message), std::string::npos)
      << errors->GetFirstError();
    EXPECT_EQ(reader->GetOutput()->GetNumberOfPoints(), 0);
  }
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

// ------------------------------------------------------------ hostile input
// Cases a seeded fuzzer found to crash, hang, blow up memory or read wrongly
// through VTK's own readers (issue 14); each must now read right or fail
// cleanly, at once, on one line.
namespace
{
std::string PlyWithFaceCount(const std::string& count)
{
  std::string text = AsciiPly();
  // The first face line: "4 0 3 2 1" -> "<count> 0 3 2 1".
  const size_t header = text.find("end_header\n") + 11;
  size_t face = header;
  for (int line = 0; line < 8; ++line)
  {
    face = text.find('\n', face) + 1;
  }
  return text.replace(face, 1, count);
}

std::string LegacyCube(const std::string& polygonsLine, const std::string& pointsLine = "")
{
  std::string text = "# vtk DataFile Version 3.0\ncube\nASCII\nDATASET POLYDATA\n";
  text += pointsLine.empty() ? "POINTS 8 float\n" : pointsLine + "\n";
  for (const auto& p : CubePoints())
  {
    text += std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(p[2]) + "\n";
  }
  text += polygonsLine + "\n";
  for (const auto& q : CubeQuads())
  {
    text += "4 " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " + std::to_string(q[2]) +
            " " + std::to_string(q[3]) + "\n";
  }
  return text;
}
}

TEST(MeshReader, HostilePlyListCountsAndLayouts)
{
  const std::string dir = OutputDir("hostile");
  ExpectBadInput(WriteText(dir + "/count0.ply", PlyWithFaceCount("0")), "0 vertices");
  ExpectBadInput(WriteText(dir + "/count2.ply", PlyWithFaceCount("2")), "2 vertices");
  ExpectBadInput(WriteText(dir + "/count255.ply", PlyWithFaceCount("255")), "past the end");
  ExpectBadInput(WriteText(dir + "/count1e9.ply", PlyWithFaceCount("1000000000")), "past the end");
  ExpectBadInput(WriteText(dir + "/count-1.ply", PlyWithFaceCount("-1")), "negative list count");
  ExpectBadInput(WriteText(dir + "/count4g.ply", PlyWithFaceCount("4294967295")), "past the end");
  ExpectBadInput(WriteText(dir + "/float_count.ply", PlyWithFaceCount("4.5")), "non-integer");

  // Faces before vertices, and a comment that says end_header, are valid PLY.
  std::string faceFirst = AsciiPly();
  const size_t vertexAt = faceFirst.find("element vertex");
  const size_t faceAt = faceFirst.find("element face");
  const size_t endAt = faceFirst.find("end_header");
  const std::string vertexDecl = faceFirst.substr(vertexAt, faceAt - vertexAt);
  const std::string faceDecl = faceFirst.substr(faceAt, endAt - faceAt);
  std::string body = faceFirst.substr(endAt + 11);
  size_t split = 0;
  for (int line = 0; line < 8; ++line)
  {
    split = body.find('\n', split) + 1;
  }
  faceFirst = faceFirst.substr(0, vertexAt) + faceDecl + vertexDecl + "end_header\n" +
              body.substr(split) + body.substr(0, split);
  ExpectCube(WriteText(dir + "/face_first.ply", faceFirst), "ply");
  std::string comment = AsciiPly();
  comment.insert(comment.find("element"), "comment an end_header inside a comment\n");
  ExpectCube(WriteText(dir + "/comment_end_header.ply", comment), "ply");

  // Truncated by one byte, and one byte too many.
  vtkNew<vtkPLYWriter> ply;
  ply->SetInputData(CubePolyData());
  ply->SetFileName((dir + "/binary.ply").c_str());
  ply->SetFileTypeToBinary();
  ASSERT_EQ(ply->Write(), 1);
  std::ifstream in(dir + "/binary.ply", std::ios::binary);
  const std::string binary((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ExpectBadInput(
    WriteText(dir + "/short_by_one.ply", binary.substr(0, binary.size() - 1)), "truncated");
  ExpectBadInput(WriteText(dir + "/long_by_one.ply", binary + "x"), "after the last record");
  std::string bigEndian = binary;
  bigEndian.replace(bigEndian.find("binary_little_endian"), 20, "binary_big_endian");
  EXPECT_EQ(Read(WriteText(dir + "/wrong_endian.ply", bigEndian)).ErrorCode,
    static_cast<unsigned long>(vtkErrorCode::FileFormatError));
}

TEST(MeshReader, PrismWithThousandGonCapsIsClosed)
{
  const int n = 1000;
  std::string text = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(2 * n) +
                     "\nproperty double x\nproperty double y\nproperty double z\nelement face " +
                     std::to_string(n + 2) +
                     "\nproperty list ushort int vertex_indices\nend_header\n";
  char line[128];
  for (int z = 0; z < 2; ++z)
  {
    for (int i = 0; i < n; ++i)
    {
      const double a = 2 * 3.14159265358979323846 * i / n;
      std::snprintf(line, sizeof line, "%.17g %.17g %d\n", std::cos(a), std::sin(a), z);
      text += line;
    }
  }
  text += std::to_string(n);
  for (int i = n - 1; i >= 0; --i)
  {
    text += " " + std::to_string(i);
  }
  text += "\n" + std::to_string(n);
  for (int i = 0; i < n; ++i)
  {
    text += " " + std::to_string(n + i);
  }
  text += "\n";
  for (int i = 0; i < n; ++i)
  {
    const int j = (i + 1) % n;
    text += "4 " + std::to_string(i) + " " + std::to_string(j) + " " + std::to_string(n + j) + " " +
            std::to_string(n + i) + "\n";
  }
  const auto r = Read(WriteText(OutputDir("hostile") + "/prism.ply", text));
  ASSERT_EQ(r.ErrorCode, 0u) << r.Message;
  EXPECT_EQ(r.Mesh->GetNumberOfPolys(), 2 * (n - 2) + 2 * n);
  // The regular 1000-gon's area: n/2 sin(2 pi / n).
  EXPECT_NEAR(Volume(r.Mesh), n / 2.0 * std::sin(2 * 3.14159265358979323846 / n), 1e-9);
}

TEST(MeshReader, HostileLegacyVtkSizes)
{
  const std::string dir = OutputDir("hostile");
  ExpectCube(WriteText(dir + "/cube.vtk", LegacyCube("POLYGONS 6 30")), "vtk");
  ExpectCube(
    WriteText(dir + "/lowercase.vtk", LegacyCube("polygons 6 30", "points 8 float")), "vtk");
  ExpectBadInput(WriteText(dir + "/size321.vtk", LegacyCube("POLYGONS 6 321")), "321");
  ExpectBadInput(WriteText(dir + "/size29.vtk", LegacyCube("POLYGONS 6 29")), "past the section");
  ExpectBadInput(WriteText(dir + "/size31.vtk", LegacyCube("POLYGONS 6 31")), "31");
  ExpectBadInput(WriteText(dir + "/size2g.vtk", LegacyCube("POLYGONS 6 2147483647")), "bytes left");
  ExpectBadInput(WriteText(dir + "/size4g.vtk", LegacyCube("POLYGONS 6 4294967295")), "bytes left");
  ExpectBadInput(
    WriteText(dir + "/points1e9.vtk", LegacyCube("POLYGONS 6 30", "points 1e9 float")), "1e9");
  ExpectBadInput(
    WriteText(dir + "/points1e10.vtk", LegacyCube("POLYGONS 6 30", "POINTS 10000000000 float")),
    "bytes left");
  const std::string cube = LegacyCube("POLYGONS 6 30");
  for (size_t cut : { size_t(60), cube.size() / 2, cube.size() - 4 })
  {
    ExpectBadInput(WriteText(dir + "/cut" + std::to_string(cut) + ".vtk", cube.substr(0, cut)), "");
  }
  // VTK 5.1 cells: offsets that run past the connectivity or go backwards.
  const std::string v51 = "# vtk DataFile Version 5.1\nx\nASCII\nDATASET POLYDATA\nPOINTS 4 float\n"
                          "0 0 0 1 0 0 0 1 0 0 0 1\nPOLYGONS 5 12\nOFFSETS vtktypeint64\n";
  const std::string connectivity = "CONNECTIVITY vtktypeint64\n0 2 1 0 1 3 0 3 2 1 2 3\n";
  const auto ok = Read(WriteText(dir + "/tet51.vtk", v51 + "0 3 6 9 12\n" + connectivity));
  ASSERT_EQ(ok.ErrorCode, 0u) << ok.Message;
  EXPECT_NEAR(Volume(ok.Mesh), 1.0 / 6, 1e-12);
  ExpectBadInput(WriteText(dir + "/past51.vtk", v51 + "0 3 6 9 40\n" + connectivity), "offset");
  ExpectBadInput(WriteText(dir + "/back51.vtk", v51 + "0 6 3 9 12\n" + connectivity), "offset");
  ExpectBadInput(WriteText(dir + "/start51.vtk", v51 + "1 3 6 9 12\n" + connectivity), "offset");
}

TEST(MeshReader, OffDialects)
{
  const std::string dir = OutputDir("hostile");
  // 4OFF: homogeneous coordinates, divided by w.
  std::string homogeneous = "4OFF\n8 6 0\n";
  for (const auto& p : CubePoints())
  {
    homogeneous += std::to_string(2 * p[0]) + " " + std::to_string(2 * p[1]) + " " +
                   std::to_string(2 * p[2]) + " 2\n";
  }
  homogeneous += Off().substr(Off().find("4 0 3 2 1"));
  ExpectCube(WriteText(dir + "/cube.4off.off", homogeneous), "off");
  // A comment that says BINARY does not make the file binary.
  std::string comment = Off();
  comment.replace(0, 4, "OFF # written in BINARY mode, but ascii\n");
  ExpectCube(WriteText(dir + "/binary_comment.off", comment), "off");
  ExpectBadInput(WriteText(dir + "/huge.off", "OFF\n10000000000 6 0\n0 0 0\n"), "truncated OFF");
  ExpectBadInput(WriteText(dir + "/w0.off", "4OFF\n1 0 0\n1 1 1 0\n"), "w = 0");
}

TEST(MeshReader, TextEncodings)
{
  const std::string dir = OutputDir("hostile");
  std::string crlf;
  for (char c : Obj())
  {
    crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  }
  ExpectCube(WriteText(dir + "/bom.obj", "\xEF\xBB\xBF" + crlf), "obj");
  ExpectCube(WriteText(dir + "/bom.off", "\xEF\xBB\xBF" + Off()), "off");
  ExpectCube(WriteText(dir + "/bom.stl", "\xEF\xBB\xBF" + AsciiStl()), "stl-ascii");
  auto utf16 = [](const std::string& text, bool little, bool mark)
  {
    std::string out = mark ? (little ? "\xFF\xFE" : "\xFE\xFF") : "";
    for (char c : text)
    {
      out += little ? std::string(1, c) + '\0' : std::string(1, '\0') + c;
    }
    return out;
  };
  ExpectCube(WriteText(dir + "/utf16le.obj", utf16(crlf, true, true)), "obj");
  ExpectCube(WriteText(dir + "/utf16be.obj", utf16(Obj(), false, true)), "obj");
  ExpectBadInput(WriteText(dir + "/utf16_no_mark.obj", utf16(Obj(), true, false)), "UTF-16");
  ExpectBadInput(
    WriteText(dir + "/utf16_non_ascii.obj", utf16("# \xE9\n", true, true) + "\xE9"), "UTF-16");
}

TEST(MeshReader, VtpArraysAreCheckedBeforeVtkReadsThem)
{
  const std::string dir = OutputDir("hostile");
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetInputData(CubePolyData());
  writer->SetDataModeToAscii();
  writer->SetFileName((dir + "/ascii.vtp").c_str());
  ASSERT_EQ(writer->Write(), 1);
  std::ifstream in(dir + "/ascii.vtp");
  const std::string ascii((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ExpectCube(dir + "/ascii.vtp", "vtp");
  const size_t points = ascii.find('>', ascii.find("Name=\"Points\"")) + 1;
  std::string dotdot = ascii;
  dotdot.insert(points, " 1..0 ");
  ExpectBadInput(WriteText(dir + "/dotdot.vtp", dotdot), "1..0");

  writer->SetDataModeToBinary();
  writer->SetFileName((dir + "/binary.vtp").c_str());
  ASSERT_EQ(writer->Write(), 1);
  std::ifstream bin(dir + "/binary.vtp");
  const std::string binary((std::istreambuf_iterator<char>(bin)), std::istreambuf_iterator<char>());
  ExpectCube(dir + "/binary.vtp", "vtp");
  std::string bad = binary;
  const size_t at = bad.find('>', bad.find("Name=\"Points\"")) + 20;
  bad.replace(at, 3, "!*!");
  ExpectBadInput(WriteText(dir + "/bad_base64.vtp", bad), "base64");
  std::string huge = binary;
  const size_t declared = huge.find("NumberOfPoints=\"8\"");
  ASSERT_NE(declared, std::string::npos);
  huge.replace(declared, 18, "NumberOfPoints=\"10000000000\"");
  ExpectBadInput(WriteText(dir + "/huge.vtp", huge), "NumberOfPoints");
  ExpectBadInput(WriteText(dir + "/cut.vtp", binary.substr(0, binary.size() / 2)), "");

  // Offsets beyond the connectivity: VTK would allocate for the largest.
  std::string offsets = ascii;
  const size_t offsetsAt = offsets.find('>', offsets.find("Name=\"offsets\"")) + 1;
  const size_t offsetsEnd = offsets.find('<', offsetsAt);
  offsets.replace(offsetsAt, offsetsEnd - offsetsAt, "\n 4 8 12 16 20 1000000000\n");
  ExpectBadInput(WriteText(dir + "/offsets.vtp", offsets), "Verts offsets");

  // Raw appended data cut short by one value: VTK read the closing tag as
  // the last offset and allocated gigabytes for it.
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToNone();
  writer->SetFileName((dir + "/raw.vtp").c_str());
  ASSERT_EQ(writer->Write(), 1);
  ExpectCube(dir + "/raw.vtp", "vtp");
  std::ifstream rawIn(dir + "/raw.vtp", std::ios::binary);
  std::string raw((std::istreambuf_iterator<char>(rawIn)), std::istreambuf_iterator<char>());
  const size_t close = raw.rfind("</AppendedData>");
  size_t cut = close;
  while (cut > 0 && (raw[cut - 1] == '\n' || raw[cut - 1] == ' '))
  {
    --cut;
  }
  raw.erase(cut - 8, 8);
  ExpectBadInput(WriteText(dir + "/raw_short.vtp", raw), "holds at most 95");
}

// Cases made for the own VTP parser (Testing/Fuzz/make_corpus.py): bombs
// and arrays shared by many pieces are refused before the work is done.
TEST(MeshReader, VtpBombsAndSharedArraysAreRefused)
{
  const std::string corpus = std::string(SHAPESIM_SOURCE_DIR) + "/Testing/Fuzz/corpus/vtp/";
  ExpectBadInput(corpus + "hostile-lzma-bomb.vtp", "can hold");
  ExpectBadInput(corpus + "hostile-zlib-bomb.vtp", "holds at most");
  ExpectBadInput(corpus + "hostile-appended-shared-by-300-pieces.vtp", "overlap");
  ExpectBadInput(corpus + "hostile-entity-expansion.vtp", "entity");
  ExpectBadInput(corpus + "hostile-image-data-type.vtp", "not PolyData");
  const auto two = Read(corpus + "clean-two-pieces-ascii.vtp");
  ASSERT_EQ(two.ErrorCode, 0u) << two.Message;
  EXPECT_EQ(two.Mesh->GetNumberOfPoints(), 16);
  EXPECT_NEAR(Volume(two.Mesh), 2 * Volume(Read(corpus + "clean-box-ascii.vtp").Mesh), 1e-12);
  for (const auto& r : { Read(corpus + "hostile-zlib-bomb.vtp"), two })
  {
    EXPECT_LT(r.Seconds, 1.0);
  }
}

// ShapeSim's own VTP parser must read what VTK writes exactly as VTK's reader
// does, in every encoding, compressor, header type, byte order, precision,
// with several pieces and with triangle strips.
TEST(MeshReader, VtpReadsAsVtkReaderDoesInEveryEncoding)
{
  const std::string dir = OutputDir("vtp-encodings");
  vtkNew<vtkSphereSource> sphere;
  sphere->SetThetaResolution(17);
  sphere->SetPhiResolution(13);
  sphere->SetOutputPointsPrecision(vtkAlgorithm::DOUBLE_PRECISION);
  vtkNew<vtkStripper> stripper;
  stripper->SetInputConnection(sphere->GetOutputPort());
  int files = 0;
  for (int strips = 0; strips < 2; ++strips)
  {
    for (int mode = 0; mode < 4; ++mode) // ascii, binary, appended raw, appended base64
    {
      for (int compressor = 0; compressor < 4; ++compressor) // none, zlib, lz4, lzma
      {
        if (mode == 0 && compressor > 0)
        {
          continue;
        }
        for (int variant = 0; variant < 3; ++variant) // UInt32 LE, UInt64 BE, 3 pieces
        {
          vtkNew<vtkXMLPolyDataWriter> writer;
          writer->SetInputConnection(strips ? stripper->GetOutputPort() : sphere->GetOutputPort());
          mode == 0   ? writer->SetDataModeToAscii()
          : mode == 1 ? writer->SetDataModeToBinary()
                      : writer->SetDataModeToAppended();
          writer->SetEncodeAppendedData(mode == 3);
          compressor == 0   ? writer->SetCompressorTypeToNone()
          : compressor == 1 ? writer->SetCompressorTypeToZLib()
          : compressor == 2 ? writer->SetCompressorTypeToLZ4()
                            : writer->SetCompressorTypeToLZMA();
          writer->SetBlockSize(256); // several compressed blocks per array
          if (variant == 1)
          {
            writer->SetHeaderTypeToUInt64();
            writer->SetByteOrderToBigEndian();
          }
          if (variant == 2)
          {
            writer->SetNumberOfPieces(3);
          }
          const std::string path = dir + "/sphere-" + std::to_string(strips) +
                                   std::to_string(mode) + std::to_string(compressor) +
                                   std::to_string(variant) + ".vtp";
          writer->SetFileName(path.c_str());
          ASSERT_EQ(writer->Write(), 1) << path;

          SCOPED_TRACE(path);
          vtkNew<vtkXMLPolyDataReader> vtkReader;
          vtkReader->SetFileName(path.c_str());
          vtkNew<vtkTriangleFilter> triangles;
          triangles->SetInputConnection(vtkReader->GetOutputPort());
          triangles->Update();
          vtkPolyData* expected = triangles->GetOutput();
          const auto r = Read(path);
          ASSERT_EQ(r.ErrorCode, 0u) << r.Message;
          ASSERT_EQ(r.Mesh->GetNumberOfPoints(), expected->GetNumberOfPoints());
          ASSERT_EQ(r.Mesh->GetNumberOfPolys(), expected->GetNumberOfPolys());
          for (vtkIdType i = 0; i < expected->GetNumberOfPoints(); ++i)
          {
            double a[3], b[3];
            r.Mesh->GetPoint(i, a);
            expected->GetPoint(i, b);
            ASSERT_TRUE(a[0] == b[0] && a[1] == b[1] && a[2] == b[2]) << "point " << i;
          }
          vtkNew<vtkIdList> got, want;
          for (vtkIdType c = 0; c < expected->GetNumberOfPolys(); ++c)
          {
            r.Mesh->GetCellPoints(c, got);
            expected->GetCellPoints(c, want);
            ASSERT_EQ(got->GetNumberOfIds(), want->GetNumberOfIds());
            for (vtkIdType k = 0; k < want->GetNumberOfIds(); ++k)
            {
              ASSERT_EQ(got->GetId(k), want->GetId(k)) << "cell " << c;
            }
          }
          ++files;
        }
      }
    }
  }
  EXPECT_EQ(files, 78);
}

TEST(MeshReader, CoordinatesOutsideTheComputableRange)
{
  const std::string dir = OutputDir("hostile");
  auto scaled = [](double s)
  {
    std::string text;
    for (const auto& p : CubePoints())
    {
      char line[128];
      std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", s * p[0], s * p[1], s * p[2]);
      text += line;
    }
    return text + Obj().substr(Obj().find("f "));
  };
  for (double s : { 1e-12, 1e15 })
  {
    const auto r = Read(WriteText(dir + "/scaled_ok.obj", scaled(s)));
    ASSERT_EQ(r.ErrorCode, 0u) << r.Message;
    EXPECT_NEAR(Volume(r.Mesh) / (s * s * s), 1.0, 1e-9);
  }
  ExpectBadInput(WriteText(dir + "/scaled_1e30.obj", scaled(1e30)), "supported range");
  ExpectBadInput(WriteText(dir + "/scaled_1e62.obj", scaled(1e62)), "supported range");
  ExpectBadInput(WriteText(dir + "/scaled_1e-30.obj", scaled(1e-30)), "supported size");
}

// The fuzz corpus's clean files (Testing/Fuzz/make_corpus.py: closed meshes in
// every encoding of every format) must read: the fuzz targets only catch
// crashes, so a wrong refusal would pass them.
TEST(MeshReader, FuzzCorpusCleanFilesAreRead)
{
  const std::filesystem::path corpus =
    std::filesystem::path(SHAPESIM_SOURCE_DIR) / "Testing/Fuzz/corpus";
  int files = 0;
  // The mesh formats' corpora (corpus/index and corpus/labels are the
  // collection targets' own).
  for (const char* format : { "stl", "obj", "off", "ply", "vtp", "vtk" })
  {
    for (const auto& entry : std::filesystem::directory_iterator(corpus / format))
    {
      if (entry.path().filename().string().rfind("clean-", 0) != 0)
      {
        continue;
      }
      SCOPED_TRACE(entry.path().string());
      const auto r = Read(entry.path().string());
      EXPECT_EQ(r.ErrorCode, 0u) << r.Message;
      EXPECT_GT(r.Mesh->GetNumberOfPolys(), 0);
      ++files;
    }
  }
  EXPECT_GE(files, 30);
}
