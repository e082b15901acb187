// Leave-one-out retrieval quality of an all-pairs score matrix (row = query,
// column = candidate, smaller = more alike) against class labels: each shape
// queries all the others.
//  - nearest-neighbour accuracy: fraction of queries whose best match has
//    the query's label;
//  - mean average precision: mean over queries of the mean, over the ranks
//    r of the same-label shapes, of (same-label shapes in the top r) / r;
//  - first tier: mean fraction of the C - 1 same-label shapes among the top
//    C - 1 matches (C = the label's count);
//  - confusion: for each label, how often each label was the nearest.
// Queries whose label no other shape has are left out (and counted). Ties
// are broken by column order. Optionally a query sees only shapes of other
// sources (subjects): how it does on subjects it has never seen.
#ifndef vtkShapeSimRetrievalMetrics_h
#define vtkShapeSimRetrievalMetrics_h

#include "ShapeSimCollectionsModule.h"
#include "vtkObject.h"

#include <map>
#include <string>
#include <vector>

class vtkTable;

class SHAPESIMCOLLECTIONS_EXPORT vtkShapeSimRetrievalMetrics : public vtkObject
{
public:
  static vtkShapeSimRetrievalMetrics* New();
  vtkTypeMacro(vtkShapeSimRetrievalMetrics, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // `scores` is n x n row-major; false when the sizes disagree. With
  // `sources` (one per shape, e.g. the subject), a query never sees shapes
  // of its own source: retrieval of shapes from subjects it has not seen.
  bool Compute(const std::vector<double>& scores, const std::vector<std::string>& labels);
  bool Compute(const std::vector<double>& scores,
    const std::vector<std::string>& labels,
    const std::vector<std::string>& sources);

  double GetNearestNeighbourAccuracy() const { return this->NearestNeighbourAccuracy; }
  double GetMeanAveragePrecision() const { return this->MeanAveragePrecision; }
  double GetFirstTier() const { return this->FirstTier; }
  int GetNumberOfQueries() const { return this->NumberOfQueries; }
  int GetNumberOfSingletons() const { return this->NumberOfSingletons; }
  // Per shape: its nearest other shape (index), its average precision (-1
  // for a singleton), whether the nearest has its label.
  const std::vector<int>& GetNearest() const { return this->Nearest; }
  const std::vector<double>& GetAveragePrecision() const { return this->AveragePrecision; }
  // confusion[true label][nearest's label] = count.
  const std::map<std::string, std::map<std::string, int>>& GetConfusion() const
  {
    return this->Confusion;
  }
  // The same as a table (emptied first), one row per non-zero cell in label
  // order: "label", "nearest_label" (strings) and "count".
  void GetConfusionTable(vtkTable* table) const;

protected:
  vtkShapeSimRetrievalMetrics();
  ~vtkShapeSimRetrievalMetrics() override;

private:
  vtkShapeSimRetrievalMetrics(const vtkShapeSimRetrievalMetrics&) = delete;
  void operator=(const vtkShapeSimRetrievalMetrics&) = delete;

  double NearestNeighbourAccuracy = 0.0;
  double MeanAveragePrecision = 0.0;
  double FirstTier = 0.0;
  int NumberOfQueries = 0;
  int NumberOfSingletons = 0;
  std::vector<int> Nearest;
  std::vector<double> AveragePrecision;
  std::map<std::string, std::map<std::string, int>> Confusion;
};

#endif
