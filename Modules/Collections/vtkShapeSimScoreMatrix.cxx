#include "vtkShapeSimScoreMatrix.h"

#include "vtkDoubleArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMultiProcessController.h"
#include "vtkObjectFactory.h"
#include "vtkSMPTools.h"
#include "vtkShapeSimDescriptorMatcher.h"
#include "vtkShapeSimDescriptorMatching.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkShapeSimScoreMatrix);
vtkCxxSetObjectMacro(vtkShapeSimScoreMatrix, Names, vtkStringArray);

vtkShapeSimScoreMatrix::vtkShapeSimScoreMatrix() = default;

vtkShapeSimScoreMatrix::~vtkShapeSimScoreMatrix()
{
  this->SetNames(nullptr);
}

vtkMTimeType vtkShapeSimScoreMatrix::GetMTime()
{
  vtkMTimeType time = this->Superclass::GetMTime();
  return this->Names ? std::max(time, this->Names->GetMTime()) : time;
}

int vtkShapeSimScoreMatrix::FillInputPortInformation(int port, vtkInformation* info)
{
  this->Superclass::FillInputPortInformation(port, info);
  info->Set(vtkAlgorithm::INPUT_IS_REPEATABLE(), 1);
  return 1;
}

int vtkShapeSimScoreMatrix::GetNumberOfLocalRows()
{
  const int n = this->GetNumberOfInputConnections(0);
  const int rank = this->GetLocalProcess(), size = this->GetNumberOfProcesses();
  return rank < n ? (n - rank + size - 1) / size : 0;
}

int vtkShapeSimScoreMatrix::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  this->SetErrorCode(0);
  vtkTable* output = vtkTable::GetData(outputVector, 0);
  output->Initialize();
  if (!this->Matcher)
  {
    vtkErrorMacro(<< "no matcher");
    this->SetErrorCode(vtkShapeSimErrorCode::InternalFailure);
    return 0;
  }
  const int n = inputVector[0]->GetNumberOfInformationObjects();
  if (this->Names && this->Names->GetNumberOfValues() != n)
  {
    return this->Fail(std::to_string(this->Names->GetNumberOfValues()) + " names for " +
                      std::to_string(n) + " descriptors");
  }
  const auto name = [this](int i)
  { return this->Names ? this->Names->GetValue(i) : vtkStdString(std::to_string(i)); };

  // Every shape made ready once.
  std::vector<std::shared_ptr<const vtkShapeSimPreparedShape>> shapes(n);
  for (int i = 0; i < n; ++i)
  {
    std::string error = "no descriptor";
    vtkImageData* descriptor = vtkImageData::GetData(inputVector[0], i);
    shapes[i] = descriptor ? vtkShapeSimDescriptorMatching::Prepare(descriptor, &error) : nullptr;
    if (!shapes[i])
    {
      return this->Fail(name(i) + ": " + error);
    }
    if (shapes[i]->Resolution != shapes[0]->Resolution ||
        shapes[i]->NumberOfBins != shapes[0]->NumberOfBins)
    {
      return this->Fail(name(i) + ": described at resolution " +
                        std::to_string(shapes[i]->Resolution) + " with " +
                        std::to_string(shapes[i]->NumberOfBins) + " bins, unlike " + name(0));
    }
  }

  // Rows r, r + P, ... here; row by row so progress moves, the pairs of a row
  // in parallel.
  const int rank = this->GetLocalProcess(), size = this->GetNumberOfProcesses();
  const int rows = this->GetNumberOfLocalRows();
  const size_t columns = static_cast<size_t>(n);
  std::vector<double> mine(static_cast<size_t>(rows) * columns);
  const vtkShapeSimDescriptorMatcher* matcher = this->Matcher;
  for (int r = 0; r < rows; ++r)
  {
    const auto& query = *shapes[rank + r * size];
    double* row = mine.data() + static_cast<size_t>(r) * columns;
    vtkSMPTools::For(0,
      static_cast<vtkIdType>(n),
      [&](vtkIdType begin, vtkIdType end)
      {
        for (vtkIdType j = begin; j < end; ++j)
        {
          row[j] = vtkShapeSimDescriptorMatching::Compare(matcher, query, *shapes[j]).NVE;
        }
      });
    this->UpdateProgress(static_cast<double>(r + 1) / rows);
  }

  // Every process's rows on every process.
  std::vector<double> scores(columns * columns);
  if (size > 1)
  {
    std::vector<vtkIdType> lengths(size), offsets(size);
    for (int p = 0; p < size; ++p)
    {
      const int rowsOf = p < n ? (n - p + size - 1) / size : 0;
      lengths[p] = static_cast<vtkIdType>(rowsOf) * n;
      offsets[p] = p ? offsets[p - 1] + lengths[p - 1] : 0;
    }
    std::vector<double> all(scores.size());
    this->Controller->AllGatherV(
      mine.data(), all.data(), static_cast<vtkIdType>(mine.size()), lengths.data(), offsets.data());
    for (int p = 0; p < size; ++p)
    {
      for (vtkIdType k = 0; k * n < lengths[p]; ++k)
      {
        std::copy_n(all.begin() + offsets[p] + k * n,
          n,
          scores.begin() + static_cast<size_t>(p + k * size) * columns);
      }
    }
  }
  else
  {
    scores.swap(mine);
  }

  for (int j = 0; j < n; ++j)
  {
    vtkNew<vtkDoubleArray> column;
    column->SetName(name(j).c_str());
    column->SetNumberOfValues(n);
    for (int i = 0; i < n; ++i)
    {
      column->SetValue(i, scores[static_cast<size_t>(i) * columns + j]);
    }
    output->AddColumn(column);
  }
  return 1;
}

void vtkShapeSimScoreMatrix::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Names: " << this->Names << "\n";
}
