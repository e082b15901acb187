// An approximate nearest-neighbour index of shape embeddings
// (vtkShapeSimShapeEmbedding) on FAISS (Johnson, Douze and Jegou; Debian's
// libfaiss-dev), the pre-filter of a collection search (issue 13): the
// embedding's top K by L2 distance is the shortlist the exact score
// (vtkShapeSimDescriptorMatcher) re-ranks.
//
// Vectors are kept with 64-bit ids (the caller's: e.g. SQLite row ids). The
// index is exact (faiss::IndexFlatL2) while it holds at most FlatLimit vectors;
// an add that takes it beyond converts it once to an inverted file
// (faiss::IndexIVFFlat, sqrt(N) lists trained by k-means on the
// vectors it holds then, searched with Probes lists), which stores the same
// floats and answers in a fraction of the time.
//
// Search takes one or more query vectors that are alternatives for ONE query
// (the poses of vtkShapeSimShapeEmbedding with QueryPoses): each is searched
// and an id's best (smallest) distance over them is kept; the k best ids are
// returned by ascending distance, ties by ascending id.
//
// AddVectors validates everything first (dimension, finite values, ids new
// and distinct): a refused add, or one FAISS fails on, leaves the index as it
// was. Write/Read save it with faiss::write_index to a file (written beside
// it and renamed into place), or to a byte array for a database blob.
// Read/ReadFromArray trust their bytes: FAISS's reader is not made for
// hostile files (its sizes and counts are believed), so they are for data
// this program wrote itself and no one could change, never for a file a
// user hands over. `search` does not read stored FAISS indexes: it builds
// the ANN from the validated embeddings table of the SQLite index.
#ifndef vtkShapeSimEmbeddingIndex_h
#define vtkShapeSimEmbeddingIndex_h

#include "ShapeSimCollectionsModule.h"
#include "vtkObject.h"
#include "vtkShapeSimErrorCode.h"

#include <memory>
#include <string>

class vtkFloatArray;
class vtkIdTypeArray;
class vtkUnsignedCharArray;

class SHAPESIMCOLLECTIONS_EXPORT vtkShapeSimEmbeddingIndex : public vtkObject
{
public:
  static vtkShapeSimEmbeddingIndex* New();
  vtkTypeMacro(vtkShapeSimEmbeddingIndex, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // Empties the index and fixes the vectors' dimension (at least 1).
  bool Initialize(int dimension);
  int GetDimension() const;
  long long GetNumberOfVectors() const;
  // "flat" or "ivf" (or "" before Initialize).
  const char* GetIndexKind() const;
  // Bytes of vectors, ids and lists held (an estimate of the index's memory).
  double GetMemoryBytes() const;

  // Vectors kept in an exact flat index (default 100000); beyond, an IVF.
  vtkSetClampMacro(FlatLimit, long long, 1, VTK_LONG_LONG_MAX);
  vtkGetMacro(FlatLimit, long long);
  // IVF lists searched per query vector (default 32).
  vtkSetClampMacro(Probes, int, 1, 1 << 20);
  vtkGetMacro(Probes, int);

  // OpenMP threads FAISS may use for one Search (default 1: a query's few
  // pose vectors gain little from more, and on a busy machine FAISS's team
  // start-up and spinning cost 40-70 ms per search, measured on the bones).
  // Adds and the IVF's training use every thread OpenMP offers.
  vtkSetClampMacro(SearchThreads, int, 1, 1024);
  vtkGetMacro(SearchThreads, int);

  // Adds one vector per tuple of `vectors` (GetDimension() components) with
  // the id in the same position of `ids`. False, after a VTK error and with
  // the index unchanged, when they do not fit or an id is already present.
  bool AddVectors(vtkIdTypeArray* ids, vtkFloatArray* vectors);
  bool Contains(vtkIdType id) const;

  // The k best ids over the alternative query vectors (tuples of `queries`)
  // into `ids` and their squared L2 distances into `distances`, ascending.
  bool Search(vtkFloatArray* queries, int k, vtkIdTypeArray* ids, vtkFloatArray* distances);

  bool Write(const char* path);
  bool Read(const char* path);
  bool WriteToArray(vtkUnsignedCharArray* bytes);
  bool ReadFromArray(vtkUnsignedCharArray* bytes);

  // Failures: false after a VTK error naming the defect (an ErrorEvent) and
  // GetErrorCode() the kind of the last one: vtkErrorCode::FileFormatError
  // (Read, ReadFromArray: not an embedding index), CannotOpenFileError
  // (Write), vtkShapeSimErrorCode::InternalFailure (arguments that do not
  // fit, a FAISS failure). Each of the calls above that can fail resets it
  // first: after a success it reads 0 (vtkErrorCode::NoError).
  vtkGetMacro(ErrorCode, unsigned long);

protected:
  vtkShapeSimEmbeddingIndex();
  ~vtkShapeSimEmbeddingIndex() override;

  long long FlatLimit = 100000;
  int Probes = 32;
  int SearchThreads = 1;

private:
  vtkShapeSimEmbeddingIndex(const vtkShapeSimEmbeddingIndex&) = delete;
  void operator=(const vtkShapeSimEmbeddingIndex&) = delete;

  bool Fail(const std::string& message, unsigned long code = vtkShapeSimErrorCode::InternalFailure);

  struct Internals;
  std::unique_ptr<Internals> Impl;
  unsigned long ErrorCode = 0;
};

#endif
