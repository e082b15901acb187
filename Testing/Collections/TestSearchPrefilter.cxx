// The embedding pre-filter inside the index and the search (issue 13): the
// default search returns the exhaustive top 10 on the shared bones (with and
// without mirrors, and with the matcher's scalar and vector voxel loops), the `embeddings` table
// follows incremental adds and replacements, a failed add leaves it as it was, and an index without
// it (an older program's) is searched exhaustively until a writer fills it.
#include "vtkShapeSimDescriptorMatcher.h"
#include "vtkShapeSimDescriptorMatching.h"
#include "vtkShapeSimErrorObserver.h"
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
