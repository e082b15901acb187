// Collections on several processes: `shapesim matrix`, `index --shards` and
// `search` over shards give what one process gives (the matrix CSV byte for
// byte, the JSON apart from timings, the same top-k), under
// `mpirun --allow-run-as-root --oversubscribe -np 2` and without it; a
// broken file on any rank fails the whole job with exit 2 and that file
// named, the one a single process names, never a hang (every mpirun runs
// under `timeout`); a failed sharded index leaves every shard as it was.
// Small bones of ../shared/data at resolution 16 keep it short.
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimShapeIndex.h"

#include "vtkNew.h"
#include "vtkTable.h"
#include "vtkVariant.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;

namespace
{
const std::string Exe = SHAPESIM_EXECUTABLE;
const std::string MpiExec = SHAPESIM_MPIEXEC;
const fs::path Data = fs::path(SHAPESIM_SHARED_DATA);
// ctest runs each test in its own process, possibly at the same time: each
// process works in its own folder.
const fs::path Out =
  fs::path(SHAPESIM_TEST_OUTPUT) / ("mpi_collections-" + std::to_string(getpid()));
// Seconds any one run may take before it counts as a hang.
constexpr int Patience = 240;

struct Result
{
  int Code = -1;
  std::string Stdout;
  std::string Stderr;
};

std::string ReadFile(const fs::path& path)
{
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

Result RunCommand(const std::string& command)
{
  static int serial = 0;
  const fs::path err = Out / ("stderr-" + std::to_string(++serial) + ".txt");
  Result result;
  FILE* pipe = popen((command + " 2>" + err.string()).c_str(), "r");
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
  {
    result.Stdout.append(buffer.data(), n);
  }
  const int status = pclose(pipe);
  result.Code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.Stderr = ReadFile(err);
  return result;
}

// One process, no MPI launcher.
Result RunAlone(const std::string& arguments)
{
  return RunCommand("timeout " + std::to_string(Patience) + " " + Exe + " " + arguments);
}

// Two ranks; `timeout` turns a hang into exit code 124.
Result RunMpi(const std::string& arguments)
{
  return RunCommand("timeout " + std::to_string(Patience) + " " + MpiExec +
                    " --allow-run-as-root --oversubscribe -np 2 " + Exe + " " + arguments);
}

std::string Join(const std::vector<std::string>& files)
{
  std::string joined;
  for (const auto& f : files)
    joined += " " + f;
  return joined;
}

// The JSON without what legitimately differs between runs.
nlohmann::json WithoutTimings(nlohmann::json report)
{
  report.erase("timings");
  return report;
}

// Keys per shard file, read back through the index class.
std::vector<std::string> KeysOf(const fs::path& db)
{
  vtkNew<vtkShapeSimShapeIndex> index;
  vtkNew<vtkShapeSimErrorObserver> indexErrors;
  indexErrors->ObserveErrorsOf(index);
  vtkNew<vtkTable> entries;
  EXPECT_TRUE(index->Open(db.string(), false)) << db << ": " << indexErrors->GetLastError();
  EXPECT_TRUE(index->ReadEntries(entries)) << indexErrors->GetLastError();
  std::vector<std::string> keys;
  for (vtkIdType e = 0; e < entries->GetNumberOfRows(); ++e)
    keys.push_back(entries->GetValueByName(e, "key").ToString());
  std::sort(keys.begin(), keys.end());
  return keys;
}

std::vector<fs::path> ShardFiles(const fs::path& db, int count)
{
  std::vector<fs::path> shards;
  for (int s = 1; s <= count; ++s)
  {
    shards.push_back(db.parent_path() / (db.stem().string() + "-" + std::to_string(s) + "-of-" +
                                          std::to_string(count) + db.extension().string()));
  }
  return shards;
}

class MpiCollections : public ::testing::Test
{
protected:
  static std::vector<std::string> Bones;
  static std::string Broken, AlsoBroken, Labels;

  static void SetUpTestSuite()
  {
    fs::remove_all(Out);
    fs::create_directories(Out);
    for (const char* bone : { "JIA_MRI/patella_l.ply",
           "JIA_MRI/patella_r.ply",
           "TLEM2_MRI/patella_r.ply",
           "LHDL_CT/patella_r.ply",
           "JIA_MRI/talus_l.ply",
           "TLEM2_MRI/talus_r.ply" })
    {
      Bones.push_back((Data / "bones" / bone).string());
    }
    Broken = (Data / "meshes" / "obj_wireframe.obj").string();
    AlsoBroken = (Data / "meshes" / "empty.stl").string();
    Labels = (Data / "bones" / "labels.csv").string();
  }

  void SetUp() override
  {
    for (const auto& f : Bones)
    {
      if (!fs::exists(f))
      {
        GTEST_SKIP() << "shared data absent: " << f;
      }
    }
  }

  static bool HaveMpi() { return !MpiExec.empty(); }
};
std::vector<std::string> MpiCollections::Bones;
std::string MpiCollections::Broken, MpiCollections::AlsoBroken, MpiCollections::Labels;

#define SKIP_WITHOUT_MPI()                                                                         \
  if (!HaveMpi())                                                                                  \
  GTEST_SKIP() << "mpirun absent or shapesim built without MPI"
}

TEST_F(MpiCollections, MatrixOnTwoRanksIsByteIdenticalToOneProcess)
{
  SKIP_WITHOUT_MPI();
  const std::string common =
    Join(Bones) + " --resolution 16 --labels " + Labels + " --group 40 --json --quiet -o ";
  Result one = RunAlone("matrix" + common + (Out / "one.csv").string());
  ASSERT_EQ(one.Code, 0) << one.Stderr;
  Result two = RunMpi("matrix" + common + (Out / "two.csv").string());
  ASSERT_EQ(two.Code, 0) << two.Stderr;

  const std::string csvOne = ReadFile(Out / "one.csv"), csvTwo = ReadFile(Out / "two.csv");
  ASSERT_FALSE(csvOne.empty());
  EXPECT_EQ(std::count(csvOne.begin(), csvOne.end(), '\n'), static_cast<long>(Bones.size() + 1));
  EXPECT_EQ(csvOne, csvTwo) << "the CSV of two ranks differs from one process";

  // One JSON object from rank 0 only (a second rank printing would break parsing).
  nlohmann::json a = nlohmann::json::parse(one.Stdout), b = nlohmann::json::parse(two.Stdout);
  EXPECT_EQ(b["timings"]["ranks"], 2);
  for (const char* key : { "matrix", "picture" })
  {
    a.erase(key);
    b.erase(key);
  }
  EXPECT_EQ(WithoutTimings(a), WithoutTimings(b));
  EXPECT_TRUE(a.contains("retrieval"));
  EXPECT_TRUE(a.contains("groups"));

  // The heat map, when this build draws one, is the same picture.
  if (fs::exists(Out / "one.png") || fs::exists(Out / "two.png"))
  {
    EXPECT_EQ(ReadFile(Out / "one.png"), ReadFile(Out / "two.png"));
  }
}

TEST_F(MpiCollections, MatrixBrokenFileOnRankOneFailsTheWholeJob)
{
  SKIP_WITHOUT_MPI();
  // Dealt round-robin: position 1 goes to rank 1, position 2 to rank 0. A
  // single process stops at position 1; so must the job.
  std::vector<std::string> files = { Bones[0], Broken, AlsoBroken, Bones[1] };
  const fs::path csv = Out / "broken.csv";
  Result one = RunAlone("matrix" + Join(files) + " --resolution 16 --quiet -o " + csv.string());
  Result two = RunMpi("matrix" + Join(files) + " --resolution 16 --quiet -o " + csv.string());
  ASSERT_NE(two.Code, 124) << "mpirun hung";
  EXPECT_EQ(one.Code, 2) << one.Stderr;
  EXPECT_EQ(two.Code, 2) << two.Stderr;
  EXPECT_NE(two.Stderr.find("shapesim: error: " + Broken), std::string::npos) << two.Stderr;
  EXPECT_EQ(two.Stderr.find(AlsoBroken), std::string::npos) << two.Stderr;
  EXPECT_NE(one.Stderr.find("shapesim: error: " + Broken), std::string::npos) << one.Stderr;
  // Said once, by rank 0, not once per rank.
  size_t said = 0;
  for (size_t at = two.Stderr.find("shapesim: error:"); at != std::string::npos;
       at = two.Stderr.find("shapesim: error:", at + 1))
  {
    ++said;
  }
  EXPECT_EQ(said, 1u) << two.Stderr;
  EXPECT_FALSE(fs::exists(csv));
  EXPECT_TRUE(two.Stdout.empty()) << two.Stdout;
}

TEST_F(MpiCollections, ShardedIndexSplitsByKeyIsIncrementalAndSearchesLikeOneFile)
{
  const fs::path set = Out / "set.db", plain = Out / "plain.db";
  Result built = RunAlone(
    "index" + Join(Bones) + " -o " + set.string() + " --shards 3 --resolution 16 --json --quiet");
  ASSERT_EQ(built.Code, 0) << built.Stderr;
  EXPECT_FALSE(fs::exists(set)) << "a sharded index has no file under the name itself";
  const auto report = nlohmann::json::parse(built.Stdout);
  EXPECT_EQ(report["entries"], Bones.size());
  EXPECT_EQ(report["shards"].size(), 3u);
  std::vector<std::string> all;
  size_t nonEmpty = 0;
  for (const auto& shard : ShardFiles(set, 3))
  {
    ASSERT_TRUE(fs::exists(shard)) << shard;
    const auto keys = KeysOf(shard);
    nonEmpty += keys.empty() ? 0 : 1;
    all.insert(all.end(), keys.begin(), keys.end());
  }
  std::sort(all.begin(), all.end());
  EXPECT_EQ(std::adjacent_find(all.begin(), all.end()), all.end()) << "a key in two shards";
  EXPECT_EQ(all.size(), Bones.size());
  EXPECT_GE(nonEmpty, 2u) << "the hash put everything in one shard";

  // Again: every file unchanged, found in its own shard.
  Result again = RunAlone("index" + Join(Bones) + " -o " + set.string() + " --json --quiet");
  ASSERT_EQ(again.Code, 0) << again.Stderr;
  const auto second = nlohmann::json::parse(again.Stdout);
  EXPECT_EQ(second["unchanged"].size(), Bones.size());
  EXPECT_TRUE(second["added"].empty());
  EXPECT_EQ(second["shards"].size(), 3u);

  // Another shard count for the same name is refused.
  Result other = RunAlone("index" + Join(Bones) + " -o " + set.string() + " --shards 2 --quiet");
  EXPECT_EQ(other.Code, 2);
  EXPECT_NE(other.Stderr.find("3"), std::string::npos) << other.Stderr;

  // Search over the shard set (by name, or listed) = search over one file.
  ASSERT_EQ(
    RunAlone("index" + Join(Bones) + " -o " + plain.string() + " --resolution 16 --quiet").Code, 0);
  const std::string query = Bones[4] + " -k 4 --json --quiet";
  Result overPlain = RunAlone("search " + query + " --index " + plain.string());
  Result overSet = RunAlone("search " + query + " --index " + set.string());
  std::string listed;
  for (const auto& shard : ShardFiles(set, 3))
    listed += " --index " + shard.string();
  Result overList = RunAlone("search " + query + listed);
  ASSERT_EQ(overPlain.Code, 0) << overPlain.Stderr;
  ASSERT_EQ(overSet.Code, 0) << overSet.Stderr;
  ASSERT_EQ(overList.Code, 0) << overList.Stderr;
  const auto p = nlohmann::json::parse(overPlain.Stdout), s = nlohmann::json::parse(overSet.Stdout),
             l = nlohmann::json::parse(overList.Stdout);
  ASSERT_EQ(p["results"].size(), 4u);
  EXPECT_EQ(p["results"][0]["file"], Bones[4]);
  EXPECT_EQ(p["results"], s["results"]);
  EXPECT_EQ(p["results"], l["results"]);
  EXPECT_EQ(s["entries"], Bones.size());
}

TEST_F(MpiCollections, BrokenFileLeavesEveryShardAsItWas)
{
  const fs::path set = Out / "kept.db";
  std::vector<std::string> first(Bones.begin(), Bones.begin() + 3);
  ASSERT_EQ(
    RunAlone("index" + Join(first) + " -o " + set.string() + " --shards 2 --resolution 16 --quiet")
      .Code,
    0);
  std::map<fs::path, std::string> before;
  for (const auto& shard : ShardFiles(set, 2))
    before[shard] = ReadFile(shard);
  std::vector<std::string> more = { Bones[3], Bones[4], Broken, Bones[5] };
  Result bad = RunAlone("index" + Join(more) + " -o " + set.string() + " --quiet");
  EXPECT_EQ(bad.Code, 2);
  EXPECT_NE(bad.Stderr.find(Broken), std::string::npos) << bad.Stderr;
  for (const auto& [shard, bytes] : before)
    EXPECT_EQ(ReadFile(shard), bytes) << shard << " changed";

  // A new sharded index that fails leaves no shard file at all.
  const fs::path fresh = Out / "fresh.db";
  Result failed = RunAlone(
    "index" + Join(more) + " -o " + fresh.string() + " --shards 3 --resolution 16 --quiet");
  EXPECT_EQ(failed.Code, 2);
  for (const auto& shard : ShardFiles(fresh, 3))
    EXPECT_FALSE(fs::exists(shard)) << shard;

  if (!HaveMpi())
  {
    return;
  }
  // The same under two ranks, each writing its own shards.
  Result badMpi = RunMpi("index" + Join(more) + " -o " + set.string() + " --quiet");
  ASSERT_NE(badMpi.Code, 124) << "mpirun hung";
  EXPECT_EQ(badMpi.Code, 2) << badMpi.Stderr;
  EXPECT_NE(badMpi.Stderr.find(Broken), std::string::npos) << badMpi.Stderr;
  for (const auto& [shard, bytes] : before)
    EXPECT_EQ(ReadFile(shard), bytes) << shard << " changed under MPI";
  Result failedMpi =
    RunMpi("index" + Join(more) + " -o " + fresh.string() + " --shards 3 --resolution 16 --quiet");
  EXPECT_EQ(failedMpi.Code, 2) << failedMpi.Stderr;
  for (const auto& shard : ShardFiles(fresh, 3))
    EXPECT_FALSE(fs::exists(shard)) << shard;
}

TEST_F(MpiCollections, ShardedIndexAndSearchOnTwoRanksMatchOneProcess)
{
  SKIP_WITHOUT_MPI();
  const fs::path single = Out / "single.db", parallel = Out / "parallel.db";
  Result one = RunAlone("index" + Join(Bones) + " -o " + single.string() +
                        " --shards 3 --resolution 16 --json --quiet");
  ASSERT_EQ(one.Code, 0) << one.Stderr;
  Result two = RunMpi("index" + Join(Bones) + " -o " + parallel.string() +
                      " --shards 3 --resolution 16 --json --quiet");
  ASSERT_EQ(two.Code, 0) << two.Stderr;
  const auto a = nlohmann::json::parse(one.Stdout), b = nlohmann::json::parse(two.Stdout);
  EXPECT_EQ(a["added"], b["added"]);
  EXPECT_EQ(a["entries"], b["entries"]);
  const auto singleShards = ShardFiles(single, 3), parallelShards = ShardFiles(parallel, 3);
  for (int s = 0; s < 3; ++s)
  {
    EXPECT_EQ(KeysOf(singleShards[s]), KeysOf(parallelShards[s])) << "shard " << s + 1;
  }

  for (const std::string& query : { Bones[0], Bones[5] })
  {
    for (const char* k : { "3", "20" })
    {
      const std::string args = "search " + query + " --index " + single.string() + " -k " + k +
                               " --allow-reflection --json --quiet";
      Result alone = RunAlone(args), spread = RunMpi(args);
      ASSERT_EQ(alone.Code, 0) << alone.Stderr;
      ASSERT_EQ(spread.Code, 0) << spread.Stderr;
      const auto x = nlohmann::json::parse(alone.Stdout), y = nlohmann::json::parse(spread.Stdout);
      EXPECT_EQ(x["results"].size(), std::min<size_t>(std::stoul(k), Bones.size()));
      EXPECT_EQ(WithoutTimings(x), WithoutTimings(y)) << query << " -k " << k;
      // The default (pre-filtered) search is the exhaustive one here, and a
      // short shortlist per shard gives the same on two ranks as on one.
      Result exhaustive = RunAlone(args + " --exhaustive");
      ASSERT_EQ(exhaustive.Code, 0) << exhaustive.Stderr;
      EXPECT_EQ(WithoutTimings(x), WithoutTimings(nlohmann::json::parse(exhaustive.Stdout)));
      Result shortAlone = RunAlone(args + " --shortlist 6"),
             shortSpread = RunMpi(args + " --shortlist 6");
      ASSERT_EQ(shortAlone.Code, 0) << shortAlone.Stderr;
      ASSERT_EQ(shortSpread.Code, 0) << shortSpread.Stderr;
      EXPECT_EQ(WithoutTimings(nlohmann::json::parse(shortAlone.Stdout)),
        WithoutTimings(nlohmann::json::parse(shortSpread.Stdout)))
        << query << " -k " << k << " --shortlist 6";
    }
  }
}

TEST_F(MpiCollections, BrokenQueryOrCorruptShardFailsTheJob)
{
  SKIP_WITHOUT_MPI();
  const fs::path set = Out / "query.db";
  ASSERT_EQ(
    RunAlone("index" + Join(Bones) + " -o " + set.string() + " --shards 2 --resolution 16 --quiet")
      .Code,
    0);
  Result query = RunMpi("search " + Broken + " --index " + set.string() + " --quiet");
  ASSERT_NE(query.Code, 124) << "mpirun hung";
  EXPECT_EQ(query.Code, 2) << query.Stderr;
  EXPECT_NE(query.Stderr.find(Broken), std::string::npos) << query.Stderr;

  // Shard 2 (rank 1's) replaced by a file that is not an index.
  const auto shards = ShardFiles(set, 2);
  std::ofstream(shards[1], std::ios::binary | std::ios::trunc) << "not a database at all";
  Result corrupt = RunMpi("search " + Bones[0] + " --index " + set.string() + " --quiet");
  ASSERT_NE(corrupt.Code, 124) << "mpirun hung";
  EXPECT_EQ(corrupt.Code, 2) << corrupt.Stderr;
  EXPECT_NE(corrupt.Stderr.find(shards[1].string()), std::string::npos) << corrupt.Stderr;
}

// Every input is read and validated before any is described, on every rank:
// a broken file last fails the job before anything is described, named once.
TEST_F(MpiCollections, BrokenFileLastFailsBeforeAnythingIsDescribed)
{
  SKIP_WITHOUT_MPI();
  std::vector<std::string> files = Bones;
  files.push_back(Broken);
  const fs::path csv = Out / "last.csv", db = Out / "last.db";
  // Not quiet: a "describing:" or "indexing:" progress line would show that
  // describing had started.
  Result matrix = RunMpi("matrix" + Join(files) + " --resolution 16 -o " + csv.string());
  ASSERT_NE(matrix.Code, 124) << "mpirun hung";
  EXPECT_EQ(matrix.Code, 2) << matrix.Stderr;
  EXPECT_EQ(matrix.Stderr.find("describing:"), std::string::npos) << matrix.Stderr;
  EXPECT_FALSE(fs::exists(csv));
  Result index = RunMpi("index" + Join(files) + " --resolution 16 --shards 2 -o " + db.string());
  ASSERT_NE(index.Code, 124) << "mpirun hung";
  EXPECT_EQ(index.Code, 2) << index.Stderr;
  EXPECT_EQ(index.Stderr.find("indexing:"), std::string::npos) << index.Stderr;
  for (const auto& shard : ShardFiles(db, 2))
    EXPECT_FALSE(fs::exists(shard)) << shard;
  for (const Result* run : { &matrix, &index })
  {
    size_t said = 0;
    for (size_t at = run->Stderr.find("shapesim: error: " + Broken); at != std::string::npos;
         at = run->Stderr.find("shapesim: error: " + Broken, at + 1))
    {
      ++said;
    }
    EXPECT_EQ(said, 1u) << run->Stderr;
  }
}

// matrix --skip-bad on two ranks: the bad files (on either rank) named once
// each, and the matrix that of the good files alone, as one process gives it.
TEST_F(MpiCollections, MatrixSkipBadOnTwoRanksIsTheMatrixOfTheGoodFiles)
{
  SKIP_WITHOUT_MPI();
  const std::vector<std::string> files = { Bones[0], Broken, Bones[1], AlsoBroken, Bones[2] };
  const std::vector<std::string> good = { Bones[0], Bones[1], Bones[2] };
  const std::string common = " --resolution 16 --png none --json -o ";
  Result alone = RunAlone("matrix" + Join(good) + common + (Out / "good.csv").string() + " -q");
  ASSERT_EQ(alone.Code, 0) << alone.Stderr;
  Result one =
    RunAlone("matrix" + Join(files) + " --skip-bad" + common + (Out / "skip1.csv").string());
  ASSERT_EQ(one.Code, 0) << one.Stderr;
  Result two =
    RunMpi("matrix" + Join(files) + " --skip-bad" + common + (Out / "skip2.csv").string());
  ASSERT_NE(two.Code, 124) << "mpirun hung";
  ASSERT_EQ(two.Code, 0) << two.Stderr;
  const std::string csv = ReadFile(Out / "good.csv");
  ASSERT_FALSE(csv.empty());
  EXPECT_EQ(ReadFile(Out / "skip1.csv"), csv);
  EXPECT_EQ(ReadFile(Out / "skip2.csv"), csv);
  const auto a = nlohmann::json::parse(one.Stdout), b = nlohmann::json::parse(two.Stdout);
  ASSERT_EQ(b["skipped"].size(), 2u) << two.Stdout;
  EXPECT_EQ(b["skipped"][0]["file"], Broken);
  EXPECT_EQ(b["skipped"][1]["file"], AlsoBroken);
  EXPECT_EQ(a["skipped"], b["skipped"]);
  EXPECT_EQ(b["files"], nlohmann::json(good));
  for (const std::string& file : { Broken, AlsoBroken })
  {
    size_t said = 0;
    for (size_t at = two.Stderr.find("skipped: " + file); at != std::string::npos;
         at = two.Stderr.find("skipped: " + file, at + 1))
    {
      ++said;
    }
    EXPECT_EQ(said, 1u) << two.Stderr;
  }
}
