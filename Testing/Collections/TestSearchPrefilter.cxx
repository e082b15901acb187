// The embedding pre-filter inside the index and the search (issue 13): the
// default search returns the exhaustive top 10 on the shared bones (with and
// without mirrors, and with the matcher's scalar and vector voxel loops), the `embeddings` table
// follows incremental adds and replacements, a failed add leaves it as it was, and an index without
// it (an older program's) is searched exhaustively until a writer fills it.
#include "vtkShapeSimDescriptorMatcher.h"
#include "vtkShapeSimDescriptorMatching.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimExteriorCodeCoding.h"
#include "vtkShapeSimIndexSearch.h"
#include "vtkShapeSimShapeDescriptor.h"
#include "vtkShapeSimShapeEmbedding.h"
#include "vtkShapeSimShapeIndex.h"
#include "vtkShapeSimShapeSource.h"
#include "vtkShapeSimShardedIndex.h"

#include "vtkCommand.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkIdTypeArray.h"
#include "vtkImageData.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkNew.h"
#include "vtkSmartPointer.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

#include <sqlite3.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;

namespace
{
const fs::path Bones = fs::path(SHAPESIM_SHARED_DATA) / "bones";
const fs::path Out =
  fs::path(SHAPESIM_TEST_OUTPUT) / ("search_prefilter-" + std::to_string(getpid()));

vtkSmartPointer<vtkImageData> Describe(const char* shape, double a, double b, double c)
{
  vtkNew<vtkShapeSimShapeSource> source;
  source->SetShapeByName(shape);
  source->SetSize(a, b, c);
  source->SetRadius(b);
  source->SetLength(a);
  vtkNew<vtkShapeSimShapeDescriptor> descriptor;
  descriptor->SetInputConnection(source->GetOutputPort());
  descriptor->SetResolution(12);
  descriptor->Update();
  EXPECT_EQ(descriptor->GetErrorCode(), 0u);
  return descriptor->GetOutput();
}

std::vector<float> Embedding(vtkImageData* descriptor)
{
  vtkNew<vtkShapeSimShapeEmbedding> embedding;
  embedding->SetInputData(descriptor);
  embedding->Update();
  auto* row = vtkFloatArray::SafeDownCast(embedding->GetOutput()->GetColumnByName("embedding"));
  return std::vector<float>(row->GetPointer(0), row->GetPointer(0) + row->GetNumberOfComponents());
}

// Rows of a query on the SQLite file itself, as text (blobs as hex).
std::vector<std::string> Rows(const fs::path& db, const char* sql)
{
  sqlite3* handle = nullptr;
  std::vector<std::string> rows;
  if (sqlite3_open_v2(db.c_str(), &handle, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK)
  {
    sqlite3_close_v2(handle);
    return { "cannot open" };
  }
  sqlite3_stmt* statement = nullptr;
  sqlite3_prepare_v2(handle, sql, -1, &statement, nullptr);
  while (statement && sqlite3_step(statement) == SQLITE_ROW)
  {
    std::string row;
    for (int c = 0; c < sqlite3_column_count(statement); ++c)
    {
      const auto* bytes = static_cast<const unsigned char*>(sqlite3_column_blob(statement, c));
      const int size = sqlite3_column_bytes(statement, c);
      for (int i = 0; i < size; ++i)
      {
        char hex[3];
        std::snprintf(hex, sizeof(hex), "%02x", bytes[i]);
        row += hex;
      }
      row += "|";
    }
    rows.push_back(row);
  }
  sqlite3_finalize(statement);
  sqlite3_close_v2(handle);
  return rows;
}

void Execute(const fs::path& db, const char* sql)
{
  sqlite3* handle = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db.c_str(), &handle, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
  EXPECT_EQ(sqlite3_exec(handle, sql, nullptr, nullptr, nullptr), SQLITE_OK) << sql;
  sqlite3_close_v2(handle);
}

// The rows' codes as format versions 2 and 3 coded them (one zstd frame,
// "SXC1"), and the version `version`: the index as an older program wrote it.
void AsOlderVersion(const fs::path& db, const char* version)
{
  sqlite3* handle = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db.c_str(), &handle, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
  sqlite3_stmt* read = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(
              handle, "SELECT id, codes, codes_size, nx, ny, nz FROM shapes", -1, &read, nullptr),
    SQLITE_OK);
  std::vector<std::pair<long long, std::string>> recoded;
  while (sqlite3_step(read) == SQLITE_ROW)
  {
    const std::string blob(static_cast<const char*>(sqlite3_column_blob(read, 1)),
      static_cast<size_t>(sqlite3_column_bytes(read, 1)));
    std::vector<unsigned char> codes(static_cast<size_t>(sqlite3_column_int64(read, 2)));
    const int dims[3] = {
      sqlite3_column_int(read, 3), sqlite3_column_int(read, 4), sqlite3_column_int(read, 5)
    };
    EXPECT_EQ(vtkShapeSimExteriorCodeCoding::DecodeTiles(blob, dims, codes.data()), "");
    std::string older;
    EXPECT_TRUE(vtkShapeSimExteriorCodeCoding::Encode(codes.data(), dims, older));
    recoded.emplace_back(sqlite3_column_int64(read, 0), older);
  }
  sqlite3_finalize(read);
  sqlite3_stmt* write = nullptr;
  ASSERT_EQ(
    sqlite3_prepare_v2(handle, "UPDATE shapes SET codes = ? WHERE id = ?", -1, &write, nullptr),
    SQLITE_OK);
  for (const auto& row : recoded)
  {
    sqlite3_reset(write);
    sqlite3_bind_blob(
      write, 1, row.second.data(), static_cast<int>(row.second.size()), SQLITE_STATIC);
    sqlite3_bind_int64(write, 2, row.first);
    EXPECT_EQ(sqlite3_step(write), SQLITE_DONE);
  }
  sqlite3_finalize(write);
  const std::string sql =
    std::string("UPDATE meta SET value = '") + version + "' WHERE key = 'version'";
  EXPECT_EQ(sqlite3_exec(handle, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close_v2(handle);
}

struct Ranking
{
  std::vector<std::string> Paths;
  std::vector<double> Scores;
  std::vector<vtkIdType> Entries;
  vtkIdType Scored = 0;
  vtkIdType Notes = 0;
};

Ranking Search(vtkShapeSimShardedIndex* index,
  vtkImageData* query,
  int k,
  bool exhaustive,
  bool mirrors,
  int shortlist = 0)
{
  vtkNew<vtkShapeSimIndexSearch> search;
  search->SetIndex(index);
  search->SetNumberOfResults(k);
  search->SetExhaustive(exhaustive);
  search->SetShortlistSize(shortlist);
  search->GetMatcher()->SetAllowReflection(mirrors);
  search->SetInputData(query);
  search->Update();
  EXPECT_EQ(search->GetErrorCode(), 0u);
  Ranking ranking;
  vtkTable* results = search->GetOutput();
  auto* paths = vtkStringArray::SafeDownCast(results->GetColumnByName("path"));
  for (vtkIdType r = 0; paths && r < results->GetNumberOfRows(); ++r)
  {
    ranking.Paths.push_back(paths->GetValue(r));
    ranking.Scores.push_back(results->GetValueByName(r, "nve").ToDouble());
    ranking.Entries.push_back(results->GetValueByName(r, "entry").ToTypeInt64());
  }
  vtkFieldData* fd = results->GetFieldData();
  ranking.Scored = fd->GetArray("EntriesScored") ? fd->GetArray("EntriesScored")->GetTuple1(0) : -1;
  ranking.Notes =
    fd->GetAbstractArray("Notes") ? fd->GetAbstractArray("Notes")->GetNumberOfValues() : -1;
  return ranking;
}

// An index of four generated shapes at resolution 12.
void MakeIndex(const fs::path& db, std::map<std::string, vtkSmartPointer<vtkImageData>>& made)
{
  fs::remove(db);
  made = { { "box", Describe("box", 1.0, 0.6, 0.3) },
    { "capsule", Describe("capsule", 2.0, 0.4, 0.4) },
    { "ellipsoid", Describe("ellipsoid", 1.0, 0.8, 0.5) },
    { "torus", Describe("torus", 1.0, 0.3, 0.3) } };
  vtkNew<vtkShapeSimShapeIndex> index;
  vtkNew<vtkShapeSimErrorObserver> indexErrors;
  indexErrors->ObserveErrorsOf(index);
  ASSERT_TRUE(index->Create(db.string(), 12, 200)) << indexErrors->GetLastError();
  ASSERT_TRUE(index->Begin());
  for (const auto& shape : made)
  {
    ASSERT_TRUE(index->PutDescriptor(shape.first.c_str(), shape.first.c_str(), "0", shape.second));
  }
  ASSERT_TRUE(index->Commit()) << indexErrors->GetLastError();
}

// Each shape's stored embedding, by key; fails unless every shape has one.
std::map<std::string, std::vector<float>> StoredEmbeddings(const fs::path& db)
{
  vtkNew<vtkShapeSimShapeIndex> index;
  vtkNew<vtkShapeSimErrorObserver> indexErrors;
  indexErrors->ObserveErrorsOf(index);
  EXPECT_TRUE(index->Open(db.string(), false)) << indexErrors->GetLastError();
  vtkNew<vtkIdTypeArray> ids;
  vtkNew<vtkFloatArray> vectors;
  EXPECT_EQ(index->ReadEmbeddings(ids, vectors), 1) << indexErrors->GetLastError();
  vtkNew<vtkTable> entries;
  EXPECT_TRUE(index->ReadEntries(entries));
  EXPECT_EQ(ids->GetNumberOfTuples(), entries->GetNumberOfRows());
  std::map<std::string, std::vector<float>> stored;
  for (vtkIdType e = 0; e < ids->GetNumberOfTuples() && e < entries->GetNumberOfRows(); ++e)
  {
    EXPECT_EQ(index->GetEntryPosition(ids->GetValue(e)), e);
    const float* v = vectors->GetPointer(e * vectors->GetNumberOfComponents());
    stored[entries->GetValueByName(e, "key").ToString()] =
      std::vector<float>(v, v + vectors->GetNumberOfComponents());
  }
  return stored;
}

class SearchPrefilter : public ::testing::Test
{
protected:
  static void SetUpTestSuite() { fs::create_directories(Out); }
  static void TearDownTestSuite() { fs::remove_all(Out); }
};
}

TEST_F(SearchPrefilter, EmbeddingsFollowIncrementalAddsAndReplacements)
{
  const fs::path db = Out / "incremental.db";
  std::map<std::string, vtkSmartPointer<vtkImageData>> made;
  MakeIndex(db, made);
  auto stored = StoredEmbeddings(db);
  ASSERT_EQ(stored.size(), made.size());
  for (const auto& shape : made)
  {
    EXPECT_EQ(stored[shape.first], Embedding(shape.second)) << shape.first;
  }
  // An added shape and a replaced one (a new row id): one embedding each,
  // the replaced shape's old one gone.
  {
    vtkNew<vtkShapeSimShapeIndex> index;
    vtkNew<vtkShapeSimErrorObserver> indexErrors;
    indexErrors->ObserveErrorsOf(index);
    ASSERT_TRUE(index->Open(db.string(), true));
    ASSERT_TRUE(index->Begin());
    made["banana"] = Describe("banana", 2.0, 0.3, 0.3);
    made["box"] = Describe("box", 1.0, 0.9, 0.2);
    ASSERT_TRUE(index->PutDescriptor("banana", "banana", "1", made["banana"]));
    ASSERT_TRUE(index->PutDescriptor("box", "box", "1", made["box"]));
    ASSERT_TRUE(index->Commit());
  }
  stored = StoredEmbeddings(db);
  ASSERT_EQ(stored.size(), made.size());
  for (const auto& shape : made)
  {
    EXPECT_EQ(stored[shape.first], Embedding(shape.second)) << shape.first;
  }
  EXPECT_EQ(Rows(db, "SELECT count(*) FROM embeddings"), Rows(db, "SELECT count(*) FROM shapes"));
  EXPECT_TRUE(
    Rows(db, "SELECT id FROM embeddings WHERE id NOT IN (SELECT id FROM shapes)").empty());
}

// The search reads a pre-filtered shard as one snapshot (BeginReading): its
// count and result positions are taken once, a writer's commit waits for it,
// and positions are right whether the row ids are contiguous (position = id -
// first id) or have gaps left by replaced rows (counted).
TEST_F(SearchPrefilter, AReadSnapshotHoldsCountAndPositionsWhileAWriterWaits)
{
  const fs::path db = Out / "snapshot.db";
  std::map<std::string, vtkSmartPointer<vtkImageData>> made;
  MakeIndex(db, made);
  const auto positionsAgree = [&](vtkShapeSimShapeIndex* reader, long long entries)
  {
    vtkNew<vtkIdTypeArray> ids;
    vtkNew<vtkFloatArray> vectors;
    ASSERT_EQ(reader->ReadEmbeddings(ids, vectors), 1);
    ASSERT_EQ(ids->GetNumberOfTuples(), entries);
    for (vtkIdType e = 0; e < entries; ++e)
    {
      EXPECT_EQ(reader->GetEntryPosition(ids->GetValue(e)), e) << "row id " << ids->GetValue(e);
    }
  };
  vtkNew<vtkShapeSimShapeIndex> reader;
  vtkNew<vtkShapeSimErrorObserver> readerErrors;
  readerErrors->ObserveErrorsOf(reader);
  ASSERT_TRUE(reader->Open(db.string(), false)) << readerErrors->GetLastError();
  ASSERT_TRUE(reader->BeginReading()) << readerErrors->GetLastError();
  EXPECT_EQ(reader->GetNumberOfEntries(), 4);
  positionsAgree(reader, 4);

  // A writer adds a shape and replaces one while the snapshot is held: its
  // commit waits (here 0.2 s) and fails with nothing written.
  vtkNew<vtkShapeSimShapeIndex> writer;
  vtkNew<vtkShapeSimErrorObserver> writerErrors;
  writerErrors->ObserveErrorsOf(writer);
  writer->SetLockTimeout(0.2);
  ASSERT_TRUE(writer->Open(db.string(), true)) << writerErrors->GetLastError();
  const auto add = [&]
  {
    return writer->Begin() &&
           writer->PutDescriptor("banana", "banana", "1", Describe("banana", 2.0, 0.3, 0.3)) &&
           writer->PutDescriptor(
             "ellipsoid", "ellipsoid", "1", Describe("ellipsoid", 1.0, 0.7, 0.5)) &&
           writer->Commit();
  };
  EXPECT_FALSE(add());
  EXPECT_NE(writerErrors->GetLastError().find("is reading"), std::string::npos)
    << writerErrors->GetLastError();
  writer->Rollback();
  EXPECT_EQ(reader->GetNumberOfEntries(), 4);
  positionsAgree(reader, 4);
  reader->EndReading();

  // Once it has ended the writer commits; the replaced row leaves a gap in
  // the row ids (1, 2, 4, 5, 6), so positions are counted.
  writerErrors->Clear();
  ASSERT_TRUE(add()) << writerErrors->GetLastError();
  EXPECT_NE(Rows(db, "SELECT max(id) - min(id) + 1 = count(*) FROM shapes"), Rows(db, "SELECT 1"));
  ASSERT_TRUE(reader->BeginReading());
  EXPECT_EQ(reader->GetNumberOfEntries(), 5);
  positionsAgree(reader, 5);
  reader->EndReading();
  EXPECT_EQ(reader->GetNumberOfEntries(), 5);
  positionsAgree(reader, 5);

  // The search over it still gives the exhaustive positions.
  vtkNew<vtkShapeSimShardedIndex> index;
  index->AddFileName(db.string().c_str());
  ASSERT_TRUE(index->OpenForReading());
  const Ranking fast = Search(index, made["capsule"], 5, false, false);
  const Ranking full = Search(index, made["capsule"], 5, true, false);
  EXPECT_EQ(fast.Paths, full.Paths);
  EXPECT_EQ(fast.Entries, full.Entries);
}

// Exactly tied NVEs (here copies of the query's own descriptor, all at NVE
// 0) are ordered by their stored embedding's distance to the query, then by
// position, in the full scan and the default search alike: the copy whose
// embedding was moved away comes last although it was indexed first.
TEST_F(SearchPrefilter, ExactTiesAreOrderedByEmbeddingDistance)
{
  const fs::path db = Out / "ties.db";
  std::map<std::string, vtkSmartPointer<vtkImageData>> made;
  MakeIndex(db, made);
  {
    vtkNew<vtkShapeSimShapeIndex> index;
    ASSERT_TRUE(index->Open(db.string(), true));
    ASSERT_TRUE(index->Begin());
    for (const char* key : { "copy-a", "copy-b", "copy-c" })
    {
      ASSERT_TRUE(index->PutDescriptor(key, key, "0", made["capsule"]));
    }
    ASSERT_TRUE(index->Commit());
  }
  // The original capsule (position 1) gets an embedding farther from the query.
  std::vector<float> moved = Embedding(made["capsule"]);
  for (float& value : moved)
  {
    value = value > 0.5f ? value - 0.2f : value + 0.2f;
  }
  {
    sqlite3* handle = nullptr;
    ASSERT_EQ(sqlite3_open_v2(db.c_str(), &handle, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
    sqlite3_stmt* update = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(handle,
                "UPDATE embeddings SET vector = ? WHERE id = (SELECT id FROM shapes WHERE key = "
                "'capsule')",
                -1,
                &update,
                nullptr),
      SQLITE_OK);
    sqlite3_bind_blob(
      update, 1, moved.data(), static_cast<int>(moved.size() * sizeof(float)), SQLITE_TRANSIENT);
    EXPECT_EQ(sqlite3_step(update), SQLITE_DONE);
    EXPECT_EQ(sqlite3_changes(handle), 1);
    sqlite3_finalize(update);
    sqlite3_close_v2(handle);
  }
  vtkNew<vtkShapeSimShardedIndex> index;
  index->AddFileName(db.string().c_str());
  ASSERT_TRUE(index->OpenForReading());
  for (bool mirrors : { false, true })
  {
    const Ranking full = Search(index, made["capsule"], 5, true, mirrors);
    const Ranking fast = Search(index, made["capsule"], 5, false, mirrors);
    ASSERT_EQ(full.Paths.size(), 5u);
    EXPECT_EQ(full.Scores[0], full.Scores[3]) << "the four copies tie";
    EXPECT_EQ(std::vector<std::string>(full.Paths.begin(), full.Paths.begin() + 4),
      (std::vector<std::string>{ "copy-a", "copy-b", "copy-c", "capsule" }));
    EXPECT_EQ(fast.Paths, full.Paths);
    EXPECT_EQ(fast.Entries, full.Entries);
    EXPECT_EQ(fast.Scores, full.Scores);
  }
}

TEST_F(SearchPrefilter, AFailedAddLeavesTheEmbeddingsAsTheyWere)
{
  const fs::path db = Out / "failed.db";
  std::map<std::string, vtkSmartPointer<vtkImageData>> made;
  MakeIndex(db, made);
  const auto before = Rows(db, "SELECT id, vector FROM embeddings ORDER BY id");
  ASSERT_EQ(before.size(), made.size());
  {
    vtkNew<vtkShapeSimShapeIndex> index;
    vtkNew<vtkShapeSimErrorObserver> indexErrors;
    indexErrors->ObserveErrorsOf(index);
    ASSERT_TRUE(index->Open(db.string(), true));
    ASSERT_TRUE(index->Begin());
    ASSERT_TRUE(index->PutDescriptor("apple", "apple", "1", Describe("apple", 1, 1, 1)));
    ASSERT_TRUE(index->PutDescriptor("box", "box", "2", Describe("box", 0.5, 0.5, 0.5)));
    vtkNew<vtkImageData> notADescriptor;
    EXPECT_FALSE(index->PutDescriptor("bad", "bad", "3", notADescriptor));
    index->Rollback();
    // And a writer that dies before its commit.
    ASSERT_TRUE(index->Begin());
    ASSERT_TRUE(index->PutDescriptor("apple", "apple", "1", Describe("apple", 1, 1, 1)));
  }
  EXPECT_EQ(Rows(db, "SELECT id, vector FROM embeddings ORDER BY id"), before);
  EXPECT_EQ(StoredEmbeddings(db).size(), made.size());
}

TEST_F(SearchPrefilter, AnOlderIndexIsSearchedExhaustivelyUntilAWriterAddsTheEmbeddings)
{
  const fs::path db = Out / "older.db";
  std::map<std::string, vtkSmartPointer<vtkImageData>> made;
  MakeIndex(db, made);
  Execute(db, "DROP TABLE embeddings; DELETE FROM meta WHERE key = 'embedding';");
  vtkNew<vtkShapeSimShardedIndex> index;
  vtkNew<vtkShapeSimErrorObserver> indexErrors;
  indexErrors->ObserveErrorsOf(index);
  index->AddFileName(db.c_str());
  ASSERT_EQ(index->OpenForReading(), 1);
  const Ranking exhaustive = Search(index, made["box"], 3, true, false);
  const Ranking fallback = Search(index, made["box"], 3, false, false);
  EXPECT_EQ(fallback.Paths, exhaustive.Paths);
  EXPECT_EQ(fallback.Scores, exhaustive.Scores);
  EXPECT_EQ(fallback.Notes, 1);
  EXPECT_EQ(fallback.Scored, static_cast<vtkIdType>(made.size()));
  index->Close();

  // A writer's transaction fills the table (and a rolled-back one does not).
  {
    vtkNew<vtkShapeSimShapeIndex> writer;
    ASSERT_TRUE(writer->Open(db.string(), true));
    ASSERT_TRUE(writer->Begin());
    writer->Rollback();
  }
  EXPECT_EQ(Rows(db, "SELECT count(*) FROM sqlite_master WHERE name = 'embeddings'"),
    std::vector<std::string>{ "30|" }); // "0" as hex text
  {
    vtkNew<vtkShapeSimShapeIndex> writer;
    ASSERT_TRUE(writer->Open(db.string(), true));
    ASSERT_TRUE(writer->Begin());
    ASSERT_TRUE(writer->Commit());
  }
  const auto stored = StoredEmbeddings(db);
  for (const auto& shape : made)
  {
    EXPECT_EQ(stored.at(shape.first), Embedding(shape.second)) << shape.first;
  }
  ASSERT_EQ(index->OpenForReading(), 1);
  const Ranking prefiltered = Search(index, made["box"], 3, false, false);
  EXPECT_EQ(prefiltered.Paths, exhaustive.Paths);
  EXPECT_EQ(prefiltered.Scores, exhaustive.Scores);
  EXPECT_EQ(prefiltered.Entries, exhaustive.Entries);
  EXPECT_EQ(prefiltered.Notes, vtkShapeSimIndexSearch::HasPrefilter() ? 0 : 1);
  index->Close();

  // A row an older program replaced has no embedding: exhaustive again.
  Execute(db, "DELETE FROM embeddings WHERE id = (SELECT max(id) FROM embeddings);");
  ASSERT_EQ(index->OpenForReading(), 1);
  const Ranking stale = Search(index, made["box"], 3, false, false);
  EXPECT_EQ(stale.Paths, exhaustive.Paths);
  EXPECT_EQ(stale.Notes, 1);
}

// A hostile or damaged embeddings table: the search fails with a message
// naming the defect, never a crash or a silently different ranking.
TEST_F(SearchPrefilter, ACorruptEmbeddingIsAClearError)
{
  if (!vtkShapeSimIndexSearch::HasPrefilter())
  {
    GTEST_SKIP() << "built without FAISS: every search is exhaustive";
  }
  const fs::path db = Out / "corrupt.db";
  std::map<std::string, vtkSmartPointer<vtkImageData>> made;
  const std::string where = " WHERE id = (SELECT min(id) FROM embeddings);";
  // 128 floats, the first a NaN (0x7fc00000, little-endian), the rest 0.
  const std::string nan = "x'0000c07f" + std::string(8 * 127, '0') + "'";
  const std::pair<std::string, const char*> damages[] = {
    { "UPDATE embeddings SET vector = x'00'" + where, "is not 128 floats" },
    { "UPDATE embeddings SET vector = 'text'" + where, "is not 128 floats" },
    { "UPDATE embeddings SET vector = " + nan + where, "outside [0, 1]" },
  };
  for (const auto& damage : damages)
  {
    MakeIndex(db, made);
    Execute(db, damage.first.c_str());
    vtkNew<vtkShapeSimShardedIndex> index;
    vtkNew<vtkShapeSimErrorObserver> indexErrors;
    indexErrors->ObserveErrorsOf(index);
    index->AddFileName(db.c_str());
    ASSERT_EQ(index->OpenForReading(), 1);
    vtkNew<vtkShapeSimIndexSearch> search;
    search->SetIndex(index);
    search->SetNumberOfResults(3);
    search->SetInputData(made["box"]);
    vtkNew<vtkShapeSimErrorObserver> errors;
    search->AddObserver(vtkCommand::ErrorEvent, errors);
    search->Update();
    EXPECT_NE(search->GetErrorCode(), 0u) << damage.first;
    const std::string message = errors->GetFirstError();
    EXPECT_NE(message.find(damage.second), std::string::npos) << damage.first << ": " << message;
    EXPECT_EQ(search->GetOutput()->GetNumberOfRows(), 0) << damage.first;
    index->Close();
  }
}

// Leave-one-out on the shared bones: a bone's own entry is its top 1 (NVE
// 0), so the top 11 is the bone and its leave-one-out top 10.
TEST_F(SearchPrefilter, DefaultSearchIsTheExhaustiveTopTenOnTheBones)
{
  if (!fs::exists(Bones / "labels.csv"))
  {
    GTEST_SKIP() << "no " << Bones;
  }
  if (!vtkShapeSimIndexSearch::HasPrefilter())
  {
    GTEST_SKIP() << "built without FAISS";
  }
  const fs::path db = Out / "bones16.db";
  const std::string command = std::string(SHAPESIM_EXECUTABLE) + " index " + Bones.string() +
                              " -o " + db.string() + " --resolution 16 -q";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  vtkNew<vtkShapeSimShardedIndex> index;
  vtkNew<vtkShapeSimErrorObserver> indexErrors;
  indexErrors->ObserveErrorsOf(index);
  index->AddFileName(db.c_str());
  ASSERT_EQ(index->OpenForReading(), 1);
  vtkNew<vtkTable> entries;
  vtkNew<vtkMultiBlockDataSet> descriptors;
  ASSERT_TRUE(index->ReadEntries(entries, descriptors));
  const unsigned int count = descriptors->GetNumberOfBlocks();
  ASSERT_EQ(count, 45u);
  for (bool mirrors : { false, true })
  {
    for (unsigned int q = 0; q < count; ++q)
    {
      auto* query = vtkImageData::SafeDownCast(descriptors->GetBlock(q));
      const Ranking exhaustive = Search(index, query, 11, true, mirrors);
      const Ranking prefiltered = Search(index, query, 11, false, mirrors);
      ASSERT_EQ(exhaustive.Paths.size(), 11u);
      EXPECT_EQ(exhaustive.Paths[0], entries->GetValueByName(q, "path").ToString());
      EXPECT_EQ(prefiltered.Paths, exhaustive.Paths) << q << " mirrors " << mirrors;
      EXPECT_EQ(prefiltered.Scores, exhaustive.Scores) << q << " mirrors " << mirrors;
      EXPECT_EQ(prefiltered.Entries, exhaustive.Entries) << q << " mirrors " << mirrors;
      EXPECT_EQ(prefiltered.Notes, 0);
      EXPECT_EQ(exhaustive.Scored, 45);
      // A shortlist shorter than the collection: still the exhaustive top 11.
      const Ranking tight = Search(index, query, 11, false, mirrors, 40);
      EXPECT_EQ(tight.Scored, 40);
      EXPECT_EQ(tight.Paths, exhaustive.Paths) << q << " mirrors " << mirrors;
      // The matcher's scalar voxel loop (what a CPU without AVX2 runs): the
      // same search, score for score.
      if (q % 5 == 0 && vtkShapeSimDescriptorMatching::GetWidestPasses() > 1)
      {
        const int widest = vtkShapeSimDescriptorMatching::GetPassWidth();
        vtkShapeSimDescriptorMatching::SetPassWidth(1);
        const Ranking scalar = Search(index, query, 11, true, mirrors);
        const Ranking scalarDefault = Search(index, query, 11, false, mirrors);
        vtkShapeSimDescriptorMatching::SetPassWidth(widest);
        EXPECT_EQ(scalar.Paths, exhaustive.Paths) << q << " mirrors " << mirrors;
        EXPECT_EQ(scalar.Scores, exhaustive.Scores) << q << " mirrors " << mirrors;
        EXPECT_EQ(scalar.Entries, exhaustive.Entries) << q << " mirrors " << mirrors;
        EXPECT_EQ(scalarDefault.Scores, prefiltered.Scores) << q << " mirrors " << mirrors;
      }
    }
  }
}

//------------------------------------------------------------------------------
// Stored embedding lists (vtkShapeSimEmbeddingLists, index format version 3).
namespace
{
// `count` generated shapes of six families and varied proportions.
std::vector<std::pair<std::string, vtkSmartPointer<vtkImageData>>> Shapes(int count, int first = 0)
{
  const char* families[] = { "box", "capsule", "ellipsoid", "torus", "banana", "apple" };
  std::vector<std::pair<std::string, vtkSmartPointer<vtkImageData>>> shapes;
  for (int i = first; i < first + count; ++i)
  {
    const double t = 0.15 * (i / 6);
    shapes.emplace_back(std::string(families[i % 6]) + "-" + std::to_string(i),
      Describe(families[i % 6], 1.0 + t, 0.5 + 0.3 * t, 0.3 + 0.1 * t));
  }
  return shapes;
}

void AddShapes(const fs::path& db,
  const std::vector<std::pair<std::string, vtkSmartPointer<vtkImageData>>>& shapes,
  long long threshold,
  bool create)
{
  vtkNew<vtkShapeSimShapeIndex> index;
  vtkNew<vtkShapeSimErrorObserver> indexErrors;
  indexErrors->ObserveErrorsOf(index);
  index->SetListThreshold(threshold);
  if (create)
  {
    fs::remove(db);
    ASSERT_TRUE(index->Create(db.string(), 12, 200)) << indexErrors->GetLastError();
  }
  else
  {
    ASSERT_TRUE(index->Open(db.string(), true)) << indexErrors->GetLastError();
  }
  ASSERT_TRUE(index->Begin()) << indexErrors->GetLastError();
  for (const auto& shape : shapes)
  {
    ASSERT_TRUE(index->PutDescriptor(shape.first.c_str(), shape.first.c_str(), "0", shape.second))
      << indexErrors->GetLastError();
  }
  ASSERT_TRUE(index->Commit()) << indexErrors->GetLastError();
}

struct StoredLists
{
  int Lists = 0;
  long long Trained = 0;
  std::vector<std::vector<float>> Centroids;
  std::map<long long, int> ListOf; // row id -> list
  int Duplicates = 0;
};

// The lists as stored, read with SQLite directly.
StoredLists ReadStoredLists(const fs::path& db)
{
  StoredLists s;
  sqlite3* handle = nullptr;
  EXPECT_EQ(sqlite3_open_v2(db.c_str(), &handle, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(handle, "SELECT key, value FROM meta WHERE key LIKE 'ivf%'", -1, &st, nullptr);
  while (st && sqlite3_step(st) == SQLITE_ROW)
  {
    const std::string key = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
    const void* blob = sqlite3_column_blob(st, 1);
    const int bytes = sqlite3_column_bytes(st, 1);
    if (key == "ivf")
    {
      int d = 0;
      std::sscanf(reinterpret_cast<const char*>(sqlite3_column_text(st, 1)),
        "lists %d dimension %d trained %lld",
        &s.Lists,
        &d,
        &s.Trained);
    }
    else if (key == "ivf centroids")
    {
      const float* f = static_cast<const float*>(blob);
      for (int c = 0; c < bytes / 512; ++c)
      {
        s.Centroids.emplace_back(f + 128 * c, f + 128 * (c + 1));
      }
    }
    else
    {
      const int list = std::stoi(key.substr(9));
      const long long* ids = static_cast<const long long*>(blob);
      for (int i = 0; i < bytes / 8; ++i)
      {
        s.Duplicates += s.ListOf.count(ids[i]) ? 1 : 0;
        s.ListOf[ids[i]] = list;
      }
    }
  }
  sqlite3_finalize(st);
  sqlite3_close_v2(handle);
  return s;
}

float Distance(const std::vector<float>& a, const std::vector<float>& b)
{
  float sum = 0;
  for (size_t i = 0; i < a.size(); ++i)
  {
    sum += (a[i] - b[i]) * (a[i] - b[i]);
  }
  return sum;
}

// Every row in exactly one list, the list of (one of) its nearest
// centroids, no list naming a row that is not there.
void ExpectConsistentLists(const fs::path& db)
{
  const StoredLists s = ReadStoredLists(db);
  ASSERT_GT(s.Lists, 0);
  ASSERT_EQ(static_cast<int>(s.Centroids.size()), s.Lists);
  EXPECT_EQ(s.Duplicates, 0);
  const auto stored = StoredEmbeddings(db);
  vtkNew<vtkShapeSimShapeIndex> index;
  ASSERT_TRUE(index->Open(db.string(), false));
  vtkNew<vtkIdTypeArray> ids;
  vtkNew<vtkFloatArray> vectors;
  ASSERT_EQ(index->ReadEmbeddings(ids, vectors), 1);
  ASSERT_EQ(static_cast<vtkIdType>(s.ListOf.size()), ids->GetNumberOfTuples());
  for (vtkIdType e = 0; e < ids->GetNumberOfTuples(); ++e)
  {
    const auto found = s.ListOf.find(ids->GetValue(e));
    ASSERT_NE(found, s.ListOf.end()) << "row " << ids->GetValue(e) << " is in no list";
    const float* v = vectors->GetPointer(e * 128);
    const std::vector<float> vector(v, v + 128);
    float best = std::numeric_limits<float>::infinity();
    for (const auto& c : s.Centroids)
    {
      best = std::min(best, Distance(vector, c));
    }
    EXPECT_LE(Distance(vector, s.Centroids[found->second]), best * (1 + 1e-5f) + 1e-6f)
      << "row " << ids->GetValue(e);
  }
}
}

TEST_F(SearchPrefilter, ListsAreBuiltAboveTheThresholdAndFollowAddsReplacementsAndGrowth)
{
  if (!vtkShapeSimIndexSearch::HasPrefilter())
  {
    GTEST_SKIP() << "built without FAISS: no lists are trained";
  }
  const fs::path db = Out / "lists.db";
  // Below the threshold: no lists.
  AddShapes(db, Shapes(12), 13, true);
  EXPECT_EQ(ReadStoredLists(db).Lists, 0);
  EXPECT_TRUE(Rows(db, "SELECT key FROM meta WHERE key LIKE 'ivf%'").empty());
  // At it, the first writer's commit trains them, even with nothing to add.
  AddShapes(db, {}, 12, false);
  StoredLists s = ReadStoredLists(db);
  EXPECT_EQ(s.Lists, 3); // round(sqrt(12))
  EXPECT_EQ(s.Trained, 12);
  ExpectConsistentLists(db);
  const auto trained = Rows(db, "SELECT value FROM meta WHERE key = 'ivf centroids'");
  // Training is reproducible: the same rows give the same centroids.
  const fs::path again = db.string() + "-again";
  AddShapes(again, Shapes(12), 12, true);
  EXPECT_EQ(Rows(again, "SELECT value FROM meta WHERE key = 'ivf centroids'"), trained);
  fs::remove(db.string() + "-again");

  // Adds and a replacement: the new rows join their nearest list, the
  // replaced row's old id leaves; the centroids stay (14 < 4 x 12).
  auto more = Shapes(2, 12);
  more.emplace_back("box-0", Describe("box", 1.3, 0.2, 0.2));
  AddShapes(db, more, 12, false);
  s = ReadStoredLists(db);
  EXPECT_EQ(s.Trained, 12);
  EXPECT_EQ(s.ListOf.size(), 14u);
  EXPECT_EQ(Rows(db, "SELECT value FROM meta WHERE key = 'ivf centroids'"), trained);
  ExpectConsistentLists(db);

  // A failed add leaves the lists as they were: a refused descriptor rolled
  // back, a writer closed before its commit.
  const auto before = Rows(db, "SELECT key, value FROM meta ORDER BY key");
  {
    vtkNew<vtkShapeSimShapeIndex> index;
    index->SetListThreshold(12);
    ASSERT_TRUE(index->Open(db.string(), true));
    ASSERT_TRUE(index->Begin());
    ASSERT_TRUE(index->PutDescriptor("apple-x", "apple-x", "1", Describe("apple", 1, 1, 1)));
    vtkNew<vtkImageData> notADescriptor;
    EXPECT_FALSE(index->PutDescriptor("bad", "bad", "3", notADescriptor));
    index->Rollback();
    ASSERT_TRUE(index->Begin());
    ASSERT_TRUE(index->PutDescriptor("apple-x", "apple-x", "1", Describe("apple", 1, 1, 1)));
  }
  EXPECT_EQ(Rows(db, "SELECT key, value FROM meta ORDER BY key"), before);

  // Grown ListGrowth-fold since the training: trained again, in the commit.
  {
    vtkNew<vtkShapeSimShapeIndex> index;
    index->SetListThreshold(12);
    index->SetListGrowth(1.5);
    ASSERT_TRUE(index->Open(db.string(), true));
    ASSERT_TRUE(index->Begin());
    for (const auto& shape : Shapes(4, 14))
    {
      ASSERT_TRUE(
        index->PutDescriptor(shape.first.c_str(), shape.first.c_str(), "0", shape.second));
    }
    ASSERT_TRUE(index->Commit());
  }
  s = ReadStoredLists(db);
  EXPECT_EQ(s.Trained, 18);
  EXPECT_EQ(s.Lists, 4); // round(sqrt(18))
  ExpectConsistentLists(db);
}

TEST_F(SearchPrefilter, AMergeAndAnOlderIndexGetConsistentLists)
{
  if (!vtkShapeSimIndexSearch::HasPrefilter())
  {
    GTEST_SKIP() << "built without FAISS: no lists are trained";
  }
  // An index of format version 2 (no lists) gets them from its first writer.
  const fs::path db = Out / "older-lists.db";
  AddShapes(db, Shapes(16), 1000, true);
  AsOlderVersion(db, "2");
  {
    vtkNew<vtkShapeSimShapeIndex> index;
    ASSERT_TRUE(index->Open(db.string(), false));
    EXPECT_EQ(index->GetFileFormatVersion(), 2);
  }
  AddShapes(db, {}, 10, false);
  EXPECT_EQ(Rows(db, "SELECT value FROM meta WHERE key = 'version'"),
    std::vector<std::string>{ "34|" }); // "4" as hex text
  EXPECT_EQ(ReadStoredLists(db).Lists, 4);
  ExpectConsistentLists(db);

  // Merging an index created concurrently (the "incoming" copy of Commit):
  // its rows join the existing lists, a replaced row leaves its list.
  const fs::path merged = Out / "merged.db";
  fs::remove(merged);
  {
    vtkNew<vtkShapeSimShapeIndex> creator;
    vtkNew<vtkShapeSimErrorObserver> errors;
    errors->ObserveErrorsOf(creator);
    creator->SetListThreshold(10);
    ASSERT_TRUE(creator->Create(merged.string(), 12, 200));
    ASSERT_TRUE(creator->Begin());
    auto shapes = Shapes(3, 20);
    shapes.emplace_back("box-0", Describe("box", 1.4, 0.3, 0.2));
    for (const auto& shape : shapes)
    {
      ASSERT_TRUE(
        creator->PutDescriptor(shape.first.c_str(), shape.first.c_str(), "0", shape.second));
    }
    // Another process creates the same index meanwhile, with lists.
    AddShapes(merged, Shapes(12), 10, true);
    ASSERT_EQ(ReadStoredLists(merged).Lists, 3);
    ASSERT_TRUE(creator->Commit()) << errors->GetLastError();
  }
  const fs::path target = merged;
  EXPECT_EQ(ReadStoredLists(target).ListOf.size(), 15u);
  EXPECT_EQ(ReadStoredLists(target).Trained, 12);
  ExpectConsistentLists(target);
}

TEST_F(SearchPrefilter, SearchThroughEveryListIsTheFlatSearch)
{
  if (!vtkShapeSimIndexSearch::HasPrefilter())
  {
    GTEST_SKIP() << "built without FAISS";
  }
  const fs::path db = Out / "probe.db";
  const auto shapes = Shapes(25);
  AddShapes(db, shapes, 20, true);
  ASSERT_EQ(ReadStoredLists(db).Lists, 5);
  const fs::path flat = Out / "probe-flat.db";
  fs::copy_file(db, flat, fs::copy_options::overwrite_existing);
  Execute(flat, "DELETE FROM meta WHERE key LIKE 'ivf%'");
  vtkNew<vtkShapeSimShardedIndex> listed, plain;
  listed->AddFileName(db.c_str());
  plain->AddFileName(flat.c_str());
  ASSERT_EQ(listed->OpenForReading(), 1);
  ASSERT_EQ(plain->OpenForReading(), 1);
  for (bool mirrors : { false, true })
  {
    for (size_t q = 0; q < shapes.size(); q += 4)
    {
      for (int shortlist : { 6, 0 })
      {
        const auto run = [&](vtkShapeSimShardedIndex* index, bool exhaustive, int probes)
        {
          vtkNew<vtkShapeSimIndexSearch> search;
          search->SetIndex(index);
          search->SetNumberOfResults(5);
          search->SetExhaustive(exhaustive);
          search->SetShortlistSize(shortlist);
          search->SetProbes(probes);
          search->GetMatcher()->SetAllowReflection(mirrors);
          search->SetInputData(shapes[q].second);
          search->Update();
          EXPECT_EQ(search->GetErrorCode(), 0u);
          vtkSmartPointer<vtkTable> out = search->GetOutput();
          return out;
        };
        const auto all = run(listed, false, 5);
        const auto reference = run(plain, false, 5);
        const auto one = run(listed, false, 1);
        ASSERT_EQ(all->GetNumberOfRows(), reference->GetNumberOfRows());
        for (vtkIdType r = 0; r < all->GetNumberOfRows(); ++r)
        {
          EXPECT_EQ(all->GetValueByName(r, "path").ToString(),
            reference->GetValueByName(r, "path").ToString());
          EXPECT_EQ(all->GetValueByName(r, "nve").ToDouble(),
            reference->GetValueByName(r, "nve").ToDouble());
          EXPECT_EQ(all->GetValueByName(r, "entry").ToTypeInt64(),
            reference->GetValueByName(r, "entry").ToTypeInt64());
        }
        EXPECT_EQ(all->GetFieldData()->GetArray("EmbeddingsCompared")->GetTuple1(0), 25);
        EXPECT_EQ(all->GetFieldData()->GetArray("ListsProbed")->GetTuple1(0), 5);
        EXPECT_EQ(reference->GetFieldData()->GetArray("ListsProbed")->GetTuple1(0), 0);
        // One list per pose: fewer rows compared (the query's own is among them).
        EXPECT_LT(one->GetFieldData()->GetArray("EmbeddingsCompared")->GetTuple1(0), 25);
        EXPECT_EQ(one->GetValueByName(0, "nve").ToDouble(), 0.0); // the query's own entry
      }
    }
  }
}

// Lists a writer would not store: the search and a writer fail with a
// message naming the file and the defect; the file stays as it was.
TEST_F(SearchPrefilter, CorruptListsAreAClearError)
{
  if (!vtkShapeSimIndexSearch::HasPrefilter())
  {
    GTEST_SKIP() << "built without FAISS";
  }
  const fs::path clean = Out / "lists-clean.db";
  const auto shapes = Shapes(12);
  AddShapes(clean, shapes, 10, true);
  ASSERT_EQ(ReadStoredLists(clean).Lists, 3);
  const std::string nan = "x'0000c07f" + std::string(8 * 127, '0') + "'";
  const std::pair<std::string, const char*> damages[] = {
    { "UPDATE meta SET value = 'lists 3 dimension 128' WHERE key = 'ivf'", "not 'lists L" },
    { "UPDATE meta SET value = 'lists 999999 dimension 128 trained 12' WHERE key = 'ivf'",
      "999999 lists" },
    { "UPDATE meta SET value = 'lists 3 dimension 64 trained 12' WHERE key = 'ivf'",
      "dimension 64" },
    { "UPDATE meta SET value = 'lists 2 dimension 128 trained 12' WHERE key = 'ivf'",
      "3 list rows for 2 lists" },
    { "UPDATE meta SET value = x'00' WHERE key = 'ivf centroids'", "the centroids are 1 bytes" },
    { "UPDATE meta SET value = CAST(" + nan +
        " || substr(value, 513) AS BLOB) WHERE key = 'ivf centroids'",
      "not finite" },
    { "DELETE FROM meta WHERE key = 'ivf centroids'", "no centroids" },
    { "INSERT INTO meta VALUES('ivf list 3', x'')", "4 list rows for 3 lists" },
    { "UPDATE meta SET value = 'text' WHERE key = 'ivf list 0'", "not a blob" },
    { "UPDATE meta SET value = substr(value, 1, length(value) - 1) WHERE key = 'ivf list 0';"
      "UPDATE meta SET value = CAST(value || x'00' AS BLOB) WHERE key = 'ivf list 1'",
      "whole number of row ids" },
    { "UPDATE meta SET value = substr(value, 1, length(value) - 8) WHERE key = 'ivf list 0'",
      "88 bytes of row ids (8 each) for 12 entries" },
    // A row moved into a second list, another list's last id dropped: the
    // total holds, the duplicate or the order does not.
    { "UPDATE meta SET value = CAST(value || substr((SELECT value FROM meta WHERE key ="
      " 'ivf list 1'), 1, 8) AS BLOB) WHERE key = 'ivf list 0';"
      "UPDATE meta SET value = substr(value, 1, length(value) - 8) WHERE key = 'ivf list 2'",
      "ascending|two lists" },
    { "UPDATE meta SET value = CAST(x'ffffffffffffff7f' || substr(value, 9) AS BLOB)"
      " WHERE key = 'ivf list 0'",
      "ascending" },
  };
  for (const auto& damage : damages)
  {
    const fs::path db = Out / "lists-corrupt.db";
    fs::copy_file(clean, db, fs::copy_options::overwrite_existing);
    Execute(db, damage.first.c_str());
    const auto bytes = Rows(db, "SELECT key, value FROM meta ORDER BY key");
    vtkNew<vtkShapeSimShardedIndex> index;
    vtkNew<vtkShapeSimErrorObserver> indexErrors;
    indexErrors->ObserveErrorsOf(index);
    index->AddFileName(db.c_str());
    ASSERT_EQ(index->OpenForReading(), 1) << damage.first;
    std::string message;
    // Every list probed, so a damage anywhere is seen.
    vtkNew<vtkShapeSimIndexSearch> search;
    search->SetIndex(index);
    search->SetNumberOfResults(3);
    search->SetProbes(100);
    search->SetInputData(shapes[0].second);
    vtkNew<vtkShapeSimErrorObserver> errors;
    search->AddObserver(vtkCommand::ErrorEvent, errors);
    search->Update();
    EXPECT_NE(search->GetErrorCode(), 0u) << damage.first;
    message = errors->GetFirstError();
    const std::string expected = damage.second;
    const size_t bar = expected.find('|');
    EXPECT_TRUE(
      message.find(expected.substr(0, bar)) != std::string::npos ||
      (bar != std::string::npos && message.find(expected.substr(bar + 1)) != std::string::npos))
      << damage.first << ": " << message;
    EXPECT_NE(message.find(db.string()), std::string::npos) << message;
    EXPECT_NE(message.find("corrupt index"), std::string::npos) << message;
    EXPECT_EQ(search->GetOutput()->GetNumberOfRows(), 0) << damage.first;
    index->Close();
    // A writer adding a row is refused at its commit, and writes nothing.
    {
      vtkNew<vtkShapeSimShapeIndex> writer;
      vtkNew<vtkShapeSimErrorObserver> writerErrors;
      writerErrors->ObserveErrorsOf(writer);
      ASSERT_TRUE(writer->Open(db.string(), true));
      ASSERT_TRUE(writer->Begin());
      ASSERT_TRUE(writer->PutDescriptor("new", "new", "0", shapes[1].second));
      EXPECT_FALSE(writer->Commit()) << damage.first;
      EXPECT_NE(writerErrors->GetLastError().find("corrupt index"), std::string::npos)
        << writerErrors->GetLastError();
    }
    EXPECT_EQ(Rows(db, "SELECT key, value FROM meta ORDER BY key"), bytes) << damage.first;
    EXPECT_EQ(Rows(db, "SELECT count(*) FROM shapes"), std::vector<std::string>{ "3132|" });
  }
  // The command line: exit 2, the message on stderr.
  const fs::path db = Out / "lists-corrupt.db";
  fs::copy_file(clean, db, fs::copy_options::overwrite_existing);
  Execute(db, "UPDATE meta SET value = x'00' WHERE key = 'ivf centroids'");
  const fs::path bone = Bones / "JIA_MRI" / "talus_r.ply";
  if (fs::exists(bone))
  {
    const std::string command = std::string(SHAPESIM_EXECUTABLE) + " search " + bone.string() +
                                " --index " + db.string() + " -q 2>" +
                                (Out / "stderr.txt").string();
    const int status = std::system(command.c_str());
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << command << ": " << status;
  }
}
