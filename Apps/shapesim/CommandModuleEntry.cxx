// The entry point of the command module (CommandModule.h): its subcommands
// and MPI. The module's other files are the subcommands' own and the code
// only they share (CollectionSupport, MpiSupport, ModuleReports,
// ModuleWriters).
#include "CommandModule.h"
#include "MpiSupport.h"

namespace
{
void RegisterModuleCommands(CLI::App& app, std::vector<shapesim::Command>& commands)
{
  using namespace shapesim;
  // One line per subcommand (see ShapeSimApp.h), after props and sdf.
  commands.push_back(RegisterAlignCommand(app));
  commands.push_back(RegisterGenerateCommand(app));
  commands.push_back(RegisterCompareCommand(app));
  commands.push_back(RegisterGlInfoCommand(app));
  commands.push_back(RegisterIndexCommand(app));
  commands.push_back(RegisterSearchCommand(app));
  commands.push_back(RegisterMatrixCommand(app));
}
}

extern "C" const shapesim::CommandModule* shapesim_command_module()
{
  static const shapesim::CommandModule module = {
    &shapesim::mpi::Initialize, &shapesim::mpi::Finalize, &RegisterModuleCommands
  };
  return &module;
}
