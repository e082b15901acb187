// The inverted lists of a vtkShapeSimShapeIndex's embeddings (issue 13): a
// coarse quantizer (k-means centroids of the stored embeddings) and, per
// centroid, the row ids of the entries nearest to it, stored in the index's
// own `meta` table so the schema stays that of format version 2 (a program
// of version 2 then refuses a version-3 index by its number):
//   'ivf'            "lists L dimension D trained N" (N: entries when trained)
//   'ivf centroids'  L x D floats (a blob)
//   'ivf list <l>'   the row ids of list l, ascending, as 64-bit integers
// Private to the module (not wrapped, not installed).
//
// Writers: Update() brings the lists in line with the embeddings table in
// the writer's open transaction (vtkShapeSimShapeIndex::Commit, and its
// merge of a concurrently created index): rows added go to their nearest
// stored centroid, replaced or removed rows leave their list, and the lists
// are trained (FAISS k-means, fixed seed, about sqrt(N) lists) when the index
// reaches its ListThreshold, and trained again when it has grown
// ListGrowth-fold since. Readers never trust the stored lists: every count,
// size, list number and float is checked before anything sized by it is
// allocated; a defect is a "corrupt index: ..." failure of the index.
#ifndef vtkShapeSimEmbeddingLists_h
#define vtkShapeSimEmbeddingLists_h

#include "ShapeSimCollectionsModule.h"

#include <string>
#include <vector>

class vtkShapeSimShapeIndex;

class SHAPESIMCOLLECTIONS_EXPORT vtkShapeSimEmbeddingLists
{
public:
  // The coarse quantizer as read (validated) from an index.
  struct Centroids
  {
    int Lists = 0;
    int Dimension = 0;
    long long Trained = 0;
    std::vector<float> Values; // Lists x Dimension
  };

  // 1 with the centroids of `index` (which holds `entries` entries: the
  // lists must hold that many row ids; -1: not checked), 0 when
  // it has no lists (a small index, or one of format version 1 or 2), -1
  // after the index's VTK error for lists that are not what a writer stores.
  static int ReadCentroids(vtkShapeSimShapeIndex* index, long long entries, Centroids& centroids);

  // The lists nearest to each of the `count` query vectors (`probes` per
  // vector, fewer when there are fewer lists): their union, ascending.
  static std::vector<int> Probe(const Centroids& centroids,
    const float* queries,
    long long count,
    int probes);

  // The row ids (ascending) and embeddings of the rows of `lists`. False
  // after the index's VTK error for a corrupt list or embedding.
  static bool ReadRows(vtkShapeSimShapeIndex* index,
    const Centroids& centroids,
    long long entries,
    const std::vector<int>& lists,
    std::vector<long long>& ids,
    std::vector<float>& vectors);

  // Writers, inside the open transaction, before its COMMIT: see above (the
  // rows added and removed are the index's ListChanges since its Begin()).
  // False after the index's VTK error (the caller rolls back).
  static bool Update(vtkShapeSimShapeIndex* index);
  // Removes the lists (the embeddings they were made of are being replaced).
  static bool Drop(vtkShapeSimShapeIndex* index);

  // The number of lists trained for `entries` entries: round(sqrt(entries)),
  // at least 1, at most MaximumLists.
  static int ListsFor(long long entries);
  static constexpr int MaximumLists = 1 << 16;
};

#endif
