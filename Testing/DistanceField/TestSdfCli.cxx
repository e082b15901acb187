// shapesim sdf: the .vti it writes reads back with the SignedDistance array
// and the right values; --canonical gives a grid symmetric about the origin;
// bad input exits 2 naming the file and leaves no output.
#include "ShapeSimTestGLBackends.h"

#include "vtkCubeSource.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkSTLWriter.h"
#include "vtkTriangleFilter.h"
#include "vtkXMLImageDataReader.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace
{
struct Result
{
  int ExitCode = -1;
  std::string Out, Err;
};

// Runs shapesim with `arguments` (no DISPLAY), capturing stdout and stderr.
Result Shapesim(const std::string& arguments)
{
  // One stderr file per test process: ctest runs them in parallel.
  const fs::path err =
    fs::path(SHAPESIM_TEST_OUTPUT) / ("sdf-cli-stderr-" + std::to_string(getpid()) + ".txt");
  const std::string command = "env -u DISPLAY '" + std::string(SHAPESIM_EXECUTABLE) + "' " +
                              arguments + " 2>'" + err.string() + "'";
  Result result;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe)
  {
    return result;
  }
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
  {
    result.Out.append(buffer.data(), n);
  }
  const int status = pclose(pipe);
  result.ExitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err);
  std::stringstream text;
  text << in.rdbuf();
  result.Err = text.str();
  return result;
}

// A 2 x 1 x 1.5 box centred at (1, 2, 3), written as STL.
std::string WriteBox()
{
  const fs::path path =
    fs::path(SHAPESIM_TEST_OUTPUT) / ("sdf-cli-box-" + std::to_string(getpid()) + ".stl");
  vtkNew<vtkCubeSource> cube;
  cube->SetCenter(1.0, 2.0, 3.0);
  cube->SetXLength(2.0);
  cube->SetYLength(1.0);
  cube->SetZLength(1.5);
  vtkNew<vtkTriangleFilter> triangles;
  triangles->SetInputConnection(cube->GetOutputPort());
  vtkNew<vtkSTLWriter> writer;
  writer->SetInputConnection(triangles->GetOutputPort());
  writer->SetFileName(path.c_str());
  writer->SetFileTypeToBinary();
  writer->Write();
  return path.string();
}

double BoxDistance(const double* p)
{
  const double centre[3] = { 1.0, 2.0, 3.0 }, half[3] = { 1.0, 0.5, 0.75 };
  double q[3], outside = 0.0;
  for (int a = 0; a < 3; ++a)
  {
    q[a] = std::abs(p[a] - centre[a]) - half[a];
    outside += std::max(q[a], 0.0) * std::max(q[a], 0.0);
  }
  return std::sqrt(outside) + std::min(std::max({ q[0], q[1], q[2] }), 0.0);
}

vtkSmartPointer<vtkImageData> ReadField(const std::string& path)
{
  vtkNew<vtkXMLImageDataReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  return reader->GetOutput();
}
}

TEST(SdfCli, WritesAFieldThatReadsBackWithTheExactDistances)
{
  const std::string box = WriteBox();
  const std::string out = (fs::path(SHAPESIM_TEST_OUTPUT) / "sdf-cli-box.vti").string();
  fs::remove(out);
  const Result r = Shapesim("sdf '" + box + "' -o '" + out + "' --resolution 40 --json");
  ASSERT_EQ(r.ExitCode, 0) << r.Err;
  const nlohmann::json json = nlohmann::json::parse(r.Out);
  EXPECT_EQ(json["backend"], "exact");
  EXPECT_EQ(json["dims"][0], 40); // x is the longest side
  ASSERT_TRUE(fs::exists(out));

  vtkSmartPointer<vtkImageData> field = ReadField(out);
  auto* values = vtkFloatArray::SafeDownCast(field->GetPointData()->GetArray("SignedDistance"));
  ASSERT_NE(values, nullptr);
  for (int a = 0; a < 3; ++a)
  {
    EXPECT_EQ(field->GetDimensions()[a], json["dims"][a].get<int>());
    EXPECT_NEAR(field->GetSpacing()[a], json["spacing"][a].get<double>(), 1e-12);
    EXPECT_NEAR(field->GetOrigin()[a], json["origin"][a].get<double>(), 1e-9);
  }
  const double h = field->GetSpacing()[0];
  double worst = 0.0;
  for (vtkIdType i = 0; i < field->GetNumberOfPoints(); ++i)
  {
    double p[3];
    field->GetPoint(i, p);
    worst = std::max(worst, std::abs(values->GetValue(i) - BoxDistance(p)));
  }
  EXPECT_LT(worst, 0.01 * h);
  // The default margin is cbrt(volume) = cbrt(3) beyond the bounds.
  EXPECT_LE(field->GetOrigin()[0], 0.0 - std::cbrt(3.0) + 1e-9);
}

TEST(SdfCli, CanonicalGridIsSymmetricAboutTheOrigin)
{
  const std::string box = WriteBox();
  const std::string out = (fs::path(SHAPESIM_TEST_OUTPUT) / "sdf-cli-canonical.vti").string();
  const Result r = Shapesim("sdf '" + box + "' -o '" + out + "' --resolution 33 --canonical");
  ASSERT_EQ(r.ExitCode, 0) << r.Err;
  vtkSmartPointer<vtkImageData> field = ReadField(out);
  ASSERT_NE(field->GetPointData()->GetArray("SignedDistance"), nullptr);
  const double h = field->GetSpacing()[0];
  for (int a = 0; a < 3; ++a)
  {
    const int n = field->GetDimensions()[a];
    EXPECT_NEAR(field->GetOrigin()[a], -(n - 1) / 2.0 * h, 1e-12);
  }
  // In the canonical frame the box has unit volume, its centroid at the
  // origin and its longest side on x (smallest moment), shortest on z.
  const double scale = 1.0 / std::cbrt(3.0);
  const double half[3] = { 1.0 * scale, 0.75 * scale, 0.5 * scale };
  auto* values = field->GetPointData()->GetArray("SignedDistance");
  double worst = 0.0;
  for (vtkIdType i = 0; i < field->GetNumberOfPoints(); ++i)
  {
    double p[3], q[3], outside = 0.0;
    field->GetPoint(i, p);
    for (int a = 0; a < 3; ++a)
    {
      q[a] = std::abs(p[a]) - half[a];
      outside += std::max(q[a], 0.0) * std::max(q[a], 0.0);
    }
    const double truth = std::sqrt(outside) + std::min(std::max({ q[0], q[1], q[2] }), 0.0);
    worst = std::max(worst, std::abs(values->GetTuple1(i) - truth));
  }
  EXPECT_LT(worst, 0.01 * h);
}

TEST(SdfCli, ZBufferThroughOSMesaAndEGL)
{
  const std::string box = WriteBox();
  for (const std::string& gl : shapesim_testing::BuiltGLBackends())
  {
    const std::string out =
      (fs::path(SHAPESIM_TEST_OUTPUT) / ("sdf-cli-zbuffer-" + gl + ".vti")).string();
    const Result r = Shapesim("sdf '" + box + "' -o '" + out +
                              "' --resolution 32 --backend zbuffer --gl " + gl + " --json");
    ASSERT_EQ(r.ExitCode, 0) << r.Err;
    const nlohmann::json json = nlohmann::json::parse(r.Out);
    EXPECT_EQ(json["gl"], gl);
    EXPECT_GE(json["renders"].get<int>(), 1);
    vtkSmartPointer<vtkImageData> field = ReadField(out);
    ASSERT_NE(field->GetPointData()->GetArray("SignedDistance"), nullptr) << gl;
  }
}

TEST(SdfCli, BadInputExitsTwoNamingTheFileAndWritesNothing)
{
  const std::string out = (fs::path(SHAPESIM_TEST_OUTPUT) / "sdf-cli-bad.vti").string();
  fs::remove(out);
  const std::string empty = std::string(SHAPESIM_SHARED_DATA) + "/meshes/empty.stl";
  if (fs::exists(empty))
  {
    const Result r = Shapesim("sdf '" + empty + "' -o '" + out + "'");
    EXPECT_EQ(r.ExitCode, 2);
    EXPECT_NE(r.Err.find("empty.stl"), std::string::npos) << r.Err;
    EXPECT_FALSE(fs::exists(out));
  }
  const Result missing = Shapesim("sdf /nonexistent/bone.ply -o '" + out + "'");
  EXPECT_EQ(missing.ExitCode, 2);
  EXPECT_NE(missing.Err.find("/nonexistent/bone.ply"), std::string::npos) << missing.Err;
  EXPECT_FALSE(fs::exists(out));

  // A resolution the machine cannot hold is refused before allocating.
  const Result huge = Shapesim("sdf '" + WriteBox() + "' -o '" + out + "' --resolution 90000");
  EXPECT_EQ(huge.ExitCode, 2);
  EXPECT_NE(huge.Err.find("memory"), std::string::npos) << huge.Err;
  EXPECT_FALSE(fs::exists(out));

  const Result extension = Shapesim("sdf '" + WriteBox() + "' -o field.vtk");
  EXPECT_EQ(extension.ExitCode, 2);
  EXPECT_NE(extension.Err.find(".vti"), std::string::npos) << extension.Err;

  // No leftover temporary of this target either (other tests running in
  // parallel may have live temporaries of their own in the same folder).
  for (const auto& entry : fs::directory_iterator(SHAPESIM_TEST_OUTPUT))
  {
    const std::string name = entry.path().filename().string();
    EXPECT_FALSE(
      name.find(".shapesim-") != std::string::npos && name.find("sdf-cli-bad") != std::string::npos)
      << entry.path();
  }
}
