# Times the signed distance backends on a real bone against Open3D and VTK.
# Run by hand: bin/BenchmarkDistanceField --help. Not a ctest test.
add_executable(BenchmarkDistanceField BenchmarkDistanceField.cxx)
target_link_libraries(BenchmarkDistanceField PRIVATE
  ShapeSim::DistanceField ShapeSim::DistanceFieldOpenGL VTK::CommonCore VTK::CommonDataModel
  VTK::FiltersCore VTK::IOPLY)
target_compile_definitions(BenchmarkDistanceField PRIVATE
  "SHAPESIM_SHARED_DATA=\"${SHAPESIM_SHARED_DATA}\""
  "SHAPESIM_OPEN3D_SCRIPT=\"${CMAKE_CURRENT_SOURCE_DIR}/open3d_distance.py\"")
vtk_module_autoinit(TARGETS BenchmarkDistanceField MODULES ShapeSim::DistanceField
  ShapeSim::DistanceFieldOpenGL VTK::RenderingOpenGL2)
