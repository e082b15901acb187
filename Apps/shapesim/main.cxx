// shapesim: geometric comparison of closed 3D surfaces (Novotni & Klein).
// Exit codes: 0 success, 2 bad input or usage, 1 internal failure.
#include "CommandModule.h"
#include "MpiSupport.h"
#include "ProcessMemory.h"
#include "ShapeSimApp.h"

#include "vtkShapeSimOutputWindow.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

// The one stderr line of a failed command: `message` folded onto one line,
// with VTK's last message appended under --verbose.
static void PrintError(const std::string& kind, const std::string& message)
{
  std::string line = vtkShapeSimOutputWindow::Fold(message);
  vtkShapeSimOutputWindow* window = vtkShapeSimOutputWindow::GetCapturingInstance();
  if (window->GetFoldIntoErrors() && !window->GetLastMessage().empty())
  {
    line += " [VTK: " + window->GetLastMessage() + "]";
  }
  std::cerr << "shapesim: " << kind << line << std::endl;
}

static int RunShapeSim(int argc, char** argv)
{
  using namespace shapesim;
  // VTK's own log output would mix multi-line messages into stderr; every
  // error reaches the user through the subcommand's one-line message instead.
  vtkShapeSimOutputWindow::GetCapturingInstance();

  CLI::App app{ "shapesim: compare closed 3D surfaces by their geometry "
                "(Novotni & Klein, \"A Geometric Approach to 3D Object Comparison\")" };
  app.require_subcommand(1);
  app.set_version_flag("--version", "shapesim 0.1.0");

  std::vector<Command> commands;
  // One line per subcommand (see ShapeSimApp.h); the command module's
  // (CommandModule.h) only when the command line needs them.
  commands.push_back(RegisterPropsCommand(app));
  commands.push_back(RegisterSdfCommand(app));
  if (CommandLineNeedsModule(argc, argv))
  {
    try
    {
      LoadCommandModule().RegisterCommands(app, commands);
    }
    catch (const InternalError& e)
    {
      PrintError("internal error: ", e.what());
      return ExitCode::InternalFailure;
    }
  }

  try
  {
    app.parse(argc, argv);
  }
  catch (const CLI::CallForHelp& e)
  {
    return app.exit(e);
  }
  catch (const CLI::CallForAllHelp& e)
  {
    return app.exit(e);
  }
  catch (const CLI::CallForVersion& e)
  {
    return app.exit(e);
  }
  catch (const CLI::ParseError& e)
  {
    // One line, not CLI11's message plus "Run with --help ...".
    PrintError("usage error: ", std::string(e.what()) + " (see --help)");
    return ExitCode::BadInput;
  }

  try
  {
    for (const auto& command : commands)
    {
      if (command.Sub->parsed())
      {
        const int code = command.Run();
        // Standard output is an output too: a report lost on a full disk
        // (or /dev/full) is a failure, not a success.
        errno = 0;
        std::cout.flush();
        if (!std::cout || std::fflush(stdout) != 0)
        {
          throw OutputError(
            "standard output", errno != 0 ? std::strerror(errno) : "the report was not written");
        }
        return code;
      }
    }
    std::cerr << "shapesim: no subcommand given (see --help)" << std::endl;
    return ExitCode::BadInput;
  }
  catch (const InputError& e)
  {
    PrintError("error: ", e.what());
    return ExitCode::BadInput;
  }
  catch (const UsageError& e)
  {
    PrintError("usage error: ", e.what());
    return ExitCode::BadInput;
  }
  catch (const OutputError& e)
  {
    PrintError("error: ", e.what());
    return ExitCode::InternalFailure;
  }
  catch (const std::bad_alloc&)
  {
    PrintError("internal error: ", "out of memory");
    return ExitCode::InternalFailure;
  }
  catch (const std::filesystem::filesystem_error& e)
  {
    // Not the library's "filesystem error: ..." text: the path and the reason.
    PrintError("error: ", e.path1().string() + ": " + e.code().message());
    return ExitCode::InternalFailure;
  }
  catch (const std::exception& e)
  {
    PrintError("internal error: ", e.what());
    return ExitCode::InternalFailure;
  }
}

// Under mpirun every rank runs the command (MpiSupport.h); MPI is set up
// only then (by the command module, which holds MPI), and all ranks leave
// with the same exit code.
int main(int argc, char** argv)
{
  shapesim::UseLargeHeapPages();
  const shapesim::CommandModule* mpi = nullptr;
  if (shapesim::mpi::LauncherSize() != 0)
  {
    try
    {
      mpi = &shapesim::LoadCommandModule();
    }
    catch (const shapesim::InternalError& e)
    {
      PrintError("internal error: ", e.what());
      return shapesim::ExitCode::InternalFailure;
    }
    if (!mpi->InitializeMpi(&argc, &argv))
    {
      return shapesim::ExitCode::BadInput;
    }
  }
  const int code = RunShapeSim(argc, argv);
  return mpi ? mpi->FinalizeMpi(code) : code;
}
