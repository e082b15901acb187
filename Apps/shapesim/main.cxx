// shapesim: geometric comparison of closed 3D surfaces (Novotni & Klein).
// Exit codes: 0 success, 2 bad input or usage, 1 internal failure.
#include "MpiSupport.h"
#include "ShapeSimApp.h"

#include "vtkOutputWindow.h"

#include <exception>
#include <iostream>
#include <vector>

static int RunShapeSim(int argc, char** argv)
{
  using namespace shapesim;
  // VTK's own log output would mix multi-line messages into stderr; every
  // error reaches the user through the subcommand's one-line message instead.
  vtkOutputWindow::GetInstance()->SetDisplayModeToNever();

  CLI::App app{ "shapesim: compare closed 3D surfaces by their geometry "
                "(Novotni & Klein, \"A Geometric Approach to 3D Object Comparison\")" };
  app.require_subcommand(1);
  app.set_version_flag("--version", "shapesim 0.1.0");

  std::vector<Command> commands;
  // One line per subcommand (see ShapeSimApp.h).
  commands.push_back(RegisterPropsCommand(app));
  commands.push_back(RegisterSdfCommand(app));
  commands.push_back(RegisterAlignCommand(app));
  commands.push_back(RegisterGenerateCommand(app));
  commands.push_back(RegisterCompareCommand(app));
  commands.push_back(RegisterGlInfoCommand(app));
  commands.push_back(RegisterIndexCommand(app));
  commands.push_back(RegisterSearchCommand(app));
  commands.push_back(RegisterMatrixCommand(app));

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
    app.exit(e);
    return ExitCode::BadInput;
  }

  try
  {
    for (const auto& command : commands)
    {
      if (command.Sub->parsed())
      {
        return command.Run();
      }
    }
    std::cerr << "shapesim: no subcommand given (see --help)" << std::endl;
    return ExitCode::BadInput;
  }
  catch (const InputError& e)
  {
    std::cerr << "shapesim: error: " << e.what() << std::endl;
    return ExitCode::BadInput;
  }
  catch (const UsageError& e)
  {
    std::cerr << "shapesim: usage error: " << e.what() << std::endl;
    return ExitCode::BadInput;
  }
  catch (const std::bad_alloc&)
  {
    std::cerr << "shapesim: internal error: out of memory" << std::endl;
    return ExitCode::InternalFailure;
  }
  catch (const std::exception& e)
  {
    std::cerr << "shapesim: internal error: " << e.what() << std::endl;
    return ExitCode::InternalFailure;
  }
}

// Under mpirun every rank runs the command (MpiSupport.h); MPI is set up
// only then, and all ranks leave with the same exit code.
int main(int argc, char** argv)
{
  if (!shapesim::mpi::Initialize(&argc, &argv))
  {
    return shapesim::ExitCode::BadInput;
  }
  return shapesim::mpi::Finalize(RunShapeSim(argc, argv));
}
