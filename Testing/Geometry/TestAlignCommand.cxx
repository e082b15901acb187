// `shapesim align` end to end: JSON contract, the transform it prints, the
// atomically written output, warnings, and bad input (exit 2, no file).
#include "GeometryTestShapes.h"

#include "vtkSphereSource.h"
#include "vtkXMLPolyDataReader.h"
#include "vtkXMLPolyDataWriter.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <sys/wait.h>

using namespace geometrytest;

namespace
{
struct CliRun
{
  int ExitCode = -1;
  std::string Stdout;
  std::string Stderr;
};

std::string Scratch(const std::string& name)
{
  const std::string dir = std::string(SHAPESIM_TEST_OUTPUT) + "/GeometryAlignCli";
  std::filesystem::create_directories(dir);
  return dir + "/" + name;
}

std::string ReadText(const std::string& path)
{
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Runs shapesim with a hard time limit (a hang is killed: exit 137).
CliRun RunShapesim(const std::string& arguments, int limitSeconds = 60)
{
  static int counter = 0;
  const std::string errFile = Scratch("stderr_" + std::to_string(counter++) + ".txt");
  const std::string command = "timeout -s KILL " + std::to_string(limitSeconds) + " '" +
                              SHAPESIM_EXECUTABLE + "' " + arguments + " 2>'" + errFile + "'";
  CliRun run;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe)
    return run;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0)
    run.Stdout.append(buffer, n);
  const int status = pclose(pipe);
  run.ExitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  run.Stderr = ReadText(errFile);
  return run;
}

void Write(vtkPolyData* mesh, const std::string& path)
{
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetFileName(path.c_str());
  writer->SetInputData(mesh);
  ASSERT_EQ(writer->Write(), 1);
}

vtkSmartPointer<vtkPolyData> Read(const std::string& path)
{
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->DeepCopy(reader->GetOutput());
  return out;
}
}

TEST(AlignCommand, JsonTransformAndOutput)
{
  auto fixed = MakeTube(2.0, 0.8, 0.3, 0.3, 0.4, 0.5);
  std::mt19937_64 rng(41);
  auto moved = Transformed(fixed, RandomRotation(rng), 1.7, { 30, -20, 10 });
  const std::string a = Scratch("tube_moved.vtp"), b = Scratch("tube.vtp");
  const std::string out = Scratch("tube_aligned.vtp");
  Write(moved, a);
  Write(fixed, b);
  std::filesystem::remove(out);

  const CliRun run = RunShapesim("align '" + a + "' '" + b + "' -o '" + out + "' --json -q");
  ASSERT_EQ(run.ExitCode, 0) << run.Stderr;
  const auto json = nlohmann::json::parse(run.Stdout);
  ASSERT_EQ(json["transform"].size(), 16u);
  EXPECT_EQ(json["case"], "distinct");
  EXPECT_EQ(json["candidates"].size(), 4u);
  EXPECT_NEAR(json["scale"].get<double>(), 1 / 1.7, 1e-9);
  EXPECT_LT(json["symmetric_difference"].get<double>(), 0.01);
  EXPECT_TRUE(json["warnings"].empty());
  double best = 1e300;
  for (const auto& c : json["candidates"])
    best = std::min(best, c["symmetric_difference"].get<double>());
  EXPECT_DOUBLE_EQ(best, json["symmetric_difference"].get<double>());

  // The printed row-major transform maps A's points onto B's.
  const auto t = json["transform"].get<std::vector<double>>();
  EXPECT_DOUBLE_EQ(t[12], 0.0);
  EXPECT_DOUBLE_EQ(t[15], 1.0);
  double sum = 0;
  for (vtkIdType i = 0; i < moved->GetNumberOfPoints(); ++i)
  {
    double p[3], q[3];
    moved->GetPoint(i, p);
    fixed->GetPoint(i, q);
    for (int r = 0; r < 3; ++r)
    {
      const double x = t[4 * r] * p[0] + t[4 * r + 1] * p[1] + t[4 * r + 2] * p[2] + t[4 * r + 3];
      sum += (x - q[r]) * (x - q[r]);
    }
  }
  EXPECT_LT(std::sqrt(sum / moved->GetNumberOfPoints()), 1e-6);

  // The written surface is A aligned (the validator may have merged points,
  // so compare extents rather than vertex lists).
  ASSERT_TRUE(std::filesystem::exists(out));
  auto aligned = Read(out);
  double ba[6], bb[6];
  aligned->GetBounds(ba);
  fixed->GetBounds(bb);
  for (int i = 0; i < 6; ++i)
    EXPECT_NEAR(ba[i], bb[i], 1e-6);
  // Nothing but the output was left in the directory by the atomic write.
  for (const auto& entry : std::filesystem::directory_iterator(Scratch("")))
    EXPECT_EQ(entry.path().filename().string().rfind(".shapesim-", 0), std::string::npos)
      << entry.path();
}

TEST(AlignCommand, SphereLikeWarns)
{
  vtkNew<vtkSphereSource> sphere;
  sphere->SetThetaResolution(20);
  sphere->SetPhiResolution(12);
  sphere->Update();
  const std::string a = Scratch("sphere_a.vtp"), b = Scratch("sphere_b.vtp");
  Write(sphere->GetOutput(), b);
  auto moved = Transformed(sphere->GetOutput(), Rotation({ 1, 1, 0 }, 0.3), 2.0, { 1, 2, 3 });
  Write(moved, a);
  const CliRun run =
    RunShapesim("align '" + a + "' '" + b + "' --json --resolution 24 --spherical-samples 32");
  ASSERT_EQ(run.ExitCode, 0) << run.Stderr;
  const auto json = nlohmann::json::parse(run.Stdout);
  EXPECT_EQ(json["case"], "spherical");
  EXPECT_FALSE(json["warnings"].empty());
  EXPECT_NE(run.Stderr.find("warning"), std::string::npos) << run.Stderr;
  EXPECT_NEAR(json["scale"].get<double>(), 0.5, 1e-9);
}

TEST(AlignCommand, OpenSurfaceIsRejectedWithoutOutput)
{
  // A box with one face missing: not a closed surface.
  auto box = MakeBox(1, 2, 3);
  vtkNew<vtkCellArray> cells;
  vtkIdType n;
  const vtkIdType* ids;
  box->GetPolys()->InitTraversal();
  int k = 0;
  while (box->GetPolys()->GetNextCell(n, ids))
    if (k++ >= 2)
      cells->InsertNextCell(n, ids);
  box->SetPolys(cells);
  const std::string open = Scratch("open_box.vtp"), good = Scratch("good_box.vtp");
  Write(box, open);
  Write(MakeBox(1, 2, 3), good);
  const std::string out = Scratch("never_written.vtp");
  std::filesystem::remove(out);
  // --strict: since the winding-number fallback an open box is aligned by
  // default (inside/outside by winding number); strict keeps the refusal.
  const CliRun run =
    RunShapesim("align '" + open + "' '" + good + "' -o '" + out + "' --json --strict");
  EXPECT_EQ(run.ExitCode, 2) << run.Stderr;
  EXPECT_TRUE(run.Stdout.empty()) << run.Stdout;
  EXPECT_NE(run.Stderr.find("open_box.vtp"), std::string::npos) << run.Stderr;
  EXPECT_FALSE(std::filesystem::exists(out));
  const CliRun fallback =
    RunShapesim("align '" + open + "' '" + good + "' -o '" + out + "' --json");
  EXPECT_EQ(fallback.ExitCode, 0) << fallback.Stderr;
  EXPECT_TRUE(std::filesystem::exists(out));
}

TEST(AlignCommand, BadUsageExitsTwo)
{
  const std::string good = Scratch("good_box2.vtp");
  Write(MakeBox(1, 2, 3), good);
  EXPECT_EQ(RunShapesim("align '" + good + "'").ExitCode, 2);
  EXPECT_EQ(RunShapesim("align '" + good + "' '" + good + "' --resolution 2").ExitCode, 2);
  EXPECT_EQ(RunShapesim("align '" + good + "' '" + Scratch("missing.vtp") + "'").ExitCode, 2);
  const CliRun noDir =
    RunShapesim("align '" + good + "' '" + good + "' -o '" + Scratch("no/such/dir/x.vtp") + "'");
  EXPECT_EQ(noDir.ExitCode, 2) << noDir.Stderr;
}
