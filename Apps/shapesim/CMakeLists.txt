find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Each subcommand lives in Command<Name>.cxx and registers itself in main.cxx.
file(GLOB shapesim_command_sources CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/Command*.cxx")
add_executable(shapesim
  main.cxx
  ShapeSimApp.cxx
  CollectionSupport.cxx
  LoadValidatedSurface.cxx
  SharedOptions.cxx
  SharedReports.cxx
  MpiSupport.cxx
  ProcessMemory.cxx
  vtkShapeSimOutputWindow.cxx
  ${shapesim_command_sources})
target_link_libraries(shapesim PRIVATE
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
vtk_module_autoinit(TARGETS shapesim MODULES ${shapesim_modules} VTK::RenderingOpenGL2
  VTK::RenderingFreeType VTK::RenderingContextOpenGL2)
# MPI is optional: with it, the same binary spreads `matrix`, `search` and
# `index` over the ranks of `mpirun -np P` (MpiSupport.h); without mpirun it
# never initialises MPI. Tests read the global property.
option(SHAPESIM_USE_MPI "Build shapesim with MPI support when MPI is found" ON)
if (SHAPESIM_USE_MPI)
  find_package(MPI COMPONENTS C)
endif ()
if (SHAPESIM_USE_MPI AND MPI_C_FOUND)
  find_package(VTK 9.1 QUIET COMPONENTS ParallelMPI)
endif ()
if (SHAPESIM_USE_MPI AND MPI_C_FOUND AND TARGET VTK::ParallelMPI)
  # The collection algorithms run on a vtkMPIController (VTK::ParallelMPI).
  target_link_libraries(shapesim PRIVATE MPI::MPI_C VTK::ParallelMPI)
  target_compile_definitions(shapesim PRIVATE SHAPESIM_HAVE_MPI)
  set_property(GLOBAL PROPERTY SHAPESIM_HAVE_MPI ON)
else ()
  set_property(GLOBAL PROPERTY SHAPESIM_HAVE_MPI OFF)
endif ()
install(TARGETS shapesim RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
