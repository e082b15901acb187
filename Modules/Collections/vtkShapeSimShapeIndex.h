// The collection index: one SQLite file holding, per shape, what a query
// needs and nothing it can recompute (DESIGN "Collections"): the source path,
// a content hash, and the descriptor of vtkShapeSimShapeDescriptor (canonical
// transform, volume, canonical moments, and the lattice box of ExteriorBin
// codes, compressed; occupancy is the code 255).
//
// Tables: `meta` (format, version, resolution, bins) and `shapes`. An index
// is refused when it is not a SQLite file, is another program's database, or
// was written by another format version; its resolution and number of bins
// are fixed when it is created. Writes happen inside Begin()/Commit(); a
// Rollback() (or closing without Commit) leaves the file as it was.
#ifndef vtkShapeSimShapeIndex_h
#define vtkShapeSimShapeIndex_h

#include "ShapeSimCollectionsModule.h"
#include "vtkObject.h"
#include "vtkShapeSimDescriptorMatcher.h"
#include "vtkSmartPointer.h"

#include <functional>

#include <string>
#include <vector>

class vtkImageData;
struct sqlite3;

class SHAPESIMCOLLECTIONS_EXPORT vtkShapeSimShapeIndex : public vtkObject
{
public:
  static vtkShapeSimShapeIndex* New();
  vtkTypeMacro(vtkShapeSimShapeIndex, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  static constexpr int FormatVersion = 1;

  // Opens an existing index (read-only unless `writable`). False, with
  // GetErrorMessage() saying why, for a missing, corrupt or foreign file.
  bool Open(const std::string& path, bool writable);
  // Creates a new, empty index at `path` (which must not exist).
  bool Create(const std::string& path, int resolution, int numberOfBins);
  void Close();
  bool IsOpen() const { return this->Database != nullptr; }

  int GetResolution() const { return this->Resolution; }
  int GetNumberOfBins() const { return this->NumberOfBins; }
  const std::string& GetErrorMessage() const { return this->ErrorMessage; }

  bool Begin();
  bool Commit();
  void Rollback();

  struct Entry
  {
    std::string Path; // as the user gave it
    std::string Key;  // absolute, normalised path: identifies the entry
    std::string Hash; // MD5 of the file's bytes
    vtkSmartPointer<vtkImageData> Descriptor;
  };
  // The hash stored for `key`, or "" when there is no such entry.
  std::string FindHash(const std::string& key);
  // Inserts or replaces the entry with Entry::Key.
  bool Put(const Entry& entry);
  long long GetNumberOfEntries();
  // Entries in insertion order; with `withDescriptors` false only the paths
  // and hashes are read.
  bool ReadEntries(std::vector<Entry>& entries, bool withDescriptors = true);

  // An entry as stored: the codes still compressed.
  struct PackedEntry
  {
    std::string Path, Key, Hash;
    int Dims[3] = { 0, 0, 0 };
    double Volume = 0.0;
    std::string Canonical, Moments, Codes; // blobs
    long long CodesSize = 0;
    long long Occupied = 0;
  };
  // Reads the entries in insertion order, `batch` at a time, and hands each
  // batch to `consume` (which may work on it in parallel and returns false to
  // stop). Memory stays at one batch, whatever the index's size.
  bool ReadPacked(size_t batch, const std::function<bool(std::vector<PackedEntry>&)>& consume);
  // Decodes a packed entry into `shape`, reusing its memory. False (and
  // `error`) for a corrupt entry.
  bool Unpack(const PackedEntry& packed,
    vtkShapeSimDescriptorMatcher::Shape& shape,
    std::string* error) const;

  // MD5 of a file's content (hex), or "" with `error` set.
  static std::string HashFile(const std::string& path, std::string* error);

protected:
  vtkShapeSimShapeIndex();
  ~vtkShapeSimShapeIndex() override;

private:
  vtkShapeSimShapeIndex(const vtkShapeSimShapeIndex&) = delete;
  void operator=(const vtkShapeSimShapeIndex&) = delete;

  bool Fail(const std::string& message);
  bool Execute(const char* sql);
  bool ReadMeta();

  sqlite3* Database = nullptr;
  std::string Path;
  int Resolution = 0;
  int NumberOfBins = 0;
  std::string ErrorMessage;
};

#endif
