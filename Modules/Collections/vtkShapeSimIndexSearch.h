// The K entries of an index most like a query: input port 0 is the query's
// descriptor (vtkShapeSimShapeDescriptor's output on the index's lattice),
// Index the collection (a vtkShapeSimShardedIndex, opened for reading here
// unless it is open already), and the output a vtkTable of the top K in
// order, one row per result:
//   "rank" (1, 2, ...), "path", "key" (strings), "nve", "nve_ab", "nve_ba",
//   "symmetric_difference", "scale", "reflected", "candidates_tried",
//   "transform" (16 components, query input -> entry input, row-major; the
//   columns of vtkShapeSimDescriptorMatcher::CompareDescriptors), "shard"
//   and "entry" (where it is stored: shard, position in the shard),
// and the field data array "NumberOfEntries" (entries scored, all shards).
//
// By default each shard is pre-filtered (issue 13): the query's embedding
// in every pose the matcher allows (vtkShapeSimShapeEmbedding with
// QueryPoses, the matcher's AllowReflection, SymmetryTolerance, SweepStep)
// searches the shard's stored embeddings exactly (vtkShapeSimEmbeddingIndex,
// flat): all of them, or, where the shard has stored embedding lists
// (vtkShapeSimEmbeddingLists: shards of at least the index's ListThreshold
// entries), only the rows of each pose's Probes nearest lists; the
// best ShortlistSize entries are read (those rows only) and scored exactly;
// the top K is the exhaustive one whenever the exhaustive top K is in the
// shortlist (measured: Documentation/scaling.md). With Exhaustive on, a
// shard without complete embeddings (an index of an older program) or a
// build without FAISS, every entry is scored (vtkShapeSimIndexScan: batches
// decoded into one buffer per thread), and the field data array "Notes"
// (strings) says which shards were and why. Either way the ranking is by
// NVE, ties by (shard, entry), the order of one stable sort over the
// concatenated shards; "EntriesScored" (field data) counts the entries the
// exact score saw, all processes; with the pre-filter also "PrefilterSeconds"
// (this process: the ANN's wall and CPU seconds, the re-rank's wall and CPU
// seconds), "EmbeddingsCompared" and "ListsProbed". With a Controller
// of P > 1 processes (each given the same query and index names), process r
// scans shards r, r + P, ... and the per-process top K are merged on every
// process: the same table one process makes. A shard that cannot be read
// fails every process with the message of the first such shard.
// ProgressEvent: the fraction of this process's entries scanned.
// Errors: a VTK error, error code vtkShapeSimErrorCode::BadInput, empty output.
#ifndef vtkShapeSimIndexSearch_h
#define vtkShapeSimIndexSearch_h

#include "ShapeSimCollectionsModule.h"
#include "vtkShapeSimCollectionAlgorithm.h"

class vtkShapeSimShardedIndex;

class SHAPESIMCOLLECTIONS_EXPORT vtkShapeSimIndexSearch : public vtkShapeSimCollectionAlgorithm
{
public:
  static vtkShapeSimIndexSearch* New();
  vtkTypeMacro(vtkShapeSimIndexSearch, vtkShapeSimCollectionAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  virtual void SetIndex(vtkShapeSimShardedIndex*);
  vtkGetObjectMacro(Index, vtkShapeSimShardedIndex);

  // Results wanted (default 10; fewer when the index has fewer entries).
  vtkSetClampMacro(NumberOfResults, int, 1, VTK_INT_MAX);
  vtkGetMacro(NumberOfResults, int);

  // Entries decoded and scored per batch (default 64).
  vtkSetClampMacro(BatchSize, int, 1, 1 << 20);
  vtkGetMacro(BatchSize, int);

  // Score every entry (default off: the embedding pre-filter first).
  vtkSetMacro(Exhaustive, bool);
  vtkGetMacro(Exhaustive, bool);
  vtkBooleanMacro(Exhaustive, bool);

  // Entries per shard the pre-filter passes on to the exact score (at least
  // NumberOfResults); 0, the default: 1000, or 100 times NumberOfResults if
  // more (200 held the exhaustive top 10 for every query at 10^3 entries but
  // not at 10^4, where 1000 did: Documentation/scaling.md).
  vtkSetClampMacro(ShortlistSize, int, 0, VTK_INT_MAX);
  vtkGetMacro(ShortlistSize, int);

  // Lists searched per query pose where a shard has stored embedding lists
  // (vtkShapeSimEmbeddingLists; default 32): the query's poses' nearest
  // Probes centroids each, the union of those lists' rows compared exactly
  // (all of a shard's lists: the same shortlist as the flat search).
  vtkSetClampMacro(Probes, int, 1, 1 << 20);
  vtkGetMacro(Probes, int);

  // Whether this build has the pre-filter (FAISS: SHAPESIM_ENABLE_FAISS).
  static bool HasPrefilter();

  vtkMTimeType GetMTime() override;

protected:
  vtkShapeSimIndexSearch();
  ~vtkShapeSimIndexSearch() override;

  int RequestData(vtkInformation* request,
    vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  vtkShapeSimShardedIndex* Index = nullptr;
  int NumberOfResults = 10;
  int BatchSize = 64;
  bool Exhaustive = false;
  int ShortlistSize = 0;
  int Probes = 32;

private:
  vtkShapeSimIndexSearch(const vtkShapeSimIndexSearch&) = delete;
  void operator=(const vtkShapeSimIndexSearch&) = delete;
};

#endif
