#include "ShapeSimApp.h"
#include "vtkShapeSimOutputWindow.h"

#include "vtkAlgorithm.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkStringArray.h"
#include "vtkTable.h"
#include "vtkXMLImageDataWriter.h"
#include "vtkXMLWriter.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <random>
#include <sstream>
#include <system_error>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

namespace shapesim
{
void AddCommonOptions(CLI::App* sub, CommonOptions& options)
{
  sub->add_flag("--json", options.Json, "Print one JSON object on stdout");
  sub->add_flag("-q,--quiet", options.Quiet, "No log lines on stderr");
  sub->add_flag_callback(
    "-v,--verbose",
    [&options]()
    {
      options.Verbose = true;
      vtkShapeSimOutputWindow::GetCapturingInstance()->SetFoldIntoErrors(true);
    },
    "Add VTK's own last message to an error line");
}

std::string JsonText(const nlohmann::json& object, int indent)
{
  // Non-finite numbers would make invalid JSON; nlohmann writes them as null.
  return object.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

void PrintJson(const nlohmann::json& object)
{
  std::cout << JsonText(object) << std::endl;
}

void Log(const CommonOptions& options, const std::string& line)
{
  if (!options.Quiet)
  {
    std::cerr << "shapesim: " << line << std::endl;
  }
}

namespace
{
namespace fs = std::filesystem;

const std::string TemporaryPrefix = ".shapesim-tmp-";

std::string ErrnoText(int error)
{
  return std::strerror(error);
}

std::string FileSystemText(const std::error_code& error)
{
  return error.message();
}

// This machine's name, without '-' (which separates the fields of a
// temporary's name). Temporaries of other machines sharing the folder are
// never judged stale: their pids mean nothing here.
const std::string& HostTag()
{
  static const std::string tag = []
  {
    char name[256] = {};
    std::string host = gethostname(name, sizeof(name) - 1) == 0 ? name : "";
    std::replace(host.begin(), host.end(), '-', '_');
    return host.empty() ? std::string("host") : host;
  }();
  return tag;
}

}

std::filesystem::path TemporaryBeside(const std::filesystem::path& target)
{
  static std::mt19937_64 generator(std::random_device{}());
  std::ostringstream name;
  name << TemporaryPrefix << HostTag() << "-" << getpid() << "-" << std::hex
       << (generator() & 0xffffffffu)
       << "-"
       // NAME_MAX is 255 bytes: a long name is cut, keeping its extension.
       << target.stem().string().substr(0, 100) << target.extension().string().substr(0, 20);
  return target.parent_path() / name.str();
}

namespace
{

fs::path DirectoryOf(const fs::path& path)
{
  return path.has_parent_path() ? path.parent_path() : fs::path(".");
}

// Makes renames and new entries in `directory` durable; best effort, as not
// every file system supports fsync on a directory.
void SyncDirectory(const fs::path& directory)
{
  const int fd = open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0)
  {
    fsync(fd);
    close(fd);
  }
}

// Writes `bytes` into the new file `file`, flushes it to disk and checks that
// all of it is there; on failure removes `file` and throws an OutputError
// naming `shown`, the path the user asked for.
void WriteNewFile(const fs::path& file, const std::string& bytes, const std::string& shown)
{
  const int fd = open(file.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0)
  {
    throw OutputError(shown, ErrnoText(errno));
  }
  auto fail = [&](const std::string& reason)
  {
    close(fd);
    unlink(file.c_str());
    throw OutputError(shown, reason);
  };
  size_t done = 0;
  while (done < bytes.size())
  {
    const ssize_t n = write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR)
    {
      continue;
    }
    if (n <= 0)
    {
      fail(n < 0 ? ErrnoText(errno) : ErrnoText(EIO));
    }
    done += static_cast<size_t>(n);
  }
  // Delayed allocation errors (ENOSPC, EIO) surface only here.
  if (fsync(fd) != 0)
  {
    fail(ErrnoText(errno));
  }
  struct stat info;
  if (fstat(fd, &info) != 0)
  {
    fail(ErrnoText(errno));
  }
  if (info.st_size <= 0 || static_cast<size_t>(info.st_size) != bytes.size())
  {
    fail(std::to_string(info.st_size) + " of " + std::to_string(bytes.size()) +
         " bytes reached the disk");
  }
  // The end of the file as the disk has it, so a lost tail (an XML file
  // without its closing tag) is caught.
  const size_t tail = std::min<size_t>(bytes.size(), 64);
  std::string back(tail, '\0');
  if (pread(fd, &back[0], tail, static_cast<off_t>(bytes.size() - tail)) !=
        static_cast<ssize_t>(tail) ||
      back != bytes.substr(bytes.size() - tail))
  {
    fail("the file on disk does not end as written");
  }
  if (close(fd) != 0)
  {
    unlink(file.c_str());
    throw OutputError(shown, ErrnoText(errno));
  }
}

// Exchanges two paths atomically (Linux renameat2); false where unsupported.
bool ExchangePaths(const fs::path& a, const fs::path& b)
{
#ifdef RENAME_EXCHANGE
  return renameat2(AT_FDCWD, a.c_str(), AT_FDCWD, b.c_str(), RENAME_EXCHANGE) == 0;
#else
  (void)a;
  (void)b;
  errno = EINVAL;
  return false;
#endif
}
}

void RemoveStaleTemporaries(const fs::path& directory)
{
  const std::string mine = TemporaryPrefix + HostTag() + "-";
  std::vector<fs::path> stale;
  std::error_code error;
  for (fs::directory_iterator entry(directory.empty() ? fs::path(".") : directory, error), end;
       !error && entry != end;
       entry.increment(error))
  {
    const std::string name = entry->path().filename().string();
    if (name.compare(0, mine.size(), mine) != 0)
    {
      continue;
    }
    const size_t dash = name.find('-', mine.size());
    const std::string digits = name.substr(mine.size(), dash - mine.size());
    if (dash == std::string::npos || digits.empty() ||
        !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }) ||
        digits.size() > 9)
    {
      continue;
    }
    const pid_t pid = static_cast<pid_t>(std::stol(digits));
    // Alive (or someone else's live process): leave it alone.
    if (pid == getpid() || kill(pid, 0) == 0 || errno == EPERM)
    {
      continue;
    }
    stale.push_back(entry->path());
  }
  for (const fs::path& path : stale)
  {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
}

namespace
{
// Temporaries for `target` in the formats of earlier versions, which had no
// pid to judge them by: ".shapesim-<n>-<name>" (files), ".<name>.tmp-<n>"
// and ".<name>.old-<n>" (compare --out), "<name>.partial" (search --out).
// They name this very target, so a run writing it may remove them.
void RemoveEarlierFormatTemporaries(const fs::path& target)
{
  const std::string name = target.filename().string();
  auto digitsBetween =
    [](const std::string& text, const std::string& before, const std::string& after)
  {
    if (text.size() <= before.size() + after.size() ||
        text.compare(0, before.size(), before) != 0 ||
        text.compare(text.size() - after.size(), after.size(), after) != 0)
    {
      return false;
    }
    const std::string digits =
      text.substr(before.size(), text.size() - before.size() - after.size());
    return std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  std::vector<fs::path> stale;
  std::error_code error;
  for (fs::directory_iterator entry(DirectoryOf(target), error), end; !error && entry != end;
       entry.increment(error))
  {
    const std::string other = entry->path().filename().string();
    if (digitsBetween(other, ".shapesim-", "-" + name) ||
        digitsBetween(other, "." + name + ".tmp-", "") ||
        digitsBetween(other, "." + name + ".old-", "") || other == name + ".partial")
    {
      stale.push_back(entry->path());
    }
  }
  for (const fs::path& path : stale)
  {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
}
}

void CheckOutputPath(const std::string& path)
{
  const fs::path target(path);
  const fs::path directory = DirectoryOf(target);
  std::error_code error;
  if (!fs::is_directory(directory, error))
  {
    throw InputError(path, "output directory does not exist");
  }
  // access() reports a read-only file system even to root.
  if (access(directory.c_str(), W_OK | X_OK) != 0)
  {
    throw OutputError(path, ErrnoText(errno));
  }
  if (fs::is_directory(target, error))
  {
    throw OutputError(path, "is a directory");
  }
}

// --out as an absolute path without a trailing slash; its parent must exist.
static fs::path OutputFolderTarget(const std::string& directory)
{
  std::error_code error;
  fs::path target = fs::absolute(directory, error).lexically_normal();
  if (!target.has_filename())
  {
    target = target.parent_path();
  }
  if (error || !fs::is_directory(target.parent_path(), error))
  {
    throw InputError(directory, "the parent directory of --out does not exist");
  }
  return target;
}

void CheckOutputFolder(const std::string& directory)
{
  const fs::path target = OutputFolderTarget(directory);
  if (access(target.parent_path().c_str(), W_OK | X_OK) != 0)
  {
    throw OutputError(directory, ErrnoText(errno));
  }
}

void CheckReplaceableOutputFolder(const std::string& directory, const std::string& marker)
{
  const fs::path target = OutputFolderTarget(directory);
  std::error_code error;
  if (fs::exists(target, error) &&
      !(fs::is_directory(target, error) && fs::exists(target / marker, error)))
  {
    throw InputError(directory,
      "--out exists and is not an earlier compare output (no " + marker + "); not overwriting it");
  }
  CheckOutputFolder(directory);
}

void CheckNewOutputFolder(const std::string& directory, bool writable)
{
  if (fs::exists(directory) && !fs::is_empty(directory))
  {
    throw UsageError(directory + " exists and is not empty; --out needs a new folder");
  }
  if (writable)
  {
    CheckOutputFolder(directory);
  }
}

OutputFiles::~OutputFiles()
{
  for (const Staged& file : this->Files)
  {
    if (!file.Temporary.empty())
    {
      unlink(file.Temporary.c_str());
    }
  }
}

void OutputFiles::Stage(const std::string& path, const std::string& bytes)
{
  CheckOutputPath(path);
  const fs::path target(path);
  RemoveStaleTemporaries(DirectoryOf(target));
  RemoveEarlierFormatTemporaries(target);
  Staged file{ target, TemporaryBeside(target) };
  WriteNewFile(file.Temporary, bytes, path);
  this->Files.push_back(file);
}

void OutputFiles::Commit()
{
  // Each target that exists gets a hard link as its backup, so a rename that
  // fails later can put the earlier files back as they were; replacing stays
  // atomic for each file.
  std::vector<fs::path> backups(this->Files.size());
  size_t placed = 0;
  auto rollBack = [&]()
  {
    for (size_t i = 0; i < placed; ++i)
    {
      if (!backups[i].empty())
      {
        rename(backups[i].c_str(), this->Files[i].Target.c_str());
      }
      else
      {
        unlink(this->Files[i].Target.c_str());
      }
    }
    for (size_t i = placed; i < backups.size(); ++i)
    {
      if (!backups[i].empty())
      {
        unlink(backups[i].c_str());
      }
    }
  };
  for (size_t i = 0; i < this->Files.size(); ++i)
  {
    struct stat info;
    if (lstat(this->Files[i].Target.c_str(), &info) == 0)
    {
      const fs::path backup = TemporaryBeside(this->Files[i].Target);
      if (link(this->Files[i].Target.c_str(), backup.c_str()) == 0)
      {
        backups[i] = backup;
      }
    }
  }
  for (; placed < this->Files.size(); ++placed)
  {
    Staged& file = this->Files[placed];
    if (rename(file.Temporary.c_str(), file.Target.c_str()) != 0)
    {
      const int error = errno;
      rollBack();
      throw OutputError(file.Target.string(), ErrnoText(error));
    }
    file.Temporary.clear();
  }
  for (const fs::path& backup : backups)
  {
    if (!backup.empty())
    {
      unlink(backup.c_str());
    }
  }
  for (const Staged& file : this->Files)
  {
    SyncDirectory(DirectoryOf(file.Target));
  }
  this->Files.clear();
}

OutputFolder::OutputFolder(const std::string& directory)
  : Shown(directory)
{
  std::error_code error;
  this->Target = fs::absolute(directory, error).lexically_normal();
  if (error)
  {
    throw OutputError(directory, FileSystemText(error));
  }
  if (!this->Target.has_filename())
  {
    this->Target = this->Target.parent_path();
  }
  const fs::path parent = this->Target.parent_path();
  if (!fs::is_directory(parent, error))
  {
    throw InputError(directory, "the parent directory of --out does not exist");
  }
  RemoveStaleTemporaries(parent);
  RemoveEarlierFormatTemporaries(this->Target);
  const fs::path temporary = TemporaryBeside(this->Target);
  if (mkdir(temporary.c_str(), 0777) != 0)
  {
    throw OutputError(directory, ErrnoText(errno));
  }
  this->Temporary = temporary;
}

OutputFolder::~OutputFolder()
{
  if (!this->Temporary.empty())
  {
    std::error_code ignored;
    fs::remove_all(this->Temporary, ignored);
  }
}

void OutputFolder::Write(const std::string& name, const std::string& bytes)
{
  WriteNewFile(this->Temporary / name, bytes, (fs::path(this->Shown) / name).string());
}

void OutputFolder::Commit()
{
  SyncDirectory(this->Temporary);
  const fs::path parent = this->Target.parent_path();
  struct stat info;
  if (lstat(this->Target.c_str(), &info) != 0)
  {
    if (rename(this->Temporary.c_str(), this->Target.c_str()) != 0)
    {
      throw OutputError(this->Shown, ErrnoText(errno));
    }
    this->Temporary.clear();
  }
  else if (ExchangePaths(this->Temporary, this->Target))
  {
    // The earlier folder now has the temporary name; the destructor removes it.
  }
  else
  {
    // No atomic exchange here: move the earlier folder aside first, and back
    // if the new one cannot take its place.
    const fs::path old = TemporaryBeside(this->Target);
    if (rename(this->Target.c_str(), old.c_str()) != 0)
    {
      throw OutputError(this->Shown, ErrnoText(errno));
    }
    if (rename(this->Temporary.c_str(), this->Target.c_str()) != 0)
    {
      const int error = errno;
      rename(old.c_str(), this->Target.c_str());
      throw OutputError(this->Shown, ErrnoText(error));
    }
    this->Temporary = old;
  }
  SyncDirectory(parent);
  if (!this->Temporary.empty())
  {
    std::error_code ignored;
    fs::remove_all(this->Temporary, ignored);
    this->Temporary.clear();
  }
}

void WriteFileAtomically(const std::string& path, const std::string& bytes)
{
  OutputFiles files;
  files.Stage(path, bytes);
  files.Commit();
}

std::string XmlBytes(vtkXMLWriter* writer, const std::string& path)
{
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(writer);
  writer->WriteToOutputStringOn();
  const int written = writer->Write();
  std::string bytes = writer->GetOutputString();
  // A whole XML file ends with its closing tag (and a newline).
  const std::string closing = "</VTKFile>";
  const size_t end = bytes.find_last_not_of("\n\r ");
  const bool complete = end != std::string::npos && end + 1 >= closing.size() &&
                        bytes.compare(end + 1 - closing.size(), closing.size(), closing) == 0;
  if (written != 1 || writer->GetErrorCode() != 0 || errors->HasErrors() || !complete)
  {
    throw InternalError("cannot write " + path + ": VTK's " + writer->GetClassName() + " failed" +
                        (errors->HasErrors() ? ": " + errors->GetFirstError() : ""));
  }
  return bytes;
}

std::string ImageXmlBytes(vtkImageData* image, const std::string& path)
{
  vtkNew<vtkXMLImageDataWriter> writer;
  writer->SetInputData(image);
  // Inline binary, not appended: Debian's ParaView 5.11 fails to parse
  // appended data with libexpat 2.5.0-1+deb12u5 (fine with +deb12u1).
  writer->SetDataModeToBinary();
  // zlib where it pays: occupancies and codes shrink several times, a float
  // field alone by 12% at eight times the cost (MC22 femur at 128: 1.66 MB
  // in 50 ms against 1.88 MB in 6 ms), so a field of floats only is stored
  // as it is. Level 1: within 1% of level 5's size at a third of its time.
  bool compressible = false;
  for (vtkDataSetAttributes* arrays : { static_cast<vtkDataSetAttributes*>(image->GetPointData()),
         static_cast<vtkDataSetAttributes*>(image->GetCellData()) })
  {
    for (int i = 0; i < arrays->GetNumberOfArrays(); ++i)
    {
      const int type = arrays->GetArray(i) ? arrays->GetArray(i)->GetDataType() : VTK_FLOAT;
      compressible = compressible || (type != VTK_FLOAT && type != VTK_DOUBLE);
    }
  }
  if (compressible)
  {
    writer->SetCompressorTypeToZLib();
    writer->SetCompressionLevel(1);
  }
  else
  {
    writer->SetCompressorTypeToNone();
  }
  return XmlBytes(writer, path);
}

std::string LowerCaseExtension(const std::string& path)
{
  std::string extension = fs::path(path).extension().string();
  std::transform(extension.begin(),
    extension.end(),
    extension.begin(),
    [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension;
}

namespace
{
std::string CsvField(const std::string& text)
{
  if (text.find_first_of(",\"\n") == std::string::npos)
  {
    return text;
  }
  std::string quoted = "\"";
  for (char c : text)
  {
    quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  }
  return quoted + "\"";
}
}

std::string CsvText(vtkTable* table,
  int precision,
  const std::string& rowHeader,
  vtkStringArray* rowNames)
{
  std::ostringstream out;
  out << std::setprecision(precision);
  const vtkIdType columns = table->GetNumberOfColumns();
  std::string separator = rowNames ? "," : "";
  if (rowNames)
  {
    out << CsvField(rowHeader);
  }
  for (vtkIdType j = 0; j < columns; ++j)
  {
    const char* name = table->GetColumnName(j);
    out << (j > 0 ? "," : separator) << CsvField(name ? name : "");
  }
  out << "\n";
  for (vtkIdType i = 0; i < table->GetNumberOfRows(); ++i)
  {
    if (rowNames)
    {
      out << CsvField(rowNames->GetValue(i));
    }
    for (vtkIdType j = 0; j < columns; ++j)
    {
      out << (j > 0 ? "," : separator);
      if (auto* numbers = vtkDataArray::SafeDownCast(table->GetColumn(j)))
      {
        out << numbers->GetTuple1(i);
      }
      else
      {
        out << CsvField(table->GetValue(i, j).ToString());
      }
    }
    out << "\n";
  }
  return out.str();
}

void ThrowIfFailed(vtkAlgorithm* algorithm,
  const vtkShapeSimErrorObserver* errors,
  const std::string& input,
  const std::string& internalContext)
{
  const unsigned long code = algorithm->GetErrorCode();
  if (code == vtkErrorCode::NoError && !errors->HasErrors())
  {
    return;
  }
  ThrowFailure(
    code, errors->HasErrors() ? errors->GetFirstError() : "failed", input, internalContext);
}

void ThrowFailure(unsigned long code,
  const std::string& message,
  const std::string& input,
  const std::string& internalContext)
{
  if (vtkShapeSimErrorCode::IsInputDefect(code))
  {
    throw InputError(input, message);
  }
  throw InternalError(internalContext + message);
}

void UpdateOrThrow(vtkAlgorithm* algorithm,
  const std::string& input,
  const std::string& internalContext)
{
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(algorithm);
  algorithm->Update();
  ThrowIfFailed(algorithm, errors, input, internalContext);
}
}
