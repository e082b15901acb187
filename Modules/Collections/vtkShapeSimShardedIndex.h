// A collection index of one or more SQLite files (vtkShapeSimShapeIndex),
// opened as one: its naming, its opening for reading or for incremental
// writing, and the routing of each entry to its shard.
//
// Naming: an index `bones.db` of S > 1 shards is the S files
// bones-1-of-S.db ... bones-S-of-S.db (no bones.db); an entry lives in shard
// ShardOfKey(key, S), a stable hash of its key (CanonicalKey of the file), so
// a file always lands in the same shard and an incremental run finds it
// there.
//
// Reading (OpenForReading): the names added with AddFileName are files, or
// shard sets by name (a name with no file but a complete set of shards);
// every shard is opened read-only and all must share one lattice. The
// shards, in order, are one collection (vtkShapeSimIndexSearch).
//
// Writing (OpenForWriting): the first name is the index to create or add to;
// RequestedNumberOfShards sets the count of a new index (an existing one keeps its
// own; asking for another is refused). With a Controller of P > 1 processes,
// process r opens and writes shards r, r + P, ... only (IsShardLocal), and
// every process learns whether any failed: all return 0 with the message of
// the lowest failing process. Put routes an entry to its shard (which must
// be local); Commit commits every local shard, Rollback undoes them.
//
// Incremental writing (FindChanges, PutChanges): which files of a collection
// this process's shards lack or hold with another content hash, and the
// descriptors of those put; unchanged files are neither read again nor
// described (`shapesim index`).
//
// Failures: 0 / false / -1 after one VTK error ("<file>: <defect>", an
// ErrorEvent) and GetErrorCode(), as vtkShapeSimShapeIndex: the shard's code
// for a shard that cannot be opened, read or committed, NoFileNameError,
// CannotOpenFileError for a file FindChanges cannot read,
// vtkShapeSimErrorCode::InternalFailure for an entry that cannot be stored
// (Put, PutChanges), FileFormatError for shard sets that do not fit. With a
// Controller, OpenForWriting fails every process with the same message and
// code.
#ifndef vtkShapeSimShardedIndex_h
#define vtkShapeSimShardedIndex_h

#include "ShapeSimCollectionsModule.h"
#include "vtkErrorCode.h"
#include "vtkObject.h"

#include <memory>
#include <string>

class vtkImageData;
class vtkMultiBlockDataSet;
class vtkMultiProcessController;
class vtkShapeSimShapeIndex;
class vtkStringArray;
class vtkTable;

class SHAPESIMCOLLECTIONS_EXPORT vtkShapeSimShardedIndex : public vtkObject
{
public:
  static vtkShapeSimShardedIndex* New();
  vtkTypeMacro(vtkShapeSimShardedIndex, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // The file of shard `shard` (0-based) of `count` for the index `index`.
  static std::string ShardFileName(const std::string& index, int shard, int count);
  // The shard (0-based) of `count` an entry with this key lives in.
  static int ShardOfKey(const std::string& key, int count);
  // The absolute, normalised path that identifies a file in an index.
  static std::string CanonicalKey(const std::string& path);

  // The shard count of an existing set named `index` (files stem-i-of-S.ext);
  // 0 when there is none; -1 (a VTK error) for an incomplete set or two
  // counts.
  int FindShardCount(const std::string& index);

  // The index names: files, or shard sets by name.
  void AddFileName(const char* name);
  void RemoveAllFileNames();
  int GetNumberOfFileNames() const;
  const char* GetFileName(int i) const;

  // For OpenForWriting: the shard count of a new index (0, the default: as
  // the existing index, else 1).
  vtkSetClampMacro(RequestedNumberOfShards, int, 0, 1 << 20);
  vtkGetMacro(RequestedNumberOfShards, int);

  // A writer waits this long (seconds) for another writer of the same file.
  vtkSetClampMacro(LockTimeout, double, 0.0, 7.0 * 86400.0);
  vtkGetMacro(LockTimeout, double);

  // Refuse shards of another lattice: 0 (the default) accepts any.
  vtkSetClampMacro(RequiredResolution, int, 0, 1024);
  vtkGetMacro(RequiredResolution, int);
  vtkSetClampMacro(RequiredNumberOfBins, int, 0, 254);
  vtkGetMacro(RequiredNumberOfBins, int);

  // Which processes share the shards of a writer (null or one process: this
  // one writes them all).
  virtual void SetController(vtkMultiProcessController*);
  vtkGetObjectMacro(Controller, vtkMultiProcessController);

  // Opens every shard read-only. 1, or 0 after a VTK error.
  int OpenForReading();
  // Opens the local shards of the first name for writing, creating the ones
  // that do not exist at `resolution` and `numberOfBins`, and begins a
  // transaction on each. Collective with a Controller. 1, or 0.
  int OpenForWriting(int resolution, int numberOfBins);
  // Rolls back what is not committed and closes every shard.
  void Close();

  // The shards of the open index, in order.
  int GetNumberOfShards() const;
  const char* GetShardFileName(int shard) const;
  // Open on this process (every shard when reading).
  bool IsShardLocal(int shard) const;
  // The shard itself, or null when it is not local.
  vtkShapeSimShapeIndex* GetShard(int shard) const;

  // The lattice every shard shares.
  vtkGetMacro(Resolution, int);
  vtkGetMacro(NumberOfBins, int);

  // The shard of an entry with this key, and whether this process writes it.
  int GetShardOfKey(const std::string& key) const;
  bool IsKeyLocal(const std::string& key) const;
  // The hash stored for `key` (in its shard), or "" when there is none.
  std::string FindHash(const std::string& key);
  // Inserts or replaces the entry `key` in its (local) shard.
  bool Put(const std::string& path,
    const std::string& key,
    const std::string& hash,
    vtkImageData* descriptor);
  // Commits every local shard (each alone: SQLite commits one file
  // atomically). False with the first that cannot.
  bool Commit();
  void Rollback();
  // Every entry of every shard (shards in order, each in insertion order),
  // as vtkShapeSimShapeIndex::ReadEntries: columns "path", "key", "hash";
  // with `descriptors`, one block per entry. Every shard must be open here
  // (reading). False after a VTK error ("<shard file>: <reason>").
  bool ReadEntries(vtkTable* entries, vtkMultiBlockDataSet* descriptors = nullptr);
  // Entries in the local shards.
  long long GetNumberOfLocalEntries();

  // What an incremental run does with each file.
  enum Change
  {
    NotLocal = -1, // its shard is another process's
    Unchanged = 0, // stored with the file's content hash: left as it is
    Added,         // no entry has its key
    Updated,       // stored with another hash
    Skipped        // changed, but no descriptor was put (PutChanges)
  };
  // The change of each of `files` against the open (writable) index, one row
  // per file in order (`changes` emptied first): "path", "key" (CanonicalKey),
  // "hash" (MD5 of the file's bytes; "" when not local), "change" (int,
  // Change) and "error" ("" so far). False at the first local file that
  // cannot be read, after a VTK error ("<file>: <reason>"), with
  // GetFailedFile() its position.
  bool FindChanges(vtkStringArray* files, vtkTable* changes);
  // Puts the Added and Updated files of `changes` (FindChanges) with their
  // descriptors, block i of `descriptors` for row i; a file without one (a
  // null block) becomes Skipped with the "error" of row i of `status` (e.g.
  // vtkShapeSimCollectionDescriber's status table; may be null). Commit()
  // afterwards. False at the first entry that cannot be stored
  // (a VTK error, GetFailedFile()).
  bool PutChanges(vtkTable* changes, vtkMultiBlockDataSet* descriptors, vtkTable* status);
  // Every process's rows of `changes` (FindChanges, then PutChanges) on
  // every process, collective with a Controller: a row this process does not
  // write (NotLocal) takes every column's value from the process that writes
  // its shard, so each row says what became of its file (columns added by
  // the caller, strings or numbers, travel too). Then the report of an
  // incremental run is the table in input order.
  bool ShareChanges(vtkTable* changes);
  // Entries in every shard: the local ones summed over the processes
  // (collective with a Controller).
  long long GetNumberOfEntries();

  // The input position of the file the last FindChanges/PutChanges failed
  // at (-1 when none did).
  vtkGetMacro(FailedFile, vtkIdType);

  // What the last failed call was (vtkErrorCode / vtkShapeSimErrorCode); 0
  // after a call that succeeded.
  vtkGetMacro(ErrorCode, unsigned long);

protected:
  vtkShapeSimShardedIndex();
  ~vtkShapeSimShardedIndex() override;

  int RequestedNumberOfShards = 0;
  double LockTimeout = 600.0;
  int RequiredResolution = 0;
  int RequiredNumberOfBins = 0;
  int Resolution = 0;
  int NumberOfBins = 0;
  vtkMultiProcessController* Controller = nullptr;
  vtkIdType FailedFile = -1;
  unsigned long ErrorCode = 0;

private:
  vtkShapeSimShardedIndex(const vtkShapeSimShardedIndex&) = delete;
  void operator=(const vtkShapeSimShardedIndex&) = delete;

  // Records the failure of the current call (raised as its one error when
  // the outermost public call returns) and returns false.
  bool Fail(const std::string& message, unsigned long code = vtkErrorCode::FileFormatError);
  class PublicCall;
  void RaiseFailure();
  bool ExpandFileNames();
  bool ChooseShardsToWrite();
  bool OpenLocalShards(int resolution, int numberOfBins);
  bool AgreeOnLattice(bool openedHere);
  int LocalProcess() const;
  int NumberOfProcesses() const;

  struct Internals;
  std::unique_ptr<Internals> Internal;
  std::string Failure; // of the current public call
  int Calls = 0;       // public calls in progress (one may call another)
};

#endif
