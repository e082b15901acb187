#include "vtkShapeSimShapeIndex.h"

#include "vtkShapeSimShapeIndexRows.h"
#include "vtkShapeSimSqliteStatement.h"

#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkIdTypeArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkIntArray.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkSMPTools.h"
#include "vtkShapeSimDistanceGrid.h"
#include "vtkShapeSimEmbeddingLists.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimExteriorCodeCoding.h"
#include "vtkShapeSimPublicCall.h"
#include "vtkShapeSimShapeEmbedding.h"
#include "vtkStringArray.h"
#include "vtkTable.h"
#include "vtkUnsignedCharArray.h"
#include <vtksys/Directory.hxx>
#include <vtksys/MD5.h>
#include <vtksys/SystemTools.hxx>

#include <sqlite3.h>

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

vtkStandardNewMacro(vtkShapeSimShapeIndex);

namespace
{
const char* const FormatName = "shapesim-index";
// What vtkShapeSimShapeDescriptor accepts.
constexpr int MinimumResolution = 4, MaximumResolution = 1024;
constexpr int MinimumBins = 1, MaximumBins = 254;
constexpr unsigned char InsideCode = 255;
const char* const Columns =
  "path, key, hash, volume, nx, ny, nz, canonical, moments, occupied, codes, codes_size";
// The schema ShapeSim writes, as SQLite stores it (sqlite_master.sql; it has
// not changed since format version 1). An index holding anything else is
// refused before any of its tables is read: a view, trigger or generated
// column in a hostile file runs SQL of the file's choosing inside our
// queries and writes (measured: an endless recursive view named `shapes`
// hung `search` and `index`; a trigger emptied `meta` on `index`; a
// generated `codes` column of zeroblob(4e8) took 1.6 GB and 18 s).
const char* const MetaTable = "CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT)";
const char* const ShapesTable = "CREATE TABLE shapes(id INTEGER PRIMARY KEY, path TEXT NOT NULL,"
                                " key TEXT NOT NULL UNIQUE, hash TEXT NOT NULL, volume REAL,"
                                " nx INTEGER, ny INTEGER, nz INTEGER, canonical BLOB,"
                                " moments BLOB, occupied INTEGER, codes BLOB, codes_size INTEGER)";
const char* const EmbeddingsTable =
  "CREATE TABLE embeddings(id INTEGER PRIMARY KEY, vector BLOB NOT NULL)";

using Statement = vtkShapeSimSqliteStatement;

std::string BlobOf(const double* values, int count)
{
  return std::string(reinterpret_cast<const char*>(values), sizeof(double) * count);
}

std::string Column(sqlite3_stmt* s, int i)
{
  const void* data = sqlite3_column_blob(s, i);
  const int size = sqlite3_column_bytes(s, i);
  return data ? std::string(static_cast<const char*>(data), size) : std::string();
}

// Messages are one line: SQLite's may hold several.
std::string OneLine(std::string text)
{
  for (char& c : text)
  {
    if (c == '\n' || c == '\r')
    {
      c = ' ';
    }
  }
  return text;
}

std::string Number(double value)
{
  std::ostringstream text;
  text << value;
  return text.str();
}

// A whole decimal integer, nothing else.
bool ParseInteger(const std::string& text, long long& value)
{
  if (text.empty() || text.size() > 18 ||
      text.find_first_not_of("0123456789", text[0] == '-' ? 1 : 0) != std::string::npos ||
      text == "-")
  {
    return false;
  }
  value = std::stoll(text);
  return true;
}

bool IsBusy(int code)
{
  return (code & 0xff) == SQLITE_BUSY || (code & 0xff) == SQLITE_LOCKED;
}

// Why `path` cannot be written, or "" when it (and its folder, where SQLite
// keeps the journal) can.
std::string WhyNotWritable(const std::string& path)
{
  if (access(path.c_str(), W_OK) != 0)
  {
    return "the file is not writable (" + std::string(std::strerror(errno)) + ")";
  }
  std::string folder = vtksys::SystemTools::GetFilenamePath(path);
  if (folder.empty())
  {
    folder = ".";
  }
  if (access(folder.c_str(), W_OK) != 0)
  {
    return "its folder is not writable (" + std::string(std::strerror(errno)) + ")";
  }
  return std::string();
}

bool SyncPath(const std::string& path, bool directory)
{
  const int fd = open(path.c_str(), (directory ? O_RDONLY | O_DIRECTORY : O_RDONLY) | O_CLOEXEC);
  if (fd < 0)
  {
    return false;
  }
  const bool synced = fsync(fd) == 0;
  close(fd);
  return synced;
}

// One row of `shapes` (the columns of `Columns`), with the storage classes
// a writer of this format gives them; false with `reason` otherwise.
bool ReadRow(sqlite3_stmt* s, vtkShapeSimPackedEntry& row, std::string& reason)
{
  row.Path = Column(s, 0);
  row.Key = Column(s, 1);
  row.Hash = Column(s, 2);
  auto integer = [&](int i, const char* name, long long& value)
  {
    if (sqlite3_column_type(s, i) != SQLITE_INTEGER)
    {
      reason = std::string(name) + " is not an integer";
      return false;
    }
    value = sqlite3_column_int64(s, i);
    return true;
  };
  auto blob = [&](int i, const char* name, std::string& value)
  {
    if (sqlite3_column_type(s, i) != SQLITE_BLOB)
    {
      reason = std::string(name) + " is not a blob";
      return false;
    }
    value = Column(s, i);
    return true;
  };
  const int volumeType = sqlite3_column_type(s, 3);
  if (volumeType != SQLITE_FLOAT && volumeType != SQLITE_INTEGER)
  {
    reason = "volume is not a number";
    return false;
  }
  row.Volume = sqlite3_column_double(s, 3);
  const char* const axes[3] = { "nx", "ny", "nz" };
  for (int a = 0; a < 3; ++a)
  {
    long long n = 0;
    if (!integer(4 + a, axes[a], n))
    {
      return false;
    }
    if (n < 0 || n > INT_MAX)
    {
      reason = "box dimension " + std::string(axes[a]) + " = " + std::to_string(n);
      return false;
    }
    row.Dims[a] = static_cast<int>(n);
  }
  return blob(7, "canonical", row.Canonical) && blob(8, "moments", row.Moments) &&
         integer(9, "occupied", row.Occupied) && blob(10, "codes", row.Codes) &&
         integer(11, "codes_size", row.CodesSize);
}

// What can be checked of a row before its codes are decoded, against the
// lattice of the index: "" when it is a descriptor's, else the reason.
std::string CheckRow(const vtkShapeSimPackedEntry& row, int resolution, int version)
{
  // The descriptor's box covers the canonical bounds plus d_max = 1 on each
  // side, symmetric about the origin: an even count, at least 2 resolution.
  double voxels = 1.0;
  for (int a = 0; a < 3; ++a)
  {
    if (row.Dims[a] < 2 * resolution || row.Dims[a] % 2)
    {
      return "box " + std::to_string(row.Dims[0]) + " x " + std::to_string(row.Dims[1]) + " x " +
             std::to_string(row.Dims[2]) + " voxels, not a box of resolution " +
             std::to_string(resolution) + " (even, at least " + std::to_string(2 * resolution) +
             " per axis)";
    }
    voxels *= row.Dims[a];
  }
  const double most = vtkShapeSimDistanceGrid::DefaultMaximumNumberOfPoints();
  if (voxels > most)
  {
    return "box of " + Number(voxels) + " voxels, more than a descriptor can have here (" +
           Number(most) + ")";
  }
  if (static_cast<double>(row.CodesSize) != voxels)
  {
    return "codes_size " + std::to_string(row.CodesSize) + " is not the box's " + Number(voxels) +
           " voxels";
  }
  // LZ4 expands a block at most about 255 times: a longer promise is a lie
  // (and would be allocated for nothing). A version-2 blob's zstd frame says
  // its size in its header: it must be the box's, and the frame whole.
  if (version == 1 && (row.Codes.empty() || static_cast<double>(row.CodesSize) >
                                              255.0 * static_cast<double>(row.Codes.size()) + 64.0))
  {
    return "the compressed codes (" + std::to_string(row.Codes.size()) + " bytes) cannot hold " +
           std::to_string(row.CodesSize) + " codes";
  }
  if (version == 2 || version == 3)
  {
    const std::string wrong =
      vtkShapeSimExteriorCodeCoding::CheckBlob(row.Codes, static_cast<size_t>(row.CodesSize));
    if (!wrong.empty())
    {
      return wrong;
    }
  }
  if (version >= 4)
  {
    // The tiles' directory and frames are checked when it is read (Unpack,
    // DecodeCodes), into memory the blob's size bounds.
    const std::string wrong = vtkShapeSimExteriorCodeCoding::CheckTilesHeader(row.Codes);
    if (!wrong.empty())
    {
      return wrong;
    }
  }
  if (row.Canonical.size() != 16 * sizeof(double))
  {
    return "canonical matrix blob of " + std::to_string(row.Canonical.size()) + " bytes, not 128";
  }
  if (row.Moments.size() != 3 * sizeof(double))
  {
    return "moments blob of " + std::to_string(row.Moments.size()) + " bytes, not 24";
  }
  if (!std::isfinite(row.Volume) || row.Volume <= 0.0)
  {
    return "volume " + Number(row.Volume) + " is not a finite positive number";
  }
  double m[16], moments[3];
  std::memcpy(m, row.Canonical.data(), sizeof(m));
  std::memcpy(moments, row.Moments.data(), sizeof(moments));
  for (double value : m)
  {
    if (!std::isfinite(value))
    {
      return "the canonical matrix holds " + Number(value);
    }
  }
  // input -> canonical: an affine map (last row 0 0 0 1) with an inverse.
  const double det = m[0] * (m[5] * m[10] - m[6] * m[9]) - m[1] * (m[4] * m[10] - m[6] * m[8]) +
                     m[2] * (m[4] * m[9] - m[5] * m[8]);
  if (m[12] != 0.0 || m[13] != 0.0 || m[14] != 0.0 || m[15] != 1.0 || !std::isfinite(det) ||
      det == 0.0)
  {
    return "the canonical matrix is not an invertible affine transform";
  }
  for (double value : moments)
  {
    if (!std::isfinite(value) || value <= 0.0)
    {
      return "canonical moment " + Number(value) + " is not a finite positive number";
    }
  }
  if (row.Occupied < 1 || row.Occupied > row.CodesSize)
  {
    return "occupied voxel count " + std::to_string(row.Occupied) + " of " +
           std::to_string(row.CodesSize);
  }
  return std::string();
}

// The decoded codes against the row: every code is a bin count (0..bins)
// or the inside code, and the inside codes are the stored occupied count.
// Blocks of 4096 keep the counter narrow, so the loop vectorises.
std::string CheckCodes(const unsigned char* codes, size_t size, int bins, long long occupied)
{
  size_t inside = 0;
  unsigned char worst = 0; // the largest code + 1, the inside code as 0
  for (size_t at = 0; at < size; at += 4096)
  {
    const size_t end = std::min(size, at + 4096);
    uint32_t count = 0;
    unsigned char top = 0;
    for (size_t v = at; v < end; ++v)
    {
      const unsigned char shifted = static_cast<unsigned char>(codes[v] + 1);
      count += shifted == 0;
      top = shifted > top ? shifted : top;
    }
    inside += count;
    worst = std::max(worst, top);
  }
  if (worst > bins + 1)
  {
    return "code " + std::to_string(worst - 1) + " in a descriptor of " + std::to_string(bins) +
           " bins";
  }
  if (static_cast<long long>(inside) != occupied)
  {
    return std::to_string(inside) + " occupied voxels, not the stored " + std::to_string(occupied);
  }
  return std::string();
}

std::string HostName()
{
  char name[256] = { 0 };
  if (gethostname(name, sizeof(name) - 1) != 0 || !name[0])
  {
    return "host";
  }
  std::string host(name);
  for (char& c : host)
  {
    if (c == '-' || c == '/')
    {
      c = '_';
    }
  }
  return host;
}

// Removes the temporary files `prefix`<pid>-... (and their journals) of
// processes of this host that no longer exist: what a creation killed
// before its commit leaves.
void RemoveAbandoned(const std::string& prefix)
{
  std::string folder = vtksys::SystemTools::GetFilenamePath(prefix);
  const std::string stem = vtksys::SystemTools::GetFilenameName(prefix);
  vtksys::Directory listing;
  if (!listing.Load(folder.empty() ? std::string(".") : folder))
  {
    return;
  }
  for (unsigned long f = 0; f < listing.GetNumberOfFiles(); ++f)
  {
    const std::string name = listing.GetFile(f);
    if (name.compare(0, stem.size(), stem) != 0)
    {
      continue;
    }
    const std::string rest = name.substr(stem.size());
    const size_t digits = rest.find_first_not_of("0123456789");
    if (digits == 0 || digits == std::string::npos || rest[digits] != '-' || digits > 9)
    {
      continue;
    }
    const pid_t pid = static_cast<pid_t>(std::stol(rest.substr(0, digits)));
    if (kill(pid, 0) != 0 && errno == ESRCH)
    {
      std::remove((folder.empty() ? name : folder + "/" + name).c_str());
    }
  }
}

std::string CorruptEntry(const std::string& path, const std::string& reason)
{
  return "corrupt entry " + path + ": " + reason;
}

// The embedding every index stores: vtkShapeSimShapeEmbedding's defaults.
std::string CurrentEmbeddingSpecification()
{
  vtkNew<vtkShapeSimShapeEmbedding> embedding;
  return embedding->GetSpecification();
}

// The stored embedding of a descriptor (its floats as bytes), or "" with
// `error`.
std::string EmbeddingBlob(vtkImageData* descriptor, std::string& error)
{
  vtkNew<vtkShapeSimShapeEmbedding> embedding;
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(embedding);
  embedding->SetInputData(descriptor);
  embedding->Update();
  auto* vectors = vtkFloatArray::SafeDownCast(embedding->GetOutput()->GetColumnByName("embedding"));
  if (embedding->GetErrorCode() != 0 || !vectors || vectors->GetNumberOfTuples() < 1)
  {
    error = "cannot embed the descriptor: " +
            (errors->HasErrors() ? errors->GetFirstError() : std::string("no embedding"));
    return std::string();
  }
  return std::string(reinterpret_cast<const char*>(vectors->GetPointer(0)),
    sizeof(float) * static_cast<size_t>(vectors->GetNumberOfComponents()));
}

// A validated row's codes decoded and checked into a descriptor image (what
// vtkShapeSimShapeDescriptor made): "" or the reason it is corrupt.
// The codes of a row checked by CheckRow, decoded as its file's version
// codes them: "" or the reason.
std::string DecodeCodes(const vtkShapeSimPackedEntry& row, int version, unsigned char* codes)
{
  if (version == 1)
  {
    return vtkShapeSimExteriorCodeCoding::DecodeLZ4(
      row.Codes, static_cast<size_t>(row.CodesSize), codes);
  }
  return version < 4 ? vtkShapeSimExteriorCodeCoding::Decode(row.Codes, row.Dims, codes)
                     : vtkShapeSimExteriorCodeCoding::DecodeTiles(row.Codes, row.Dims, codes);
}

std::string DecodeDescriptor(const vtkShapeSimPackedEntry& row,
  int resolution,
  int bins,
  int version,
  vtkSmartPointer<vtkImageData>& image)
{
  vtkNew<vtkUnsignedCharArray> codes;
  codes->SetName("ExteriorBin");
  codes->SetNumberOfValues(row.CodesSize);
  std::string wrong = DecodeCodes(row, version, codes->GetPointer(0));
  if (!wrong.empty())
  {
    return wrong;
  }
  wrong = CheckCodes(codes->GetPointer(0), static_cast<size_t>(row.CodesSize), bins, row.Occupied);
  if (!wrong.empty())
  {
    return wrong;
  }
  image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(row.Dims);
  const double h = 1.0 / resolution;
  image->SetSpacing(h, h, h);
  image->SetOrigin(
    (-row.Dims[0] / 2 + 0.5) * h, (-row.Dims[1] / 2 + 0.5) * h, (-row.Dims[2] / 2 + 0.5) * h);
  image->GetPointData()->AddArray(codes);
  image->GetPointData()->SetActiveScalars("ExteriorBin");
  vtkFieldData* fd = image->GetFieldData();
  auto add = [fd](const char* name, const double* values, int count)
  {
    vtkNew<vtkDoubleArray> array;
    array->SetName(name);
    for (int i = 0; i < count; ++i)
    {
      array->InsertNextValue(values[i]);
    }
    fd->AddArray(array);
  };
  double canonical[16], moments[3];
  std::memcpy(canonical, row.Canonical.data(), sizeof(canonical));
  std::memcpy(moments, row.Moments.data(), sizeof(moments));
  add("CanonicalMatrix", canonical, 16);
  add("CanonicalMoments", moments, 3);
  add("Volume", &row.Volume, 1);
  const double occupied = static_cast<double>(row.Occupied);
  add("OccupiedVoxels", &occupied, 1);
  vtkNew<vtkIntArray> resolutionArray, binsArray;
  resolutionArray->SetName("Resolution");
  resolutionArray->InsertNextValue(resolution);
  binsArray->SetName("NumberOfBins");
  binsArray->InsertNextValue(bins);
  fd->AddArray(resolutionArray);
  fd->AddArray(binsArray);
  return std::string();
}
}

//------------------------------------------------------------------------------
vtkShapeSimShapeIndex::vtkShapeSimShapeIndex() = default;

vtkShapeSimShapeIndex::~vtkShapeSimShapeIndex()
{
  this->Close();
}

// Each public call that can fail holds one (vtkShapeSimPublicCall.h).
class vtkShapeSimShapeIndex::PublicCall : public vtkShapeSimPublicCall
{
public:
  explicit PublicCall(vtkShapeSimShapeIndex* index)
    : vtkShapeSimPublicCall(index->Calls,
        index->Failure,
        index->ErrorCode,
        [index] { index->RaiseFailure(); })
  {
  }
};

bool vtkShapeSimShapeIndex::Fail(const std::string& message, unsigned long code)
{
  this->Failure = OneLine(message);
  this->ErrorCode = code;
  if (this->Calls == 0)
  {
    this->RaiseFailure();
  }
  return false;
}

void vtkShapeSimShapeIndex::RaiseFailure()
{
  vtkErrorMacro(<< this->Failure);
}

bool vtkShapeSimShapeIndexRows::Fail(vtkShapeSimShapeIndex* index,
  const std::string& message,
  unsigned long code)
{
  return index->Fail(
    message, code ? code : static_cast<unsigned long>(vtkErrorCode::FileFormatError));
}

bool vtkShapeSimShapeIndex::Execute(const char* sql)
{
  char* message = nullptr;
  const int code = sqlite3_exec(this->Database, sql, nullptr, nullptr, &message);
  if (code != SQLITE_OK)
  {
    this->LastCode = code;
    const std::string text = message ? message : "unknown SQLite error";
    sqlite3_free(message);
    return this->Fail(text);
  }
  return true;
}

std::string vtkShapeSimShapeIndex::BusyMessage(const char* what, bool writing) const
{
  return std::string("another process ") + what + " this index and has not finished within " +
         Number(this->LockTimeout) + " s (the longest wait allowed)" +
         (writing ? ": nothing was written" : "") + "; try again when it has finished";
}

void vtkShapeSimShapeIndex::RemoveTemporary()
{
  if (!this->TemporaryPath.empty())
  {
    std::remove(this->TemporaryPath.c_str());
    std::remove((this->TemporaryPath + "-journal").c_str());
    this->TemporaryPath.clear();
  }
}

void vtkShapeSimShapeIndex::Close()
{
  this->Recoded = false;
  this->Reading = false;
  if (this->Database)
  {
    // Closing inside an open transaction rolls it back.
    sqlite3_close_v2(this->Database);
    this->Database = nullptr;
  }
  // A created index that was never published leaves nothing.
  this->RemoveTemporary();
}

bool vtkShapeSimShapeIndex::OpenDatabase(const std::string& file, int flags)
{
  this->LastCode = 0;
  if (sqlite3_open_v2(file.c_str(), &this->Database, flags, nullptr) != SQLITE_OK)
  {
    const std::string message = this->Database ? sqlite3_errmsg(this->Database) : "cannot open";
    sqlite3_close_v2(this->Database);
    this->Database = nullptr;
    return this->Fail("cannot open the index: " + message, vtkErrorCode::CannotOpenFileError);
  }
  sqlite3_extended_result_codes(this->Database, 1);
  // Defence in depth for hostile files (ReadMeta refuses any schema but
  // ours): no SQL functions with side effects from the schema, no writes to
  // SQLite's own tables.
  sqlite3_db_config(this->Database, SQLITE_DBCONFIG_TRUSTED_SCHEMA, 0, nullptr);
  sqlite3_db_config(this->Database, SQLITE_DBCONFIG_DEFENSIVE, 1, nullptr);
  sqlite3_busy_timeout(this->Database, static_cast<int>(this->LockTimeout * 1000.0));
  return true;
}

//------------------------------------------------------------------------------
bool vtkShapeSimShapeIndex::Open(const std::string& path, bool writable)
{
  const PublicCall call(this);
  this->Close();
  this->Path = path;
  this->Failure.clear();
  if (!vtksys::SystemTools::FileExists(path, true))
  {
    return vtksys::SystemTools::FileIsDirectory(path)
             ? this->Fail("is a directory, not an index", vtkErrorCode::CannotOpenFileError)
             : this->Fail("no such index file", vtkErrorCode::FileNotFoundError);
  }
  if (!this->OpenDatabase(path, writable ? SQLITE_OPEN_READWRITE : SQLITE_OPEN_READONLY))
  {
    return false;
  }
  if (this->ReadMeta())
  {
    if (writable)
    {
      // What a creation of this name killed on this host left.
      RemoveAbandoned(path + ".new-" + HostName() + "-");
    }
    return true;
  }
  const bool hotJournal = this->LastCode == SQLITE_READONLY_ROLLBACK;
  this->Close();
  if (writable || !hotJournal)
  {
    return false;
  }
  // An interrupted writer left a hot journal: a read-write connection rolls
  // it back on its first read, restoring the file as it was before.
  const std::string why = WhyNotWritable(path);
  if (!why.empty())
  {
    return this->Fail(
      "has a hot journal (" + path +
        "-journal) left by an interrupted write, and rolling it back needs write access, but " +
        why + ": run this command once with write access",
      vtkErrorCode::CannotOpenFileError);
  }
  if (!this->OpenDatabase(path, SQLITE_OPEN_READWRITE) || !this->ReadMeta())
  {
    this->Close();
    return false;
  }
  // Rolled back: the read-only attempt's failure is no longer one.
  this->Failure.clear();
  this->ErrorCode = vtkErrorCode::NoError;
  return true;
}

bool vtkShapeSimShapeIndex::ReadMeta()
{
  // sqlite_master first: it runs no SQL of the file's, the tables may.
  Statement schema(this->Database, "SELECT type, name, sql FROM sqlite_master");
  if (!schema)
  {
    const int code = sqlite3_extended_errcode(this->Database);
    this->LastCode = code;
    if (code == SQLITE_NOTADB || (code & 0xff) == SQLITE_CORRUPT)
    {
      return this->Fail("not a ShapeSim index: not a SQLite database, or a corrupt one");
    }
    if (IsBusy(code))
    {
      return this->Fail(this->BusyMessage("is writing", false), vtkErrorCode::CannotOpenFileError);
    }
    if (code == SQLITE_READONLY_ROLLBACK)
    {
      return this->Fail(
        "has a hot journal (" + this->Path +
        "-journal) left by an interrupted write, which a read-only open cannot roll back");
    }
    return this->Fail(std::string("not a ShapeSim index (") + sqlite3_errmsg(this->Database) + ")");
  }
  std::string foreign;
  int rc;
  while ((rc = sqlite3_step(*schema)) == SQLITE_ROW && foreign.empty())
  {
    const auto text = [&](int i)
    {
      const unsigned char* t = sqlite3_column_text(*schema, i);
      return t ? std::string(reinterpret_cast<const char*>(t)) : std::string();
    };
    const std::string type = text(0), name = text(1), sql = text(2);
    const bool ours = (type == "table" && ((name == "meta" && sql == MetaTable) ||
                                            (name == "shapes" && sql == ShapesTable) ||
                                            (name == "embeddings" && sql == EmbeddingsTable))) ||
                      (type == "index" && sqlite3_column_type(*schema, 2) == SQLITE_NULL &&
                        (name == "sqlite_autoindex_meta_1" || name == "sqlite_autoindex_shapes_1"));
    if (!ours)
    {
      const bool ourName = name == "meta" || name == "shapes" || name == "embeddings";
      foreign = (ourName ? "its " : "it holds ") + type + " '" + OneLine(name.substr(0, 64)) +
                (ourName ? "' is not the one ShapeSim writes" : "', which ShapeSim does not write");
    }
  }
  if (!foreign.empty())
  {
    return this->Fail("not a ShapeSim index (a SQLite database of another kind: " + foreign + ")");
  }
  if (rc != SQLITE_DONE)
  {
    this->LastCode = sqlite3_extended_errcode(this->Database);
    if (IsBusy(this->LastCode))
    {
      return this->Fail(this->BusyMessage("is writing", false));
    }
    return this->Fail(std::string("not a ShapeSim index: ") + sqlite3_errmsg(this->Database));
  }
  // The embedding lists' rows are read when a search needs them, not here.
  Statement query(this->Database,
    "SELECT key, value FROM meta WHERE NOT (key = 'ivf centroids' OR"
    " (key >= 'ivf list ' AND key < 'ivf list!'))");
  if (!query)
  {
    this->LastCode = sqlite3_extended_errcode(this->Database);
    return this->Fail(std::string("not a ShapeSim index (") + sqlite3_errmsg(this->Database) + ")");
  }
  std::string format, version, resolution, bins;
  this->EmbeddingSpecification.clear();
  while ((rc = sqlite3_step(*query)) == SQLITE_ROW)
  {
    const unsigned char* name = sqlite3_column_text(*query, 0);
    const std::string key = name ? reinterpret_cast<const char*>(name) : "";
    const unsigned char* text = sqlite3_column_text(*query, 1);
    const std::string value = text ? reinterpret_cast<const char*>(text) : "";
    if (key == "format")
      format = value;
    else if (key == "version")
      version = value;
    else if (key == "resolution")
      resolution = value;
    else if (key == "bins")
      bins = value;
    else if (key == "embedding")
      this->EmbeddingSpecification = value;
  }
  if (rc != SQLITE_DONE)
  {
    this->LastCode = sqlite3_extended_errcode(this->Database);
    if (IsBusy(this->LastCode))
    {
      return this->Fail(this->BusyMessage("is writing", false), vtkErrorCode::CannotOpenFileError);
    }
    return this->Fail(std::string("not a ShapeSim index: ") + sqlite3_errmsg(this->Database));
  }
  if (format != FormatName)
  {
    return this->Fail("not a ShapeSim index (a SQLite database of another kind)");
  }
  if (version != "1" && version != "2" && version != "3" &&
      version != std::to_string(FormatVersion))
  {
    return this->Fail("index format version " + version + ", this program reads versions 1 to " +
                      std::to_string(FormatVersion) + ": rebuild the index");
  }
  this->FileVersion = version == "1" ? 1 : version == "2" ? 2 : version == "3" ? 3 : FormatVersion;
  // The lattice every entry is decoded on: what a descriptor can be, or the
  // index is refused before anything is allocated for it.
  long long r = 0, n = 0;
  if (!ParseInteger(resolution, r) || r < MinimumResolution || r > MaximumResolution)
  {
    return this->Fail("corrupt index: meta says resolution '" + resolution +
                      "'; a descriptor's resolution is " + std::to_string(MinimumResolution) +
                      " to " + std::to_string(MaximumResolution));
  }
  if (!ParseInteger(bins, n) || n < MinimumBins || n > MaximumBins)
  {
    return this->Fail("corrupt index: meta says bins '" + bins + "'; a descriptor has " +
                      std::to_string(MinimumBins) + " to " + std::to_string(MaximumBins) + " bins");
  }
  this->Resolution = static_cast<int>(r);
  this->NumberOfBins = static_cast<int>(n);
  Statement shapes(this->Database, "SELECT count(*) FROM shapes");
  if (!shapes || sqlite3_step(*shapes) != SQLITE_ROW)
  {
    return this->Fail("corrupt index: no readable shapes table");
  }
  Statement table(
    this->Database, "SELECT count(*) FROM sqlite_master WHERE type='table' AND name='embeddings'");
  this->EmbeddingTable =
    table && sqlite3_step(*table) == SQLITE_ROW && sqlite3_column_int(*table, 0) == 1;
  return true;
}

bool vtkShapeSimShapeIndex::CheckIntegrity()
{
  const std::string refused = ": nothing was written; rebuild the index";
  Statement check(this->Database, "PRAGMA quick_check(1)");
  if (!check)
  {
    return this->Fail(
      std::string("corrupt index (") + sqlite3_errmsg(this->Database) + ")" + refused);
  }
  const int rc = sqlite3_step(*check);
  if (rc != SQLITE_ROW)
  {
    return this->Fail(
      std::string("corrupt index (") + sqlite3_errmsg(this->Database) + ")" + refused);
  }
  const unsigned char* text = sqlite3_column_text(*check, 0);
  const std::string result = text ? reinterpret_cast<const char*>(text) : "";
  if (result != "ok")
  {
    return this->Fail("corrupt index (SQLite's integrity check: " + result + ")" + refused);
  }
  return true;
}

bool vtkShapeSimShapeIndex::Create(const std::string& path, int resolution, int numberOfBins)
{
  const PublicCall call(this);
  this->Close();
  this->Path = path;
  this->Failure.clear();
  if (resolution < MinimumResolution || resolution > MaximumResolution ||
      numberOfBins < MinimumBins || numberOfBins > MaximumBins)
  {
    return this->Fail("cannot create the index: resolution " + std::to_string(resolution) +
                      " with " + std::to_string(numberOfBins) +
                      " bins is not a descriptor's lattice");
  }
  if (vtksys::SystemTools::PathExists(path))
  {
    return this->Fail("exists already", vtkErrorCode::CannotOpenFileError);
  }
  // The new index is built beside `path` and published by Commit(), so
  // `path` never names an incomplete index. The name tells whose it is: one
  // left by a killed process of this host is removed here.
  const std::string prefix = path + ".new-" + HostName() + "-";
  RemoveAbandoned(prefix);
  static std::atomic<unsigned> serial{ 0 };
  std::random_device entropy;
  int fd = -1;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt)
  {
    this->TemporaryPath = prefix + std::to_string(getpid()) + "-" + std::to_string(serial++) + "-" +
                          std::to_string(entropy() % 1000000);
    fd = open(this->TemporaryPath.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST)
    {
      break;
    }
  }
  if (fd < 0)
  {
    const std::string reason = std::strerror(errno);
    this->TemporaryPath.clear();
    return this->Fail("cannot create the index: " + reason, vtkErrorCode::CannotOpenFileError);
  }
  close(fd);
  if (!this->OpenDatabase(this->TemporaryPath, SQLITE_OPEN_READWRITE))
  {
    this->RemoveTemporary();
    return false;
  }
  // Nobody else sees the file before it is published: its journal can live
  // in memory (a rollback still works) and one fsync before publishing
  // replaces SQLite's.
  const std::string sql =
    std::string("PRAGMA journal_mode=MEMORY;PRAGMA synchronous=OFF;BEGIN;") + MetaTable + ";" +
    ShapesTable + ";" + EmbeddingsTable + ";INSERT INTO meta VALUES('embedding','" +
    CurrentEmbeddingSpecification() + "');INSERT INTO meta VALUES('format','" + FormatName +
    "');INSERT INTO meta VALUES('version','" + std::to_string(FormatVersion) +
    "');INSERT INTO meta VALUES('resolution','" + std::to_string(resolution) +
    "');INSERT INTO meta VALUES('bins','" + std::to_string(numberOfBins) + "');COMMIT;";
  if (!this->Execute(sql.c_str()))
  {
    const std::string message = this->Failure;
    this->Close();
    return this->Fail("cannot create the index: " + message);
  }
  this->Resolution = resolution;
  this->NumberOfBins = numberOfBins;
  this->FileVersion = FormatVersion;
  this->EmbeddingTable = true;
  this->EmbeddingSpecification = CurrentEmbeddingSpecification();
  return true;
}

bool vtkShapeSimShapeIndex::Begin()
{
  const PublicCall call(this);
  if (!this->Database)
  {
    return this->Fail("no open index", vtkShapeSimErrorCode::InternalFailure);
  }
  this->EndReading(); // a writer's transaction replaces a read snapshot
  sqlite3_busy_timeout(this->Database, static_cast<int>(this->LockTimeout * 1000.0));
  // The write lock first (waiting for another writer), then the check, so
  // what is checked is what is written to.
  const int code = sqlite3_exec(this->Database, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr);
  if (code != SQLITE_OK)
  {
    this->LastCode = code;
    return this->Fail(IsBusy(code) ? this->BusyMessage("is writing", true)
                                   : std::string(sqlite3_errmsg(this->Database)));
  }
  if (this->TemporaryPath.empty() && !this->CheckIntegrity())
  {
    sqlite3_exec(this->Database, "ROLLBACK", nullptr, nullptr, nullptr);
    return false;
  }
  // An index of an older program (or embedding) gets its embeddings now, in
  // this transaction: committed with what the writer adds, or not at all.
  // Likewise its codes are re-coded (versions 1 to 3 to 4) now.
  if (!this->FillEmbeddings() || !this->UpgradeCodes())
  {
    const std::string message = this->Failure;
    this->Rollback();
    return this->Fail(message);
  }
  this->ListChanges.clear();
  this->EntriesAtBegin = this->GetNumberOfEntries();
  return true;
}

bool vtkShapeSimShapeIndex::Commit()
{
  const PublicCall call(this);
  if (!this->Database)
  {
    return this->Fail("no open index", vtkShapeSimErrorCode::InternalFailure);
  }
  // A created index is published even when nothing was begun (empty).
  const bool nothingBegun =
    !this->TemporaryPath.empty() && sqlite3_get_autocommit(this->Database) != 0;
  // The embedding lists follow the rows in the same transaction.
  if (!nothingBegun && sqlite3_get_autocommit(this->Database) == 0 &&
      !vtkShapeSimEmbeddingLists::Update(this))
  {
    const std::string message = this->Failure;
    const unsigned long kind = this->ErrorCode;
    this->Rollback();
    return this->Fail(message + ": nothing was written", kind);
  }
  this->ListChanges.clear();
  const int code =
    nothingBegun ? SQLITE_OK : sqlite3_exec(this->Database, "COMMIT", nullptr, nullptr, nullptr);
  if (code != SQLITE_OK)
  {
    this->LastCode = code;
    return this->Fail(IsBusy(code) ? this->BusyMessage("is reading", true)
                                   : std::string(sqlite3_errmsg(this->Database)));
  }
  if (this->TemporaryPath.empty())
  {
    this->CompactAfterRecoding();
    return true;
  }
  return this->Publish();
}

void vtkShapeSimShapeIndex::CompactAfterRecoding()
{
  if (!this->Recoded)
  {
    return;
  }
  this->Recoded = false;
  // The re-coded rows are committed; their old pages are only free pages of
  // the file until it is rebuilt. A failure (a reader holding the file
  // past the lock timeout, no space for the copy) leaves a valid, larger
  // file: said, not an error.
  char* message = nullptr;
  if (sqlite3_exec(this->Database, "VACUUM", nullptr, nullptr, &message) != SQLITE_OK)
  {
    vtkWarningMacro(<< this->Path << ": the index was re-coded to format version " << FormatVersion
                    << " but not compacted (" << (message ? message : "unknown SQLite error")
                    << "); VACUUM it to return the space");
  }
  sqlite3_free(message);
}

bool vtkShapeSimShapeIndex::Publish()
{
  sqlite3_close_v2(this->Database);
  this->Database = nullptr;
  const std::string temporary = this->TemporaryPath;
  if (!SyncPath(temporary, false))
  {
    const std::string reason = std::strerror(errno);
    this->RemoveTemporary();
    return this->Fail("cannot create the index: " + reason, vtkErrorCode::CannotOpenFileError);
  }
  // A hard link publishes the complete file and never replaces another;
  // where links are not supported, a rename that does not replace.
  int published = link(temporary.c_str(), this->Path.c_str());
  if (published == 0)
  {
    std::remove(temporary.c_str());
  }
  else if (errno != EEXIST)
  {
    published =
      renameat2(AT_FDCWD, temporary.c_str(), AT_FDCWD, this->Path.c_str(), RENAME_NOREPLACE);
    if (published != 0 && (errno == EINVAL || errno == ENOSYS || errno == EPERM))
    {
      // Neither is supported here: a plain rename, unless the name exists
      // (a creation racing between the two can then replace the other's).
      errno = EEXIST;
      published = vtksys::SystemTools::PathExists(this->Path)
                    ? -1
                    : std::rename(temporary.c_str(), this->Path.c_str());
    }
  }
  if (published != 0)
  {
    if (errno == EEXIST)
    {
      // Another process created the index meanwhile: add to it.
      return this->MergeTemporary();
    }
    const std::string reason = std::strerror(errno);
    this->RemoveTemporary();
    return this->Fail("cannot create the index: " + reason, vtkErrorCode::CannotOpenFileError);
  }
  this->TemporaryPath.clear();
  std::string folder = vtksys::SystemTools::GetFilenamePath(this->Path);
  SyncPath(folder.empty() ? std::string(".") : folder, true);
  if (!this->OpenDatabase(this->Path, SQLITE_OPEN_READWRITE) || !this->ReadMeta())
  {
    this->Close();
    return false;
  }
  return true;
}

bool vtkShapeSimShapeIndex::MergeTemporary()
{
  const int resolution = this->Resolution, bins = this->NumberOfBins;
  const std::string prefix = "was created by another process meanwhile; ";
  auto fail = [&](const std::string& message)
  {
    this->Close(); // removes the temporary file
    return this->Fail(prefix + message);
  };
  if (!this->OpenDatabase(this->Path, SQLITE_OPEN_READWRITE) || !this->ReadMeta())
  {
    return fail(this->Failure);
  }
  if (this->Resolution != resolution || this->NumberOfBins != bins)
  {
    return fail("it is at resolution " + std::to_string(this->Resolution) + " with " +
                std::to_string(this->NumberOfBins) + " bins, not " + std::to_string(resolution) +
                " with " + std::to_string(bins) + ": nothing was added");
  }
  Statement attach(this->Database, "ATTACH DATABASE ? AS incoming");
  if (!attach)
  {
    return fail(sqlite3_errmsg(this->Database));
  }
  sqlite3_bind_text(*attach, 1, this->TemporaryPath.c_str(), -1, SQLITE_TRANSIENT);
  if (sqlite3_step(*attach) != SQLITE_DONE)
  {
    return fail(sqlite3_errmsg(this->Database));
  }
  if (!this->Begin())
  {
    return fail(this->Failure);
  }
  if (!this->CheckIntegrity())
  {
    sqlite3_exec(this->Database, "ROLLBACK", nullptr, nullptr, nullptr);
    return fail(this->Failure);
  }
  const std::string copy = std::string("INSERT OR REPLACE INTO main.shapes(") + Columns +
                           ") SELECT " + Columns + " FROM incoming.shapes ORDER BY id";
  // The incoming embeddings follow their shapes' keys to the new row ids.
  const char* const embeddings =
    "DELETE FROM main.embeddings WHERE id NOT IN (SELECT id FROM main.shapes);"
    "INSERT OR REPLACE INTO main.embeddings(id, vector) SELECT m.id, e.vector"
    " FROM incoming.embeddings e JOIN incoming.shapes s ON s.id = e.id"
    " JOIN main.shapes m ON m.key = s.key;";
  // The rows the copy replaces leave their lists, the copied rows join.
  const auto ids = [this](const char* sql, bool added)
  {
    Statement query(this->Database, sql);
    if (!query)
    {
      return this->Fail(sqlite3_errmsg(this->Database));
    }
    int rc;
    while ((rc = sqlite3_step(*query)) == SQLITE_ROW)
    {
      this->ListChanges.emplace_back(added, sqlite3_column_int64(*query, 0));
    }
    return rc == SQLITE_DONE || this->Fail(sqlite3_errmsg(this->Database));
  };
  const char* const matching =
    "SELECT m.id FROM main.shapes m JOIN incoming.shapes s ON s.key = m.key ORDER BY m.id";
  if (!ids(matching, false) || !this->Execute(copy.c_str()) || !this->Execute(embeddings) ||
      !ids(matching, true) || !vtkShapeSimEmbeddingLists::Update(this) || !this->Execute("COMMIT"))
  {
    const std::string message = this->Failure;
    sqlite3_exec(this->Database, "ROLLBACK", nullptr, nullptr, nullptr);
    return fail(IsBusy(this->LastCode) ? this->BusyMessage("is reading", true) : message);
  }
  sqlite3_exec(this->Database, "DETACH DATABASE incoming", nullptr, nullptr, nullptr);
  this->RemoveTemporary();
  this->CompactAfterRecoding();
  return true;
}

void vtkShapeSimShapeIndex::Rollback()
{
  if (this->Database && !sqlite3_get_autocommit(this->Database))
  {
    this->Execute("ROLLBACK");
    // Embeddings filled in the transaction are gone with it.
    Statement table(this->Database,
      "SELECT count(*) FROM sqlite_master WHERE type='table' AND name='embeddings'");
    this->EmbeddingTable =
      table && sqlite3_step(*table) == SQLITE_ROW && sqlite3_column_int(*table, 0) == 1;
    Statement meta(this->Database, "SELECT value FROM meta WHERE key = 'embedding'");
    const bool found = meta && sqlite3_step(*meta) == SQLITE_ROW;
    const unsigned char* text = found ? sqlite3_column_text(*meta, 0) : nullptr;
    this->EmbeddingSpecification = text ? reinterpret_cast<const char*>(text) : "";
    // So is a re-coding of the rows.
    this->FileVersion = this->ReadFileVersion();
    this->Recoded = false;
    this->ListChanges.clear();
  }
}

int vtkShapeSimShapeIndex::ReadFileVersion()
{
  Statement meta(this->Database, "SELECT value FROM meta WHERE key = 'version'");
  const bool found = meta && sqlite3_step(*meta) == SQLITE_ROW;
  const unsigned char* text = found ? sqlite3_column_text(*meta, 0) : nullptr;
  const std::string version = text ? reinterpret_cast<const char*>(text) : "";
  return version == "1" ? 1 : version == "2" ? 2 : version == "3" ? 3 : FormatVersion;
}

//------------------------------------------------------------------------------
std::string vtkShapeSimShapeIndex::FindHash(const std::string& key)
{
  Statement query(this->Database, "SELECT hash FROM shapes WHERE key = ?");
  if (!query)
  {
    return std::string();
  }
  sqlite3_bind_text(*query, 1, key.c_str(), -1, SQLITE_TRANSIENT);
  if (sqlite3_step(*query) == SQLITE_ROW)
  {
    const unsigned char* text = sqlite3_column_text(*query, 0);
    return text ? reinterpret_cast<const char*>(text) : std::string();
  }
  return std::string();
}

long long vtkShapeSimShapeIndex::GetNumberOfEntries()
{
  if (this->Reading && this->ReadingEntries >= 0)
  {
    return this->ReadingEntries;
  }
  Statement query(this->Database, "SELECT count(*) FROM shapes");
  const long long entries =
    query && sqlite3_step(*query) == SQLITE_ROW ? sqlite3_column_int64(*query, 0) : 0;
  if (this->Reading)
  {
    this->ReadingEntries = entries;
  }
  return entries;
}

bool vtkShapeSimShapeIndex::BeginReading()
{
  const PublicCall call(this);
  if (!this->Database)
  {
    return this->Fail("no open index", vtkShapeSimErrorCode::InternalFailure);
  }
  if (this->Reading || !sqlite3_get_autocommit(this->Database))
  {
    return true; // a snapshot or a writer's transaction already
  }
  sqlite3_busy_timeout(this->Database, static_cast<int>(this->LockTimeout * 1000.0));
  if (!this->Execute("BEGIN"))
  {
    return false;
  }
  // A deferred transaction takes its read lock at its first read: here.
  Statement query(this->Database, "SELECT count(*) FROM shapes");
  const int code = query ? sqlite3_step(*query) : SQLITE_ERROR;
  if (code != SQLITE_ROW)
  {
    this->LastCode = code;
    const std::string message = IsBusy(code) ? this->BusyMessage("is writing", false)
                                             : std::string(sqlite3_errmsg(this->Database));
    sqlite3_exec(this->Database, "ROLLBACK", nullptr, nullptr, nullptr);
    return this->Fail(message);
  }
  this->Reading = true;
  this->ReadingEntries = sqlite3_column_int64(*query, 0);
  this->ReadingContiguous = -1;
  return true;
}

void vtkShapeSimShapeIndex::EndReading()
{
  if (this->Reading && this->Database)
  {
    // A read transaction has nothing to commit: this only drops its lock.
    if (sqlite3_exec(this->Database, "COMMIT", nullptr, nullptr, nullptr) != SQLITE_OK)
    {
      sqlite3_exec(this->Database, "ROLLBACK", nullptr, nullptr, nullptr);
    }
  }
  this->Reading = false;
  this->ReadingEntries = -1;
  this->ReadingContiguous = -1;
}

bool vtkShapeSimShapeIndexRows::Put(vtkShapeSimShapeIndex* self, const vtkShapeSimIndexEntry& entry)
{
  const vtkShapeSimShapeIndex::PublicCall call(self);
  vtkImageData* descriptor = entry.Descriptor;
  auto* codes = descriptor ? vtkUnsignedCharArray::SafeDownCast(
                               descriptor->GetPointData()->GetArray("ExteriorBin"))
                           : nullptr;
  vtkFieldData* fd = descriptor ? descriptor->GetFieldData() : nullptr;
  if (!codes || !fd->GetArray("CanonicalMatrix") || !fd->GetArray("CanonicalMoments") ||
      !fd->GetArray("Volume") || !fd->GetArray("OccupiedVoxels"))
  {
    return self->Fail("not a shape descriptor");
  }
  double canonical[16], moments[3];
  for (int i = 0; i < 16; ++i)
  {
    canonical[i] = fd->GetArray("CanonicalMatrix")->GetComponent(i, 0);
  }
  for (int i = 0; i < 3; ++i)
  {
    moments[i] = fd->GetArray("CanonicalMoments")->GetComponent(i, 0);
  }
  const size_t rawSize = static_cast<size_t>(codes->GetNumberOfValues());
  int dims[3];
  descriptor->GetDimensions(dims);
  std::string packed;
  if (static_cast<double>(dims[0]) * dims[1] * dims[2] != static_cast<double>(rawSize) ||
      !vtkShapeSimExteriorCodeCoding::EncodeTiles(codes->GetPointer(0), dims, packed))
  {
    return self->Fail("cannot compress the descriptor");
  }
  // The embedding first: nothing is written for a descriptor it refuses.
  std::string embeddingError;
  const std::string embedding = EmbeddingBlob(descriptor, embeddingError);
  if (embedding.empty())
  {
    return self->Fail(embeddingError);
  }
  if (!self->FillEmbeddings() || !self->UpgradeCodes())
  {
    return false;
  }
  // A replaced row gets a new id: its old embedding goes with it (and its
  // list entry at Commit, vtkShapeSimEmbeddingLists::Update).
  {
    Statement old(self->Database, "SELECT id FROM shapes WHERE key = ?");
    if (!old)
    {
      return self->Fail(sqlite3_errmsg(self->Database));
    }
    sqlite3_bind_text(*old, 1, entry.Key.c_str(), -1, SQLITE_TRANSIENT);
    if (sqlite3_step(*old) == SQLITE_ROW)
    {
      self->ListChanges.emplace_back(false, sqlite3_column_int64(*old, 0));
    }
  }
  Statement forget(
    self->Database, "DELETE FROM embeddings WHERE id IN (SELECT id FROM shapes WHERE key = ?)");
  if (!forget)
  {
    return self->Fail(sqlite3_errmsg(self->Database));
  }
  sqlite3_bind_text(*forget, 1, entry.Key.c_str(), -1, SQLITE_TRANSIENT);
  if (sqlite3_step(*forget) != SQLITE_DONE)
  {
    return self->Fail(sqlite3_errmsg(self->Database));
  }

  Statement insert(self->Database,
    "INSERT OR REPLACE INTO shapes(path, key, hash, volume, nx, ny, nz, canonical, moments,"
    " occupied, codes, codes_size) VALUES(?,?,?,?,?,?,?,?,?,?,?,?)");
  if (!insert)
  {
    return self->Fail(sqlite3_errmsg(self->Database));
  }
  const std::string canonicalBlob = BlobOf(canonical, 16), momentsBlob = BlobOf(moments, 3);
  sqlite3_bind_text(*insert, 1, entry.Path.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(*insert, 2, entry.Key.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(*insert, 3, entry.Hash.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_double(*insert, 4, fd->GetArray("Volume")->GetComponent(0, 0));
  for (int a = 0; a < 3; ++a)
  {
    sqlite3_bind_int(*insert, 5 + a, dims[a]);
  }
  sqlite3_bind_blob(
    *insert, 8, canonicalBlob.data(), static_cast<int>(canonicalBlob.size()), SQLITE_TRANSIENT);
  sqlite3_bind_blob(
    *insert, 9, momentsBlob.data(), static_cast<int>(momentsBlob.size()), SQLITE_TRANSIENT);
  sqlite3_bind_int64(
    *insert, 10, static_cast<long long>(fd->GetArray("OccupiedVoxels")->GetComponent(0, 0)));
  sqlite3_bind_blob(*insert, 11, packed.data(), static_cast<int>(packed.size()), SQLITE_STATIC);
  sqlite3_bind_int64(*insert, 12, static_cast<long long>(rawSize));
  if (sqlite3_step(*insert) != SQLITE_DONE)
  {
    return self->Fail(sqlite3_errmsg(self->Database));
  }
  Statement vector(self->Database, "INSERT INTO embeddings(id, vector) VALUES(?, ?)");
  if (!vector)
  {
    return self->Fail(sqlite3_errmsg(self->Database));
  }
  const long long added = sqlite3_last_insert_rowid(self->Database);
  sqlite3_bind_int64(*vector, 1, added);
  sqlite3_bind_blob(
    *vector, 2, embedding.data(), static_cast<int>(embedding.size()), SQLITE_STATIC);
  if (sqlite3_step(*vector) != SQLITE_DONE)
  {
    return self->Fail(sqlite3_errmsg(self->Database));
  }
  self->ListChanges.emplace_back(true, added);
  return true;
}

//------------------------------------------------------------------------------
bool vtkShapeSimShapeIndex::FillEmbeddings()
{
  const std::string specification = CurrentEmbeddingSpecification();
  if (this->EmbeddingTable && this->EmbeddingSpecification == specification)
  {
    return true;
  }
  // A savepoint: inside the writer's transaction, or alone without one.
  const std::string create = this->EmbeddingTable ? "" : std::string(EmbeddingsTable) + ";";
  if (!this->Execute(("SAVEPOINT fill_embeddings;" + create + "DELETE FROM embeddings;").c_str()))
  {
    return false;
  }
  auto undo = [this](const std::string& message)
  {
    sqlite3_exec(this->Database,
      "ROLLBACK TO fill_embeddings; RELEASE fill_embeddings",
      nullptr,
      nullptr,
      nullptr);
    return this->Fail("cannot add the embeddings to the index: " + message);
  };
  // Lists of other embeddings are no lists of these: trained again at Commit.
  if (!vtkShapeSimEmbeddingLists::Drop(this))
  {
    return undo(this->Failure);
  }
  {
    const std::string sql = std::string("SELECT ") + Columns + ", id FROM shapes ORDER BY id";
    Statement query(this->Database, sql.c_str());
    Statement insert(this->Database, "INSERT INTO embeddings(id, vector) VALUES(?, ?)");
    Statement meta(this->Database, "INSERT OR REPLACE INTO meta VALUES('embedding', ?)");
    if (!query || !insert || !meta)
    {
      return undo(sqlite3_errmsg(this->Database));
    }
    int rc;
    while ((rc = sqlite3_step(*query)) == SQLITE_ROW)
    {
      vtkShapeSimPackedEntry row;
      std::string reason;
      vtkSmartPointer<vtkImageData> image;
      if (!ReadRow(*query, row, reason) ||
          !(reason = CheckRow(row, this->Resolution, this->FileVersion)).empty() ||
          !(reason =
              DecodeDescriptor(row, this->Resolution, this->NumberOfBins, this->FileVersion, image))
             .empty())
      {
        return undo(CorruptEntry(row.Path, reason));
      }
      const std::string embedding = EmbeddingBlob(image, reason);
      if (embedding.empty())
      {
        return undo(CorruptEntry(row.Path, reason));
      }
      sqlite3_reset(*insert);
      sqlite3_bind_int64(*insert, 1, sqlite3_column_int64(*query, 12));
      sqlite3_bind_blob(
        *insert, 2, embedding.data(), static_cast<int>(embedding.size()), SQLITE_TRANSIENT);
      if (sqlite3_step(*insert) != SQLITE_DONE)
      {
        return undo(sqlite3_errmsg(this->Database));
      }
    }
    if (rc != SQLITE_DONE)
    {
      return undo(sqlite3_errmsg(this->Database));
    }
    sqlite3_bind_text(*meta, 1, specification.c_str(), -1, SQLITE_TRANSIENT);
    if (sqlite3_step(*meta) != SQLITE_DONE)
    {
      return undo(sqlite3_errmsg(this->Database));
    }
  }
  if (!this->Execute("RELEASE fill_embeddings"))
  {
    return undo(this->Failure);
  }
  // A rollback of the writer's transaction undoes this too: ReadMeta after
  // it would say so, and until then this object writes with the table.
  this->EmbeddingTable = true;
  this->EmbeddingSpecification = specification;
  return true;
}

bool vtkShapeSimShapeIndex::UpgradeCodes()
{
  if (this->FileVersion == FormatVersion)
  {
    return true;
  }
  const int from = this->FileVersion;
  // A savepoint, as FillEmbeddings: every row re-coded and the version
  // changed together, or nothing.
  if (!this->Execute("SAVEPOINT upgrade_codes"))
  {
    return false;
  }
  auto undo = [this, from](const std::string& message)
  {
    sqlite3_exec(this->Database,
      "ROLLBACK TO upgrade_codes; RELEASE upgrade_codes",
      nullptr,
      nullptr,
      nullptr);
    return this->Fail("cannot re-code the index's rows (format version " + std::to_string(from) +
                      " to " + std::to_string(FormatVersion) + "): " + message);
  };
  {
    // The ids first: rows are not rewritten under a running query of them.
    std::vector<long long> ids;
    Statement list(this->Database, "SELECT id FROM shapes ORDER BY id");
    if (!list)
    {
      return undo(sqlite3_errmsg(this->Database));
    }
    int rc;
    while ((rc = sqlite3_step(*list)) == SQLITE_ROW)
    {
      ids.push_back(sqlite3_column_int64(*list, 0));
    }
    if (rc != SQLITE_DONE)
    {
      return undo(sqlite3_errmsg(this->Database));
    }
    const std::string sql = std::string("SELECT ") + Columns + " FROM shapes WHERE id = ?";
    Statement query(this->Database, sql.c_str());
    Statement update(this->Database, "UPDATE shapes SET codes = ? WHERE id = ?");
    Statement meta(this->Database, "UPDATE meta SET value = ? WHERE key = 'version'");
    if (!query || !update || !meta)
    {
      return undo(sqlite3_errmsg(this->Database));
    }
    std::vector<unsigned char> codes;
    for (long long id : ids)
    {
      sqlite3_reset(*query);
      sqlite3_bind_int64(*query, 1, id);
      if (sqlite3_step(*query) != SQLITE_ROW)
      {
        return undo(sqlite3_errmsg(this->Database));
      }
      vtkShapeSimPackedEntry row;
      std::string reason;
      if (!ReadRow(*query, row, reason) ||
          !(reason = CheckRow(row, this->Resolution, from)).empty())
      {
        return undo(CorruptEntry(row.Path, reason));
      }
      codes.resize(static_cast<size_t>(row.CodesSize));
      if (!(reason = DecodeCodes(row, from, codes.data())).empty() ||
          !(reason = CheckCodes(codes.data(), codes.size(), this->NumberOfBins, row.Occupied))
             .empty())
      {
        return undo(CorruptEntry(row.Path, reason));
      }
      std::string packed;
      if (!vtkShapeSimExteriorCodeCoding::EncodeTiles(codes.data(), row.Dims, packed))
      {
        return undo("cannot compress the codes of " + row.Path);
      }
      sqlite3_reset(*update);
      sqlite3_bind_blob(*update, 1, packed.data(), static_cast<int>(packed.size()), SQLITE_STATIC);
      sqlite3_bind_int64(*update, 2, id);
      if (sqlite3_step(*update) != SQLITE_DONE)
      {
        return undo(sqlite3_errmsg(this->Database));
      }
    }
    const std::string version = std::to_string(FormatVersion);
    sqlite3_bind_text(*meta, 1, version.c_str(), -1, SQLITE_TRANSIENT);
    if (sqlite3_step(*meta) != SQLITE_DONE)
    {
      return undo(sqlite3_errmsg(this->Database));
    }
  }
  if (!this->Execute("RELEASE upgrade_codes"))
  {
    return undo(this->Failure);
  }
  // A rollback of the writer's transaction undoes this too (Rollback reads
  // the version again).
  this->FileVersion = FormatVersion;
  this->Recoded = true;
  return true;
}

int vtkShapeSimShapeIndex::ReadEmbeddings(vtkIdTypeArray* ids, vtkFloatArray* vectors)
{
  const PublicCall call(this);
  if (!ids || !vectors || !this->Database)
  {
    this->Fail(
      "ReadEmbeddings needs an open index and two arrays", vtkShapeSimErrorCode::InternalFailure);
    return -1;
  }
  ids->Initialize();
  vectors->Initialize();
  this->EmbeddingsNote.clear();
  if (!this->EmbeddingTable)
  {
    this->EmbeddingsNote = "the index has no embeddings (written before they were stored)";
    return 0;
  }
  const std::string specification = CurrentEmbeddingSpecification();
  if (this->EmbeddingSpecification != specification)
  {
    this->EmbeddingsNote = "the index's embeddings are '" + this->EmbeddingSpecification +
                           "', not '" + specification + "'";
    return 0;
  }
  vtkNew<vtkShapeSimShapeEmbedding> embedding;
  const int dimension = embedding->GetDimension();
  const size_t bytes = sizeof(float) * static_cast<size_t>(dimension);
  vectors->SetNumberOfComponents(dimension);
  // Every shape must have one (an older program may have replaced rows).
  Statement query(this->Database,
    "SELECT s.id, e.vector FROM shapes s LEFT JOIN embeddings e ON e.id = s.id ORDER BY s.id");
  Statement count(this->Database, "SELECT count(*) FROM embeddings");
  if (!query || !count || sqlite3_step(*count) != SQLITE_ROW)
  {
    this->Fail(std::string("corrupt index: ") + sqlite3_errmsg(this->Database));
    return -1;
  }
  const long long stored = sqlite3_column_int64(*count, 0);
  int rc;
  while ((rc = sqlite3_step(*query)) == SQLITE_ROW)
  {
    if (sqlite3_column_type(*query, 1) == SQLITE_NULL)
    {
      this->EmbeddingsNote =
        "the index's embeddings are incomplete (rows written by an older program)";
      ids->Initialize();
      vectors->Initialize();
      return 0;
    }
    if (sqlite3_column_type(*query, 1) != SQLITE_BLOB ||
        static_cast<size_t>(sqlite3_column_bytes(*query, 1)) != bytes)
    {
      this->Fail("corrupt index: an embedding is not " + std::to_string(dimension) + " floats");
      return -1;
    }
    ids->InsertNextValue(static_cast<vtkIdType>(sqlite3_column_int64(*query, 0)));
    float* to = vectors->WritePointer(vectors->GetNumberOfValues(), dimension);
    std::memcpy(to, sqlite3_column_blob(*query, 1), bytes);
    // Stored values lie in [0, 1]; a NaN would break the ANN's ordering.
    if (!std::all_of(to, to + dimension, [](float v) { return v >= 0.0f && v <= 1.0f; }))
    {
      this->Fail("corrupt index: an embedding has a value outside [0, 1]");
      return -1;
    }
  }
  if (rc != SQLITE_DONE)
  {
    this->Fail(std::string("corrupt index: ") + sqlite3_errmsg(this->Database));
    return -1;
  }
  if (stored != ids->GetNumberOfTuples())
  {
    this->EmbeddingsNote = "the index's embeddings are stale (rows replaced by an older program)";
    ids->Initialize();
    vectors->Initialize();
    return 0;
  }
  return 1;
}

long long vtkShapeSimShapeIndex::GetEntryPosition(vtkIdType id)
{
  std::vector<long long> positions;
  return this->GetEntryPositions({ static_cast<long long>(id) }, positions) ? positions[0] : -1;
}

bool vtkShapeSimShapeIndex::GetEntryPositions(const std::vector<long long>& ids,
  std::vector<long long>& positions)
{
  positions.assign(ids.size(), -1);
  if (!this->Database)
  {
    return false;
  }
  if (this->Reading && this->ReadingContiguous < 0)
  {
    // Two b-tree descents (min and max in one SELECT would scan the table);
    // with N distinct integer ids, max - min + 1 == N means every id between
    // is present.
    Statement range(
      this->Database, "SELECT (SELECT min(id) FROM shapes), (SELECT max(id) FROM shapes)");
    const long long entries = this->GetNumberOfEntries();
    this->ReadingContiguous = 0;
    if (range && sqlite3_step(*range) == SQLITE_ROW &&
        sqlite3_column_type(*range, 0) == SQLITE_INTEGER)
    {
      const long long first = sqlite3_column_int64(*range, 0);
      const long long last = sqlite3_column_int64(*range, 1);
      this->ReadingFirstId = first;
      this->ReadingContiguous = last >= first && last - first == entries - 1 ? 1 : 0;
    }
  }
  if (this->Reading && this->ReadingContiguous == 1)
  {
    const long long entries = this->GetNumberOfEntries();
    for (size_t i = 0; i < ids.size(); ++i)
    {
      const long long position = ids[i] - this->ReadingFirstId;
      positions[i] = position >= 0 && position < entries ? position : -1;
    }
    return true;
  }
  // Otherwise one pass over the row ids (SQLite reads them from the key's
  // covering index, ~0.1 s at 10^6 entries: a `count(*) WHERE id < ?` walks
  // the table's pages instead, 1.6 s there), each counted below every wanted
  // id above it.
  std::vector<long long> sorted(ids);
  std::sort(sorted.begin(), sorted.end());
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  std::vector<long long> below(sorted.size() + 1, 0);
  Statement scan(this->Database, "SELECT id FROM shapes");
  if (!scan)
  {
    return false;
  }
  std::vector<char> present(sorted.size(), 0);
  int code = SQLITE_ROW;
  while ((code = sqlite3_step(*scan)) == SQLITE_ROW)
  {
    const long long id = sqlite3_column_int64(*scan, 0);
    const auto above = std::upper_bound(sorted.begin(), sorted.end(), id);
    ++below[static_cast<size_t>(above - sorted.begin())];
    if (above != sorted.begin() && *(above - 1) == id)
    {
      present[static_cast<size_t>(above - sorted.begin()) - 1] = 1;
    }
  }
  if (code != SQLITE_DONE)
  {
    return false;
  }
  // below[j]: ids below sorted[j] and at or above sorted[j - 1]; summed, the
  // position of sorted[j].
  long long sum = 0;
  std::vector<long long> position(sorted.size());
  for (size_t j = 0; j < sorted.size(); ++j)
  {
    sum += below[j];
    position[j] = present[j] ? sum : -1;
  }
  for (size_t i = 0; i < ids.size(); ++i)
  {
    positions[i] = position[static_cast<size_t>(
      std::lower_bound(sorted.begin(), sorted.end(), ids[i]) - sorted.begin())];
  }
  return true;
}

bool vtkShapeSimShapeIndexRows::ReadPackedById(vtkShapeSimShapeIndex* self,
  const std::vector<long long>& ids,
  std::vector<vtkShapeSimPackedEntry>& rows)
{
  const vtkShapeSimShapeIndex::PublicCall call(self);
  rows.clear();
  const std::string sql = std::string("SELECT ") + Columns + ", id FROM shapes WHERE id = ?";
  Statement query(self->Database, sql.c_str());
  if (!query)
  {
    return self->Fail(std::string("corrupt index: ") + sqlite3_errmsg(self->Database));
  }
  for (long long id : ids)
  {
    sqlite3_reset(*query);
    sqlite3_bind_int64(*query, 1, id);
    const int rc = sqlite3_step(*query);
    if (rc == SQLITE_DONE)
    {
      continue;
    }
    vtkShapeSimPackedEntry row;
    std::string reason;
    if (rc != SQLITE_ROW)
    {
      return self->Fail(std::string("corrupt index: ") + sqlite3_errmsg(self->Database));
    }
    if (!ReadRow(*query, row, reason))
    {
      return self->Fail(CorruptEntry(row.Path, reason));
    }
    row.Id = sqlite3_column_int64(*query, 12);
    rows.push_back(std::move(row));
  }
  return true;
}

void vtkShapeSimShapeIndexRows::ReadEmbeddingsByKey(vtkShapeSimShapeIndex* self,
  const std::vector<std::string>& keys,
  int dimension,
  std::vector<float>& vectors,
  std::vector<bool>& found)
{
  const size_t size = static_cast<size_t>(std::max(dimension, 0));
  vectors.assign(keys.size() * size, 0.0f);
  found.assign(keys.size(), false);
  if (!self->Database || !self->EmbeddingTable || size == 0)
  {
    return;
  }
  Statement query(self->Database,
    "SELECT e.vector FROM shapes s JOIN embeddings e ON e.id = s.id WHERE s.key = ?");
  for (size_t i = 0; query && i < keys.size(); ++i)
  {
    sqlite3_reset(*query);
    sqlite3_bind_text(*query, 1, keys[i].c_str(), -1, SQLITE_TRANSIENT);
    if (sqlite3_step(*query) != SQLITE_ROW || sqlite3_column_type(*query, 0) != SQLITE_BLOB ||
        static_cast<size_t>(sqlite3_column_bytes(*query, 0)) != sizeof(float) * size)
    {
      continue;
    }
    const auto* bytes = static_cast<const char*>(sqlite3_column_blob(*query, 0));
    float* v = vectors.data() + i * size;
    std::memcpy(v, bytes, sizeof(float) * size);
    found[i] = std::all_of(v, v + size, [](float x) { return std::isfinite(x); });
    if (!found[i])
    {
      std::fill(v, v + size, 0.0f);
    }
  }
}

//------------------------------------------------------------------------------
bool vtkShapeSimShapeIndexRows::ReadEntries(vtkShapeSimShapeIndex* self,
  std::vector<vtkShapeSimIndexEntry>& entries,
  bool withDescriptors)
{
  const vtkShapeSimShapeIndex::PublicCall call(self);
  entries.clear();
  const std::string sql = withDescriptors
                            ? std::string("SELECT ") + Columns + " FROM shapes ORDER BY id"
                            : std::string("SELECT path, key, hash FROM shapes ORDER BY id");
  Statement query(self->Database, sql.c_str());
  if (!query)
  {
    return self->Fail(std::string("corrupt index: ") + sqlite3_errmsg(self->Database));
  }
  std::vector<vtkShapeSimPackedEntry> rows;
  int rc;
  while ((rc = sqlite3_step(*query)) == SQLITE_ROW)
  {
    vtkShapeSimPackedEntry row;
    if (withDescriptors)
    {
      std::string reason;
      if (!ReadRow(*query, row, reason) ||
          !(reason = CheckRow(row, self->Resolution, self->FileVersion)).empty())
      {
        return self->Fail(CorruptEntry(row.Path, reason));
      }
    }
    else
    {
      row.Path = Column(*query, 0);
      row.Key = Column(*query, 1);
      row.Hash = Column(*query, 2);
    }
    rows.push_back(std::move(row));
  }
  if (rc != SQLITE_DONE)
  {
    return self->Fail(std::string("corrupt index: ") + sqlite3_errmsg(self->Database));
  }
  if (!withDescriptors)
  {
    for (vtkShapeSimPackedEntry& row : rows)
    {
      entries.push_back({ std::move(row.Path), std::move(row.Key), std::move(row.Hash), nullptr });
    }
    return true;
  }

  // Decompression is the bulk of reading: in parallel.
  std::vector<std::string> problems(rows.size());
  std::vector<vtkSmartPointer<vtkImageData>> images(rows.size());
  const int resolution = self->Resolution, bins = self->NumberOfBins, version = self->FileVersion;
  vtkSMPTools::For(0,
    static_cast<vtkIdType>(rows.size()),
    [&](vtkIdType begin, vtkIdType end)
    {
      for (vtkIdType r = begin; r < end; ++r)
      {
        vtkShapeSimPackedEntry& row = rows[r];
        const std::string wrong = DecodeDescriptor(row, resolution, bins, version, images[r]);
        if (!wrong.empty())
        {
          problems[r] = CorruptEntry(row.Path, wrong);
          continue;
        }
        std::string().swap(row.Codes);
      }
    });
  for (const std::string& problem : problems)
  {
    if (!problem.empty())
    {
      return self->Fail(problem);
    }
  }
  for (size_t r = 0; r < rows.size(); ++r)
  {
    entries.push_back(
      { std::move(rows[r].Path), std::move(rows[r].Key), std::move(rows[r].Hash), images[r] });
  }
  return true;
}

//------------------------------------------------------------------------------
bool vtkShapeSimShapeIndexRows::ReadPacked(vtkShapeSimShapeIndex* self,
  size_t batch,
  const std::function<bool(std::vector<vtkShapeSimPackedEntry>&)>& consume)
{
  const vtkShapeSimShapeIndex::PublicCall call(self);
  const std::string sql = std::string("SELECT ") + Columns + " FROM shapes ORDER BY id";
  Statement query(self->Database, sql.c_str());
  if (!query)
  {
    return self->Fail(std::string("corrupt index: ") + sqlite3_errmsg(self->Database));
  }
  std::vector<vtkShapeSimPackedEntry> rows;
  rows.reserve(batch);
  int rc;
  while ((rc = sqlite3_step(*query)) == SQLITE_ROW)
  {
    vtkShapeSimPackedEntry row;
    std::string reason;
    if (!ReadRow(*query, row, reason))
    {
      return self->Fail(CorruptEntry(row.Path, reason));
    }
    rows.push_back(std::move(row));
    if (rows.size() == batch)
    {
      if (!consume(rows))
      {
        return true;
      }
      rows.clear();
    }
  }
  if (rc != SQLITE_DONE)
  {
    return self->Fail(std::string("corrupt index: ") + sqlite3_errmsg(self->Database));
  }
  if (!rows.empty())
  {
    consume(rows);
  }
  return true;
}

bool vtkShapeSimShapeIndexRows::Unpack(const vtkShapeSimShapeIndex* self,
  const vtkShapeSimPackedEntry& row,
  vtkShapeSimPreparedShape& shape,
  std::string* error)
{
  auto fail = [&](const std::string& reason)
  {
    if (error)
    {
      *error = CorruptEntry(row.Path, reason);
    }
    return false;
  };
  // Everything that sizes an allocation or feeds the score is checked
  // before it is used.
  std::string wrong = CheckRow(row, self->Resolution, self->FileVersion);
  if (!wrong.empty())
  {
    return fail(wrong);
  }
  vtkShapeSimPendingCodes& pending = shape.Pending;
  size_t listFrom = 0, listTo = static_cast<size_t>(row.CodesSize);
  if (self->FileVersion >= 4)
  {
    // Only the tiles with inside codes now (the voxel lists); the others
    // when a score reads them (vtkShapeSimPendingCodes). Until then they
    // hold the saturated count: a constant tile of it is already right.
    pending.Blob.assign(row.Codes);
    std::copy(row.Dims, row.Dims + 3, pending.Dims);
    wrong = vtkShapeSimExteriorCodeCoding::ParseTiles(pending);
    if (!wrong.empty())
    {
      return fail(wrong);
    }
    // Until a tile is decoded it holds the saturated count: a constant tile
    // of it is already right. (The fill also brings the box into the cache
    // that the pose search's reads then hit: not filling it, and clearing
    // only the last entry's inside codes instead, made the re-rank slower.)
    const auto saturated = static_cast<unsigned char>(self->NumberOfBins);
    shape.Codes.assign(static_cast<size_t>(row.CodesSize), saturated);
    size_t first = shape.Codes.size(), last = 0;
    for (size_t t = 0; t < pending.Kind.size(); ++t)
    {
      const unsigned char kind = pending.Kind[t];
      if (kind == vtkShapeSimExteriorCodeCoding::TileConstant && pending.Value[t] == saturated)
      {
        pending.Ready[t] = 1;
        --pending.Remaining;
      }
      else if (kind == vtkShapeSimExteriorCodeCoding::TileInside ||
               (kind == vtkShapeSimExteriorCodeCoding::TileConstant &&
                 pending.Value[t] == InsideCode))
      {
        if (!vtkShapeSimExteriorCodeCoding::DecodeTile(pending, t, shape.Codes.data()))
        {
          shape.Codes.clear();
          shape.Voxels.clear();
          return fail(pending.Error);
        }
        size_t from[3], to[3];
        vtkShapeSimExteriorCodeCoding::TileBounds(pending, t, from, to);
        first = std::min(
          first, (from[2] * static_cast<size_t>(row.Dims[1]) + from[1]) * row.Dims[0] + from[0]);
        last = std::max(
          last, ((to[2] - 1) * static_cast<size_t>(row.Dims[1]) + to[1] - 1) * row.Dims[0] + to[0]);
      }
    }
    listFrom = first;
    listTo = last;
  }
  else
  {
    pending.Remaining = 0;
    pending.Error.clear();
    shape.Codes.resize(static_cast<size_t>(row.CodesSize));
    wrong = DecodeCodes(row, self->FileVersion, shape.Codes.data());
    if (!wrong.empty())
    {
      shape.Codes.clear(); // partly written: its inside codes are not its lists'
      shape.Voxels.clear();
      return fail(wrong);
    }
  }
  for (int a = 0; a < 3; ++a)
  {
    shape.Half[a] = row.Dims[a] / 2;
  }
  std::memcpy(shape.CanonicalMatrix, row.Canonical.data(), sizeof(shape.CanonicalMatrix));
  std::memcpy(shape.Moments, row.Moments.data(), sizeof(shape.Moments));
  shape.Volume = row.Volume;
  shape.Resolution = self->Resolution;
  shape.NumberOfBins = self->NumberOfBins;
  // The voxel lists count the inside codes anyway; the codes' range is not
  // checked here (a pass over every code costs about as much as decoding
  // them, and the matcher indexes nothing by a code: one out of range only
  // raises that entry's score; ReadEntries does check it).
  if (!vtkShapeSimDescriptorMatching::BuildVoxelLists(shape, 1024, 2048, listFrom, listTo) ||
      static_cast<long long>(shape.CountOccupied()) != row.Occupied)
  {
    shape.Codes.clear(); // its inside codes are not its voxel lists'
    shape.Voxels.clear();
    return fail(std::to_string(shape.CountOccupied()) + " occupied voxels, not the stored " +
                std::to_string(row.Occupied));
  }
  return true;
}

bool vtkShapeSimShapeIndexRows::CheckPending(const vtkShapeSimPackedEntry& row,
  const vtkShapeSimPreparedShape& shape,
  std::string* error)
{
  if (shape.Pending.Error.empty())
  {
    return true;
  }
  if (error)
  {
    *error = CorruptEntry(row.Path, shape.Pending.Error);
  }
  return false;
}

//------------------------------------------------------------------------------
std::string vtkShapeSimShapeIndex::HashFile(const std::string& path)
{
  std::ifstream file(path, std::ios::binary);
  if (!file)
  {
    return std::string();
  }
  vtksysMD5* md5 = vtksysMD5_New();
  vtksysMD5_Initialize(md5);
  std::vector<char> buffer(1 << 20);
  while (file)
  {
    file.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const std::streamsize got = file.gcount();
    if (got > 0)
    {
      vtksysMD5_Append(
        md5, reinterpret_cast<const unsigned char*>(buffer.data()), static_cast<int>(got));
    }
  }
  char hex[33] = { 0 };
  vtksysMD5_FinalizeHex(md5, hex);
  vtksysMD5_Delete(md5);
  return std::string(hex, 32);
}

void vtkShapeSimShapeIndex::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Path: " << this->Path << "\n";
  os << indent << "Resolution: " << this->Resolution << "\n";
  os << indent << "NumberOfBins: " << this->NumberOfBins << "\n";
  os << indent << "FileFormatVersion: " << this->FileVersion << "\n";
  os << indent << "ListThreshold: " << this->ListThreshold << "\n";
  os << indent << "ListGrowth: " << this->ListGrowth << "\n";
  os << indent << "LockTimeout: " << this->LockTimeout << "\n";
  os << indent << "ErrorCode: " << this->ErrorCode << "\n";
}

//------------------------------------------------------------------------------
bool vtkShapeSimShapeIndex::PutDescriptor(const char* path,
  const char* key,
  const char* hash,
  vtkImageData* descriptor)
{
  const PublicCall call(this);
  if (!path || !key || !hash || !descriptor)
  {
    return this->Fail("PutDescriptor needs a path, a key, a hash and a descriptor",
      vtkShapeSimErrorCode::InternalFailure);
  }
  // Outside Begin() on an existing index the row gets a transaction of its
  // own, so its embedding list (and every other guarantee of a writer) is
  // updated with it; a created index is only published at Commit().
  if (this->Database && this->TemporaryPath.empty() && sqlite3_get_autocommit(this->Database))
  {
    if (!this->Begin())
    {
      return false;
    }
    if (!vtkShapeSimShapeIndexRows::Put(this, { path, key, hash, descriptor }))
    {
      this->Rollback();
      return false;
    }
    return this->Commit();
  }
  return vtkShapeSimShapeIndexRows::Put(this, { path, key, hash, descriptor });
}

void vtkShapeSimShapeIndexRows::ToTable(const std::vector<vtkShapeSimIndexEntry>& read,
  vtkTable* entries,
  vtkMultiBlockDataSet* descriptors)
{
  vtkNew<vtkStringArray> paths, keys, hashes;
  paths->SetName("path");
  keys->SetName("key");
  hashes->SetName("hash");
  for (const vtkShapeSimIndexEntry& entry : read)
  {
    paths->InsertNextValue(entry.Path);
    keys->InsertNextValue(entry.Key);
    hashes->InsertNextValue(entry.Hash);
  }
  entries->Initialize();
  entries->AddColumn(paths);
  entries->AddColumn(keys);
  entries->AddColumn(hashes);
  if (descriptors)
  {
    descriptors->Initialize();
    descriptors->SetNumberOfBlocks(static_cast<unsigned int>(read.size()));
    for (size_t e = 0; e < read.size(); ++e)
    {
      const auto block = static_cast<unsigned int>(e);
      descriptors->SetBlock(block, read[e].Descriptor);
      descriptors->GetMetaData(block)->Set(vtkCompositeDataSet::NAME(), read[e].Path.c_str());
    }
  }
}

bool vtkShapeSimShapeIndex::ReadEntries(vtkTable* entries, vtkMultiBlockDataSet* descriptors)
{
  const PublicCall call(this);
  if (!entries)
  {
    return this->Fail("ReadEntries needs a table", vtkShapeSimErrorCode::InternalFailure);
  }
  std::vector<vtkShapeSimIndexEntry> read;
  if (!vtkShapeSimShapeIndexRows::ReadEntries(this, read, descriptors != nullptr))
  {
    return false;
  }
  vtkShapeSimShapeIndexRows::ToTable(read, entries, descriptors);
  return true;
}
