// `shapesim props` on every shared mesh and bone, and on generated bad input:
// exit 0 with valid JSON and a positive volume, or exit 2 with one line on
// stderr naming the file -- never another code, a crash or a hang.
#include "IOTestFiles.h"

#include "vtkShapeSimMeshReader.h"

#include "vtkMassProperties.h"
#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkTransform.h"
#include "vtkTransformPolyDataFilter.h"
#include "vtkXMLPolyDataWriter.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

using namespace iotest;

namespace
{
const std::string SharedData = SHAPESIM_SHARED_DATA;

struct CliRun
{
  int ExitCode = -1;
  std::string Stdout;
  std::string Stderr;
  double Seconds = 0.0;    // wall clock
  double CpuSeconds = 0.0; // user + system time of the child: robust to a loaded machine
};

// Runs shapesim with a hard time limit (timeout(1) kills a hang: exit 124).
CliRun RunShapesim(const std::string& arguments, int limitSeconds)
{
  static int counter = 0;
  // One file per process and run: ctest runs the cases in parallel processes.
  const std::string errFile = OutputDir("cli") + "/stderr_" + std::to_string(getpid()) + "_" +
                              std::to_string(counter++) + ".txt";
  const std::string command = "timeout -s KILL " + std::to_string(limitSeconds) + " '" +
                              SHAPESIM_EXECUTABLE + "' " + arguments + " 2>'" + errFile + "'";
  CliRun run;
  rusage before{};
  getrusage(RUSAGE_CHILDREN, &before);
  const auto start = std::chrono::steady_clock::now();
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe)
  {
    return run;
  }
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0)
  {
    run.Stdout.append(buffer, n);
  }
  const int status = pclose(pipe);
  run.Seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  rusage after{};
  getrusage(RUSAGE_CHILDREN, &after);
  auto seconds = [](const timeval& t) { return t.tv_sec + 1e-6 * t.tv_usec; };
  run.CpuSeconds = seconds(after.ru_utime) + seconds(after.ru_stime) - seconds(before.ru_utime) -
                   seconds(before.ru_stime);
  run.ExitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  std::ifstream err(errFile);
  std::stringstream text;
  text << err.rdbuf();
  run.Stderr = text.str();
  return run;
}

std::string Quote(const std::string& path)
{
  return "'" + path + "'";
}

size_t Lines(const std::string& text)
{
  return static_cast<size_t>(std::count(text.begin(), text.end(), '\n'));
}

// Exit 0 with a JSON volume, or exit 2 with one stderr line naming the file.
void CheckContract(const CliRun& run, const std::string& path, int expected)
{
  const std::string name = std::filesystem::path(path).filename().string();
  ASSERT_TRUE(run.ExitCode == 0 || run.ExitCode == 2)
    << "exit " << run.ExitCode << " (crash, hang or internal error): " << run.Stderr;
  EXPECT_EQ(run.ExitCode, expected) << run.Stderr;
  if (run.ExitCode == 0)
  {
    nlohmann::json json;
    ASSERT_NO_THROW(json = nlohmann::json::parse(run.Stdout)) << run.Stdout;
    ASSERT_TRUE(json["volume"].is_number());
    EXPECT_GT(json["volume"].get<double>(), 0.0);
    EXPECT_GT(json["area"].get<double>(), 0.0);
    EXPECT_TRUE(json["watertight"].is_boolean());
    EXPECT_TRUE(json["reoriented"].is_boolean());
    EXPECT_TRUE(json["components"].is_array());
    EXPECT_FALSE(json["components"].empty());
    EXPECT_TRUE(json["defects"].is_array());
    EXPECT_GT(json["faces"].get<long long>(), 3);
    EXPECT_EQ(json["file"].get<std::string>(), path);
  }
  else if (run.ExitCode == 2)
  {
    EXPECT_TRUE(run.Stdout.empty()) << run.Stdout;
    EXPECT_EQ(Lines(run.Stderr), 1u) << run.Stderr;
    EXPECT_NE(run.Stderr.find(name), std::string::npos) << run.Stderr;
  }
}

// Closed, consistently oriented as read, and no piece removed: then the
// validated volume must be the file's own.
bool UnchangedByValidation(const nlohmann::json& json)
{
  for (const auto& d : json["defects"])
  {
    const std::string kind = d["kind"].get<std::string>();
    if (kind == "open_debris_components" || kind == "closed_debris_components")
    {
      return false;
    }
  }
  return json["watertight"].get<bool>() && !json["reoriented"].get<bool>();
}

// Volume of the reader's output by vtkMassProperties (only meaningful for
// closed, consistently oriented input).
double VtkVolume(const std::string& path)
{
  vtkNew<vtkShapeSimMeshReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkNew<vtkMassProperties> mass;
  mass->SetInputConnection(reader->GetOutputPort());
  mass->Update();
  return mass->GetVolume();
}

// Expected outcome per file of shared/data/meshes, decided by looking at each
// file: 0 = a closed surface, 2 = no closed surface in it.
const std::map<std::string, int>& ExpectedMeshes()
{
  static const std::map<std::string, int> expected{
    { "20mm-xyz-cube.stl", 0 }, // binary, closed calibration cube
    { "7_8ths_cube.stl", 0 },   // binary, closed cube with a notch
    { "angle_block.STL", 0 },   // binary with a "solid" header, closed CAD part
    { "ballA.off", 0 },
    { "ballB.off", 0 },    // closed spheres
    { "box.obj", 0 },      // closed quad box
    { "bunny.ply", 0 },    // open holes in its base: filled (2 with --strict)
    { "busted.STL", 0 },   // SolidWorks header text, closed geometry
    { "capsule.obj", 0 },  // closed, poles stored as repeated vertices
    { "comments.off", 0 }, // cube with comments and face colours
    { "cube.OBJ", 0 },     // closed cube, uppercase extension
    { "cylinder.stl", 0 }, // binary with an all-zero header, closed
    { "empty.obj", 2 },
    { "empty.ply", 2 },
    { "empty.stl", 2 },             // no geometry
    { "fandisk.obj", 0 },           // closed CAD model
    { "featuretype.STL", 0 },       // closed CAD part
    { "fuze.obj", 0 },              // closed
    { "ico4.obj", 0 },              // closed icosphere
    { "idler_riser.STL", 0 },       // closed CAD part
    { "joined_tetrahedra.obj", 0 }, // two tetrahedra glued along a face
    { "large_block.STL", 0 },       // closed block, large coordinates
    { "mirror.ply", 0 },            // closed (binary PLY)
    { "multibody.stl", 0 },         // ascii, two closed bodies
    { "negative_indices.obj", 0 },  // closed cube with relative indices
    { "not_convex.obj", 0 },        // closed, touching along edges
    { "notenoughindices.obj", 2 },  // a 2-vertex face, then a single triangle
    { "obj_points.obj", 2 },        // points only
    { "obj_wireframe.obj", 2 },     // lines only
    { "octagonal_pocket.stl", 0 },  // closed CAD part
    { "origin_inside.STL", 0 },     // closed
    { "plane.ply", 2 },             // one open quad
    { "plate_holes.STL", 0 },       // closed plate with through-holes (genus > 0)
    { "ply_empty_header.ply", 2 },  // header only
    { "ply_points_bin.ply", 2 },    // points only
    { "points_ascii.ply", 2 },      // points only
    { "quadknot.obj", 0 },          // closed knot
    { "rabbit.obj", 0 },            // closed pieces
    { "round.stl", 0 },             // closed
    { "stl_empty_ascii.stl", 2 },
    { "stl_empty_bin.stl", 2 }, // no facets
  };
  return expected;
}

std::vector<std::string> MeshNames()
{
  std::vector<std::string> names;
  for (const auto& [name, code] : ExpectedMeshes())
  {
    names.push_back(name);
  }
  return names;
}

std::vector<std::string> BoneFiles()
{
  std::vector<std::string> files;
  std::ifstream labels(SharedData + "/bones/labels.csv");
  std::string line;
  std::getline(labels, line); // header
  while (std::getline(labels, line))
  {
    if (!line.empty())
    {
      files.push_back(line.substr(0, line.find(',')));
    }
  }
  return files;
}

std::string TestName(const std::string& file)
{
  std::string name;
  for (char c : file)
  {
    name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  }
  return name;
}
}

TEST(PropsCli, TableCoversEveryMeshFile)
{
  if (!std::filesystem::is_directory(SharedData + "/meshes"))
  {
    GTEST_SKIP() << "no shared data at " << SharedData;
  }
  size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(SharedData + "/meshes"))
  {
    ++files;
    EXPECT_EQ(ExpectedMeshes().count(entry.path().filename().string()), 1u)
      << entry.path() << " has no expected outcome in the table";
  }
  EXPECT_EQ(files, ExpectedMeshes().size());
}

class SharedMesh : public testing::TestWithParam<std::string>
{
};

TEST_P(SharedMesh, ExitCodeAndJson)
{
  const std::string path = SharedData + "/meshes/" + GetParam();
  if (!std::filesystem::exists(path))
  {
    GTEST_SKIP() << "no shared data at " << path;
  }
  const int expected = ExpectedMeshes().at(GetParam());
  const CliRun run = RunShapesim("props " + Quote(path) + " --json -q", 20);
  CheckContract(run, path, expected);
  // Bad input is answered within a second of CPU time (wall time only bounds
  // hangs: the machine is shared with parallel builds).
  EXPECT_LT(expected == 2 ? run.CpuSeconds : run.Seconds, expected == 2 ? 1.0 : 15.0);
  if (run.ExitCode == 0)
  {
    const auto json = nlohmann::json::parse(run.Stdout);
    if (UnchangedByValidation(json))
    {
      const double volume = json["volume"].get<double>();
      EXPECT_NEAR(VtkVolume(path), volume, 1e-6 * volume) << "vtkMassProperties disagrees";
    }
  }
  // Without --json a short summary goes to stdout instead.
  if (expected == 0)
  {
    const CliRun text = RunShapesim("props " + Quote(path) + " -q", 20);
    EXPECT_EQ(text.ExitCode, 0);
    EXPECT_NE(text.Stdout.find("volume"), std::string::npos);
    EXPECT_FALSE(nlohmann::json::accept(text.Stdout));
  }
}

INSTANTIATE_TEST_SUITE_P(Meshes,
  SharedMesh,
  testing::ValuesIn(MeshNames()),
  [](const testing::TestParamInfo<std::string>& info) { return TestName(info.param); });

class SharedBone : public testing::TestWithParam<std::string>
{
};

TEST_P(SharedBone, UsableAndTranslationInvariant)
{
  const std::string path = SharedData + "/bones/" + GetParam();
  if (!std::filesystem::exists(path))
  {
    GTEST_SKIP() << "no shared data at " << path;
  }
  const CliRun run = RunShapesim("props " + Quote(path) + " --json -q", 60);
  CheckContract(run, path, 0);
  ASSERT_EQ(run.ExitCode, 0);
  const auto json = nlohmann::json::parse(run.Stdout);
  const double volume = json["volume"].get<double>();

  // The same surface moved by 1000 mm (double precision, so the move is exact).
  vtkNew<vtkShapeSimMeshReader> reader;
  reader->SetFileName(path.c_str());
  vtkNew<vtkTransform> shift;
  shift->Translate(1000.0, -1000.0, 1000.0);
  vtkNew<vtkTransformPolyDataFilter> move;
  move->SetInputConnection(reader->GetOutputPort());
  move->SetTransform(shift);
  move->SetOutputPointsPrecision(vtkAlgorithm::DOUBLE_PRECISION);
  const std::string moved = OutputDir("bones") + "/" + TestName(GetParam()) + "_moved.vtp";
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetInputConnection(move->GetOutputPort());
  writer->SetFileName(moved.c_str());
  ASSERT_EQ(writer->Write(), 1);
  const CliRun movedRun = RunShapesim("props " + Quote(moved) + " --json -q", 60);
  ASSERT_EQ(movedRun.ExitCode, 0) << movedRun.Stderr;
  const double movedVolume = nlohmann::json::parse(movedRun.Stdout)["volume"].get<double>();
  EXPECT_NEAR(movedVolume, volume, 1e-9 * volume);

  double shares = 0.0;
  for (const auto& c : json["components"])
  {
    shares += c["volume_share"].get<double>();
  }
  EXPECT_NEAR(shares, 1.0, 1e-9);
  if (UnchangedByValidation(json))
  {
    EXPECT_NEAR(VtkVolume(path), volume, 1e-6 * volume) << "vtkMassProperties disagrees";
  }
}

INSTANTIATE_TEST_SUITE_P(Bones,
  SharedBone,
  testing::ValuesIn(BoneFiles()),
  [](const testing::TestParamInfo<std::string>& info) { return TestName(info.param); });
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(SharedBone);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(SharedMesh);

TEST(PropsCli, GeneratedBadInputExitsTwoWithinASecond)
{
  const std::string dir = OutputDir("cli_bad");
  std::filesystem::create_directories(dir + "/a_directory.stl");
  const std::vector<std::string> files{
    dir + "/missing.stl",
    dir + "/a_directory.stl",
    WriteText(dir + "/unknown.xyz", "1 2 3\n"),
    WriteText(dir + "/empty.stl", ""),
    WriteText(dir + "/points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"),
    WriteText(dir + "/lines.obj", "v 0 0 0\nv 1 0 0\nl 1 2\n"),
    WriteBinaryStl(dir + "/truncated.stl", "bin", -1, 5),
    WriteBinaryStl(dir + "/billions.stl", "bin", 4000000000LL, 12),
    WriteText(dir + "/text.obj", Obj(false, "", "0 zero 0")),
    WriteText(dir + "/nan.stl", AsciiStl("nan 0 0")),
    WriteText(dir + "/index.obj", Obj(false, "f 1 2 99\n")),
    WriteText(dir + "/index.off", Off("3 0 1 99\n", 7)),
    WriteText(dir + "/sheet.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
  };
  for (const auto& file : files)
  {
    SCOPED_TRACE(file);
    const CliRun run = RunShapesim("props " + Quote(file) + " --json", 10);
    CheckContract(run, file, 2);
    EXPECT_LT(run.CpuSeconds, 1.0);
    EXPECT_LT(run.Seconds, 5.0);
  }
  // A good file through the same path, with negative (relative) OBJ indices.
  const std::string good = WriteText(dir + "/relative.obj", Obj(true));
  const CliRun run = RunShapesim("props " + Quote(good) + " --json", 10);
  CheckContract(run, good, 0);
  EXPECT_NEAR(nlohmann::json::parse(run.Stdout)["volume"].get<double>(), 1.0, 1e-12);
}

// Not certified closed as read: the bunny's five holes in its base are filled
// with faired patches (closed again, exact path), refused as before with
// --strict (Documentation/imperfect-meshes.md).
TEST(PropsCli, StrictRefusesWhatTheFallbackRepairs)
{
  const std::string path = SharedData + "/meshes/bunny.ply";
  if (!std::filesystem::exists(path))
  {
    GTEST_SKIP() << "no shared data at " << path;
  }
  const CliRun run = RunShapesim("props " + Quote(path) + " --json -q", 60);
  ASSERT_EQ(run.ExitCode, 0) << run.Stderr;
  const auto json = nlohmann::json::parse(run.Stdout);
  EXPECT_EQ(json["inside_outside"].get<std::string>(), "closed_surface");
  bool named = false;
  for (const auto& d : json["defects"])
  {
    named = named || (d["kind"].get<std::string>() == "faired_holes" &&
                       d["action"].get<std::string>().find("faired patch") != std::string::npos);
  }
  EXPECT_TRUE(named);
  // Before the fills, {w > 1/2} of the open bunny: 0.0007525.
  EXPECT_NEAR(json["volume"].get<double>(), 0.0007525, 0.0000075);
  const CliRun strict = RunShapesim("props " + Quote(path) + " --strict --json -q", 60);
  EXPECT_EQ(strict.ExitCode, 2);
  EXPECT_NE(strict.Stderr.find("open surface"), std::string::npos) << strict.Stderr;
}
