// The collection index: one SQLite file holding, per shape, what a query
// needs and nothing it can recompute (DESIGN "Collections"): the source path,
// a content hash, and the descriptor of vtkShapeSimShapeDescriptor (canonical
// transform, volume, canonical moments, and the lattice box of ExteriorBin
// codes, compressed; occupancy is the code 255).
//
// Tables: `meta` (format, version, resolution, bins, embedding, and the
// embedding lists of vtkShapeSimEmbeddingLists: 'ivf', 'ivf centroids',
// 'ivf list <l>'), `shapes`
// and `embeddings` (id = the shape's row id, vector = the floats of
// vtkShapeSimShapeEmbedding with its defaults, from the descriptor: the
// search pre-filter's; written with the shape's row, so in its transaction).
// An index written before `embeddings` existed is searched exhaustively until
// a writer adds them: Begin() makes the table and fills it from the stored
// descriptors, in the writer's transaction. An
// is refused when it is not a SQLite file, is another program's database, was
// written by another format version, or its meta is outside what a
// descriptor can be (resolution 4-1024, 1-254 bins); its resolution and
// number of bins are fixed when it is created. Writes happen inside
// Begin()/Commit(); a Rollback() (or closing without Commit) leaves the file
// as it was.
//
// Hostile files and concurrent use:
//  - Begin() takes the write lock (waiting up to LockTimeout for another
//    writer's whole run) and then runs SQLite's quick_check: a damaged file
//    is refused before anything is written.
//  - Open() rolls back a hot journal left by an interrupted writer (SQLite
//    does it on a read-write connection; a read-only Open reopens read-write
//    for it, or says why it cannot).
//  - Create() builds the new index in a temporary file beside `path`
//    (`path`.new-*), which Commit() publishes under `path` only when complete
//    (a hard link: never over another file). If another process published
//    `path` meanwhile, Commit() adds this index's entries to that one in one
//    transaction. A failed or abandoned creation removes the temporary file.
//  - Every row is validated before it is decoded (ReadEntries, and the
//    module's streaming scan):
//    "corrupt entry <path>: <reason>".
//
// Failures: a method returns false (0, -1, "") after a VTK error naming the
// defect (an ErrorEvent: observe it, e.g. with vtkShapeSimErrorObserver)
// and GetErrorCode() says what kind: vtkErrorCode::FileNotFoundError (no
// such file), CannotOpenFileError (a directory, unopenable, locked by
// another process, not creatable), FileFormatError (not an index, another
// version, corrupt), vtkShapeSimErrorCode::InternalFailure (misuse). One
// error per failed call; the code is reset by each call.
#ifndef vtkShapeSimShapeIndex_h
#define vtkShapeSimShapeIndex_h

#include "ShapeSimCollectionsModule.h"
#include "vtkErrorCode.h"
#include "vtkObject.h"

#include <string>
#include <utility>
#include <vector>

class vtkFloatArray;
class vtkIdTypeArray;
class vtkImageData;
class vtkMultiBlockDataSet;
class vtkTable;
struct sqlite3;

class SHAPESIMCOLLECTIONS_EXPORT vtkShapeSimShapeIndex : public vtkObject
{
public:
  static vtkShapeSimShapeIndex* New();
  vtkTypeMacro(vtkShapeSimShapeIndex, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // The version this program writes: 4, the stored embedding lists of
  // version 3 in `meta` (an index of at least ListThreshold entries has
  // them) and the codes in tiles decoded only where a score reads them
  // (vtkShapeSimExteriorCodeCoding). Versions 1 (LZ4-coded codes), 2 (one
  // zstd frame of the codes, no lists: the pre-filter searches all
  // embeddings) and 3 (version 2's codes with the lists) are still read and
  // searched; the first write to one makes it version 4 in the writer's
  // transaction (its rows are re-coded, and after its commit the file is
  // compacted: VACUUM returns the pages the old blobs held). Older programs
  // refuse version 4 by its number ("index format version 4, this program
  // reads versions 1 to 3: rebuild the index") instead of reading codes
  // they cannot decode.
  static constexpr int FormatVersion = 4;
  // The version of the open file (1 to 4).
  int GetFileFormatVersion() const { return this->FileVersion; }

  // Opens an existing index (read-only unless `writable`). False, with a VTK
  // error saying why, for a missing, corrupt or foreign file.
  bool Open(const std::string& path, bool writable);
  // Creates a new, empty index for `path` (which must not exist). It is
  // built in a temporary file beside `path` and appears under `path` at
  // Commit() (with or without a Begin()); closing before leaves nothing.
  bool Create(const std::string& path, int resolution, int numberOfBins);
  void Close();
  bool IsOpen() const { return this->Database != nullptr; }

  int GetResolution() const { return this->Resolution; }
  int GetNumberOfBins() const { return this->NumberOfBins; }
  // What the last failed call was (vtkErrorCode / vtkShapeSimErrorCode); 0
  // after a call that succeeded.
  vtkGetMacro(ErrorCode, unsigned long);

  bool Begin();
  bool Commit();
  void Rollback();

  // How long an operation waits for another process's lock on the file
  // before it gives up with a message saying so, in seconds (default 600:
  // a writer waits for another writer's whole run). Applies from the next
  // Open()/Create()/Begin().
  vtkSetClampMacro(LockTimeout, double, 0.0, 7.0 * 86400.0);
  vtkGetMacro(LockTimeout, double);

  // The hash stored for `key`, or "" when there is no such entry.
  std::string FindHash(const std::string& key);
  // Inserts or replaces an entry: `key` identifies it (the CLI uses the
  // absolute, normalised path), `hash` is the MD5 of the file's bytes in hex
  // (Python: hashlib.md5(data).hexdigest()), `descriptor` the output of
  // vtkShapeSimShapeDescriptor on the index's lattice. False with a VTK error.
  // Called outside Begin() on an opened index it runs in a transaction of its
  // own (Begin, the row, Commit: its embedding list updated with it).
  bool PutDescriptor(const char* path, const char* key, const char* hash, vtkImageData* descriptor);
  long long GetNumberOfEntries();
  // The entries in insertion order: `entries` gets the columns "path" (as
  // the user gave it), "key" (absolute, normalised path: identifies the
  // entry) and "hash" (MD5 of the file's bytes); with `descriptors`, one
  // block per entry, its descriptor (named by its path), every row validated
  // before it is decoded. False after a VTK error.
  bool ReadEntries(vtkTable* entries, vtkMultiBlockDataSet* descriptors = nullptr);

  // Embeddings: 1 with `ids` (the shapes' row ids, insertion order) and
  // `vectors` (vtkShapeSimShapeEmbedding's floats) of every entry; 0 when
  // they are absent, stale or incomplete (written before the table existed,
  // by an older program, or with another embedding: no error,
  // GetEmbeddingsNote() says which); -1 after a VTK error for a corrupt table.
  int ReadEmbeddings(vtkIdTypeArray* ids, vtkFloatArray* vectors);
  // Why the last ReadEmbeddings found no usable embeddings ("" otherwise).
  const char* GetEmbeddingsNote() const { return this->EmbeddingsNote.c_str(); }
  // Whether the file has the table (it may still be incomplete).
  bool HasEmbeddingTable() const { return this->EmbeddingTable; }
  // The position, in insertion order, of the entry with this row id (-1
  // when there is none).
  long long GetEntryPosition(vtkIdType id);
  // The positions of several row ids in one pass (-1 for an id not there);
  // false when the index cannot be read.
  bool GetEntryPositions(const std::vector<long long>& ids, std::vector<long long>& positions);

  // A read snapshot: between BeginReading() and EndReading() every read sees
  // one state of the file (a read transaction: another process's commit
  // waits, up to its LockTimeout, for EndReading), so the entry count is
  // counted once and positions come from the row ids when those are
  // 1..N-like (no row replaced: position = id - first id) instead of a
  // count(*) each (measured at 10^6 entries: Documentation/scaling.md). Inside
  // a writer's Begin()/Commit() it is the writer's transaction: nothing is
  // cached. BeginReading waits up to LockTimeout for a writer's commit; false
  // after a VTK error.
  bool BeginReading();
  void EndReading();

  // Embedding lists (vtkShapeSimEmbeddingLists): a writer's Commit() trains
  // them when the index holds at least ListThreshold entries and has none
  // (default 20000: below it the flat search over every stored embedding is
  // as fast, Documentation/scaling.md), and trains them again when it holds
  // ListGrowth times the entries they were trained on (default 4: sqrt(N)
  // lists, so twice the lists; the training's cost summed over the index's
  // growth stays within 4/3 of the last one's). In between, added rows join
  // their nearest list and replaced rows leave theirs, in the same
  // transaction.
  vtkSetClampMacro(ListThreshold, long long, 1, VTK_LONG_LONG_MAX);
  vtkGetMacro(ListThreshold, long long);
  vtkSetClampMacro(ListGrowth, double, 1.5, 1e6);
  vtkGetMacro(ListGrowth, double);

  // MD5 of a file's content (hex), or "" when it cannot be read.
  static std::string HashFile(const std::string& path);

protected:
  vtkShapeSimShapeIndex();
  ~vtkShapeSimShapeIndex() override;

private:
  vtkShapeSimShapeIndex(const vtkShapeSimShapeIndex&) = delete;
  void operator=(const vtkShapeSimShapeIndex&) = delete;
  // The rows as C++ structs (vtkShapeSimShapeIndexRows.h, private).
  friend class vtkShapeSimShapeIndexRows;
  friend class vtkShapeSimEmbeddingLists;

  // Records the failure of the current call (raised as its one error when
  // the outermost public call returns, PublicCall) and returns false.
  bool Fail(const std::string& message, unsigned long code = vtkErrorCode::FileFormatError);
  class PublicCall;
  void RaiseFailure();
  bool Execute(const char* sql);
  bool OpenDatabase(const std::string& file, int flags);
  bool ReadMeta();
  bool CheckIntegrity();
  bool FillEmbeddings();
  bool UpgradeCodes();
  int ReadFileVersion();
  void CompactAfterRecoding();
  bool Publish();
  bool MergeTemporary();
  void RemoveTemporary();
  std::string BusyMessage(const char* what, bool writing) const;

  sqlite3* Database = nullptr;
  std::string Path;
  std::string TemporaryPath; // a created index not yet published
  int Resolution = 0;
  int NumberOfBins = 0;
  int FileVersion = FormatVersion; // meta's "version": how the codes are coded, lists or not
  bool Recoded = false; // UpgradeCodes ran in the open transaction: VACUUM after its commit
  bool EmbeddingTable = false;
  std::string EmbeddingSpecification; // meta's "embedding"
  int LastCode = 0;                   // extended SQLite result code of the last failure
  double LockTimeout = 600.0;
  std::string Failure; // of the current public call
  unsigned long ErrorCode = 0;
  int Calls = 0; // public calls in progress (one may call another)
  std::string EmbeddingsNote;
  long long ListThreshold = 20000;
  double ListGrowth = 4.0;
  // Rows added (true) and removed (false) in the open transaction, in order,
  // and the entries at its Begin(): what the embedding lists must follow.
  std::vector<std::pair<bool, long long>> ListChanges;
  long long EntriesAtBegin = 0;
  // BeginReading's snapshot: its entry count (-1 until counted) and whether
  // its row ids are contiguous from ReadingFirstId (-1 until looked at).
  bool Reading = false;
  long long ReadingEntries = -1;
  int ReadingContiguous = -1;
  long long ReadingFirstId = 0;
};

#endif
