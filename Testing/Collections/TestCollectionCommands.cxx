// shapesim index / search / matrix end to end on generated shapes: the JSON
// contract, incremental indexing, a bad file leaving the index untouched (or
// skipped with --skip-bad), refused indexes, search agreeing with the matrix,
// the CSV's header and first column, labels, groups and the pictures.
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPNGReader.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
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
  fs::path(SHAPESIM_TEST_OUTPUT) / ("collection_commands-" + std::to_string(getpid()));

struct Result
{
  int Code = -1;
  std::string Stdout;
  std::string Stderr;
};

Result RunShapesim(const std::string& arguments)
{
  const fs::path err = Out / "stderr.txt";
  const std::string command =
    "cd " + Out.string() + " && " + Exe + " " + arguments + " 2>" + err.string();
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

std::string Bytes(const fs::path& path)
{
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Relative paths (the commands run in Out): the CSV must keep them as given.
const std::vector<std::string> Shapes = { "shapes/banana1.ply",
  "shapes/banana2.vtp",
  "shapes/apple1.stl",
  "shapes/apple2.ply",
  "shapes/box.obj" };

class CollectionCommands : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    fs::remove_all(Out);
    fs::create_directories(Out / "shapes");
    const char* makers[] = { "generate banana --bend 1.0 --random-pose 1 -o ",
      "generate banana --bend 1.4 --random-pose 2 -o ",
      "generate apple --dimple 0.1 --random-pose 3 -o ",
      "generate apple --dimple 0.3 --random-pose 4 -o ",
      "generate box --size 1 0.6 0.3 --random-pose 5 -o " };
    for (size_t i = 0; i < Shapes.size(); ++i)
    {
      ASSERT_EQ(RunShapesim(makers[i] + Shapes[i] + " -q").Code, 0);
    }
    std::ofstream(Out / "shapes" / "labels.csv")
      << "file,class\nbanana1.ply,banana\nbanana2.vtp,banana\napple1.stl,apple\napple2.ply,"
         "apple\nbox.obj,box\n";
    std::ofstream(Out / "broken.stl")
      << "solid broken\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n";
  }
  static std::string Inputs()
  {
    std::string all;
    for (const auto& s : Shapes)
      all += " " + s;
    return all;
  }
};
}

TEST_F(CollectionCommands, IndexIsIncrementalAndSearchFindsEachShapeFirst)
{
  fs::remove(Out / "c.db");
  Result first = RunShapesim("index" + Inputs() + " -o c.db --resolution 16 --json -q");
  ASSERT_EQ(first.Code, 0) << first.Stderr;
  auto report = nlohmann::json::parse(first.Stdout);
  EXPECT_EQ(report["added"].size(), Shapes.size());
  EXPECT_EQ(report["entries"], Shapes.size());
  EXPECT_EQ(report["resolution"], 16);

  // Unchanged files are skipped by hash; a changed one is described again.
  Result again = RunShapesim("index" + Inputs() + " -o c.db --json -q");
  ASSERT_EQ(again.Code, 0) << again.Stderr;
  report = nlohmann::json::parse(again.Stdout);
  EXPECT_EQ(report["unchanged"].size(), Shapes.size());
  EXPECT_TRUE(report["added"].empty());
  ASSERT_EQ(
    RunShapesim("generate apple --dimple 0.35 --random-pose 4 -o shapes/apple2.ply -q").Code, 0);
  report = nlohmann::json::parse(RunShapesim("index" + Inputs() + " -o c.db --json -q").Stdout);
  EXPECT_EQ(report["updated"], nlohmann::json::array({ "shapes/apple2.ply" }));
  EXPECT_EQ(report["entries"], Shapes.size());

  for (const auto& shape : Shapes)
  {
    Result search = RunShapesim("search " + shape + " --index c.db -k 3 --json -q");
    ASSERT_EQ(search.Code, 0) << search.Stderr;
    const auto found = nlohmann::json::parse(search.Stdout);
    ASSERT_EQ(found["results"].size(), 3u);
    EXPECT_EQ(found["results"][0]["file"], shape);
    EXPECT_EQ(found["results"][0]["nve"], 0.0);
    EXPECT_EQ(found["results"][0]["rank"], 1);
    EXPECT_LE(found["results"][1]["nve"].get<double>(), found["results"][2]["nve"].get<double>());
    EXPECT_EQ(found["results"][0]["transform"].size(), 4u);
  }
  // The banana's nearest other shape is the other banana.
  const auto banana = nlohmann::json::parse(
    RunShapesim("search shapes/banana1.ply --index c.db -k 2 --json -q").Stdout);
  EXPECT_EQ(banana["results"][1]["file"], "shapes/banana2.vtp");
}

TEST_F(CollectionCommands, SearchAgreesWithTheMatrixRow)
{
  fs::remove(Out / "m.db");
  ASSERT_EQ(RunShapesim("index" + Inputs() + " -o m.db --resolution 16 -q").Code, 0);
  Result matrix =
    RunShapesim("matrix" + Inputs() + " --resolution 16 -o m.csv --png none --json -q");
  ASSERT_EQ(matrix.Code, 0) << matrix.Stderr;
  // Header row and first column are the inputs exactly as given.
  std::ifstream csv(Out / "m.csv");
  std::string line;
  std::getline(csv, line);
  std::string expected = "query";
  for (const auto& s : Shapes)
    expected += "," + s;
  EXPECT_EQ(line, expected);
  std::vector<std::vector<double>> rows;
  while (std::getline(csv, line))
  {
    std::stringstream fields(line);
    std::string field;
    std::getline(fields, field, ',');
    EXPECT_EQ(field, Shapes[rows.size()]);
    rows.emplace_back();
    while (std::getline(fields, field, ','))
      rows.back().push_back(std::stod(field));
  }
  ASSERT_EQ(rows.size(), Shapes.size());
  for (size_t i = 0; i < Shapes.size(); ++i)
  {
    EXPECT_EQ(rows[i][i], 0.0);
    const auto found = nlohmann::json::parse(
      RunShapesim("search " + Shapes[i] + " --index m.db -k 5 --json -q").Stdout);
    for (const auto& item : found["results"])
    {
      const size_t j =
        std::find(Shapes.begin(), Shapes.end(), item["file"].get<std::string>()) - Shapes.begin();
      ASSERT_LT(j, Shapes.size());
      EXPECT_NEAR(item["nve"].get<double>(), rows[i][j], 1e-6 * (1 + rows[i][j]));
    }
  }
}

TEST_F(CollectionCommands, ABadFileLeavesTheIndexAsItWas)
{
  fs::remove(Out / "b.db");
  ASSERT_EQ(
    RunShapesim("index shapes/banana1.ply shapes/apple1.stl -o b.db --resolution 16 -q").Code, 0);
  const std::string before = Bytes(Out / "b.db");
  Result bad = RunShapesim("index shapes/box.obj broken.stl -o b.db --json -q");
  EXPECT_EQ(bad.Code, 2);
  EXPECT_NE(bad.Stderr.find("broken.stl"), std::string::npos) << bad.Stderr;
  EXPECT_TRUE(bad.Stdout.empty());
  EXPECT_EQ(Bytes(Out / "b.db"), before);
  // A new index is not created at all.
  fs::remove(Out / "new.db");
  EXPECT_EQ(RunShapesim("index broken.stl -o new.db -q").Code, 2);
  EXPECT_FALSE(fs::exists(Out / "new.db"));
  // --skip-bad indexes the rest and lists what it skipped.
  Result skip = RunShapesim("index shapes/box.obj broken.stl -o b.db --skip-bad --json -q");
  ASSERT_EQ(skip.Code, 0) << skip.Stderr;
  const auto report = nlohmann::json::parse(skip.Stdout);
  ASSERT_EQ(report["skipped"].size(), 1u);
  EXPECT_EQ(report["skipped"][0]["file"], "broken.stl");
  EXPECT_EQ(report["entries"], 3);
}

TEST_F(CollectionCommands, RefusesCorruptForeignAndMismatchedIndexes)
{
  std::ofstream(Out / "junk.db")
    << "SQLite format 3 - not really, only text pretending to be one\n";
  const std::string junk = Bytes(Out / "junk.db");
  for (const std::string& command : { std::string("search shapes/box.obj --index junk.db -q"),
         std::string("index shapes/box.obj -o junk.db -q"),
         std::string("matrix --index junk.db -q") })
  {
    Result run = RunShapesim(command);
    EXPECT_EQ(run.Code, 2) << command;
    EXPECT_NE(run.Stderr.find("junk.db"), std::string::npos) << run.Stderr;
    EXPECT_NE(run.Stderr.find("not a ShapeSim index"), std::string::npos) << run.Stderr;
  }
  EXPECT_EQ(Bytes(Out / "junk.db"), junk);
  fs::remove(Out / "r.db");
  ASSERT_EQ(RunShapesim("index shapes/box.obj -o r.db --resolution 16 -q").Code, 0);
  Result other = RunShapesim("index shapes/apple1.stl -o r.db --resolution 24 -q");
  EXPECT_EQ(other.Code, 2);
  EXPECT_NE(other.Stderr.find("resolution 16"), std::string::npos) << other.Stderr;
  Result search = RunShapesim("search shapes/box.obj --index r.db --resolution 24 -q");
  EXPECT_EQ(search.Code, 2);
  EXPECT_NE(search.Stderr.find("resolution 16"), std::string::npos) << search.Stderr;
  EXPECT_EQ(RunShapesim("search shapes/box.obj --index missing.db -q").Code, 2);
}

TEST_F(CollectionCommands, LabelsGroupsAndPictures)
{
  fs::remove(Out / "l.csv");
  fs::remove(Out / "l.png");
  Result run =
    RunShapesim("matrix" + Inputs() +
                " --resolution 16 -o l.csv --labels shapes/labels.csv --group 8 --json -q");
  ASSERT_EQ(run.Code, 0) << run.Stderr;
  const auto report = nlohmann::json::parse(run.Stdout);
  const auto& retrieval = report["retrieval"];
  EXPECT_EQ(retrieval["queries"], 4); // the box is the only box
  EXPECT_EQ(retrieval["singletons"], 1);
  EXPECT_DOUBLE_EQ(retrieval["nearest_neighbour_accuracy"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(retrieval["mean_average_precision"].get<double>(), 1.0);
  EXPECT_EQ(report["groups"]["members"].size(), report["groups"]["count"].get<size_t>());
  EXPECT_GE(report["groups"]["count"].get<int>(), 2);
  vtkNew<vtkPNGReader> png;
  png->SetFileName((Out / "l.png").string().c_str());
  png->Update();
  int dims[3];
  png->GetOutput()->GetDimensions(dims);
  EXPECT_GT(dims[0], 500);

  // Without --json the metrics are printed.
  Result text =
    RunShapesim("matrix" + Inputs() + " --resolution 16 --png none --labels shapes/labels.csv -q");
  ASSERT_EQ(text.Code, 0) << text.Stderr;
  EXPECT_NE(text.Stdout.find("nearest-neighbour accuracy 1.000"), std::string::npos) << text.Stdout;
  // An input without a label is named.
  ASSERT_EQ(RunShapesim("generate sphere -o shapes/extra.ply -q").Code, 0);
  Result unlabeled =
    RunShapesim("matrix shapes/extra.ply shapes/box.obj --labels shapes/labels.csv -q");
  EXPECT_EQ(unlabeled.Code, 2);
  EXPECT_NE(unlabeled.Stderr.find("extra.ply"), std::string::npos);

  // search --out: the contact sheet and the tables.
  fs::remove(Out / "p.db");
  ASSERT_EQ(RunShapesim("index" + Inputs() + " -o p.db --resolution 16 -q").Code, 0);
  fs::remove_all(Out / "found");
  Result search = RunShapesim("search shapes/banana1.ply --index p.db -k 4 --out found --json -q");
  ASSERT_EQ(search.Code, 0) << search.Stderr;
  for (const char* file : { "results.png", "results.csv", "results.json" })
  {
    EXPECT_TRUE(fs::exists(Out / "found" / file)) << file;
  }
  png->SetFileName((Out / "found" / "results.png").string().c_str());
  png->Update();
  png->GetOutput()->GetDimensions(dims);
  EXPECT_GT(dims[0], 500);
  // A broken matrix input: exit 2 naming it, no CSV.
  fs::remove(Out / "x.csv");
  Result bad = RunShapesim("matrix shapes/box.obj broken.stl -o x.csv -q");
  EXPECT_EQ(bad.Code, 2);
  EXPECT_NE(bad.Stderr.find("broken.stl"), std::string::npos);
  EXPECT_FALSE(fs::exists(Out / "x.csv"));
}

// Every input is read and validated before any is described: a folder whose
// last file is broken fails at once (exit 2, the file named), before the
// progress of describing starts, and writes nothing.
TEST_F(CollectionCommands, ABadFileLastInAFolderFailsBeforeAnythingIsDescribed)
{
  const fs::path folder = Out / "folder";
  fs::remove_all(folder);
  fs::create_directories(folder);
  for (const auto& shape : Shapes)
  {
    fs::copy_file(Out / shape, folder / fs::path(shape).filename());
  }
  fs::copy_file(Out / "broken.stl", folder / "zz_broken.stl"); // sorted last
  fs::remove(Out / "ff.db");
  fs::remove(Out / "ff.csv");
  fs::remove(Out / "ff.png");
  fs::remove(Out / "good.csv");

  auto seconds = [](const std::string& arguments, Result& result)
  {
    const auto start = std::chrono::steady_clock::now();
    result = RunShapesim(arguments);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  // Not quiet: the progress lines ("indexing: 1/5 ...", "describing: ...")
  // are what would show that describing had started.
  Result index;
  const double indexSeconds = seconds("index folder -o ff.db", index);
  EXPECT_EQ(index.Code, 2) << index.Stderr;
  EXPECT_NE(index.Stderr.find("shapesim: error: folder/zz_broken.stl"), std::string::npos)
    << index.Stderr;
  EXPECT_EQ(index.Stderr.find("indexing:"), std::string::npos) << index.Stderr;
  EXPECT_TRUE(index.Stdout.empty());
  EXPECT_FALSE(fs::exists(Out / "ff.db"));

  Result matrix;
  const double matrixSeconds = seconds("matrix folder -o ff.csv --json", matrix);
  EXPECT_EQ(matrix.Code, 2) << matrix.Stderr;
  EXPECT_NE(matrix.Stderr.find("shapesim: error: folder/zz_broken.stl"), std::string::npos)
    << matrix.Stderr;
  EXPECT_EQ(matrix.Stderr.find("describing:"), std::string::npos) << matrix.Stderr;
  EXPECT_TRUE(matrix.Stdout.empty());
  EXPECT_FALSE(fs::exists(Out / "ff.csv"));
  EXPECT_FALSE(fs::exists(Out / "ff.png"));

  // The same files without the broken one take longer: they are described.
  Result good;
  const double goodSeconds = seconds("matrix" + Inputs() + " -o good.csv --png none -q", good);
  ASSERT_EQ(good.Code, 0) << good.Stderr;
  EXPECT_LT(matrixSeconds, goodSeconds);
  std::cout << "bad file last: index " << indexSeconds << " s, matrix " << matrixSeconds
            << " s; matrix of the good files " << goodSeconds << " s\n";
}

// matrix --skip-bad: the bad files are named on stderr and in the JSON, and
// the matrix is the matrix of the good files alone, byte for byte.
TEST_F(CollectionCommands, MatrixSkipBadEqualsTheMatrixOfTheGoodFiles)
{
  std::ofstream(Out / "sheet.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n";
  fs::remove(Out / "skip.csv");
  fs::remove(Out / "only.csv");
  const std::string common = " --resolution 16 --png none --labels shapes/labels.csv";
  Result skip = RunShapesim("matrix shapes/banana1.ply broken.stl shapes/apple1.stl sheet.obj "
                            "shapes/box.obj shapes/banana2.vtp --skip-bad -o skip.csv --json" +
                            common);
  ASSERT_EQ(skip.Code, 0) << skip.Stderr;
  const auto report = nlohmann::json::parse(skip.Stdout);
  ASSERT_EQ(report["skipped"].size(), 2u) << report.dump();
  EXPECT_EQ(report["skipped"][0]["file"], "broken.stl");
  EXPECT_EQ(report["skipped"][1]["file"], "sheet.obj");
  EXPECT_NE(
    report["skipped"][1]["error"].get<std::string>().find("encloses nothing"), std::string::npos)
    << report.dump();
  EXPECT_EQ(report["files"],
    nlohmann::json::array(
      { "shapes/banana1.ply", "shapes/apple1.stl", "shapes/box.obj", "shapes/banana2.vtp" }));
  EXPECT_EQ(report["shapes"], 4);
  EXPECT_NE(skip.Stderr.find("skipped: broken.stl"), std::string::npos) << skip.Stderr;
  EXPECT_NE(skip.Stderr.find("skipped: sheet.obj"), std::string::npos) << skip.Stderr;

  Result only = RunShapesim(
    "matrix shapes/banana1.ply shapes/apple1.stl shapes/box.obj shapes/banana2.vtp -o only.csv "
    "--json -q" +
    common);
  ASSERT_EQ(only.Code, 0) << only.Stderr;
  const std::string csv = Bytes(Out / "skip.csv");
  ASSERT_FALSE(csv.empty());
  EXPECT_EQ(csv, Bytes(Out / "only.csv"));
  const auto alone = nlohmann::json::parse(only.Stdout);
  EXPECT_EQ(report["retrieval"], alone["retrieval"]);
  EXPECT_TRUE(alone["skipped"].empty());

  // Without --skip-bad the first bad file stops it; with it, fewer than two
  // usable files is still an error.
  Result stop = RunShapesim("matrix shapes/banana1.ply sheet.obj broken.stl shapes/box.obj -q");
  EXPECT_EQ(stop.Code, 2);
  EXPECT_NE(stop.Stderr.find("sheet.obj"), std::string::npos) << stop.Stderr;
  EXPECT_EQ(stop.Stderr.find("broken.stl"), std::string::npos) << stop.Stderr;
  Result few = RunShapesim("matrix shapes/banana1.ply sheet.obj broken.stl --skip-bad -q");
  EXPECT_EQ(few.Code, 2);
  EXPECT_NE(few.Stderr.find("at least two shapes"), std::string::npos) << few.Stderr;
}

// index --skip-bad names the skipped files on stderr as well as in the JSON.
TEST_F(CollectionCommands, IndexSkipBadNamesTheSkippedFilesOnStderr)
{
  fs::remove(Out / "sk.db");
  Result skip = RunShapesim(
    "index shapes/box.obj broken.stl shapes/apple1.stl -o sk.db --resolution 16 --skip-bad --json");
  ASSERT_EQ(skip.Code, 0) << skip.Stderr;
  const auto report = nlohmann::json::parse(skip.Stdout);
  ASSERT_EQ(report["skipped"].size(), 1u);
  EXPECT_EQ(report["skipped"][0]["file"], "broken.stl");
  EXPECT_EQ(report["added"], nlohmann::json::array({ "shapes/box.obj", "shapes/apple1.stl" }));
  EXPECT_NE(skip.Stderr.find("skipped: broken.stl"), std::string::npos) << skip.Stderr;
  EXPECT_TRUE(report["timings"].contains("validate_seconds"));
}
