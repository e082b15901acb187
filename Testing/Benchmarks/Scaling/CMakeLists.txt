# Index size, descriptor memory, search cost per entry and the matrix on 1..P
# MPI ranks, by running shapesim itself; the numbers Documentation/scaling.md
# extrapolates from. Run by hand (not a ctest test):
#   build/bin/BenchmarkScaling [--resolutions 32,64] [--configs 1x2,1x1,2x1] [--json FILE]
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_program(SHAPESIM_MPIEXEC NAMES mpirun mpiexec DOC "MPI launcher for the scaling benchmark")
get_property(shapesim_have_mpi GLOBAL PROPERTY SHAPESIM_HAVE_MPI)
set(benchmark_mpiexec "")
if (shapesim_have_mpi AND SHAPESIM_MPIEXEC)
  set(benchmark_mpiexec "${SHAPESIM_MPIEXEC}")
endif ()
add_executable(BenchmarkScaling BenchmarkScaling.cxx)
target_link_libraries(BenchmarkScaling PRIVATE ShapeSim::Collections VTK::CommonCore
  VTK::CommonDataModel CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(BenchmarkScaling PRIVATE
  "SHAPESIM_SHARED_DATA=\"${SHAPESIM_SHARED_DATA}\""
  "SHAPESIM_EXECUTABLE=\"$<TARGET_FILE:shapesim>\""
  "SHAPESIM_MPIEXEC=\"${benchmark_mpiexec}\"")
add_dependencies(BenchmarkScaling shapesim)
vtk_module_autoinit(TARGETS BenchmarkScaling MODULES ShapeSim::Collections)
