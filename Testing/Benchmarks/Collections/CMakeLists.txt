# Collection speed, whole processes: indexing throughput and size, search
# cost per index entry (slope over an index of replicated entries), and the
# all-pairs matrix end to end. Run by hand (not a ctest test):
#   build/bin/BenchmarkCollections [--bones DIR] [--resolutions 32,48] [--replicas 20]
add_executable(BenchmarkCollections BenchmarkCollections.cxx)
target_link_libraries(BenchmarkCollections PRIVATE ShapeSim::Collections ShapeSim::IO VTK::CommonCore
  VTK::CommonDataModel)
target_compile_definitions(BenchmarkCollections PRIVATE
  "SHAPESIM_SHARED_DATA=\"${SHAPESIM_SHARED_DATA}\""
  "SHAPESIM_EXECUTABLE=\"$<TARGET_FILE:shapesim>\"")
add_dependencies(BenchmarkCollections shapesim)
vtk_module_autoinit(TARGETS BenchmarkCollections MODULES ShapeSim::Collections ShapeSim::IO)
