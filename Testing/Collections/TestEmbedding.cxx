// The search pre-filter's pieces (issue 13): the shape embedding
// (vtkShapeSimShapeEmbedding: its poses are exact lattice symmetries, mirrors
// only when allowed) and the FAISS embedding index (vtkShapeSimEmbeddingIndex:
// flat search is brute force, save/load round trips, a refused add changes
// nothing, the IVF beyond FlatLimit).
#include "vtkShapeSimEmbeddingIndex.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimShapeDescriptor.h"
#include "vtkShapeSimShapeEmbedding.h"
#include "vtkShapeSimShapeSource.h"

#include "vtkFloatArray.h"
#include "vtkIdTypeArray.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkSmartPointer.h"
#include "vtkTable.h"
#include "vtkUnsignedCharArray.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <vector>

namespace fs = std::filesystem;

namespace
{
const fs::path Out = fs::path(SHAPESIM_TEST_OUTPUT) / "embedding";

// A box of three different edges: no two principal moments close, so its
// poses are the 4 (8) flips.
vtkSmartPointer<vtkImageData> BoxDescriptor()
{
  vtkNew<vtkShapeSimShapeSource> source;
  source->SetShape(vtkShapeSimShapeSource::Box);
  source->SetSize(1.0, 0.7, 0.4);
  vtkNew<vtkShapeSimShapeDescriptor> descriptor;
  descriptor->SetInputConnection(source->GetOutputPort());
  descriptor->SetResolution(16);
  descriptor->Update();
  EXPECT_EQ(descriptor->GetErrorCode(), 0u);
  return descriptor->GetOutput();
}

// The descriptor with its codes reversed along the axes where `flip` is -1
// (the shape under diag(flip), on the same symmetric lattice).
vtkSmartPointer<vtkImageData> Flipped(vtkImageData* descriptor, const int flip[3])
{
  auto copy = vtkSmartPointer<vtkImageData>::New();
  copy->DeepCopy(descriptor);
  int dims[3];
  descriptor->GetDimensions(dims);
  auto* in =
    vtkUnsignedCharArray::SafeDownCast(descriptor->GetPointData()->GetArray("ExteriorBin"));
  auto* out = vtkUnsignedCharArray::SafeDownCast(copy->GetPointData()->GetArray("ExteriorBin"));
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i)
      {
        const int si = flip[0] < 0 ? dims[0] - 1 - i : i;
        const int sj = flip[1] < 0 ? dims[1] - 1 - j : j;
        const int sk = flip[2] < 0 ? dims[2] - 1 - k : k;
        out->SetValue(
          i + dims[0] * (j + dims[1] * k), in->GetValue(si + dims[0] * (sj + dims[1] * sk)));
      }
  return copy;
}

// The descriptor with a block of inside voxels added in the octant
// (+x, +y, +z) only: a shape no mirror maps onto itself or onto a proper flip.
vtkSmartPointer<vtkImageData> Chiral(vtkImageData* descriptor)
{
  auto copy = vtkSmartPointer<vtkImageData>::New();
  copy->DeepCopy(descriptor);
  int dims[3];
  copy->GetDimensions(dims);
  auto* codes = vtkUnsignedCharArray::SafeDownCast(copy->GetPointData()->GetArray("ExteriorBin"));
  for (int k = dims[2] / 2 + 2; k < dims[2] / 2 + 8 && k < dims[2]; ++k)
    for (int j = dims[1] / 2 + 4; j < dims[1] / 2 + 12 && j < dims[1]; ++j)
      for (int i = dims[0] / 2 + 8; i < dims[0] / 2 + 18 && i < dims[0]; ++i)
        codes->SetValue(i + dims[0] * (j + dims[1] * k), vtkShapeSimShapeDescriptor::InsideCode);
  return copy;
}

vtkSmartPointer<vtkTable> Embed(vtkImageData* descriptor, bool poses, bool mirrors)
{
  vtkNew<vtkShapeSimShapeEmbedding> embedding;
  embedding->SetInputData(descriptor);
  embedding->SetQueryPoses(poses);
  embedding->SetAllowReflection(mirrors);
  embedding->Update();
  EXPECT_EQ(embedding->GetErrorCode(), 0u);
  return embedding->GetOutput();
}

double SquaredDistance(vtkFloatArray* a, vtkIdType i, vtkFloatArray* b, vtkIdType j)
{
  double sum = 0.0;
  for (int c = 0; c < a->GetNumberOfComponents(); ++c)
    sum += std::pow(a->GetComponent(i, c) - b->GetComponent(j, c), 2);
  return sum;
}

// The smallest distance from row 0 of `stored` to a row of `poses` with the
// given "proper" value.
double Nearest(vtkTable* poses, vtkTable* stored, int proper)
{
  auto* rows = vtkFloatArray::SafeDownCast(poses->GetColumnByName("embedding"));
  auto* isProper = vtkIntArray::SafeDownCast(poses->GetColumnByName("proper"));
  auto* target = vtkFloatArray::SafeDownCast(stored->GetColumnByName("embedding"));
  double best = 1e300;
  for (vtkIdType r = 0; r < rows->GetNumberOfTuples(); ++r)
    if (isProper->GetValue(r) == proper)
      best = std::min(best, SquaredDistance(rows, r, target, 0));
  return best;
}
}

TEST(ShapeEmbedding, RowsAreThePosesTheMatcherAllows)
{
  auto descriptor = BoxDescriptor();
  auto stored = Embed(descriptor, false, false);
  auto* row = vtkFloatArray::SafeDownCast(stored->GetColumnByName("embedding"));
  ASSERT_NE(row, nullptr);
  EXPECT_EQ(row->GetNumberOfTuples(), 1);
  EXPECT_EQ(row->GetNumberOfComponents(), 8 * 4 * 4); // the default grid
  float lo = 1, hi = 0;
  for (int c = 0; c < row->GetNumberOfComponents(); ++c)
  {
    lo = std::min(lo, row->GetValue(c));
    hi = std::max(hi, row->GetValue(c));
  }
  EXPECT_GE(lo, 0.0f);
  EXPECT_LT(lo, 0.5f); // cells mostly inside the box
  EXPECT_EQ(hi, 1.0f); // cells beyond d_max

  auto proper = Embed(descriptor, true, false);
  auto mirrors = Embed(descriptor, true, true);
  EXPECT_EQ(proper->GetNumberOfRows(), 4);
  EXPECT_EQ(mirrors->GetNumberOfRows(), 8);
  auto* p = vtkIntArray::SafeDownCast(mirrors->GetColumnByName("proper"));
  int properRows = 0;
  for (vtkIdType r = 0; r < p->GetNumberOfTuples(); ++r)
    properRows += p->GetValue(r);
  EXPECT_EQ(properRows, 4);
  // Row 0 is the stored embedding.
  EXPECT_EQ(
    SquaredDistance(vtkFloatArray::SafeDownCast(proper->GetColumnByName("embedding")), 0, row, 0),
    0.0);
}

TEST(ShapeEmbedding, FlipsAreExactAndMirrorsOnlyWhenAllowed)
{
  auto descriptor = Chiral(BoxDescriptor());
  auto poses = Embed(descriptor, true, true);
  // The shape turned by a proper flip: one of the proper rows, exactly.
  const int turn[3] = { -1, -1, 1 };
  auto turned = Embed(Flipped(descriptor, turn), false, false);
  EXPECT_EQ(Nearest(poses, turned, 1), 0.0);
  // Its mirror image: one of the improper rows exactly, and no proper row.
  const int mirror[3] = { 1, 1, -1 };
  auto mirrored = Embed(Flipped(descriptor, mirror), false, false);
  EXPECT_EQ(Nearest(poses, mirrored, 0), 0.0);
  EXPECT_GT(Nearest(poses, mirrored, 1), 0.0);
}

TEST(ShapeEmbedding, RefusesWhatIsNotADescriptor)
{
  vtkNew<vtkImageData> image;
  image->SetDimensions(4, 4, 4);
  vtkNew<vtkShapeSimShapeEmbedding> embedding;
  embedding->SetInputData(image);
  embedding->GlobalWarningDisplayOff();
  embedding->Update();
  EXPECT_NE(embedding->GetErrorCode(), 0u);
}

namespace
{
constexpr int Dimension = 24;

void RandomVectors(int n,
  unsigned seed,
  vtkFloatArray* vectors,
  vtkIdTypeArray* ids,
  vtkIdType firstId)
{
  std::mt19937 random(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  vectors->SetNumberOfComponents(Dimension);
  vectors->SetNumberOfTuples(n);
  ids->SetNumberOfTuples(n);
  for (int i = 0; i < n; ++i)
  {
    for (int c = 0; c < Dimension; ++c)
      vectors->SetComponent(i, c, unit(random));
    ids->SetValue(i, firstId + 3 * i); // ids need not be positions
  }
}

// Brute force: every stored vector's best distance over the query rows.
std::vector<std::pair<double, vtkIdType>> BruteForce(vtkFloatArray* stored,
  vtkIdTypeArray* ids,
  vtkFloatArray* queries,
  int k)
{
  std::vector<std::pair<double, vtkIdType>> all;
  for (vtkIdType i = 0; i < stored->GetNumberOfTuples(); ++i)
  {
    double best = 1e300;
    for (vtkIdType q = 0; q < queries->GetNumberOfTuples(); ++q)
      best = std::min(best, SquaredDistance(queries, q, stored, i));
    all.emplace_back(best, ids->GetValue(i));
  }
  std::sort(all.begin(), all.end());
  all.resize(std::min<size_t>(all.size(), k));
  return all;
}

std::vector<vtkIdType> SearchIds(vtkShapeSimEmbeddingIndex* index, vtkFloatArray* queries, int k)
{
  vtkNew<vtkIdTypeArray> ids;
  vtkNew<vtkFloatArray> distances;
  EXPECT_TRUE(index->Search(queries, k, ids, distances)) << "error code " << index->GetErrorCode();
  return std::vector<vtkIdType>(ids->GetPointer(0), ids->GetPointer(0) + ids->GetNumberOfTuples());
}

std::vector<unsigned char> Bytes(vtkShapeSimEmbeddingIndex* index)
{
  vtkNew<vtkUnsignedCharArray> bytes;
  EXPECT_TRUE(index->WriteToArray(bytes));
  return std::vector<unsigned char>(
    bytes->GetPointer(0), bytes->GetPointer(0) + bytes->GetNumberOfTuples());
}
}

TEST(EmbeddingIndex, FlatSearchIsBruteForce)
{
  vtkNew<vtkFloatArray> stored, queries;
  vtkNew<vtkIdTypeArray> ids, unused;
  RandomVectors(500, 1, stored, ids, 100);
  RandomVectors(4, 2, queries, unused, 0); // four alternative poses of one query
  vtkNew<vtkShapeSimEmbeddingIndex> index;
  vtkNew<vtkShapeSimErrorObserver> indexErrors;
  indexErrors->ObserveErrorsOf(index);
  ASSERT_TRUE(index->Initialize(Dimension));
  ASSERT_TRUE(index->AddVectors(ids, stored)) << indexErrors->GetLastError();
  EXPECT_STREQ(index->GetIndexKind(), "flat");
  EXPECT_EQ(index->GetNumberOfVectors(), 500);
  for (int k : { 1, 10, 200, 500, 900 })
  {
    vtkNew<vtkIdTypeArray> found;
    vtkNew<vtkFloatArray> distances;
    ASSERT_TRUE(index->Search(queries, k, found, distances));
    const auto expected = BruteForce(stored, ids, queries, k);
    ASSERT_EQ(found->GetNumberOfTuples(), static_cast<vtkIdType>(expected.size()));
    for (size_t i = 0; i < expected.size(); ++i)
    {
      EXPECT_EQ(found->GetValue(i), expected[i].second) << "k " << k << " rank " << i;
      EXPECT_NEAR(distances->GetValue(i), expected[i].first, 1e-4);
    }
  }
}

TEST(EmbeddingIndex, SavedAndLoadedAnswersTheSame)
{
  fs::create_directories(Out);
  vtkNew<vtkFloatArray> stored, queries;
  vtkNew<vtkIdTypeArray> ids, unused;
  RandomVectors(300, 3, stored, ids, 0);
  RandomVectors(2, 4, queries, unused, 0);
  vtkNew<vtkShapeSimEmbeddingIndex> index;
  vtkNew<vtkShapeSimErrorObserver> indexErrors;
  indexErrors->ObserveErrorsOf(index);
  ASSERT_TRUE(index->Initialize(Dimension));
  ASSERT_TRUE(index->AddVectors(ids, stored));
  const auto expected = SearchIds(index, queries, 50);

  const fs::path file = Out / "round-trip.faiss";
  ASSERT_TRUE(index->Write(file.string().c_str())) << indexErrors->GetLastError();
  vtkNew<vtkShapeSimEmbeddingIndex> fromFile;
  vtkNew<vtkShapeSimErrorObserver> fromFileErrors;
  fromFileErrors->ObserveErrorsOf(fromFile);
  ASSERT_TRUE(fromFile->Read(file.string().c_str())) << fromFileErrors->GetLastError();
  EXPECT_EQ(fromFile->GetNumberOfVectors(), 300);
  EXPECT_EQ(SearchIds(fromFile, queries, 50), expected);
  EXPECT_TRUE(fromFile->Contains(ids->GetValue(7)));
  EXPECT_EQ(Bytes(fromFile), Bytes(index));

  vtkNew<vtkUnsignedCharArray> blob;
  ASSERT_TRUE(index->WriteToArray(blob));
  vtkNew<vtkShapeSimEmbeddingIndex> fromBlob;
  vtkNew<vtkShapeSimErrorObserver> fromBlobErrors;
  fromBlobErrors->ObserveErrorsOf(fromBlob);
  ASSERT_TRUE(fromBlob->ReadFromArray(blob)) << fromBlobErrors->GetLastError();
  EXPECT_EQ(SearchIds(fromBlob, queries, 50), expected);

  // Not an index: refused, and what was loaded stays.
  const fs::path junk = Out / "junk.faiss";
  std::ofstream(junk) << "not a FAISS index";
  EXPECT_FALSE(fromFile->Read(junk.string().c_str()));
  EXPECT_EQ(SearchIds(fromFile, queries, 50), expected);
  // An unwritable place: refused, nothing left behind.
  EXPECT_FALSE(index->Write((Out / "no-such-dir" / "x.faiss").string().c_str()));
  EXPECT_FALSE(fs::exists(Out / "no-such-dir"));
}

TEST(EmbeddingIndex, ARefusedAddLeavesTheIndexAsItWas)
{
  vtkNew<vtkFloatArray> stored, queries;
  vtkNew<vtkIdTypeArray> ids, unused;
  RandomVectors(100, 5, stored, ids, 0);
  RandomVectors(1, 6, queries, unused, 0);
  vtkNew<vtkShapeSimEmbeddingIndex> index;
  vtkNew<vtkShapeSimErrorObserver> indexErrors;
  indexErrors->ObserveErrorsOf(index);
  ASSERT_TRUE(index->Initialize(Dimension));
  ASSERT_TRUE(index->AddVectors(ids, stored));
  const auto before = Bytes(index);
  const auto answer = SearchIds(index, queries, 20);

  vtkNew<vtkFloatArray> more;
  vtkNew<vtkIdTypeArray> moreIds;
  RandomVectors(10, 7, more, moreIds, 1000);
  // A value that is not finite, in the last vector.
  more->SetComponent(9, 3, std::nanf(""));
  EXPECT_FALSE(index->AddVectors(moreIds, more));
  more->SetComponent(9, 3, 0.5f);
  // An id already present (the last one of the batch).
  moreIds->SetValue(9, ids->GetValue(0));
  EXPECT_FALSE(index->AddVectors(moreIds, more));
  // An id twice in the batch.
  moreIds->SetValue(9, moreIds->GetValue(0));
  EXPECT_FALSE(index->AddVectors(moreIds, more));
  moreIds->SetValue(9, 5000);
  // Fewer ids than vectors; another dimension.
  vtkNew<vtkIdTypeArray> shortIds;
  shortIds->SetNumberOfTuples(3);
  EXPECT_FALSE(index->AddVectors(shortIds, more));
  vtkNew<vtkFloatArray> wide;
  wide->SetNumberOfComponents(Dimension + 1);
  wide->SetNumberOfTuples(10);
  wide->FillValue(0.5f);
  EXPECT_FALSE(index->AddVectors(moreIds, wide));
  EXPECT_NE(indexErrors->GetLastError(), "");

  EXPECT_EQ(index->GetNumberOfVectors(), 100);
  EXPECT_EQ(Bytes(index), before);
  EXPECT_EQ(SearchIds(index, queries, 20), answer);
  // The same batch, now valid, goes in.
  EXPECT_TRUE(index->AddVectors(moreIds, more)) << indexErrors->GetLastError();
  EXPECT_EQ(index->GetNumberOfVectors(), 110);
}

// GetErrorCode() is the last call's: a failed call of each kind, then a good
// one of the same kind, reads 0 again (as the other index classes do).
TEST(EmbeddingIndex, AGoodCallAfterAFailedOneReadsNoError)
{
  fs::create_directories(Out);
  vtkNew<vtkFloatArray> stored, queries;
  vtkNew<vtkIdTypeArray> ids, unused;
  RandomVectors(50, 8, stored, ids, 0);
  RandomVectors(1, 9, queries, unused, 0);
  vtkNew<vtkShapeSimEmbeddingIndex> index;
  vtkNew<vtkShapeSimErrorObserver> indexErrors; // (also keeps the errors off stderr)
  indexErrors->ObserveErrorsOf(index);

  EXPECT_FALSE(index->Initialize(0));
  EXPECT_NE(index->GetErrorCode(), 0u);
  ASSERT_TRUE(index->Initialize(Dimension));
  EXPECT_EQ(index->GetErrorCode(), 0u);

  vtkNew<vtkIdTypeArray> shortIds;
  shortIds->SetNumberOfTuples(3);
  EXPECT_FALSE(index->AddVectors(shortIds, stored));
  EXPECT_EQ(
    index->GetErrorCode(), static_cast<unsigned long>(vtkShapeSimErrorCode::InternalFailure));
  ASSERT_TRUE(index->AddVectors(ids, stored));
  EXPECT_EQ(index->GetErrorCode(), 0u);

  vtkNew<vtkIdTypeArray> found;
  vtkNew<vtkFloatArray> distances;
  EXPECT_FALSE(index->Search(queries, 0, found, distances));
  EXPECT_NE(index->GetErrorCode(), 0u);
  ASSERT_TRUE(index->Search(queries, 5, found, distances));
  EXPECT_EQ(index->GetErrorCode(), 0u);

  const fs::path file = Out / "error-code.faiss";
  EXPECT_FALSE(index->Write((Out / "no-such-dir" / "x.faiss").string().c_str()));
  EXPECT_EQ(index->GetErrorCode(), static_cast<unsigned long>(vtkErrorCode::CannotOpenFileError));
  ASSERT_TRUE(index->Write(file.string().c_str()));
  EXPECT_EQ(index->GetErrorCode(), 0u);

  const fs::path junk = Out / "error-code-junk.faiss";
  std::ofstream(junk) << "not a FAISS index";
  EXPECT_FALSE(index->Read(junk.string().c_str()));
  EXPECT_EQ(index->GetErrorCode(), static_cast<unsigned long>(vtkErrorCode::FileFormatError));
  ASSERT_TRUE(index->Read(file.string().c_str()));
  EXPECT_EQ(index->GetErrorCode(), 0u);

  vtkNew<vtkUnsignedCharArray> bytes;
  EXPECT_FALSE(index->WriteToArray(nullptr));
  EXPECT_NE(index->GetErrorCode(), 0u);
  ASSERT_TRUE(index->WriteToArray(bytes));
  EXPECT_EQ(index->GetErrorCode(), 0u);

  vtkNew<vtkUnsignedCharArray> junkBytes;
  junkBytes->InsertNextValue(7);
  EXPECT_FALSE(index->ReadFromArray(junkBytes));
  EXPECT_EQ(index->GetErrorCode(), static_cast<unsigned long>(vtkErrorCode::FileFormatError));
  ASSERT_TRUE(index->ReadFromArray(bytes));
  EXPECT_EQ(index->GetErrorCode(), 0u);
  EXPECT_EQ(index->GetNumberOfVectors(), 50);
}

TEST(EmbeddingIndex, BeyondTheFlatLimitAnInvertedFile)
{
  vtkNew<vtkFloatArray> first, second, queries;
  vtkNew<vtkIdTypeArray> firstIds, secondIds, unused;
  RandomVectors(1500, 8, first, firstIds, 0);
  RandomVectors(1500, 9, second, secondIds, 10000);
  RandomVectors(3, 10, queries, unused, 0);
  vtkNew<vtkShapeSimEmbeddingIndex> index;
  vtkNew<vtkShapeSimErrorObserver> indexErrors;
  indexErrors->ObserveErrorsOf(index);
  index->SetFlatLimit(2000);
  ASSERT_TRUE(index->Initialize(Dimension));
  ASSERT_TRUE(index->AddVectors(firstIds, first));
  EXPECT_STREQ(index->GetIndexKind(), "flat");
  ASSERT_TRUE(index->AddVectors(secondIds, second)) << indexErrors->GetLastError();
  EXPECT_STREQ(index->GetIndexKind(), "ivf");
  EXPECT_EQ(index->GetNumberOfVectors(), 3000);
  EXPECT_TRUE(index->Contains(firstIds->GetValue(0)));
  EXPECT_TRUE(index->Contains(secondIds->GetValue(1499)));

  // Every list probed: the IVF finds what brute force finds.
  index->SetProbes(1 << 20);
  vtkNew<vtkFloatArray> all;
  vtkNew<vtkIdTypeArray> allIds;
  all->DeepCopy(first);
  allIds->DeepCopy(firstIds);
  for (vtkIdType i = 0; i < second->GetNumberOfTuples(); ++i)
  {
    all->InsertNextTuple(second->GetTuple(i));
    allIds->InsertNextValue(secondIds->GetValue(i));
  }
  const auto expected = BruteForce(all, allIds, queries, 30);
  const auto found = SearchIds(index, queries, 30);
  ASSERT_EQ(found.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i)
    EXPECT_EQ(found[i], expected[i].second) << "rank " << i;

  // And it saves and loads as an IVF.
  vtkNew<vtkUnsignedCharArray> blob;
  ASSERT_TRUE(index->WriteToArray(blob));
  vtkNew<vtkShapeSimEmbeddingIndex> loaded;
  loaded->SetProbes(1 << 20);
  ASSERT_TRUE(loaded->ReadFromArray(blob));
  EXPECT_STREQ(loaded->GetIndexKind(), "ivf");
  EXPECT_EQ(SearchIds(loaded, queries, 30), found);
}
