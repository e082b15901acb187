// shapesim compare end to end: the JSON contract, every output file read back
// and checked against the JSON, and bad input leaving nothing behind.
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPNGReader.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkXMLImageDataReader.h"
#include "vtkXMLPolyDataReader.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <unistd.h>

namespace fs = std::filesystem;

namespace
{
const std::string Exe = SHAPESIM_EXECUTABLE;
// ctest runs each test in its own process, possibly at the same time: each
// process works in its own folder.
const fs::path Out =
  fs::path(SHAPESIM_TEST_OUTPUT) / ("compare_command-" + std::to_string(getpid()));

struct Result
{
  int Code = -1;
  std::string Stdout;
  std::string Stderr;
};

Result RunShapesim(const std::string& arguments)
{
  const fs::path err = Out / "stderr.txt";
  const std::string command = Exe + " " + arguments + " 2>" + err.string();
  Result result;
  FILE* pipe = popen(command.c_str(), "r");
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
  {
    result.Stdout.append(buffer.data(), n);
  }
  const int status = pclose(pipe);
  result.Code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err);
  std::stringstream text;
  text << in.rdbuf();
  result.Stderr = text.str();
  return result;
}

class CompareCommand : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    fs::create_directories(Out);
    ASSERT_EQ(
      RunShapesim("generate banana --radius 0.3 --length 2 --bend 1.3 --random-pose 21 -o " +
                  (Out / "banana.vtp").string())
        .Code,
      0);
    ASSERT_EQ(
      RunShapesim("generate apple --random-pose 22 -o " + (Out / "apple.ply").string()).Code, 0);
  }
};
}

TEST_F(CompareCommand, JsonAndEveryOutputFileAgree)
{
  const fs::path dir = Out / "banana_vs_apple";
  fs::remove_all(dir);
  Result run =
    RunShapesim("compare " + (Out / "banana.vtp").string() + " " + (Out / "apple.ply").string() +
                " --resolution 48 --bins 100 --json --out " + dir.string());
  ASSERT_EQ(run.Code, 0) << run.Stderr;
  const auto report = nlohmann::json::parse(run.Stdout);
  for (const char* key : { "nve",
         "nve_ab",
         "nve_ba",
         "mean_exterior_distance_ab",
         "mean_exterior_distance_ba",
         "transform",
         "symmetric_difference",
         "resolution",
         "backend",
         "timings" })
  {
    EXPECT_TRUE(report.contains(key)) << key;
  }
  EXPECT_EQ(report["transform"].size(), 16u);
  EXPECT_NEAR(report["nve"].get<double>(),
    report["nve_ab"].get<double>() + report["nve_ba"].get<double>(),
    1e-9);
  EXPECT_GT(report["nve"].get<double>(), 1.0); // a banana is no apple
  EXPECT_EQ(report["backend"], "exact");

  // report.json holds the same numbers.
  std::ifstream saved(dir / "report.json");
  const auto written = nlohmann::json::parse(saved);
  EXPECT_EQ(written["nve"], report["nve"]);

  // Surfaces with deviation maps.
  for (const char* name : { "A_aligned.vtp", "B.vtp" })
  {
    vtkNew<vtkXMLPolyDataReader> reader;
    reader->SetFileName((dir / name).string().c_str());
    reader->Update();
    vtkPolyData* surface = reader->GetOutput();
    EXPECT_GT(surface->GetNumberOfCells(), 100) << name;
    vtkDataArray* distance = surface->GetPointData()->GetArray("SignedDistance");
    ASSERT_NE(distance, nullptr) << name;
    EXPECT_LT(distance->GetRange()[0], 0.0) << name;
    EXPECT_GT(distance->GetRange()[1], 0.0) << name;
  }

  // Both fields and occupancies on the grid the JSON names.
  vtkNew<vtkXMLImageDataReader> image;
  image->SetFileName((dir / "fields.vti").string().c_str());
  image->Update();
  int dims[3];
  image->GetOutput()->GetDimensions(dims);
  for (int k = 0; k < 3; ++k)
  {
    EXPECT_EQ(dims[k], report["grid"][k].get<int>());
  }
  // --resolution counts grid points along the longest side.
  EXPECT_EQ(std::max({ dims[0], dims[1], dims[2] }), 48);
  for (const char* name : { "SignedDistanceA", "SignedDistanceB", "OccupancyA", "OccupancyB" })
  {
    vtkDataArray* array = image->GetOutput()->GetPointData()->GetArray(name);
    ASSERT_NE(array, nullptr) << name;
    EXPECT_EQ(array->GetNumberOfTuples(), vtkIdType(dims[0]) * dims[1] * dims[2]);
  }

  // Histograms: header plus one row per bin, cumulative, ending at d_max = 1.
  std::ifstream csv(dir / "histograms.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "offset,h_A,h_B");
  int rows = 0;
  double previousA = 0.0, offset = 0.0, hA = 0.0, hB = 0.0;
  char comma;
  while (std::getline(csv, line))
  {
    std::istringstream fields(line);
    fields >> offset >> comma >> hA >> comma >> hB;
    EXPECT_GE(hA, previousA);
    EXPECT_LE(hA, 1.0);
    EXPECT_LE(hB, 1.0);
    previousA = hA;
    ++rows;
  }
  EXPECT_EQ(rows, 100);
  EXPECT_NEAR(offset, 1.0, 1e-12);

  for (const char* name : { "histograms.png", "compare.png" })
  {
    vtkNew<vtkPNGReader> png;
    ASSERT_TRUE(png->CanReadFile((dir / name).string().c_str())) << name;
    png->SetFileName((dir / name).string().c_str());
    png->Update();
    int size[3];
    png->GetOutput()->GetDimensions(size);
    EXPECT_GE(size[0], 600) << name;
    EXPECT_GE(size[1], 400) << name;
  }

  // Running again replaces the earlier output directory as a whole.
  run =
    RunShapesim("compare " + (Out / "banana.vtp").string() + " " + (Out / "banana.vtp").string() +
                " --resolution 32 --json -q --out " + dir.string());
  ASSERT_EQ(run.Code, 0) << run.Stderr;
  std::ifstream again(dir / "report.json");
  EXPECT_EQ(nlohmann::json::parse(again)["nve"].get<double>(), 0.0);
  for (const auto& entry : fs::directory_iterator(Out))
  {
    EXPECT_EQ(entry.path().filename().string().find(".banana_vs_apple."), std::string::npos)
      << "left behind: " << entry.path();
  }
}

TEST_F(CompareCommand, BadInputLeavesNoOutput)
{
  const fs::path dir = Out / "never";
  fs::remove_all(dir);
  Result run = RunShapesim("compare " + (Out / "missing.stl").string() + " " +
                           (Out / "apple.ply").string() + " --out " + dir.string());
  EXPECT_EQ(run.Code, 2);
  EXPECT_NE(run.Stderr.find("missing.stl"), std::string::npos) << run.Stderr;
  EXPECT_FALSE(fs::exists(dir));

  // A file that is not a surface.
  {
    std::ofstream junk(Out / "junk.obj");
    junk << "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\n";
  }
  run = RunShapesim("compare " + (Out / "junk.obj").string() + " " + (Out / "apple.ply").string() +
                    " --out " + dir.string());
  EXPECT_EQ(run.Code, 2);
  EXPECT_NE(run.Stderr.find("junk.obj"), std::string::npos) << run.Stderr;
  EXPECT_FALSE(fs::exists(dir));

  // An existing directory that is not an earlier compare output is not replaced.
  fs::create_directories(dir);
  {
    std::ofstream keep(dir / "precious.txt");
    keep << "mine\n";
  }
  run = RunShapesim("compare " + (Out / "banana.vtp").string() + " " +
                    (Out / "apple.ply").string() + " --resolution 32 --out " + dir.string());
  EXPECT_EQ(run.Code, 2);
  EXPECT_TRUE(fs::exists(dir / "precious.txt"));
  EXPECT_FALSE(fs::exists(dir / "report.json"));

  // Usage errors.
  EXPECT_EQ(RunShapesim("compare " + (Out / "banana.vtp").string()).Code, 2);
  EXPECT_EQ(RunShapesim("compare " + (Out / "banana.vtp").string() + " " +
                        (Out / "apple.ply").string() + " --backend magic")
              .Code,
    2);
  EXPECT_EQ(RunShapesim("compare --help").Code, 0);
}
