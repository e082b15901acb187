# Times `compare` of two real bones end to end, per step, at several
# resolutions and both distance backends. Run by hand (not a ctest test):
#   build/bin/BenchmarkCompare [A.ply B.ply] [--resolutions 64,128,256]
add_executable(BenchmarkCompare BenchmarkCompare.cxx)
target_link_libraries(BenchmarkCompare PRIVATE ShapeSim::Similarity ShapeSim::DistanceField
  ShapeSim::DistanceFieldOpenGL ShapeSim::IO VTK::CommonCore
  VTK::CommonSystem)
target_compile_definitions(BenchmarkCompare PRIVATE
  "SHAPESIM_SHARED_DATA=\"${SHAPESIM_SHARED_DATA}\"")
vtk_module_autoinit(TARGETS BenchmarkCompare MODULES ShapeSim::Similarity ShapeSim::IO
  ShapeSim::DistanceFieldOpenGL VTK::RenderingOpenGL2)
