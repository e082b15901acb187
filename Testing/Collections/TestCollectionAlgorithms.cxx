// The collection algorithms of Modules/Collections on their own: the score
// matrix is every pair of the matcher (descriptors of different boxes
// included), the index search is the stable top k of an exhaustive scan over
// the shards, the sharded index's naming, routing and refusals, and the label
// CSV.
#include "vtkShapeSimCollectionLabels.h"
#include "vtkShapeSimDescriptorMatcher.h"
#include "vtkShapeSimDescriptorMatching.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimIndexSearch.h"
#include "vtkShapeSimScoreMatrix.h"
#include "vtkShapeSimShapeDescriptor.h"
#include "vtkShapeSimShapeSource.h"
#include "vtkShapeSimShardedIndex.h"

#include "vtkCallbackCommand.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkIdList.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkSmartPointer.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

namespace
{
const fs::path Out = fs::path(SHAPESIM_TEST_OUTPUT) / "collection-algorithms";

// Five shapes whose descriptor boxes all differ.
std::vector<vtkSmartPointer<vtkImageData>> Descriptors(int resolution = 16)
{
  std::vector<vtkSmartPointer<vtkImageData>> descriptors;
  for (int shape : { vtkShapeSimShapeSource::Box,
         vtkShapeSimShapeSource::Banana,
         vtkShapeSimShapeSource::Torus,
         vtkShapeSimShapeSource::Capsule,
         vtkShapeSimShapeSource::Ellipsoid })
  {
    vtkNew<vtkShapeSimShapeSource> source;
    source->SetShape(shape);
    source->SetRadius(0.3);
    source->SetLength(1.5);
    source->SetSize(1.0, 0.7, 0.4);
    vtkNew<vtkShapeSimShapeDescriptor> descriptor;
    descriptor->SetInputConnection(source->GetOutputPort());
    descriptor->SetResolution(resolution);
    descriptor->Update();
    EXPECT_EQ(descriptor->GetErrorCode(), 0u);
    descriptors.emplace_back(descriptor->GetOutput());
  }
  return descriptors;
}

double Compare(vtkShapeSimDescriptorMatcher* matcher, vtkImageData* a, vtkImageData* b)
{
  std::string error;
  const auto shapeA = vtkShapeSimDescriptorMatching::Prepare(a, &error);
  const auto shapeB = vtkShapeSimDescriptorMatching::Prepare(b, &error);
  return vtkShapeSimDescriptorMatching::Compare(matcher, *shapeA, *shapeB).NVE;
}

std::string Name(int i)
{
  return "shape" + std::to_string(i);
}
}

TEST(CollectionAlgorithms, ScoreMatrixIsEveryPairOfTheMatcher)
{
  const auto descriptors = Descriptors();
  vtkNew<vtkShapeSimScoreMatrix> matrix;
  vtkNew<vtkStringArray> names;
  for (size_t i = 0; i < descriptors.size(); ++i)
  {
    matrix->AddInputData(descriptors[i]);
    names->InsertNextValue(Name(static_cast<int>(i)));
  }
  matrix->SetNames(names);
  matrix->GetMatcher()->SetAllowReflection(true);
  std::vector<double> progress;
  vtkNew<vtkCallbackCommand> onProgress;
  onProgress->SetClientData(&progress);
  onProgress->SetCallback([](vtkObject*, unsigned long, void* client, void* data)
    { static_cast<std::vector<double>*>(client)->push_back(*static_cast<double*>(data)); });
  matrix->AddObserver(vtkCommand::ProgressEvent, onProgress);
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(matrix);
  matrix->Update();
  ASSERT_EQ(matrix->GetErrorCode(), 0u);
  ASSERT_FALSE(errors->HasErrors()) << errors->GetFirstError();
  vtkTable* table = matrix->GetOutput();
  ASSERT_EQ(table->GetNumberOfColumns(), 5);
  ASSERT_EQ(table->GetNumberOfRows(), 5);
  EXPECT_EQ(matrix->GetNumberOfLocalRows(), 5);
  // One event per row (the pipeline adds 0 and 1).
  EXPECT_NE(std::find(progress.begin(), progress.end(), 0.2), progress.end());
  EXPECT_EQ(progress.back(), 1.0);
  for (int j = 0; j < 5; ++j)
  {
    EXPECT_EQ(table->GetColumn(j)->GetName(), Name(j));
    for (int i = 0; i < 5; ++i)
    {
      // Bit for bit the matcher's score of (query i, candidate j).
      EXPECT_EQ(vtkDataArray::SafeDownCast(table->GetColumn(j))->GetTuple1(i),
        Compare(matrix->GetMatcher(), descriptors[i], descriptors[j]))
        << i << ", " << j;
    }
  }
}

TEST(CollectionAlgorithms, ScoreMatrixRefusesMixedLatticesAndWrongNames)
{
  const auto coarse = Descriptors(16), fine = Descriptors(20);
  vtkNew<vtkShapeSimScoreMatrix> matrix;
  matrix->AddInputData(coarse[0]);
  matrix->AddInputData(fine[1]);
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(matrix);
  matrix->Update();
  EXPECT_EQ(matrix->GetErrorCode(), static_cast<unsigned long>(vtkShapeSimErrorCode::BadInput));
  EXPECT_NE(errors->GetFirstError().find("1: described at resolution 20"), std::string::npos)
    << errors->GetFirstError();
  EXPECT_EQ(matrix->GetOutput()->GetNumberOfColumns(), 0);

  vtkNew<vtkStringArray> names;
  names->InsertNextValue("only one");
  vtkNew<vtkShapeSimScoreMatrix> named;
  named->AddInputData(coarse[0]);
  named->AddInputData(coarse[1]);
  named->SetNames(names);
  vtkNew<vtkShapeSimErrorObserver> namedErrors;
  namedErrors->ObserveErrorsOf(named);
  named->Update();
  EXPECT_EQ(named->GetErrorCode(), static_cast<unsigned long>(vtkShapeSimErrorCode::BadInput));
  EXPECT_NE(namedErrors->GetFirstError().find("1 names for 2 descriptors"), std::string::npos);
}

TEST(CollectionAlgorithms, IndexSearchIsTheStableTopKOverTheShards)
{
  const fs::path folder = Out / "search";
  fs::remove_all(folder);
  fs::create_directories(folder);
  const std::string name = (folder / "shapes.db").string();
  const auto descriptors = Descriptors();
  {
    vtkNew<vtkShapeSimShardedIndex> index;
    vtkNew<vtkShapeSimErrorObserver> indexErrors;
    indexErrors->ObserveErrorsOf(index);
    index->AddFileName(name.c_str());
    index->SetRequestedNumberOfShards(3);
    ASSERT_EQ(index->OpenForWriting(16, 200), 1) << indexErrors->GetLastError();
    // The query's own descriptor twice: a tie, broken by shard and entry.
    for (int i = 0; i < 6; ++i)
    {
      ASSERT_TRUE(
        index->Put(Name(i), Name(i), "hash" + std::to_string(i), descriptors[i == 5 ? 0 : i]))
        << indexErrors->GetLastError();
    }
    ASSERT_TRUE(index->Commit()) << indexErrors->GetLastError();
    EXPECT_EQ(index->GetNumberOfLocalEntries(), 6);
    EXPECT_EQ(index->FindHash(Name(3)), "hash3");
    EXPECT_EQ(index->GetShardOfKey(Name(3)), vtkShapeSimShardedIndex::ShardOfKey(Name(3), 3));
  }
  for (int s = 0; s < 3; ++s)
  {
    EXPECT_TRUE(fs::exists(vtkShapeSimShardedIndex::ShardFileName(name, s, 3)));
  }
  EXPECT_FALSE(fs::exists(name));

  vtkNew<vtkShapeSimShardedIndex> index;

  vtkNew<vtkShapeSimErrorObserver> indexErrors;

  indexErrors->ObserveErrorsOf(index);
  index->AddFileName(name.c_str());
  vtkNew<vtkShapeSimIndexSearch> search;
  search->SetIndex(index); // opened by the search
  search->SetInputData(descriptors[0]);
  for (int k : { 3, 10 })
  {
    search->SetNumberOfResults(k);
    search->Update();
    ASSERT_EQ(search->GetErrorCode(), 0u);
    vtkTable* hits = search->GetOutput();
    EXPECT_EQ(hits->GetFieldData()->GetArray("NumberOfEntries")->GetTuple1(0), 6);
    ASSERT_EQ(hits->GetNumberOfRows(), std::min(k, 6));
    // The expected order: a stable sort of (NVE, shard, entry).
    struct Expected
    {
      double NVE;
      int Shard;
      std::string Path;
    };
    std::vector<Expected> expected;
    for (int i = 0; i < 6; ++i)
    {
      expected.push_back(
        { Compare(search->GetMatcher(), descriptors[0], descriptors[i == 5 ? 0 : i]),
          vtkShapeSimShardedIndex::ShardOfKey(Name(i), 3),
          Name(i) });
    }
    std::stable_sort(expected.begin(),
      expected.end(),
      [](const Expected& a, const Expected& b)
      { return a.NVE != b.NVE ? a.NVE < b.NVE : a.Shard < b.Shard; });
    auto* paths = vtkStringArray::SafeDownCast(hits->GetColumnByName("path"));
    for (vtkIdType r = 0; r < hits->GetNumberOfRows(); ++r)
    {
      EXPECT_EQ(paths->GetValue(r), expected[r].Path) << r;
      EXPECT_EQ(
        vtkDataArray::SafeDownCast(hits->GetColumnByName("nve"))->GetTuple1(r), expected[r].NVE);
      EXPECT_EQ(vtkDataArray::SafeDownCast(hits->GetColumnByName("rank"))->GetTuple1(r), r + 1);
      EXPECT_EQ(vtkDataArray::SafeDownCast(hits->GetColumnByName("shard"))->GetTuple1(r),
        expected[r].Shard);
    }
  }

  // A query of another lattice is refused.
  const auto fine = Descriptors(20);
  search->SetInputData(fine[0]);
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(search);
  search->Update();
  EXPECT_EQ(search->GetErrorCode(), static_cast<unsigned long>(vtkShapeSimErrorCode::BadInput));
  EXPECT_NE(errors->GetFirstError().find("query: descriptor of resolution 20"), std::string::npos)
    << errors->GetFirstError();
  EXPECT_EQ(search->GetOutput()->GetNumberOfRows(), 0);
}

TEST(CollectionAlgorithms, ShardedIndexRefusesOtherCountsAndIncompleteSets)
{
  const fs::path folder = Out / "shards";
  fs::remove_all(folder);
  fs::create_directories(folder);
  const auto descriptors = Descriptors();
  const std::string sharded = (folder / "set.db").string(), single = (folder / "one.db").string();
  for (const auto& [name, count] : { std::pair<std::string, int>(sharded, 2), { single, 1 } })
  {
    vtkNew<vtkShapeSimShardedIndex> index;
    vtkNew<vtkShapeSimErrorObserver> indexErrors;
    indexErrors->ObserveErrorsOf(index);
    index->AddFileName(name.c_str());
    index->SetRequestedNumberOfShards(count);
    ASSERT_EQ(index->OpenForWriting(16, 200), 1) << indexErrors->GetLastError();
    ASSERT_TRUE(index->Put("a", "a", "h", descriptors[0]));
    ASSERT_TRUE(index->Commit());
  }
  EXPECT_TRUE(fs::exists(single));

  vtkNew<vtkShapeSimShardedIndex> index;

  vtkNew<vtkShapeSimErrorObserver> indexErrors;

  indexErrors->ObserveErrorsOf(index);
  index->AddFileName(sharded.c_str());
  index->SetRequestedNumberOfShards(3);
  EXPECT_EQ(index->OpenForWriting(16, 200), 0);
  EXPECT_EQ(indexErrors->GetLastError(),
    sharded + ": is an index of 2 shards (" +
      vtkShapeSimShardedIndex::ShardFileName(sharded, 0, 2) +
      " ...), not 3: give --shards 2 or a new index name");
  EXPECT_FALSE(fs::exists(vtkShapeSimShardedIndex::ShardFileName(sharded, 0, 3)));

  vtkNew<vtkShapeSimShardedIndex> one;

  vtkNew<vtkShapeSimErrorObserver> oneErrors;

  oneErrors->ObserveErrorsOf(one);
  one->AddFileName(single.c_str());
  one->SetRequestedNumberOfShards(2);
  EXPECT_EQ(one->OpenForWriting(16, 200), 0);
  EXPECT_NE(oneErrors->GetLastError().find("is an index of one file"), std::string::npos);

  // Another lattice is refused when one is required.
  vtkNew<vtkShapeSimShardedIndex> lattice;
  vtkNew<vtkShapeSimErrorObserver> latticeErrors;
  latticeErrors->ObserveErrorsOf(lattice);
  lattice->AddFileName(single.c_str());
  lattice->SetRequiredResolution(20);
  EXPECT_EQ(lattice->OpenForReading(), 0);
  EXPECT_EQ(latticeErrors->GetLastError(), single + ": index was built at resolution 16, not 20");

  // Both shards read as one collection by the set's name; with one gone,
  // the set is refused naming the missing file.
  vtkNew<vtkShapeSimShardedIndex> reading;
  vtkNew<vtkShapeSimErrorObserver> readingErrors;
  readingErrors->ObserveErrorsOf(reading);
  reading->AddFileName(sharded.c_str());
  ASSERT_EQ(reading->OpenForReading(), 1) << readingErrors->GetLastError();
  EXPECT_EQ(reading->GetNumberOfShards(), 2);
  EXPECT_TRUE(reading->IsShardLocal(1));
  reading->Close();
  const std::string second = vtkShapeSimShardedIndex::ShardFileName(sharded, 1, 2);
  fs::remove(second);
  EXPECT_EQ(reading->FindShardCount(sharded), -1);
  EXPECT_EQ(
    readingErrors->GetLastError(), second + ": missing: the index " + sharded + " has 2 shards");
  EXPECT_EQ(reading->OpenForReading(), 0);
}

TEST(CollectionAlgorithms, LabelsComeFromTheCsvByCanonicalPath)
{
  const fs::path folder = Out / "labels";
  fs::remove_all(folder);
  fs::create_directories(folder / "sub");
  const std::string csv = (folder / "labels.csv").string();
  std::ofstream(csv) << "file,subject,side,class\nsub/a.ply,S1,l,femur\r\nb.ply,S2,r,tibia\n\n";
  vtkNew<vtkShapeSimCollectionLabels> labels;
  // Failures are VTK errors (ErrorEvent) naming the CSV and the defect.
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(labels);
  labels->SetLabelBy("class,side");
  ASSERT_EQ(labels->ReadFile(csv.c_str()), 1) << errors->GetFirstError();
  EXPECT_FALSE(errors->HasErrors());
  EXPECT_EQ(labels->GetNumberOfLabelledFiles(), 2);
  EXPECT_STREQ(
    labels->GetLabel((folder / "sub" / ".." / "sub" / "a.ply").string().c_str()), "femur/l");
  EXPECT_STREQ(labels->GetLabel((folder / "b.ply").string().c_str()), "tibia/r");
  EXPECT_EQ(labels->GetLabel((folder / "c.ply").string().c_str()), nullptr);
  // Every file's label at once, and the files without one.
  vtkNew<vtkStringArray> files, found;
  for (const char* name : { "c.ply", "b.ply", "sub/a.ply" })
  {
    files->InsertNextValue((folder / name).string());
  }
  vtkNew<vtkIdList> unlabelled;
  EXPECT_EQ(labels->GetLabels(files, found, unlabelled), 1);
  ASSERT_EQ(found->GetNumberOfValues(), 3);
  EXPECT_EQ(found->GetValue(0), "");
  EXPECT_EQ(found->GetValue(1), "tibia/r");
  EXPECT_EQ(found->GetValue(2), "femur/l");
  ASSERT_EQ(unlabelled->GetNumberOfIds(), 1);
  EXPECT_EQ(unlabelled->GetId(0), 0);

  labels->SetLabelBy("colour");
  EXPECT_EQ(labels->ReadFile(csv.c_str()), 0);
  EXPECT_EQ(errors->GetFirstError(), csv + ": has no column 'colour' (for --label-by)");
  errors->Clear();
  std::ofstream(csv) << "file,class\na.ply\n";
  labels->SetLabelBy("class");
  EXPECT_EQ(labels->ReadFile(csv.c_str()), 0);
  EXPECT_EQ(errors->GetFirstError(), csv + ": line 2 has too few columns");
  EXPECT_EQ(labels->GetNumberOfLabelledFiles(), 0);
  // A line no label CSV has (a binary file, a device) is refused when seen,
  // not read whole: /dev/zero would otherwise never end.
  errors->Clear();
  std::ofstream(csv) << "file,class\na.ply,femur\n" << std::string(3 << 20, 'x') << "\n";
  EXPECT_EQ(labels->ReadFile(csv.c_str()), 0);
  EXPECT_EQ(errors->GetFirstError(),
    csv + ": line 3 is longer than 1048576 characters; not a label CSV");
  EXPECT_EQ(labels->GetNumberOfLabelledFiles(), 0);
  errors->Clear();
  EXPECT_EQ(labels->ReadFile("/dev/zero"), 0);
  EXPECT_EQ(
    errors->GetFirstError(), "/dev/zero: line 1 is longer than 1048576 characters; not a label CSV");
}
