// What every shapesim subcommand shares: the exit-code contract, the error
// classes that map onto it, and JSON output on stdout.
#ifndef ShapeSimApp_h
#define ShapeSimApp_h

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <functional>

class vtkPolyData;
#include <stdexcept>
#include <string>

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

// Options every subcommand has.
struct CommonOptions
{
  bool Json = false;
  bool Quiet = false;
};

// A subcommand: its CLI11 definition and the function that runs it.
struct Command
{
  CLI::App* Sub = nullptr;
  std::function<int()> Run;
};

// Adds --json and --quiet to a subcommand.
void AddCommonOptions(CLI::App* sub, CommonOptions& options);

// Prints one JSON object on stdout (pretty, newline-terminated).
void PrintJson(const nlohmann::json& object);

// A log line on stderr, suppressed by --quiet.
void Log(const CommonOptions& options, const std::string& line);

// Writes an output file so that it appears whole or not at all: `write` is
// called with a temporary path in the same directory, which is renamed to
// `path` only when `write` returns true. On failure the temporary is removed
// and an InternalError (or the exception `write` threw) propagates.
void WriteFileAtomically(const std::string& path,
  const std::function<bool(const std::string&)>& write);

// Writes a surface atomically, in the format its extension names: .vtp (XML,
// what ParaView prefers), .vtk (legacy), .stl (binary), .ply (binary), .obj.
// An unknown extension is a UsageError.
void WriteSurface(const std::string& path, vtkPolyData* surface);

// Registration functions, one per Command<Name>.cxx.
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
