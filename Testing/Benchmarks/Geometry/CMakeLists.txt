# Timings of mass properties and pose alignment on real bones (not a test).
add_executable(GeometryBenchmark BenchmarkGeometry.cxx)
target_include_directories(GeometryBenchmark PRIVATE "${CMAKE_SOURCE_DIR}/Testing/Geometry")
target_link_libraries(GeometryBenchmark PRIVATE ShapeSim::Geometry ShapeSim::IO ShapeSim::Core
  VTK::FiltersCore VTK::FiltersGeneral VTK::IOPLY VTK::CommonTransforms)
target_compile_definitions(GeometryBenchmark PRIVATE
  "SHAPESIM_SHARED_DATA=\"${SHAPESIM_SHARED_DATA}\"")
vtk_module_autoinit(TARGETS GeometryBenchmark MODULES ShapeSim::Geometry ShapeSim::IO)
