// The command module: the subcommands that need more of VTK than reading,
// validating and the distance field, and MPI (align, generate, compare,
// glinfo, index, search, matrix; rendering, the collections, the mesh and
// picture writers) are built into a shared module, ShapeSimCommands, which
// shapesim loads (dlopen) only when the command line names one of them, asks
// for the help of all of them, runs under an MPI launcher, or sdf needs the
// z-buffer backend's OpenGL renderer. props and sdf are shapesim's own: their
// process loads a third of the libraries (35 instead of 107), which took
// ~40 ms of each run's start.
//
// The module's entry point hands back the functions below; it reaches the
// executable's shared code (ShapeSimApp.h, SharedOptions.h, ...) through the
// executable's exported symbols, so there is one copy of it and of its state
// (the output window, --strict).
#ifndef CommandModule_h
#define CommandModule_h

#include "ShapeSimApp.h"

#include <vector>

namespace shapesim
{
struct CommandModule
{
  // mpi::Initialize and mpi::Finalize (MpiSupport.h).
  bool (*InitializeMpi)(int* argc, char*** argv);
  int (*FinalizeMpi)(int exitCode);
  // Registers the module's subcommands on `app`, after the executable's own,
  // in the order of `shapesim --help`.
  void (*RegisterCommands)(CLI::App& app, std::vector<Command>& commands);
};

// Loads the module (once; its static initialisers register the OpenGL
// implementations with VTK's object factory) and returns its functions. An
// InternalError naming the module's file when it cannot be loaded.
const CommandModule& LoadCommandModule();

// Whether the command line `argv` needs the module: unless its first
// argument names one of the executable's own subcommands (props, sdf) or it
// is `shapesim --version`.
bool CommandLineNeedsModule(int argc, char** argv);
}

// The module's one exported function (CommandModuleEntry.cxx).
extern "C" const shapesim::CommandModule* shapesim_command_module();

#endif
