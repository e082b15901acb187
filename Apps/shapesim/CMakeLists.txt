find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Each subcommand lives in Command<Name>.cxx and registers itself in main.cxx
# (props, sdf) or in the command module (CommandModule.h): the subcommands
# that need rendering, the collections, MPI or the mesh and picture writers
# are built into the module ShapeSimCommands, which shapesim loads only when a
# command line needs it, so `shapesim sdf` and `shapesim props` start without
# those libraries (35 shared libraries instead of 107).
set(shapesim_module_name ShapeSimCommands)
add_library(${shapesim_module_name} MODULE
  CommandModuleEntry.cxx
  CommandAlign.cxx
  CommandGenerate.cxx
  CommandCompare.cxx
  CommandGlInfo.cxx
  CommandIndex.cxx
  CommandSearch.cxx
  CommandMatrix.cxx
  CollectionSupport.cxx
  MpiSupport.cxx
  ModuleReports.cxx
  ModuleWriters.cxx)
# The module uses the executable's shared code (ShapeSimApp.h, ...) through
# the symbols shapesim exports (ENABLE_EXPORTS below), resolved when it is
# loaded: it is not linked against the executable, so building shapesim
# builds the module first.
target_link_libraries(${shapesim_module_name} PRIVATE
  ${shapesim_modules}
  CLI11::CLI11
  nlohmann_json::nlohmann_json
  VTK::CommonCore
  VTK::CommonTransforms
  VTK::FiltersGeneral
  VTK::IOGeometry
  VTK::IOImage
  VTK::IOLegacy
  VTK::IOPLY
  VTK::IOXML
  VTK::RenderingOpenGL2
  VTK::RenderingFreeType
  VTK::RenderingContextOpenGL2)
# Loading the module registers the OpenGL implementations (the z-buffer's
# renderer, VTK's render windows and text) with VTK's object factory.
vtk_module_autoinit(TARGETS ${shapesim_module_name} MODULES ${shapesim_modules}
  VTK::RenderingOpenGL2 VTK::RenderingFreeType VTK::RenderingContextOpenGL2)

add_executable(shapesim
  main.cxx
  CommandModule.cxx
  CommandProps.cxx
  CommandSdf.cxx
  LoadValidatedSurface.cxx
  ShapeSimApp.cxx
  SharedOptions.cxx
  SharedReports.cxx
  ProcessMemory.cxx
  vtkShapeSimOutputWindow.cxx)
set_target_properties(shapesim PROPERTIES ENABLE_EXPORTS ON)
target_link_libraries(shapesim PRIVATE
  ShapeSim::Core
  ShapeSim::DistanceField
  ShapeSim::Geometry
  ShapeSim::IO
  CLI11::CLI11
  nlohmann_json::nlohmann_json
  VTK::CommonCore
  VTK::CommonDataModel
  VTK::CommonExecutionModel
  VTK::CommonMath
  VTK::IOXML
  ${CMAKE_DL_LIBS})
add_dependencies(shapesim ${shapesim_module_name})
# The module's file as the executable finds it: <bindir>/<relative>/<file>,
# the same layout in the build tree and installed.
file(RELATIVE_PATH shapesim_module_directory "/${CMAKE_INSTALL_BINDIR}" "/${CMAKE_INSTALL_LIBDIR}")
target_compile_definitions(shapesim PRIVATE
  "SHAPESIM_COMMAND_MODULE_DIRECTORY=\"${shapesim_module_directory}\""
  "SHAPESIM_COMMAND_MODULE_FILE=\"${CMAKE_SHARED_MODULE_PREFIX}${shapesim_module_name}${CMAKE_SHARED_MODULE_SUFFIX}\"")

# MPI is optional: with it, the same binary spreads `matrix`, `search` and
# `index` over the ranks of `mpirun -np P` (MpiSupport.h); without mpirun it
# never initialises MPI (nor loads it: MPI is linked into the command module).
# Tests read the global property.
option(SHAPESIM_USE_MPI "Build shapesim with MPI support when MPI is found" ON)
if (SHAPESIM_USE_MPI)
  find_package(MPI COMPONENTS C)
endif ()
if (SHAPESIM_USE_MPI AND MPI_C_FOUND)
  find_package(VTK 9.1 QUIET COMPONENTS ParallelMPI)
endif ()
if (SHAPESIM_USE_MPI AND MPI_C_FOUND AND TARGET VTK::ParallelMPI)
  # The collection algorithms run on a vtkMPIController (VTK::ParallelMPI).
  target_link_libraries(${shapesim_module_name} PRIVATE MPI::MPI_C VTK::ParallelMPI)
  target_compile_definitions(${shapesim_module_name} PRIVATE SHAPESIM_HAVE_MPI)
  set_property(GLOBAL PROPERTY SHAPESIM_HAVE_MPI ON)
else ()
  set_property(GLOBAL PROPERTY SHAPESIM_HAVE_MPI OFF)
endif ()
install(TARGETS shapesim RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
install(TARGETS ${shapesim_module_name} LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}")
