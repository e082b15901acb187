#include "CommandModule.h"
#include "MpiSupport.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>

#include <dlfcn.h>

namespace shapesim
{
namespace
{
// The module's file, beside the libraries: <prefix>/<libdir>/<file>, found
// from the executable's own path (<prefix>/<bindir>/shapesim), the same
// layout in the build tree and installed.
std::filesystem::path ModulePath()
{
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error || self.empty())
  {
    // Left to the dynamic loader's search (RUNPATH, LD_LIBRARY_PATH).
    return SHAPESIM_COMMAND_MODULE_FILE;
  }
  return self.parent_path() / SHAPESIM_COMMAND_MODULE_DIRECTORY / SHAPESIM_COMMAND_MODULE_FILE;
}
}

const CommandModule& LoadCommandModule()
{
  static const CommandModule* module = nullptr;
  if (module)
  {
    return *module;
  }
  const std::string path = ModulePath().string();
  // RTLD_GLOBAL: VTK's object factories and the module's own dependencies
  // resolve as if linked. RTLD_LAZY as for linked libraries: binding all of
  // the module's and its 70 libraries' functions now (RTLD_NOW) added 8 ms
  // to every module command's start.
  void* handle = dlopen(path.c_str(), RTLD_LAZY | RTLD_GLOBAL);
  if (!handle)
  {
    const char* why = dlerror();
    throw InternalError(
      "cannot load the command module " + path + ": " + (why ? why : "unknown reason"));
  }
  using Entry = const CommandModule* (*)();
  // POSIX allows converting dlsym's object pointer to a function pointer.
  const auto entry = reinterpret_cast<Entry>(dlsym(handle, "shapesim_command_module"));
  const CommandModule* loaded = entry ? entry() : nullptr;
  if (!loaded || !loaded->InitializeMpi || !loaded->FinalizeMpi || !loaded->RegisterCommands)
  {
    throw InternalError(
      "cannot load the command module " + path + ": it has no shapesim_command_module entry");
  }
  module = loaded;
  return *module;
}

bool CommandLineNeedsModule(int argc, char** argv)
{
  // Only a command line that starts with the subcommand: with an option
  // before it (`shapesim --help sdf`) the top level answers, listing all.
  if (argc >= 2 && (std::strcmp(argv[1], "props") == 0 || std::strcmp(argv[1], "sdf") == 0))
  {
    return false;
  }
  return !(argc == 2 && std::strcmp(argv[1], "--version") == 0);
}

namespace mpi
{
int LauncherSize()
{
  for (const char* name : { "OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE" })
  {
    if (const char* value = std::getenv(name))
    {
      return std::max(1, std::atoi(value));
    }
  }
  for (const char* name : { "PMIX_RANK", "PMI_RANK", "OMPI_COMM_WORLD_RANK" })
  {
    if (std::getenv(name))
    {
      return -1;
    }
  }
  return 0;
}
}
}
