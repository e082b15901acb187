#include "vtkShapeSimShapeGrouping.h"

#include "vtkObjectFactory.h"

#include <algorithm>
#include <numeric>

vtkStandardNewMacro(vtkShapeSimShapeGrouping);

vtkShapeSimShapeGrouping::vtkShapeSimShapeGrouping() = default;
vtkShapeSimShapeGrouping::~vtkShapeSimShapeGrouping() = default;

bool vtkShapeSimShapeGrouping::Compute(const std::vector<double>& scores, size_t n)
{
  if (scores.size() != n * n)
  {
    vtkErrorMacro("the score matrix is not " << n << " x " << n);
    return false;
  }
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
  return true;
}

std::vector<int> vtkShapeSimShapeGrouping::GetOrder() const
{
  std::vector<int> order(this->Groups.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(
    order.begin(), order.end(), [this](int a, int b) { return this->Groups[a] < this->Groups[b]; });
  return order;
}

void vtkShapeSimShapeGrouping::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Threshold: " << this->Threshold << "\n";
  os << indent << "NumberOfGroups: " << this->NumberOfGroups << "\n";
}
