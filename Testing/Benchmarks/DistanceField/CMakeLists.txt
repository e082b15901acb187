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

# One-thread timing of the tree's searches over a field's grid, checked bitwise
# against the field `shapesim sdf` wrote: build/bin/BenchmarkTriangleBVH MESH FIELD.vti.
add_executable(BenchmarkTriangleBVH BenchmarkTriangleBVH.cxx)
target_link_libraries(BenchmarkTriangleBVH PRIVATE
  ShapeSim::DistanceField VTK::CommonCore VTK::CommonDataModel VTK::IOPLY VTK::IOXML)
target_include_directories(BenchmarkTriangleBVH PRIVATE
  "${CMAKE_SOURCE_DIR}/Modules/DistanceField")
