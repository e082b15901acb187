#include "vtkShapeSimShapeIndex.h"

#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkLZ4DataCompressor.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkSMPTools.h"
#include "vtkUnsignedCharArray.h"
#include <vtksys/MD5.h>
#include <vtksys/SystemTools.hxx>

#include <sqlite3.h>

#include <cstring>
#include <fstream>

vtkStandardNewMacro(vtkShapeSimShapeIndex);

namespace
{
const char* const FormatName = "shapesim-index";

// RAII for one prepared statement.
class Statement
{
public:
  Statement(sqlite3* db, const char* sql)
  {
    if (sqlite3_prepare_v2(db, sql, -1, &this->Handle, nullptr) != SQLITE_OK)
    {
      this->Handle = nullptr;
    }
  }
  ~Statement() { sqlite3_finalize(this->Handle); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  sqlite3_stmt* operator*() const { return this->Handle; }
  explicit operator bool() const { return this->Handle != nullptr; }

private:
  sqlite3_stmt* Handle = nullptr;
};

std::string BlobOf(const double* values, int count)
{
  return std::string(reinterpret_cast<const char*>(values), sizeof(double) * count);
}

// A row read from `shapes`, before decompression.
struct RawRow
{
  vtkShapeSimShapeIndex::Entry Entry;
  int Dims[3] = { 0, 0, 0 };
  double Volume = 0.0;
  std::string Canonical, Moments, Codes;
  long long CodesSize = 0;
  long long Occupied = 0;
};

std::string Column(sqlite3_stmt* s, int i)
{
  const void* data = sqlite3_column_blob(s, i);
  const int size = sqlite3_column_bytes(s, i);
  return data ? std::string(static_cast<const char*>(data), size) : std::string();
}
}

//------------------------------------------------------------------------------
vtkShapeSimShapeIndex::vtkShapeSimShapeIndex() = default;

vtkShapeSimShapeIndex::~vtkShapeSimShapeIndex()
{
  this->Close();
}

bool vtkShapeSimShapeIndex::Fail(const std::string& message)
{
  this->ErrorMessage = message;
  return false;
}

bool vtkShapeSimShapeIndex::Execute(const char* sql)
{
  char* message = nullptr;
  if (sqlite3_exec(this->Database, sql, nullptr, nullptr, &message) != SQLITE_OK)
  {
    const std::string text = message ? message : "unknown SQLite error";
    sqlite3_free(message);
    return this->Fail(text);
  }
  return true;
}

void vtkShapeSimShapeIndex::Close()
{
  if (this->Database)
  {
    // Closing inside an open transaction rolls it back.
    sqlite3_close_v2(this->Database);
    this->Database = nullptr;
  }
}

//------------------------------------------------------------------------------
bool vtkShapeSimShapeIndex::Open(const std::string& path, bool writable)
{
  this->Close();
  this->Path = path;
  if (!vtksys::SystemTools::FileExists(path, true))
  {
    return this->Fail(vtksys::SystemTools::FileIsDirectory(path) ? "is a directory, not an index"
                                                                 : "no such index file");
  }
  const int flags = writable ? SQLITE_OPEN_READWRITE : SQLITE_OPEN_READONLY;
  if (sqlite3_open_v2(path.c_str(), &this->Database, flags, nullptr) != SQLITE_OK)
  {
    const std::string message = this->Database ? sqlite3_errmsg(this->Database) : "cannot open";
    this->Close();
    return this->Fail("cannot open the index: " + message);
  }
  sqlite3_busy_timeout(this->Database, 10000);
  if (!this->ReadMeta())
  {
    this->Close();
    return false;
  }
  return true;
}

bool vtkShapeSimShapeIndex::ReadMeta()
{
  Statement query(this->Database, "SELECT key, value FROM meta");
  if (!query)
  {
    const int code = sqlite3_errcode(this->Database);
    if (code == SQLITE_NOTADB || code == SQLITE_CORRUPT)
    {
      return this->Fail("not a ShapeSim index: not a SQLite database, or a corrupt one");
    }
    return this->Fail(std::string("not a ShapeSim index (") + sqlite3_errmsg(this->Database) + ")");
  }
  std::string format, version, resolution, bins;
  int rc;
  while ((rc = sqlite3_step(*query)) == SQLITE_ROW)
  {
    const std::string key = reinterpret_cast<const char*>(sqlite3_column_text(*query, 0));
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
  }
  if (rc != SQLITE_DONE)
  {
    return this->Fail(std::string("not a ShapeSim index: ") + sqlite3_errmsg(this->Database));
  }
  if (format != FormatName)
  {
    return this->Fail("not a ShapeSim index (a SQLite database of another kind)");
  }
  if (version != std::to_string(FormatVersion))
  {
    return this->Fail("index format version " + version + ", this program reads version " +
                      std::to_string(FormatVersion) + ": rebuild the index");
  }
  try
  {
    this->Resolution = std::stoi(resolution);
    this->NumberOfBins = std::stoi(bins);
  }
  catch (const std::exception&)
  {
    return this->Fail("corrupt index: resolution or bins missing");
  }
  Statement shapes(this->Database, "SELECT count(*) FROM shapes");
  if (!shapes || sqlite3_step(*shapes) != SQLITE_ROW)
  {
    return this->Fail("corrupt index: no readable shapes table");
  }
  return true;
}

bool vtkShapeSimShapeIndex::Create(const std::string& path, int resolution, int numberOfBins)
{
  this->Close();
  this->Path = path;
  if (vtksys::SystemTools::PathExists(path))
  {
    return this->Fail("exists already");
  }
  if (sqlite3_open_v2(
        path.c_str(), &this->Database, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK)
  {
    const std::string message = this->Database ? sqlite3_errmsg(this->Database) : "cannot create";
    this->Close();
    return this->Fail("cannot create the index: " + message);
  }
  const std::string sql =
    std::string("BEGIN;"
                "CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT);"
                "CREATE TABLE shapes(id INTEGER PRIMARY KEY, path TEXT NOT NULL,"
                " key TEXT NOT NULL UNIQUE, hash TEXT NOT NULL, volume REAL,"
                " nx INTEGER, ny INTEGER, nz INTEGER, canonical BLOB,"
                " moments BLOB, occupied INTEGER, codes BLOB, codes_size INTEGER);"
                "INSERT INTO meta VALUES('format','") +
    FormatName + "');INSERT INTO meta VALUES('version','" + std::to_string(FormatVersion) +
    "');INSERT INTO meta VALUES('resolution','" + std::to_string(resolution) +
    "');INSERT INTO meta VALUES('bins','" + std::to_string(numberOfBins) + "');COMMIT;";
  if (!this->Execute(sql.c_str()))
  {
    const std::string message = this->ErrorMessage;
    this->Close();
    vtksys::SystemTools::RemoveFile(path);
    return this->Fail("cannot create the index: " + message);
  }
  this->Resolution = resolution;
  this->NumberOfBins = numberOfBins;
  return true;
}

bool vtkShapeSimShapeIndex::Begin()
{
  return this->Execute("BEGIN IMMEDIATE");
}

bool vtkShapeSimShapeIndex::Commit()
{
  return this->Execute("COMMIT");
}

void vtkShapeSimShapeIndex::Rollback()
{
  if (this->Database && !sqlite3_get_autocommit(this->Database))
  {
    this->Execute("ROLLBACK");
  }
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
    return reinterpret_cast<const char*>(sqlite3_column_text(*query, 0));
  }
  return std::string();
}

long long vtkShapeSimShapeIndex::GetNumberOfEntries()
{
  Statement query(this->Database, "SELECT count(*) FROM shapes");
  return query && sqlite3_step(*query) == SQLITE_ROW ? sqlite3_column_int64(*query, 0) : 0;
}

bool vtkShapeSimShapeIndex::Put(const Entry& entry)
{
  vtkImageData* descriptor = entry.Descriptor;
  auto* codes = descriptor ? vtkUnsignedCharArray::SafeDownCast(
                               descriptor->GetPointData()->GetArray("ExteriorBin"))
                           : nullptr;
  vtkFieldData* fd = descriptor ? descriptor->GetFieldData() : nullptr;
  if (!codes || !fd->GetArray("CanonicalMatrix") || !fd->GetArray("CanonicalMoments") ||
      !fd->GetArray("Volume") || !fd->GetArray("OccupiedVoxels"))
  {
    return this->Fail("not a shape descriptor");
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
  vtkNew<vtkLZ4DataCompressor> compressor;
  const size_t rawSize = static_cast<size_t>(codes->GetNumberOfValues());
  std::string packed(compressor->GetMaximumCompressionSpace(rawSize), '\0');
  const size_t packedSize = compressor->Compress(
    codes->GetPointer(0), rawSize, reinterpret_cast<unsigned char*>(&packed[0]), packed.size());
  if (packedSize == 0)
  {
    return this->Fail("cannot compress the descriptor");
  }
  packed.resize(packedSize);
  int dims[3];
  descriptor->GetDimensions(dims);

  Statement insert(this->Database,
    "INSERT OR REPLACE INTO shapes(path, key, hash, volume, nx, ny, nz, canonical, moments,"
    " occupied, codes, codes_size) VALUES(?,?,?,?,?,?,?,?,?,?,?,?)");
  if (!insert)
  {
    return this->Fail(sqlite3_errmsg(this->Database));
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
    return this->Fail(sqlite3_errmsg(this->Database));
  }
  return true;
}

//------------------------------------------------------------------------------
bool vtkShapeSimShapeIndex::ReadEntries(std::vector<Entry>& entries, bool withDescriptors)
{
  entries.clear();
  Statement query(this->Database,
    withDescriptors ? "SELECT path, key, hash, volume, nx, ny, nz, canonical, moments, occupied,"
                      " codes, codes_size FROM shapes ORDER BY id"
                    : "SELECT path, key, hash FROM shapes ORDER BY id");
  if (!query)
  {
    return this->Fail(std::string("corrupt index: ") + sqlite3_errmsg(this->Database));
  }
  std::vector<RawRow> rows;
  int rc;
  while ((rc = sqlite3_step(*query)) == SQLITE_ROW)
  {
    RawRow row;
    row.Entry.Path = Column(*query, 0);
    row.Entry.Key = Column(*query, 1);
    row.Entry.Hash = Column(*query, 2);
    if (withDescriptors)
    {
      row.Volume = sqlite3_column_double(*query, 3);
      for (int a = 0; a < 3; ++a)
      {
        row.Dims[a] = sqlite3_column_int(*query, 4 + a);
      }
      row.Canonical = Column(*query, 7);
      row.Moments = Column(*query, 8);
      row.Occupied = sqlite3_column_int64(*query, 9);
      row.Codes = Column(*query, 10);
      row.CodesSize = sqlite3_column_int64(*query, 11);
    }
    rows.push_back(std::move(row));
  }
  if (rc != SQLITE_DONE)
  {
    return this->Fail(std::string("corrupt index: ") + sqlite3_errmsg(this->Database));
  }
  if (!withDescriptors)
  {
    for (RawRow& row : rows)
    {
      entries.push_back(std::move(row.Entry));
    }
    return true;
  }

  // Decompression is the bulk of reading: in parallel.
  std::vector<std::string> problems(rows.size());
  const int resolution = this->Resolution, bins = this->NumberOfBins;
  vtkSMPTools::For(0,
    static_cast<vtkIdType>(rows.size()),
    [&](vtkIdType begin, vtkIdType end)
    {
      vtkNew<vtkLZ4DataCompressor> compressor;
      for (vtkIdType r = begin; r < end; ++r)
      {
        RawRow& row = rows[r];
        const double voxels = static_cast<double>(row.Dims[0]) * row.Dims[1] * row.Dims[2];
        if (row.Dims[0] < 2 || row.Dims[1] < 2 || row.Dims[2] < 2 || voxels != row.CodesSize ||
            row.Canonical.size() != 16 * sizeof(double) || row.Moments.size() != 3 * sizeof(double))
        {
          problems[r] = "corrupt index entry for " + row.Entry.Path;
          continue;
        }
        vtkNew<vtkUnsignedCharArray> codes;
        codes->SetName("ExteriorBin");
        codes->SetNumberOfValues(row.CodesSize);
        if (compressor->Uncompress(reinterpret_cast<const unsigned char*>(row.Codes.data()),
              row.Codes.size(),
              codes->GetPointer(0),
              static_cast<size_t>(row.CodesSize)) != static_cast<size_t>(row.CodesSize))
        {
          problems[r] = "corrupt index entry for " + row.Entry.Path + " (codes do not decompress)";
          continue;
        }
        auto image = vtkSmartPointer<vtkImageData>::New();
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
        row.Entry.Descriptor = image;
      }
    });
  for (const std::string& problem : problems)
  {
    if (!problem.empty())
    {
      return this->Fail(problem);
    }
  }
  for (RawRow& row : rows)
  {
    entries.push_back(std::move(row.Entry));
  }
  return true;
}

//------------------------------------------------------------------------------
bool vtkShapeSimShapeIndex::ReadPacked(size_t batch,
  const std::function<bool(std::vector<PackedEntry>&)>& consume)
{
  Statement query(this->Database,
    "SELECT path, key, hash, volume, nx, ny, nz, canonical, moments, occupied, codes, codes_size"
    " FROM shapes ORDER BY id");
  if (!query)
  {
    return this->Fail(std::string("corrupt index: ") + sqlite3_errmsg(this->Database));
  }
  std::vector<PackedEntry> rows;
  rows.reserve(batch);
  int rc;
  while ((rc = sqlite3_step(*query)) == SQLITE_ROW)
  {
    PackedEntry row;
    row.Path = Column(*query, 0);
    row.Key = Column(*query, 1);
    row.Hash = Column(*query, 2);
    row.Volume = sqlite3_column_double(*query, 3);
    for (int a = 0; a < 3; ++a)
    {
      row.Dims[a] = sqlite3_column_int(*query, 4 + a);
    }
    row.Canonical = Column(*query, 7);
    row.Moments = Column(*query, 8);
    row.Occupied = sqlite3_column_int64(*query, 9);
    row.Codes = Column(*query, 10);
    row.CodesSize = sqlite3_column_int64(*query, 11);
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
    return this->Fail(std::string("corrupt index: ") + sqlite3_errmsg(this->Database));
  }
  if (!rows.empty())
  {
    consume(rows);
  }
  return true;
}

bool vtkShapeSimShapeIndex::Unpack(const PackedEntry& row,
  vtkShapeSimDescriptorMatcher::Shape& shape,
  std::string* error) const
{
  auto fail = [&](const std::string& message)
  {
    if (error)
    {
      *error = "corrupt index entry for " + row.Path + message;
    }
    return false;
  };
  const double voxels = static_cast<double>(row.Dims[0]) * row.Dims[1] * row.Dims[2];
  if (row.Dims[0] < 2 || row.Dims[1] < 2 || row.Dims[2] < 2 || row.Dims[0] % 2 || row.Dims[1] % 2 ||
      row.Dims[2] % 2 || voxels != static_cast<double>(row.CodesSize) ||
      row.Canonical.size() != 16 * sizeof(double) || row.Moments.size() != 3 * sizeof(double))
  {
    return fail("");
  }
  shape.Codes.resize(static_cast<size_t>(row.CodesSize));
  vtkNew<vtkLZ4DataCompressor> compressor;
  if (compressor->Uncompress(reinterpret_cast<const unsigned char*>(row.Codes.data()),
        row.Codes.size(),
        shape.Codes.data(),
        shape.Codes.size()) != shape.Codes.size())
  {
    return fail(" (codes do not decompress)");
  }
  for (int a = 0; a < 3; ++a)
  {
    shape.Half[a] = row.Dims[a] / 2;
  }
  std::memcpy(shape.CanonicalMatrix, row.Canonical.data(), sizeof(shape.CanonicalMatrix));
  std::memcpy(shape.Moments, row.Moments.data(), sizeof(shape.Moments));
  shape.Volume = row.Volume;
  shape.Resolution = this->Resolution;
  shape.NumberOfBins = this->NumberOfBins;
  if (!vtkShapeSimDescriptorMatcher::BuildVoxelLists(shape))
  {
    return fail(" (no occupied voxel)");
  }
  return true;
}

//------------------------------------------------------------------------------
std::string vtkShapeSimShapeIndex::HashFile(const std::string& path, std::string* error)
{
  std::ifstream file(path, std::ios::binary);
  if (!file)
  {
    if (error)
    {
      *error = "cannot be read";
    }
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
}
