// What every shapesim subcommand shares: the exit-code contract, the error
// classes that map onto it, and JSON output on stdout.
#ifndef ShapeSimApp_h
#define ShapeSimApp_h

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

class vtkAlgorithm;
class vtkImageData;
class vtkPolyData;
class vtkShapeSimErrorObserver;
class vtkStringArray;
class vtkTable;
class vtkXMLWriter;

namespace shapesim
{
enum ExitCode : int
{
  Success = 0,
  InternalFailure = 1,
  BadInput = 2 // also bad usage
};

// A defect of the user's input: a file that cannot be read or used. The
// message names the file and the defect; the program exits with 2.
class InputError : public std::runtime_error
{
public:
  InputError(const std::string& file, const std::string& defect)
    : std::runtime_error(file.empty() ? defect : file + ": " + defect)
  {
  }
};

// Wrong options or arguments; exit 2.
class UsageError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

// A failure that is not the input's fault; exit 1.
class InternalError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

// An output that could not be written (full or read-only disk, ...): exit 1,
// one line naming the path and the system's reason.
class OutputError : public std::runtime_error
{
public:
  OutputError(const std::string& path, const std::string& reason)
    : std::runtime_error("cannot write " + path + ": " + reason)
  {
  }
};

// The one place a failed ShapeSim algorithm becomes the user's one-line error
// and exit code (the library's convention: a VTK error naming the defect and
// an error code, Documentation/README.md "Errors"). `errors` observed
// `algorithm` while it ran (vtkShapeSimErrorObserver::ObserveErrorsOf);
// nothing happens when it has no error code and reported no error. A defect of
// the input (vtkShapeSimErrorCode::IsInputDefect: VTK's file codes, BadInput)
// throws InputError(input, message), `input` being the file at fault as the
// caller knows it structurally (the path it gave, the failing port's file;
// empty when the message names it). Any other failure (NoGraphicsContext,
// InternalFailure, no code) throws InternalError(internalContext + message).
void ThrowIfFailed(vtkAlgorithm* algorithm,
  const vtkShapeSimErrorObserver* errors,
  const std::string& input,
  const std::string& internalContext = std::string());

// The same mapping for a failed call of an object that is not an algorithm
// (an index handle: vtkShapeSimShardedIndex, ...): `code` is its
// GetErrorCode() after the call, `message` the error it raised (observed,
// vtkShapeSimErrorObserver::GetLastError). Always throws.
[[noreturn]] void ThrowFailure(unsigned long code,
  const std::string& message,
  const std::string& input,
  const std::string& internalContext = std::string());

// Update()s `algorithm` under an observer of its own and ThrowIfFailed.
void UpdateOrThrow(vtkAlgorithm* algorithm,
  const std::string& input,
  const std::string& internalContext = std::string());

// Options every subcommand has.
struct CommonOptions
{
  bool Json = false;
  bool Quiet = false;
  bool Verbose = false;
};

// A subcommand: its CLI11 definition and the function that runs it.
struct Command
{
  CLI::App* Sub = nullptr;
  std::function<int()> Run;
};

// Adds --json, --quiet and --verbose to a subcommand.
void AddCommonOptions(CLI::App* sub, CommonOptions& options);

// JSON text that never throws: invalid UTF-8 (e.g. in a file name) is
// replaced by U+FFFD instead of failing the whole output.
std::string JsonText(const nlohmann::json& object, int indent = 2);

// Prints one JSON object on stdout (pretty, newline-terminated).
void PrintJson(const nlohmann::json& object);

// A log line on stderr, suppressed by --quiet.
void Log(const CommonOptions& options, const std::string& line);

// Output files are written to temporaries in their target's directory, named
// ".shapesim-tmp-<host>-<pid>-<random>-<name>", flushed to disk (fsync) and
// checked (size on disk, tail) before they are renamed into place. Each
// writer first removes this host's temporaries whose process is gone (left
// by a killed run).
void RemoveStaleTemporaries(const std::filesystem::path& directory);

// A new temporary's path beside `target` (the naming above), for writers
// that must be given a file name of their own (ModuleWriters.cxx).
std::filesystem::path TemporaryBeside(const std::filesystem::path& target);

// Fails early, before the work, when `path` cannot be created: its directory
// is missing (InputError) or not writable, e.g. a read-only file system
// (OutputError).
void CheckOutputPath(const std::string& path);

// The same for an output folder (OutputFolder below): its parent must exist
// and be writable.
void CheckOutputFolder(const std::string& directory);

// The same for an --out folder a command may replace: a new folder, or an
// earlier output of `compare` (it holds `marker`, report.json; the one
// command with --out, which the messages name).
void CheckReplaceableOutputFolder(const std::string& directory, const std::string& marker);

// The same for an --out folder that must be new (`search`): one that exists
// and is not empty is a UsageError; with `writable` (on the process that
// will write it) its parent must exist and be writable, as above.
void CheckNewOutputFolder(const std::string& directory, bool writable);

// The output files of one command, which appear together or not at all:
// Stage writes and checks each one into a temporary, Commit renames them all
// into place (putting back what was there if a rename fails). Whatever was
// staged but not committed is removed on destruction.
class OutputFiles
{
public:
  OutputFiles() = default;
  ~OutputFiles();
  OutputFiles(const OutputFiles&) = delete;
  OutputFiles& operator=(const OutputFiles&) = delete;

  void Stage(const std::string& path, const std::string& bytes);
  void Commit();

private:
  struct Staged
  {
    std::filesystem::path Target;
    std::filesystem::path Temporary;
  };
  std::vector<Staged> Files;
};

// A folder of outputs that appears whole or not at all: files are written
// (checked, as above) into a temporary sibling folder that Commit renames into
// place, atomically replacing an earlier folder of the same name.
class OutputFolder
{
public:
  explicit OutputFolder(const std::string& directory);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  void Write(const std::string& name, const std::string& bytes);
  void Commit();

private:
  std::filesystem::path Target;
  std::filesystem::path Temporary;
  std::string Shown; // the folder as the user named it
};

// One file written as OutputFiles does.
void WriteFileAtomically(const std::string& path, const std::string& bytes);

// Serialisers: VTK writes into memory (never onto the disk, where its XML
// writer misbehaves on write errors); `path` only names the output in
// errors. A writer failure is an InternalError. PngBytes, SurfaceBytes and
// WriteSurface are defined in ModuleWriters.cxx, part of the command module
// (CommandModule.h).
std::string XmlBytes(vtkXMLWriter* writer, const std::string& path);
std::string PngBytes(vtkImageData* image, const std::string& path);
// Image data as a .vti (XML, inline binary, zlib; what ParaView reads).
std::string ImageXmlBytes(vtkImageData* image, const std::string& path);
// A surface in the format its extension names: .vtp (XML, what ParaView
// prefers), .vtk (legacy), .stl (binary), .ply (binary), .obj. An unknown
// extension is a UsageError.
std::string SurfaceBytes(const std::string& path, vtkPolyData* surface);

// A table as CSV text: a header of the column names, then one line per row,
// numbers with `precision` significant digits; with `rowNames`, a first
// column headed `rowHeader` holding them. A field holding ',', '"' or a line
// break is quoted.
std::string CsvText(vtkTable* table,
  int precision,
  const std::string& rowHeader = std::string(),
  vtkStringArray* rowNames = nullptr);

// The extension of `path` in lower case (".vtp" for "a.VTP"; empty without).
std::string LowerCaseExtension(const std::string& path);

// Writes a surface atomically (SurfaceBytes + WriteFileAtomically).
void WriteSurface(const std::string& path, vtkPolyData* surface);

// Registration functions, one per Command<Name>.cxx: props and sdf are the
// executable's own, the others are in the command module (CommandModule.h).
Command RegisterPropsCommand(CLI::App& app);
Command RegisterSdfCommand(CLI::App& app);
Command RegisterAlignCommand(CLI::App& app);
Command RegisterGenerateCommand(CLI::App& app);
Command RegisterCompareCommand(CLI::App& app);
Command RegisterGlInfoCommand(CLI::App& app);
Command RegisterIndexCommand(CLI::App& app);
Command RegisterSearchCommand(CLI::App& app);
Command RegisterMatrixCommand(CLI::App& app);
}

#endif
