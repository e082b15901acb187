#include "vtkShapeSimRetrievalMetrics.h"

#include "vtkDoubleArray.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkShapeSimScoreValues.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

#include <algorithm>
#include <limits>
#include <numeric>

vtkStandardNewMacro(vtkShapeSimRetrievalMetrics);

vtkShapeSimRetrievalMetrics::vtkShapeSimRetrievalMetrics() = default;
vtkShapeSimRetrievalMetrics::~vtkShapeSimRetrievalMetrics() = default;

bool vtkShapeSimRetrievalMetrics::Compute(vtkTable* scores,
  vtkStringArray* labels,
  vtkStringArray* sources)
{
  std::vector<double> values;
  size_t n = 0;
  if (!vtkShapeSimScoreValues(scores, values, n))
  {
    vtkErrorMacro("the score table is not n x n numeric columns");
    return false;
  }
  return this->Compute(values, n, labels, sources);
}

bool vtkShapeSimRetrievalMetrics::Compute(vtkDataArray* scores,
  vtkStringArray* labels,
  vtkStringArray* sources)
{
  std::vector<double> values;
  size_t n = 0;
  if (!vtkShapeSimScoreValues(scores, values, n))
  {
    vtkErrorMacro("the scores are not n x n values");
    return false;
  }
  return this->Compute(values, n, labels, sources);
}

bool vtkShapeSimRetrievalMetrics::Compute(const std::vector<double>& scores,
  size_t n,
  vtkStringArray* labelArray,
  vtkStringArray* sourceArray)
{
  if (!labelArray || static_cast<size_t>(labelArray->GetNumberOfValues()) != n || n < 2 ||
      (sourceArray && static_cast<size_t>(sourceArray->GetNumberOfValues()) != n))
  {
    vtkErrorMacro("need an n x n matrix for n >= 2 labels (and n sources, if any)");
    return false;
  }
  std::vector<std::string> labels(n), sources;
  for (size_t i = 0; i < n; ++i)
  {
    labels[i] = labelArray->GetValue(static_cast<vtkIdType>(i));
  }
  if (sourceArray)
  {
    sources.resize(n);
    for (size_t i = 0; i < n; ++i)
    {
      sources[i] = sourceArray->GetValue(static_cast<vtkIdType>(i));
    }
  }
  auto visible = [&](size_t q, size_t j)
  { return j != q && (sources.empty() || sources[j] != sources[q]); };
  this->Nearest.assign(n, -1);
  this->AveragePrecision.assign(n, -1.0);
  this->NearestScore.assign(n, std::numeric_limits<double>::quiet_NaN());
  this->Missed.assign(n, 0);
  this->Confusion.clear();
  this->NumberOfQueries = 0;
  this->NumberOfSingletons = 0;
  double correct = 0.0, precision = 0.0, tier = 0.0;
  std::vector<size_t> order;
  for (size_t q = 0; q < n; ++q)
  {
    order.clear();
    int relevant = 0;
    for (size_t j = 0; j < n; ++j)
    {
      if (visible(q, j))
      {
        order.push_back(j);
        relevant += labels[j] == labels[q] ? 1 : 0;
      }
    }
    if (order.empty())
    {
      ++this->NumberOfSingletons;
      continue;
    }
    std::stable_sort(order.begin(),
      order.end(),
      [&](size_t a, size_t b) { return scores[q * n + a] < scores[q * n + b]; });
    this->Nearest[q] = static_cast<int>(order.front());
    this->NearestScore[q] = scores[q * n + order.front()];
    if (relevant == 0)
    {
      ++this->NumberOfSingletons;
      continue;
    }
    ++this->NumberOfQueries;
    ++this->Confusion[labels[q]][labels[order.front()]];
    correct += labels[order.front()] == labels[q] ? 1.0 : 0.0;
    this->Missed[q] = labels[order.front()] == labels[q] ? 0 : 1;
    int found = 0, inTier = 0;
    double sum = 0.0;
    for (size_t r = 0; r < order.size(); ++r)
    {
      if (labels[order[r]] == labels[q])
      {
        ++found;
        sum += static_cast<double>(found) / static_cast<double>(r + 1);
        if (static_cast<int>(r) < relevant)
        {
          ++inTier;
        }
      }
    }
    this->AveragePrecision[q] = sum / relevant;
    precision += this->AveragePrecision[q];
    tier += static_cast<double>(inTier) / relevant;
  }
  const double queries = std::max(1, this->NumberOfQueries);
  this->NearestNeighbourAccuracy = correct / queries;
  this->MeanAveragePrecision = precision / queries;
  this->FirstTier = tier / queries;
  return true;
}

void vtkShapeSimRetrievalMetrics::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "NearestNeighbourAccuracy: " << this->NearestNeighbourAccuracy << "\n";
  os << indent << "MeanAveragePrecision: " << this->MeanAveragePrecision << "\n";
  os << indent << "FirstTier: " << this->FirstTier << "\n";
}

//------------------------------------------------------------------------------
void vtkShapeSimRetrievalMetrics::GetConfusionTable(vtkTable* table) const
{
  if (!table)
  {
    return;
  }
  table->Initialize();
  vtkNew<vtkStringArray> label;
  label->SetName("label");
  vtkNew<vtkStringArray> nearest;
  nearest->SetName("nearest_label");
  vtkNew<vtkIntArray> count;
  count->SetName("count");
  for (const auto& row : this->Confusion)
  {
    for (const auto& cell : row.second)
    {
      label->InsertNextValue(row.first);
      nearest->InsertNextValue(cell.first);
      count->InsertNextValue(cell.second);
    }
  }
  table->AddColumn(label);
  table->AddColumn(nearest);
  table->AddColumn(count);
}

//------------------------------------------------------------------------------
int vtkShapeSimRetrievalMetrics::GetNearest(vtkIdType q) const
{
  return q >= 0 && static_cast<size_t>(q) < this->Nearest.size() ? this->Nearest[q] : -1;
}

double vtkShapeSimRetrievalMetrics::GetAveragePrecision(vtkIdType q) const
{
  return q >= 0 && static_cast<size_t>(q) < this->AveragePrecision.size()
           ? this->AveragePrecision[q]
           : -1.0;
}

void vtkShapeSimRetrievalMetrics::GetQueryTable(vtkTable* table) const
{
  if (!table)
  {
    return;
  }
  table->Initialize();
  vtkNew<vtkIntArray> nearest;
  nearest->SetName("nearest");
  vtkNew<vtkDoubleArray> precision;
  precision->SetName("average_precision");
  vtkNew<vtkDoubleArray> score;
  score->SetName("nearest_score");
  vtkNew<vtkIntArray> miss;
  miss->SetName("miss");
  for (size_t q = 0; q < this->Nearest.size(); ++q)
  {
    nearest->InsertNextValue(this->Nearest[q]);
    precision->InsertNextValue(this->AveragePrecision[q]);
    score->InsertNextValue(this->NearestScore[q]);
    miss->InsertNextValue(this->Missed[q]);
  }
  table->AddColumn(nearest);
  table->AddColumn(precision);
  table->AddColumn(score);
  table->AddColumn(miss);
}
