// The rows of a vtkShapeSimShapeIndex as C++ structs, for the module's own
// streaming scans (vtkShapeSimIndexScan, vtkShapeSimIndexSearch) and its
// tests: a private header, outside the wrapped and installed surface (the
// public one reads entries as a vtkTable, ReadEntries).
#ifndef vtkShapeSimShapeIndexRows_h
#define vtkShapeSimShapeIndexRows_h

#include "ShapeSimCollectionsModule.h"
#include "vtkShapeSimDescriptorMatcher.h"
#include "vtkShapeSimDescriptorMatching.h"
#include "vtkSmartPointer.h"

#include <functional>
#include <string>
#include <vector>

class vtkImageData;
class vtkShapeSimShapeIndex;

// One entry: what the index stores of one shape.
struct vtkShapeSimIndexEntry
{
  std::string Path; // as the user gave it
  std::string Key;  // absolute, normalised path: identifies the entry
  std::string Hash; // MD5 of the file's bytes
  vtkSmartPointer<vtkImageData> Descriptor;
};

// An entry as stored: the codes still compressed.
struct vtkShapeSimPackedEntry
{
  std::string Path, Key, Hash;
  long long Id = 0; // the row id (ReadPackedById)
  int Dims[3] = { 0, 0, 0 };
  double Volume = 0.0;
  std::string Canonical, Moments, Codes; // blobs
  long long CodesSize = 0;
  long long Occupied = 0;
};

class vtkMultiBlockDataSet;
class vtkTable;

class SHAPESIMCOLLECTIONS_EXPORT vtkShapeSimShapeIndexRows
{
public:
  // Inserts or replaces the entry with Key. False after the index's VTK
  // error (as every failure below: vtkShapeSimShapeIndex, "Failures").
  static bool Put(vtkShapeSimShapeIndex* index, const vtkShapeSimIndexEntry& entry);
  // Entries in insertion order; with `withDescriptors` false only the paths
  // and hashes are read. Every row is validated before it is decoded.
  static bool ReadEntries(vtkShapeSimShapeIndex* index,
    std::vector<vtkShapeSimIndexEntry>& entries,
    bool withDescriptors = true);
  // `entries` as the public ReadEntries gives them: a table (path, key,
  // hash) and, when `descriptors` is given, one block per entry named by its
  // path.
  static void ToTable(const std::vector<vtkShapeSimIndexEntry>& entries,
    vtkTable* table,
    vtkMultiBlockDataSet* descriptors);
  // Reads the entries in insertion order, `batch` at a time, and hands each
  // batch to `consume` (which may work on it in parallel and returns false to
  // stop). Memory stays at one batch, whatever the index's size.
  static bool ReadPacked(vtkShapeSimShapeIndex* index,
    size_t batch,
    const std::function<bool(std::vector<vtkShapeSimPackedEntry>&)>& consume);
  // The rows with these row ids (absent ones are left out), in the order of
  // `ids`. False after the index's VTK error.
  static bool ReadPackedById(vtkShapeSimShapeIndex* index,
    const std::vector<long long>& ids,
    std::vector<vtkShapeSimPackedEntry>& rows);
  // The stored embeddings of the entries with these keys, `dimension` floats
  // each in `vectors` (found[i] false, its floats 0, for a key without one,
  // or one that is not `dimension` finite floats). No error: what it reads
  // only orders exactly tied scores.
  static void ReadEmbeddingsByKey(vtkShapeSimShapeIndex* index,
    const std::vector<std::string>& keys,
    int dimension,
    std::vector<float>& vectors,
    std::vector<bool>& found);
  // Decodes a packed entry into `shape`, reusing its memory. False (and
  // `error`) for a corrupt entry. From a version-4 index only the tiles with
  // inside codes are decoded; the rest are pending until a score reads them
  // (vtkShapeSimPendingCodes), so call CheckPending after scoring it.
  static bool Unpack(const vtkShapeSimShapeIndex* index,
    const vtkShapeSimPackedEntry& packed,
    vtkShapeSimPreparedShape& shape,
    std::string* error);
  // False (and `error`, a corrupt entry) when a tile that a score decoded
  // from `shape`, unpacked from `packed`, was corrupt: that score is void.
  static bool CheckPending(const vtkShapeSimPackedEntry& packed,
    const vtkShapeSimPreparedShape& shape,
    std::string* error);
  // Fails `index` with `message` (a corrupt entry a scan found): its VTK
  // error and error code (vtkErrorCode::FileFormatError unless given).
  // Returns false.
  static bool Fail(vtkShapeSimShapeIndex* index,
    const std::string& message,
    unsigned long code = 0);
};

#endif
