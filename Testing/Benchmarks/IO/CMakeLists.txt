# Time and peak memory of ShapeSim's VTP parser against vtkXMLPolyDataReader
# (not a test).
add_executable(ReaderBenchmark BenchmarkReaders.cxx)
target_link_libraries(ReaderBenchmark PRIVATE ShapeSim::IO ShapeSim::Core
  VTK::FiltersCore VTK::IOXML)
target_compile_definitions(ReaderBenchmark PRIVATE
  "SHAPESIM_SHARED_DATA=\"${SHAPESIM_SHARED_DATA}\"")
vtk_module_autoinit(TARGETS ReaderBenchmark MODULES ShapeSim::IO)

# Reading and validating one mesh in one process (not a test).
add_executable(ReadValidateBenchmark BenchmarkReadValidate.cxx
  ${PROJECT_SOURCE_DIR}/Apps/shapesim/ProcessMemory.cxx)
target_include_directories(ReadValidateBenchmark PRIVATE ${PROJECT_SOURCE_DIR}/Apps/shapesim)
target_link_libraries(ReadValidateBenchmark PRIVATE ShapeSim::IO ShapeSim::Core
  VTK::CommonSystem)
target_compile_definitions(ReadValidateBenchmark PRIVATE
  "SHAPESIM_SHARED_DATA=\"${SHAPESIM_SHARED_DATA}\"")
vtk_module_autoinit(TARGETS ReadValidateBenchmark MODULES ShapeSim::IO)
