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

class vtkDataArray;
class vtkStringArray;
class vtkTable;

class SHAPESIMCOLLECTIONS_EXPORT vtkShapeSimRetrievalMetrics : public vtkObject
{
public:
  static vtkShapeSimRetrievalMetrics* New();
  vtkTypeMacro(vtkShapeSimRetrievalMetrics, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // The score matrix either as vtkShapeSimScoreMatrix's output (n numeric
  // columns, row = query) or as n * n values row-major (a flattened numpy
  // matrix), and one label per shape. False (and a VTK error) when the sizes
  // disagree. With `sources` (one per shape, e.g. the subject), a query never
  // sees shapes of its own source: retrieval of shapes from subjects it has
  // not seen.
  bool Compute(vtkTable* scores, vtkStringArray* labels, vtkStringArray* sources = nullptr);
  bool Compute(vtkDataArray* scores, vtkStringArray* labels, vtkStringArray* sources = nullptr);

  double GetNearestNeighbourAccuracy() const { return this->NearestNeighbourAccuracy; }
  double GetMeanAveragePrecision() const { return this->MeanAveragePrecision; }
  double GetFirstTier() const { return this->FirstTier; }
  int GetNumberOfQueries() const { return this->NumberOfQueries; }
  int GetNumberOfSingletons() const { return this->NumberOfSingletons; }
  // Per shape q: its nearest other visible shape (-1 when it sees none) and
  // its average precision (-1 for a query left out, a singleton).
  int GetNearest(vtkIdType q) const;
  double GetAveragePrecision(vtkIdType q) const;
  // The same as a table (emptied first), one row per shape: "nearest" (int),
  // "average_precision" (double), "nearest_score" (the score of the nearest;
  // NaN when there is none) and "miss" (1 for a query whose nearest has
  // another label: what `shapesim matrix --labels` lists as misses).
  void GetQueryTable(vtkTable* table) const;
  // How often each label was the nearest of each label, as a table (emptied
  // first), one row per non-zero cell in label order: "label",
  // "nearest_label" (strings) and "count".
  void GetConfusionTable(vtkTable* table) const;

protected:
  vtkShapeSimRetrievalMetrics();
  ~vtkShapeSimRetrievalMetrics() override;

private:
  vtkShapeSimRetrievalMetrics(const vtkShapeSimRetrievalMetrics&) = delete;
  void operator=(const vtkShapeSimRetrievalMetrics&) = delete;

  bool Compute(const std::vector<double>& scores,
    size_t n,
    vtkStringArray* labels,
    vtkStringArray* sources);

  double NearestNeighbourAccuracy = 0.0;
  double MeanAveragePrecision = 0.0;
  double FirstTier = 0.0;
  int NumberOfQueries = 0;
  int NumberOfSingletons = 0;
  std::vector<int> Nearest;
  std::vector<double> AveragePrecision;
  std::vector<double> NearestScore;
  std::vector<int> Missed;
  std::map<std::string, std::map<std::string, int>> Confusion;
};

#endif
