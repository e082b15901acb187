// Uses the installed collection modules from an outside project: generated
// shapes written to mesh files and the files described as a collection
// (vtkShapeSimCollectionDescriber), a sharded index written with incremental
// puts, the index searched, and the all-pairs matrix, each checked against
// the others. Usage: shapesim_collections_consumer <scratch folder>
#include "vtkCellArray.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkIdList.h"
#include "vtkImageData.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkShapeSimCollectionDescriber.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimIndexSearch.h"
#include "vtkShapeSimScoreMatrix.h"
#include "vtkShapeSimShapeSource.h"
#include "vtkShapeSimShardedIndex.h"
#include "vtkSmartPointer.h"
#include "vtkStringArray.h"
#include "vtkTable.h"
#include "vtkVariant.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

namespace
{
int Fail(const std::string& what)
{
  std::cerr << "collections consumer: " << what << std::endl;
  return 1;
}

// A surface as an OFF file (every coordinate as it is).
bool WriteOff(vtkPolyData* surface, const std::string& file)
{
  std::ofstream out(file);
  out << std::setprecision(17) << "OFF\n"
      << surface->GetNumberOfPoints() << " " << surface->GetNumberOfPolys() << " 0\n";
  for (vtkIdType p = 0; p < surface->GetNumberOfPoints(); ++p)
  {
    double x[3];
    surface->GetPoint(p, x);
    out << x[0] << " " << x[1] << " " << x[2] << "\n";
  }
  vtkNew<vtkIdList> cell;
  vtkCellArray* polys = surface->GetPolys();
  for (polys->InitTraversal(); polys->GetNextCell(cell);)
  {
    out << cell->GetNumberOfIds();
    for (vtkIdType k = 0; k < cell->GetNumberOfIds(); ++k)
    {
      out << " " << cell->GetId(k);
    }
    out << "\n";
  }
  return static_cast<bool>(out.flush());
}
}

int main(int argc, char* argv[])
{
  if (argc != 2)
  {
    return Fail("usage: shapesim_collections_consumer <scratch folder>");
  }
  const std::filesystem::path folder(argv[1]);
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  const std::string indexName = (folder / "shapes.sqlite").string();

  // Five shapes, two of them the same kind at other sizes.
  struct Made
  {
    std::string Name;
    int Shape;
    double Radius;
  };
  const std::vector<Made> made = { { "sphere", vtkShapeSimShapeSource::Sphere, 1.0 },
    { "big-sphere", vtkShapeSimShapeSource::Sphere, 2.0 },
    { "box", vtkShapeSimShapeSource::Box, 1.0 },
    { "torus", vtkShapeSimShapeSource::Torus, 1.0 },
    { "banana", vtkShapeSimShapeSource::Banana, 1.0 } };
  const int resolution = 16, bins = 100;
  // Each shape written to a mesh file, and the files described as a
  // collection: read and validated first, then described on one lattice.
  vtkNew<vtkStringArray> files;
  for (const Made& shape : made)
  {
    vtkNew<vtkShapeSimShapeSource> source;
    source->SetShape(shape.Shape);
    source->SetRadius(shape.Radius);
    source->Update();
    const std::string file = (folder / (shape.Name + ".off")).string();
    if (!WriteOff(source->GetOutput(), file))
    {
      return Fail(file + ": not written");
    }
    files->InsertNextValue(file);
  }
  vtkNew<vtkShapeSimCollectionDescriber> describer;
  describer->SetFileNames(files);
  describer->SetResolution(resolution);
  describer->SetNumberOfBins(bins);
  describer->Update();
  vtkTable* status = describer->GetStatusTable();
  if (describer->GetErrorCode() != 0 || status->GetNumberOfRows() != 5)
  {
    return Fail("describer: not 5 shapes described");
  }
  std::vector<vtkSmartPointer<vtkImageData>> descriptors;
  for (vtkIdType i = 0; i < 5; ++i)
  {
    auto* descriptor =
      vtkImageData::SafeDownCast(describer->GetOutput()->GetBlock(static_cast<unsigned int>(i)));
    if (status->GetValueByName(i, "ok").ToInt() != 1 || !descriptor)
    {
      return Fail(files->GetValue(i) + ": " + status->GetValueByName(i, "error").ToString());
    }
    descriptors.emplace_back(descriptor);
  }

  // The index in two shards, an entry in the shard its key hashes to.
  {
    vtkNew<vtkShapeSimShardedIndex> index;
    vtkNew<vtkShapeSimErrorObserver> indexErrors;
    indexErrors->ObserveErrorsOf(index);
    index->AddFileName(indexName.c_str());
    index->SetRequestedNumberOfShards(2);
    if (!index->OpenForWriting(resolution, bins))
    {
      return Fail(indexErrors->GetLastError());
    }
    for (size_t i = 0; i < made.size(); ++i)
    {
      if (!index->Put(made[i].Name, made[i].Name, "generated", descriptors[i]))
      {
        return Fail(indexErrors->GetLastError());
      }
    }
    if (!index->Commit() || index->GetNumberOfLocalEntries() != 5)
    {
      return Fail(std::string("commit: ") + indexErrors->GetLastError());
    }
    index->Close();
    for (int s = 0; s < 2; ++s)
    {
      if (!std::filesystem::exists(vtkShapeSimShardedIndex::ShardFileName(indexName, s, 2)))
      {
        return Fail("shard " + std::to_string(s + 1) + " missing");
      }
    }
  }

  // The matrix: zero on the diagonal, a sphere nearest the other sphere.
  vtkNew<vtkShapeSimScoreMatrix> matrix;
  vtkNew<vtkStringArray> names;
  for (size_t i = 0; i < made.size(); ++i)
  {
    matrix->AddInputData(descriptors[i]);
    names->InsertNextValue(made[i].Name);
  }
  matrix->SetNames(names);
  matrix->Update();
  vtkTable* scores = matrix->GetOutput();
  if (matrix->GetErrorCode() != 0 || scores->GetNumberOfColumns() != 5 ||
      scores->GetNumberOfRows() != 5)
  {
    return Fail("matrix: not 5 x 5");
  }
  const auto score = [scores](int i, int j)
  { return vtkDataArray::SafeDownCast(scores->GetColumn(j))->GetTuple1(i); };
  for (int i = 0; i < 5; ++i)
  {
    if (std::abs(score(i, i)) > 1e-9)
    {
      return Fail("matrix: diagonal " + std::to_string(score(i, i)));
    }
  }

  // Search the index with the first sphere: itself, then the other sphere,
  // with the matrix row's scores, to the bit.
  vtkNew<vtkShapeSimShardedIndex> reading;
  reading->AddFileName(indexName.c_str());
  vtkNew<vtkShapeSimIndexSearch> search;
  search->SetIndex(reading);
  search->SetNumberOfResults(3);
  search->SetInputData(descriptors[0]);
  search->Update();
  vtkTable* hits = search->GetOutput();
  if (search->GetErrorCode() != 0 || hits->GetNumberOfRows() != 3 ||
      hits->GetFieldData()->GetArray("NumberOfEntries")->GetTuple1(0) != 5)
  {
    return Fail("search: not 3 of 5 entries");
  }
  auto* paths = vtkStringArray::SafeDownCast(hits->GetColumnByName("path"));
  auto* nve = vtkDataArray::SafeDownCast(hits->GetColumnByName("nve"));
  if (paths->GetValue(0) != "sphere" || paths->GetValue(1) != "big-sphere")
  {
    return Fail("search: ranked " + paths->GetValue(0) + ", " + paths->GetValue(1));
  }
  for (vtkIdType r = 0; r < 3; ++r)
  {
    const int column = static_cast<int>(names->LookupValue(paths->GetValue(r)));
    if (nve->GetTuple1(r) != score(0, column))
    {
      return Fail("search: " + paths->GetValue(r) + " scored " + std::to_string(nve->GetTuple1(r)) +
                  ", the matrix " + std::to_string(score(0, column)));
    }
  }
  std::cout << "ShapeSim collections found, linked: indexed 5 shapes in 2 shards, searched, "
               "and the matrix agrees"
            << std::endl;
  return 0;
}
