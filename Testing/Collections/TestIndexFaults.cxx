// Hostile indexes (issue 14): `shapesim index`, `search` and `matrix --index`
// on damaged files, with a concurrent writer, after a writer was killed, and
// on a full disk. Each damaged index is made with the SQLite API from a good
// one; a refusal must exit 2 with one line on stderr naming the file, and a
// refused write must leave the file byte for byte as it was.
#include "vtkLZ4DataCompressor.h"
#include "vtkNew.h"
#include "vtkShapeSimDescriptorMatching.h"
#include "vtkShapeSimExteriorCodeCoding.h"

#include <sqlite3.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace
{
const std::string Exe = SHAPESIM_EXECUTABLE;
// Each test process works in its own folder (ctest may run them at once).
const fs::path Out = fs::path(SHAPESIM_TEST_OUTPUT) / ("index_faults-" + std::to_string(getpid()));

struct Result
{
  int Code = -1;
  std::string Stdout;
  std::string Stderr;
};

Result RunShapesim(const std::string& arguments)
{
  const fs::path err = Out / ("stderr-" + std::to_string(getpid()) + ".txt");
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

// A refusal: exit 2 and exactly one line on stderr, naming `file` and
// containing `reason`.
void ExpectRefusal(const Result& run, const std::string& file, const std::string& reason)
{
  EXPECT_EQ(run.Code, 2) << run.Stderr;
  ASSERT_FALSE(run.Stderr.empty());
  EXPECT_EQ(run.Stderr.find('\n'), run.Stderr.size() - 1) << "not one line: " << run.Stderr;
  EXPECT_NE(run.Stderr.find(file), std::string::npos) << run.Stderr;
  EXPECT_NE(run.Stderr.find(reason), std::string::npos) << run.Stderr;
}

// Runs SQL statements on an index (the damage), with optional blob
// parameters for the first statement.
void Sql(const fs::path& path,
  const std::string& sql,
  const std::vector<std::string>& blobs = std::vector<std::string>())
{
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.string().c_str(), &db), SQLITE_OK);
  sqlite3_stmt* statement = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &statement, nullptr), SQLITE_OK)
    << sqlite3_errmsg(db);
  for (size_t b = 0; b < blobs.size(); ++b)
  {
    sqlite3_bind_blob(statement,
      static_cast<int>(b + 1),
      blobs[b].data(),
      static_cast<int>(blobs[b].size()),
      SQLITE_TRANSIENT);
  }
  EXPECT_EQ(sqlite3_step(statement), SQLITE_DONE) << sqlite3_errmsg(db);
  sqlite3_finalize(statement);
  sqlite3_close(db);
}

long long Count(const fs::path& path)
{
  sqlite3* db = nullptr;
  long long count = -1;
  if (sqlite3_open_v2(path.string().c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK)
  {
    sqlite3_stmt* statement = nullptr;
    if (sqlite3_prepare_v2(db, "SELECT count(*) FROM shapes", -1, &statement, nullptr) ==
          SQLITE_OK &&
        sqlite3_step(statement) == SQLITE_ROW)
    {
      count = sqlite3_column_int64(statement, 0);
    }
    sqlite3_finalize(statement);
  }
  sqlite3_close(db);
  return count;
}

std::string Doubles(std::vector<double> values)
{
  return std::string(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(double));
}

// Files of a folder (names), to see what a failure left behind.
std::vector<std::string> Listing(const fs::path& folder)
{
  std::vector<std::string> names;
  for (const auto& item : fs::directory_iterator(folder))
  {
    names.push_back(item.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string Join(const std::vector<std::string>& names)
{
  std::string all;
  for (const auto& name : names)
    all += name + " ";
  return all;
}

// A small tmpfs at `folder` (root only); false when it cannot be mounted.
bool MountTmpfs(const fs::path& folder, const std::string& options)
{
  fs::create_directories(folder);
  return mount("tmpfs", folder.string().c_str(), "tmpfs", 0, options.c_str()) == 0;
}

const std::vector<std::string> Shapes = { "shapes/banana.ply",
  "shapes/apple.stl",
  "shapes/box.obj",
  "shapes/torus.ply",
  "shapes/capsule.ply" };

class CollectionIndexFaults : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    fs::remove_all(Out);
    fs::create_directories(Out / "shapes");
    const char* makers[] = { "generate banana --bend 1.0 --random-pose 1 -o ",
      "generate apple --dimple 0.2 --random-pose 3 -o ",
      "generate box --size 1 0.6 0.3 --random-pose 5 -o ",
      "generate torus --random-pose 6 -o ",
      "generate capsule --random-pose 7 -o " };
    for (size_t i = 0; i < Shapes.size(); ++i)
    {
      ASSERT_EQ(RunShapesim(makers[i] + Shapes[i] + " -q").Code, 0) << Shapes[i];
    }
    // The good index every test damages a copy of: the first three shapes.
    const Result made = RunShapesim(
      "index " + Shapes[0] + " " + Shapes[1] + " " + Shapes[2] + " -o base.db --resolution 16 -q");
    ASSERT_EQ(made.Code, 0) << made.Stderr;
  }
  static void TearDownTestSuite() { fs::remove_all(Out); }

  // A fresh copy of the good index.
  static fs::path Copy(const std::string& name)
  {
    const fs::path path = Out / name;
    fs::remove(path);
    fs::remove(path.string() + "-journal");
    fs::copy_file(Out / "base.db", path);
    return path;
  }
};
}

TEST_F(CollectionIndexFaults, OverwrittenPagesAreRefusedBeforeAnyWrite)
{
  const fs::path path = Copy("pages.db");
  // Random bytes over three pages in the middle of the file.
  std::string bytes = Bytes(path);
  const size_t page = 4096, pages = bytes.size() / page;
  ASSERT_GT(pages, 8u);
  std::mt19937 random(14);
  for (size_t at = (pages / 2) * page; at < (pages / 2 + 3) * page; ++at)
  {
    bytes[at] = static_cast<char>(random() & 0xff);
  }
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  const Result index = RunShapesim("index " + Shapes[3] + " -o pages.db -q");
  ExpectRefusal(index, "pages.db", "corrupt index");
  EXPECT_NE(index.Stderr.find("nothing was written"), std::string::npos) << index.Stderr;
  EXPECT_EQ(Bytes(path), bytes);
  EXPECT_FALSE(fs::exists(path.string() + "-journal"));
  ExpectRefusal(RunShapesim("search " + Shapes[0] + " --index pages.db -q"), "pages.db", "corrupt");
}

TEST_F(CollectionIndexFaults, MetaOutsideTheDescriptorsRangeIsRefused)
{
  const std::vector<std::pair<std::string, std::string>> damage = {
    { "resolution", "0" },
    { "resolution", "1000000000" },
    { "resolution", "16abc" },
    { "bins", "0" },
    { "bins", "1000" },
  };
  for (const auto& [key, value] : damage)
  {
    SCOPED_TRACE(key + " = " + value);
    const fs::path path = Copy("meta.db");
    Sql(path, "UPDATE meta SET value = '" + value + "' WHERE key = '" + key + "'");
    const std::string before = Bytes(path);
    const std::string reason = "corrupt index: meta says " + key + " '" + value + "'";
    ExpectRefusal(RunShapesim("index " + Shapes[3] + " -o meta.db -q"), "meta.db", reason);
    EXPECT_EQ(Bytes(path), before);
    ExpectRefusal(RunShapesim("search " + Shapes[0] + " --index meta.db -q"), "meta.db", reason);
    ExpectRefusal(RunShapesim("matrix --index meta.db -o meta.csv -q"), "meta.db", reason);
    EXPECT_FALSE(fs::exists(Out / "meta.csv"));
  }
}

TEST_F(CollectionIndexFaults, CorruptRowsAreRefusedBeforeTheyAreScored)
{
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> identity = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1 };
  std::vector<double> withNaN = identity;
  withNaN[5] = nan;
  std::vector<double> singular = identity;
  singular[0] = 0.0;
  struct Damage
  {
    std::string Sql;
    std::vector<std::string> Blobs;
    std::string Reason;
  };
  const std::vector<Damage> damages = {
    { "UPDATE shapes SET canonical = ?", { Doubles(withNaN) }, "canonical matrix holds nan" },
    { "UPDATE shapes SET canonical = ?", { Doubles(singular) }, "not an invertible" },
    { "UPDATE shapes SET canonical = ?", { Doubles({ 1, 0, 0 }) }, "canonical matrix blob" },
    { "UPDATE shapes SET moments = ?", { Doubles({ 0.1, nan, 0.2 }) }, "canonical moment nan" },
    { "UPDATE shapes SET moments = ?", { Doubles({ 0.1, 0.2 }) }, "moments blob of 16 bytes" },
    { "UPDATE shapes SET volume = -1", {}, "volume -1 is not a finite positive number" },
    { "UPDATE shapes SET volume = NULL", {}, "volume is not a number" },
    { "UPDATE shapes SET nx = 1000000, ny = 1000000, nz = 1000000,"
      " codes_size = 1000000000000000000",
      {},
      "more than a descriptor can have" },
    { "UPDATE shapes SET nx = 4294967360", {}, "box dimension nx = 4294967360" },
    { "UPDATE shapes SET nx = nx + 1", {}, "not a box of resolution 16" },
    { "UPDATE shapes SET nx = 8, codes_size = 8 * ny * nz", {}, "not a box of resolution 16" },
    { "UPDATE shapes SET codes_size = codes_size + 1", {}, "is not the box's" },
    // The codes (format version 4: "SXC2", tile sizes, a directory of the
    // tiles and their zstd frames) are checked against the box before
    // anything is allocated for them: every size in the directory, every
    // frame's header against its tile.
    { "UPDATE shapes SET nx = nx * 512, codes_size = codes_size * 512",
      {},
      "cannot hold the 13312 tiles of its box" },
    { "UPDATE shapes SET codes = ?", { std::string(50000, '\x7f') }, "not tagged SXC2" },
    { "UPDATE shapes SET codes = substr(codes, 1, 3)", {}, "not tagged SXC2" },
    { "UPDATE shapes SET codes = CAST(substr(codes, 1, 4) || x'05040b' || substr(codes, 8) AS "
      "BLOB)",
      {},
      "tiles are 2^11 voxels along axis 2" },
    { "UPDATE shapes SET codes = substr(codes, 1, 20)", {}, "cannot hold the" },
    { "UPDATE shapes SET codes = substr(codes, 1, length(codes) - 9)",
      {},
      "after the tile directory" },
    // (|| makes text: cast back to a blob.)
    { "UPDATE shapes SET codes = CAST(codes || x'00' AS BLOB)", {}, "after the tile directory" },
    // The first tile (a corner of the padding: one code) said to be of
    // another kind.
    { "UPDATE shapes SET codes = CAST(substr(codes, 1, 7) || x'07' || substr(codes, 9) AS BLOB)",
      {},
      "the codes' tile 0 is of kind 7" },
    { "UPDATE shapes SET codes = 'text'", {}, "codes is not a blob" },
    { "UPDATE shapes SET occupied = 0", {}, "occupied voxel count 0" },
    { "UPDATE shapes SET occupied = occupied + 1", {}, "not the stored" },
  };
  for (const Damage& damage : damages)
  {
    SCOPED_TRACE(damage.Sql);
    const fs::path path = Copy("rows.db");
    // Only the second entry is damaged.
    Sql(path, damage.Sql + " WHERE id = 2", damage.Blobs);
    const std::string entry = "rows.db: corrupt entry " + Shapes[1] + ": ";
    const Result search = RunShapesim("search " + Shapes[0] + " --index rows.db --json -q");
    ExpectRefusal(search, entry, damage.Reason);
    EXPECT_TRUE(search.Stdout.empty()) << search.Stdout;
    fs::remove(Out / "rows.csv");
    ExpectRefusal(RunShapesim("matrix --index rows.db -o rows.csv -q"), entry, damage.Reason);
    EXPECT_FALSE(fs::exists(Out / "rows.csv"));
  }
}

// SQL stored in a hostile index (views, triggers, generated columns) would
// run inside ShapeSim's own queries and writes: an index whose schema is not
// exactly ShapeSim's is refused before any of its tables is read.
TEST_F(CollectionIndexFaults, SqlStoredInTheIndexIsNeverRun)
{
  const std::vector<std::pair<std::string, std::string>> damage = {
    { "CREATE TRIGGER t AFTER INSERT ON shapes BEGIN DELETE FROM meta; END",
      "it holds trigger 't', which ShapeSim does not write" },
    { "ALTER TABLE meta RENAME TO m0; CREATE VIEW meta AS SELECT * FROM m0",
      "which ShapeSim does not write" },
    { "CREATE TABLE s2(id INTEGER PRIMARY KEY, path TEXT NOT NULL, key TEXT NOT NULL UNIQUE, "
      "hash TEXT NOT NULL, volume REAL, nx INTEGER, ny INTEGER, nz INTEGER, canonical BLOB, "
      "moments BLOB, occupied INTEGER, c0 BLOB, codes BLOB AS (zeroblob(100000000)), "
      "codes_size INTEGER); INSERT INTO s2(id, path, key, hash, volume, nx, ny, nz, canonical, "
      "moments, occupied, c0, codes_size) SELECT id, path, key, hash, volume, nx, ny, nz, "
      "canonical, moments, occupied, codes, codes_size FROM shapes; DROP TABLE shapes; "
      "ALTER TABLE s2 RENAME TO shapes",
      "a SQLite database of another kind" },
    { "CREATE INDEX by_volume ON shapes(volume)", "it holds index 'by_volume'" },
  };
  for (const auto& [sql, reason] : damage)
  {
    SCOPED_TRACE(sql);
    const fs::path path = Copy("schema.db");
    Sql(path, sql);
    const std::string before = Bytes(path);
    const std::string refusal = "not a ShapeSim index (a SQLite database of another kind: ";
    const Result index = RunShapesim("index " + Shapes[3] + " -o schema.db -q");
    ExpectRefusal(index, "schema.db", refusal);
    EXPECT_NE(index.Stderr.find(reason), std::string::npos) << index.Stderr;
    EXPECT_TRUE(Bytes(path) == before) << "the refused index changed";
    ExpectRefusal(
      RunShapesim("search " + Shapes[0] + " --index schema.db -q"), "schema.db", refusal);
    ExpectRefusal(RunShapesim("matrix --index schema.db -o schema.csv -q"), "schema.db", refusal);
    EXPECT_FALSE(fs::exists(Out / "schema.csv"));
  }
}

TEST_F(CollectionIndexFaults, CodesOutOfRangeAreRefusedByMatrix)
{
  // A code above the number of bins (200), coded as the index does:
  // matrix --index decodes every entry and checks every code.
  const fs::path path = Copy("codes.db");
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.string().c_str(), &db), SQLITE_OK);
  sqlite3_stmt* read = nullptr;
  ASSERT_EQ(
    sqlite3_prepare_v2(
      db, "SELECT codes, codes_size, nx, ny, nz FROM shapes WHERE id = 2", -1, &read, nullptr),
    SQLITE_OK);
  ASSERT_EQ(sqlite3_step(read), SQLITE_ROW);
  const std::string packed(static_cast<const char*>(sqlite3_column_blob(read, 0)),
    static_cast<size_t>(sqlite3_column_bytes(read, 0)));
  std::vector<unsigned char> codes(static_cast<size_t>(sqlite3_column_int64(read, 1)));
  const int dims[3] = {
    sqlite3_column_int(read, 2), sqlite3_column_int(read, 3), sqlite3_column_int(read, 4)
  };
  sqlite3_finalize(read);
  sqlite3_close(db);
  ASSERT_EQ(vtkShapeSimExteriorCodeCoding::DecodeTiles(packed, dims, codes.data()), "");
  ASSERT_NE(codes[0], 255);
  codes[0] = 250;
  std::string again;
  ASSERT_TRUE(vtkShapeSimExteriorCodeCoding::EncodeTiles(codes.data(), dims, again));
  Sql(path, "UPDATE shapes SET codes = ? WHERE id = 2", { again });
  ExpectRefusal(RunShapesim("matrix --index codes.db -o codes.csv -q"),
    "codes.db: corrupt entry " + Shapes[1] + ": ",
    "code 250 in a descriptor of 200 bins");
  EXPECT_FALSE(fs::exists(Out / "codes.csv"));
}

namespace
{
// The codes of row `id` of an index of format version 2 to 4, decoded.
std::vector<unsigned char> DecodedCodes(const fs::path& path, int id, int dims[3])
{
  sqlite3* db = nullptr;
  std::vector<unsigned char> codes;
  EXPECT_EQ(sqlite3_open(path.string().c_str(), &db), SQLITE_OK);
  sqlite3_stmt* read = nullptr;
  EXPECT_EQ(
    sqlite3_prepare_v2(
      db, "SELECT codes, codes_size, nx, ny, nz FROM shapes WHERE id = ?", -1, &read, nullptr),
    SQLITE_OK);
  sqlite3_bind_int(read, 1, id);
  if (sqlite3_step(read) == SQLITE_ROW)
  {
    const std::string packed(static_cast<const char*>(sqlite3_column_blob(read, 0)),
      static_cast<size_t>(sqlite3_column_bytes(read, 0)));
    codes.resize(static_cast<size_t>(sqlite3_column_int64(read, 1)));
    for (int a = 0; a < 3; ++a)
    {
      dims[a] = sqlite3_column_int(read, 2 + a);
    }
    EXPECT_EQ(packed.compare(0, 4, "SXC2") == 0
                ? vtkShapeSimExteriorCodeCoding::DecodeTiles(packed, dims, codes.data())
                : vtkShapeSimExteriorCodeCoding::Decode(packed, dims, codes.data()),
      "");
  }
  sqlite3_finalize(read);
  sqlite3_close(db);
  return codes;
}

// A copy of the good index as format version 3 wrote it (the codes as one
// zstd frame of planar residuals each, "SXC1").
fs::path VersionThreeCopy(const fs::path& from, const fs::path& path)
{
  fs::remove(path);
  fs::copy_file(from, path);
  for (int id = 1; id <= 3; ++id)
  {
    int dims[3];
    const std::vector<unsigned char> codes = DecodedCodes(from, id, dims);
    std::string blob;
    EXPECT_TRUE(vtkShapeSimExteriorCodeCoding::Encode(codes.data(), dims, blob));
    Sql(path, "UPDATE shapes SET codes = ? WHERE id = " + std::to_string(id), { blob });
  }
  Sql(path, "UPDATE meta SET value = '3' WHERE key = 'version'");
  return path;
}

// Row `id`'s codes blob of format 4 with one byte of a frame changed: the
// frame of the first tile of `kind` (a payload byte in its middle).
std::string DamagedTile(const fs::path& path, int id, unsigned char kind)
{
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open(path.string().c_str(), &db), SQLITE_OK);
  sqlite3_stmt* read = nullptr;
  EXPECT_EQ(
    sqlite3_prepare_v2(db, "SELECT codes, nx, ny, nz FROM shapes WHERE id = ?", -1, &read, nullptr),
    SQLITE_OK);
  sqlite3_bind_int(read, 1, id);
  vtkShapeSimPendingCodes pending;
  if (sqlite3_step(read) == SQLITE_ROW)
  {
    pending.Blob.assign(static_cast<const char*>(sqlite3_column_blob(read, 0)),
      static_cast<size_t>(sqlite3_column_bytes(read, 0)));
    for (int a = 0; a < 3; ++a)
    {
      pending.Dims[a] = sqlite3_column_int(read, 1 + a);
    }
  }
  sqlite3_finalize(read);
  sqlite3_close(db);
  EXPECT_EQ(vtkShapeSimExteriorCodeCoding::ParseTiles(pending), "");
  for (size_t t = 0; t < pending.Kind.size(); ++t)
  {
    if (pending.Kind[t] == kind && pending.Size[t] > 16)
    {
      char& byte = pending.Blob[pending.Start[t] + pending.Size[t] / 2];
      byte = static_cast<char>(byte ^ 0x5a);
      return pending.Blob;
    }
  }
  ADD_FAILURE() << "no tile of kind " << static_cast<int>(kind);
  return pending.Blob;
}

std::string LZ4Block(const std::vector<unsigned char>& codes)
{
  vtkNew<vtkLZ4DataCompressor> lz4;
  std::string block(lz4->GetMaximumCompressionSpace(codes.size()), '\0');
  block.resize(lz4->Compress(
    codes.data(), codes.size(), reinterpret_cast<unsigned char*>(&block[0]), block.size()));
  return block;
}

// A copy of the good index as format version 1 wrote it (the codes as one
// LZ4 block each).
fs::path VersionOneCopy(const fs::path& from, const fs::path& path)
{
  fs::remove(path);
  fs::copy_file(from, path);
  for (int id = 1; id <= 3; ++id)
  {
    int dims[3];
    Sql(path,
      "UPDATE shapes SET codes = ? WHERE id = " + std::to_string(id),
      { LZ4Block(DecodedCodes(from, id, dims)) });
  }
  Sql(path, "UPDATE meta SET value = '1' WHERE key = 'version'");
  return path;
}

std::string WithoutTimings(const std::string& json)
{
  // `search --json`'s "timings" object is the only part that differs between runs.
  const size_t at = json.find("\"timings\"");
  if (at == std::string::npos)
  {
    return json;
  }
  const size_t end = json.find('}', at);
  return json.substr(0, at) + json.substr(end == std::string::npos ? json.size() : end + 1);
}
}

TEST_F(CollectionIndexFaults, VersionOneIndexesAreReadAndTheirLiesRefused)
{
  // The same rows in both codings: the same search and matrix, to the byte.
  const fs::path v1 = VersionOneCopy(Out / "base.db", Out / "v1.db");
  const Result search1 = RunShapesim("search " + Shapes[0] + " --index v1.db --json -q");
  const Result search2 = RunShapesim("search " + Shapes[0] + " --index base.db --json -q");
  ASSERT_EQ(search1.Code, 0) << search1.Stderr;
  ASSERT_EQ(search2.Code, 0) << search2.Stderr;
  std::string one = WithoutTimings(search1.Stdout), two = WithoutTimings(search2.Stdout);
  for (std::string* text : { &one, &two })
  {
    for (size_t at; (at = text->find("v1.db")) != std::string::npos;)
    {
      text->replace(at, 5, "base.db");
    }
  }
  EXPECT_EQ(one, two);
  ASSERT_EQ(RunShapesim("matrix --index v1.db -o v1.csv -q").Code, 0);
  ASSERT_EQ(RunShapesim("matrix --index base.db -o v2.csv -q").Code, 0);
  EXPECT_EQ(Bytes(Out / "v1.csv"), Bytes(Out / "v2.csv"));

  // Version-1 blobs that lie: refused by the readers, and by a writer (whose
  // first step re-codes every row) with the file left byte for byte.
  int dims[3];
  std::vector<unsigned char> outOfRange = DecodedCodes(Out / "base.db", 2, dims);
  ASSERT_NE(outOfRange[0], 255);
  outOfRange[0] = 250;
  struct Damage
  {
    std::string Sql;
    std::vector<std::string> Blobs;
    std::string Reason;
    bool Search; // whether search sees it (the code range is checked by matrix and writers)
  };
  const std::vector<Damage> damages = {
    { "UPDATE shapes SET codes = ?", { std::string(50000, '\x7f') }, "do not decompress", true },
    { "UPDATE shapes SET codes = substr(codes, 1, length(codes) / 2)",
      {},
      "do not decompress",
      true },
    { "UPDATE shapes SET codes = ?", { std::string(4, '\0') }, "cannot hold", true },
    { "UPDATE shapes SET nx = nx * 512, codes_size = codes_size * 512", {}, "cannot hold", true },
    { "UPDATE shapes SET codes = ?",
      { LZ4Block(outOfRange) },
      "code 250 in a descriptor of 200",
      false },
  };
  for (const Damage& damage : damages)
  {
    SCOPED_TRACE(damage.Sql);
    const fs::path path = VersionOneCopy(Out / "base.db", Out / "lies1.db");
    Sql(path, damage.Sql + " WHERE id = 2", damage.Blobs);
    const std::string before = Bytes(path);
    const std::string entry = "lies1.db: corrupt entry " + Shapes[1] + ": ";
    if (damage.Search)
    {
      ExpectRefusal(RunShapesim("search " + Shapes[0] + " --index lies1.db --exhaustive --json -q"),
        entry,
        damage.Reason);
    }
    fs::remove(Out / "lies1.csv");
    ExpectRefusal(RunShapesim("matrix --index lies1.db -o lies1.csv -q"), entry, damage.Reason);
    EXPECT_FALSE(fs::exists(Out / "lies1.csv"));
    const Result index = RunShapesim("index " + Shapes[3] + " -o lies1.db -q");
    ExpectRefusal(index, "lies1.db: ", damage.Reason);
    EXPECT_NE(index.Stderr.find("cannot re-code the index's rows (format version 1 to 4): "
                                "corrupt entry " +
                                Shapes[1] + ": "),
      std::string::npos)
      << index.Stderr;
    EXPECT_TRUE(Bytes(path) == before) << "the refused index changed";
  }

  // A writer re-codes a good version-1 index: version 4 afterwards, every
  // blob tagged, the same matrix, and the file compacted (smaller than the
  // version-1 file: the LZ4 blobs' pages returned).
  const auto v1Size = fs::file_size(v1);
  const Result upgrade = RunShapesim("index " + Shapes[0] + " -o v1.db -q");
  ASSERT_EQ(upgrade.Code, 0) << upgrade.Stderr;
  EXPECT_TRUE(upgrade.Stderr.empty()) << upgrade.Stderr;
  EXPECT_LT(fs::file_size(v1), v1Size);
  EXPECT_FALSE(fs::exists(v1.string() + "-journal"));
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(v1.string().c_str(), &db), SQLITE_OK);
  sqlite3_stmt* check = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db,
              "SELECT (SELECT value FROM meta WHERE key = 'version'),"
              " (SELECT count(*) FROM shapes WHERE hex(substr(codes, 1, 4)) = '53584332')",
              -1,
              &check,
              nullptr),
    SQLITE_OK);
  ASSERT_EQ(sqlite3_step(check), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(check, 0)), "4");
  EXPECT_EQ(sqlite3_column_int(check, 1), 3);
  sqlite3_finalize(check);
  sqlite3_close(db);
  ASSERT_EQ(RunShapesim("matrix --index v1.db -o v1.csv -q").Code, 0);
  EXPECT_EQ(Bytes(Out / "v1.csv"), Bytes(Out / "v2.csv"));
}

TEST_F(CollectionIndexFaults, ConcurrentWritersWaitForEachOther)
{
  // Two runs at once, on a new index and then on an existing one: both
  // succeed and the index holds the files of both.
  for (const bool existing : { false, true })
  {
    SCOPED_TRACE(existing ? "existing index" : "new index");
    const fs::path path = Out / "both.db";
    fs::remove(path);
    if (existing)
    {
      Copy("both.db");
    }
    const std::string a = Shapes[3] + " " + Shapes[0], b = Shapes[4] + " " + Shapes[2];
    const std::string command = "cd " + Out.string() + " && (" + Exe + " index " + a +
                                " -o both.db --resolution 16 -q 2>a.err; echo $? >a.rc) & (cd " +
                                Out.string() + " && " + Exe + " index " + b +
                                " -o both.db --resolution 16 -q 2>b.err; echo $? >b.rc) & wait";
    ASSERT_EQ(std::system(command.c_str()), 0);
    EXPECT_EQ(Bytes(Out / "a.rc"), "0\n") << Bytes(Out / "a.err");
    EXPECT_EQ(Bytes(Out / "b.rc"), "0\n") << Bytes(Out / "b.err");
    EXPECT_EQ(Count(path), existing ? 5 : 4);
    for (const auto& name : Listing(Out))
    {
      EXPECT_EQ(name.find("both.db."), std::string::npos) << "left behind: " << name;
      EXPECT_NE(name, "both.db-journal");
    }
  }
}

TEST_F(CollectionIndexFaults, AWriterThatWaitsTooLongSaysSoAndWritesNothing)
{
  const fs::path path = Copy("locked.db");
  const std::string before = Bytes(path);
  // This process holds the write lock.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.string().c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), SQLITE_OK);
  const auto start = std::chrono::steady_clock::now();
  const Result index = RunShapesim("index " + Shapes[3] + " -o locked.db --wait 2 -q");
  const double seconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  ExpectRefusal(index, "locked.db", "another process is writing this index");
  EXPECT_NE(index.Stderr.find("within 2 s"), std::string::npos) << index.Stderr;
  EXPECT_GE(seconds, 2.0);
  EXPECT_LT(seconds, 60.0);
  EXPECT_EQ(Bytes(path), before);
}

// Runs `command` in a child process and kills it (SIGKILL) once `ready`
// says so; false when it never did.
template<typename Ready>
bool KillWhen(const std::string& command, Ready ready)
{
  const pid_t child = fork();
  if (child < 0)
  {
    return false;
  }
  if (child == 0)
  {
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  bool happened = false;
  // Polled every millisecond: an index run describes every file before it
  // writes, so its transaction (the journal's life) lasts only milliseconds.
  for (int i = 0; i < 60000 && !happened; ++i)
  {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    happened = ready();
  }
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  return happened;
}

TEST_F(CollectionIndexFaults, AKilledIndexRunLeavesTheIndexAsItWas)
{
  const fs::path path = Copy("killed.db");
  const std::string before = Bytes(path);
  const fs::path journal = path.string() + "-journal";
  // kill -9 an index run once it has begun writing (its journal exists).
  ASSERT_TRUE(KillWhen("cd " + Out.string() + " && exec " + Exe + " index " + Shapes[3] + " " +
                         Shapes[4] + " -o killed.db -q",
    [&] { return fs::exists(journal); }))
    << "the index run never wrote";
  const Result search = RunShapesim("search " + Shapes[0] + " --index killed.db -k 5 --json -q");
  ASSERT_EQ(search.Code, 0) << search.Stderr;
  EXPECT_EQ(Bytes(path), before);
  EXPECT_EQ(Count(path), 3);
  // A killed creation leaves no index, only its temporary file, which the
  // next creation of that name removes (its process is gone), and so does
  // the next writer when another process has created the index meanwhile.
  auto leftovers = [&]
  {
    std::vector<std::string> found;
    for (const auto& name : Listing(Out))
      if (name.rfind("killednew.db.", 0) == 0)
        found.push_back(name);
    return found;
  };
  for (const bool createdMeanwhile : { false, true })
  {
    SCOPED_TRACE(createdMeanwhile ? "then written to" : "then created");
    fs::remove(Out / "killednew.db");
    ASSERT_TRUE(KillWhen("cd " + Out.string() + " && exec " + Exe + " index " + Shapes[3] + " " +
                           Shapes[4] + " -o killednew.db --resolution 16 -q",
      [&] { return !leftovers().empty(); }));
    EXPECT_FALSE(fs::exists(Out / "killednew.db"));
    if (createdMeanwhile)
    {
      Copy("killednew.db");
    }
    const Result next = RunShapesim("index " + Shapes[2] + " -o killednew.db --resolution 16 -q");
    ASSERT_EQ(next.Code, 0) << next.Stderr;
    EXPECT_EQ(Join(leftovers()), "");
  }
}

TEST_F(CollectionIndexFaults, AHotJournalIsRolledBackByEveryCommand)
{
  const fs::path path = Copy("hot.db");
  const std::string before = Bytes(path);
  const fs::path journal = path.string() + "-journal";
  // A writer killed after SQLite synced its journal and wrote pages into
  // the file (what a killed `index` leaves when its cache spilled or it was
  // committing): a hot journal, and a file that needs it rolled back. A tiny
  // page cache makes the update spill.
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0)
  {
    sqlite3* db = nullptr;
    if (sqlite3_open(path.string().c_str(), &db) == SQLITE_OK &&
        sqlite3_exec(db,
          "PRAGMA cache_size=1; BEGIN; UPDATE shapes SET hash = hash || 'x', codes = codes || "
          "zeroblob(100000);",
          nullptr,
          nullptr,
          nullptr) == SQLITE_OK)
    {
      raise(SIGKILL);
    }
    _exit(1);
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the writer did not get to write";
  ASSERT_TRUE(fs::exists(journal));
  ASSERT_NE(Bytes(path), before) << "nothing was written to the file: no hot journal to test";
  const std::string damaged = Bytes(path), journalBytes = Bytes(journal);
  ASSERT_NE(journalBytes[0], '\0') << "the journal is not hot";

  // Where the file cannot be written, a reader says why it cannot recover.
  const fs::path readOnly = Out / "ro";
  if (MountTmpfs(readOnly, "size=8m"))
  {
    std::ofstream(readOnly / "hot.db", std::ios::binary) << damaged;
    std::ofstream(readOnly / "hot.db-journal", std::ios::binary) << journalBytes;
    ASSERT_EQ(
      mount("tmpfs", readOnly.string().c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, "size=8m"), 0);
    const Result refused = RunShapesim("search " + Shapes[0] + " --index ro/hot.db -q");
    ExpectRefusal(refused, "ro/hot.db", "hot journal");
    EXPECT_NE(refused.Stderr.find("not writable"), std::string::npos) << refused.Stderr;
    umount(readOnly.string().c_str());
  }
  else
  {
    std::cerr << "not checked: a read-only file (cannot mount a tmpfs: " << std::strerror(errno)
              << ")\n";
  }

  // search (a reader) rolls it back: the index as it was.
  const Result search = RunShapesim("search " + Shapes[0] + " --index hot.db -k 5 --json -q");
  ASSERT_EQ(search.Code, 0) << search.Stderr;
  EXPECT_FALSE(fs::exists(journal));
  EXPECT_EQ(Bytes(path), before);
  EXPECT_EQ(Count(path), 3);
  // So does matrix --index, and index.
  for (const std::string& command : { std::string("matrix --index hot.db -o hot.csv --png none -q"),
         "index " + Shapes[0] + " -o hot.db -q" })
  {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << damaged;
    std::ofstream(journal, std::ios::binary) << journalBytes;
    const Result run = RunShapesim(command);
    ASSERT_EQ(run.Code, 0) << command << ": " << run.Stderr;
    EXPECT_FALSE(fs::exists(journal)) << command;
    EXPECT_EQ(Bytes(path), before) << command;
  }
}

TEST_F(CollectionIndexFaults, AFullDiskLeavesNothingBehind)
{
  const fs::path full = Out / "full";
  if (!MountTmpfs(full, "size=64k"))
  {
    GTEST_SKIP() << "cannot mount a tmpfs (" << std::strerror(errno)
                 << "): needs root; the full disk is not tested";
  }
  struct Unmount
  {
    fs::path Folder;
    ~Unmount() { umount(Folder.string().c_str()); }
  } unmount{ full };
  // A new index: refused with the reason, and no file of it is left.
  std::string all;
  for (const auto& s : Shapes)
    all += " " + s;
  const Result fresh = RunShapesim("index" + all + " -o full/i.db --resolution 16 -q");
  EXPECT_NE(fresh.Code, 0);
  EXPECT_EQ(fresh.Stderr.find('\n'), fresh.Stderr.size() - 1) << fresh.Stderr;
  EXPECT_NE(fresh.Stderr.find("full/i.db"), std::string::npos) << fresh.Stderr;
  EXPECT_NE(fresh.Stderr.find("full"), std::string::npos) << fresh.Stderr;
  EXPECT_EQ(Join(Listing(full)), "");

  // An existing index: left as it was, with no journal.
  const Result small = RunShapesim("index " + Shapes[2] + " -o full/e.db --resolution 16 -q");
  ASSERT_EQ(small.Code, 0) << small.Stderr;
  const std::string before = Bytes(full / "e.db");
  const Result more = RunShapesim("index" + all + " -o full/e.db -q");
  EXPECT_NE(more.Code, 0);
  EXPECT_NE(more.Stderr.find("full/e.db"), std::string::npos) << more.Stderr;
  EXPECT_EQ(Bytes(full / "e.db"), before);
  EXPECT_EQ(Join(Listing(full)), "e.db ");
}

TEST_F(CollectionIndexFaults, VersionThreeIndexesAreReadAndRecodedToTheSameResults)
{
  // Format version 3 (one zstd frame per entry) and 4 (tiles): the same
  // search and matrix, to the byte.
  const fs::path v3 = VersionThreeCopy(Out / "base.db", Out / "v3.db");
  auto search = [](const std::string& index)
  {
    const Result run = RunShapesim("search " + Shapes[0] + " --index " + index + " --json -q");
    EXPECT_EQ(run.Code, 0) << run.Stderr;
    std::string text = WithoutTimings(run.Stdout);
    for (size_t at; (at = text.find(index)) != std::string::npos;)
    {
      text.replace(at, index.size(), "X.db");
    }
    return text;
  };
  const std::string expected = search("base.db");
  EXPECT_FALSE(expected.empty());
  EXPECT_EQ(search("v3.db"), expected);
  ASSERT_EQ(RunShapesim("matrix --index v3.db -o v3.csv -q").Code, 0);
  ASSERT_EQ(RunShapesim("matrix --index base.db -o v4.csv -q").Code, 0);
  EXPECT_EQ(Bytes(Out / "v3.csv"), Bytes(Out / "v4.csv"));

  // Its first writer re-codes every row: version 4, the blobs those a new
  // index has, the same results.
  const Result upgrade = RunShapesim("index " + Shapes[0] + " -o v3.db -q");
  ASSERT_EQ(upgrade.Code, 0) << upgrade.Stderr;
  EXPECT_TRUE(upgrade.Stderr.empty()) << upgrade.Stderr;
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(v3.string().c_str(), &db), SQLITE_OK);
  sqlite3_stmt* check = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db,
              "SELECT (SELECT value FROM meta WHERE key = 'version'),"
              " (SELECT count(*) FROM shapes WHERE hex(substr(codes, 1, 4)) = '53584332')",
              -1,
              &check,
              nullptr),
    SQLITE_OK);
  ASSERT_EQ(sqlite3_step(check), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(check, 0)), "4");
  EXPECT_EQ(sqlite3_column_int(check, 1), 3);
  sqlite3_finalize(check);
  sqlite3_close(db);
  for (int id = 1; id <= 3; ++id)
  {
    int a[3], b[3];
    EXPECT_TRUE(DecodedCodes(v3, id, a) == DecodedCodes(Out / "base.db", id, b)) << id;
  }
  EXPECT_EQ(search("v3.db"), expected);
  ASSERT_EQ(RunShapesim("matrix --index v3.db -o v3.csv -q").Code, 0);
  EXPECT_EQ(Bytes(Out / "v3.csv"), Bytes(Out / "v4.csv"));
}

TEST_F(CollectionIndexFaults, DamagedTileFramesAreRefused)
{
  // A damaged frame of a tile with inside codes: the search decodes it for
  // the voxel lists, the matrix for every code: refused by both. One of a
  // tile without them: the matrix refuses it (the search decodes it only
  // where a score reads it, and refuses it then; a score that never reads
  // it is the intact entry's).
  for (unsigned char kind :
    { vtkShapeSimExteriorCodeCoding::TileInside, vtkShapeSimExteriorCodeCoding::TileCoded })
  {
    SCOPED_TRACE(static_cast<int>(kind));
    const fs::path path = Copy("tiles.db");
    Sql(path, "UPDATE shapes SET codes = ? WHERE id = 2", { DamagedTile(path, 2, kind) });
    const std::string entry = "tiles.db: corrupt entry " + Shapes[1] + ": ";
    const std::string reason = "does not decompress to its voxels";
    const Result search = RunShapesim("search " + Shapes[0] + " --index tiles.db --json -q");
    if (kind == vtkShapeSimExteriorCodeCoding::TileInside)
    {
      ExpectRefusal(search, entry, reason);
      EXPECT_TRUE(search.Stdout.empty()) << search.Stdout;
    }
    else
    {
      EXPECT_TRUE(search.Code == 0 || search.Stderr.find(reason) != std::string::npos)
        << search.Stderr;
    }
    fs::remove(Out / "tiles.csv");
    ExpectRefusal(RunShapesim("matrix --index tiles.db -o tiles.csv -q"), entry, reason);
    EXPECT_FALSE(fs::exists(Out / "tiles.csv"));
  }
}
