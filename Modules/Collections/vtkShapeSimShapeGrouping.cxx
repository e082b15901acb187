#include "vtkShapeSimShapeGrouping.h"

#include "vtkIntArray.h"
#include "vtkObjectFactory.h"
#include "vtkShapeSimScoreValues.h"

#include <algorithm>
#include <numeric>

vtkStandardNewMacro(vtkShapeSimShapeGrouping);

vtkShapeSimShapeGrouping::vtkShapeSimShapeGrouping() = default;
vtkShapeSimShapeGrouping::~vtkShapeSimShapeGrouping() = default;

bool vtkShapeSimShapeGrouping::Compute(vtkTable* scores)
{
  std::vector<double> values;
  size_t n = 0;
  if (!vtkShapeSimScoreValues(scores, values, n))
  {
    vtkErrorMacro("the score table is not n x n numeric columns");
    return false;
  }
  this->Compute(values, n);
  return true;
}

bool vtkShapeSimShapeGrouping::Compute(vtkDataArray* scores)
{
  std::vector<double> values;
  size_t n = 0;
  if (!vtkShapeSimScoreValues(scores, values, n))
  {
    vtkErrorMacro("the scores are not n x n values");
    return false;
  }
  this->Compute(values, n);
  return true;
}

void vtkShapeSimShapeGrouping::Compute(const std::vector<double>& scores, size_t n)
{
  // Union-find over the links.
  std::vector<size_t> parent(n);
  std::iota(parent.begin(), parent.end(), size_t(0));
  auto root = [&](size_t i)
  {
    while (parent[i] != i)
    {
      parent[i] = parent[parent[i]];
      i = parent[i];
    }
    return i;
  };
  for (size_t i = 0; i < n; ++i)
  {
    for (size_t j = i + 1; j < n; ++j)
    {
      if (0.5 * (scores[i * n + j] + scores[j * n + i]) <= this->Threshold)
      {
        const size_t a = root(i), b = root(j);
        parent[std::max(a, b)] = std::min(a, b);
      }
    }
  }
  this->Groups.assign(n, -1);
  std::vector<int> idOfRoot(n, -1);
  this->NumberOfGroups = 0;
  for (size_t i = 0; i < n; ++i)
  {
    const size_t r = root(i);
    if (idOfRoot[r] < 0)
    {
      idOfRoot[r] = this->NumberOfGroups++;
    }
    this->Groups[i] = idOfRoot[r];
  }
}

int vtkShapeSimShapeGrouping::GetGroup(vtkIdType i) const
{
  return i >= 0 && static_cast<size_t>(i) < this->Groups.size() ? this->Groups[i] : -1;
}

void vtkShapeSimShapeGrouping::GetGroups(vtkIntArray* groups) const
{
  if (!groups)
  {
    return;
  }
  groups->SetNumberOfComponents(1);
  groups->SetNumberOfValues(static_cast<vtkIdType>(this->Groups.size()));
  for (size_t i = 0; i < this->Groups.size(); ++i)
  {
    groups->SetValue(static_cast<vtkIdType>(i), this->Groups[i]);
  }
}

void vtkShapeSimShapeGrouping::GetOrder(vtkIntArray* order) const
{
  if (!order)
  {
    return;
  }
  std::vector<int> sorted(this->Groups.size());
  std::iota(sorted.begin(), sorted.end(), 0);
  std::stable_sort(sorted.begin(),
    sorted.end(),
    [this](int a, int b) { return this->Groups[a] < this->Groups[b]; });
  order->SetNumberOfComponents(1);
  order->SetNumberOfValues(static_cast<vtkIdType>(sorted.size()));
  for (size_t i = 0; i < sorted.size(); ++i)
  {
    order->SetValue(static_cast<vtkIdType>(i), sorted[i]);
  }
}

void vtkShapeSimShapeGrouping::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Threshold: " << this->Threshold << "\n";
  os << indent << "NumberOfGroups: " << this->NumberOfGroups << "\n";
}
