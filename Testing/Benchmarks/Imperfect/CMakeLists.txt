# Imperfect meshes: a corruption suite built from clean bones (holes, flipped
# patches, duplicated sheets, overlapping copies, soup, deleted faces), each
# compared with its clean original, and the cost of the winding-number sign.
add_executable(ImperfectMeshesBenchmark BenchmarkImperfectMeshes.cxx)
target_include_directories(ImperfectMeshesBenchmark PRIVATE "${CMAKE_SOURCE_DIR}/Testing/IO")
target_link_libraries(ImperfectMeshesBenchmark PRIVATE ShapeSim::Similarity ShapeSim::DistanceField
  ShapeSim::DistanceFieldOpenGL ShapeSim::IO ShapeSim::Core VTK::CommonDataModel VTK::CommonSystem VTK::CommonTransforms
  VTK::RenderingOpenGL2 VTK::FiltersCore VTK::FiltersModeling)
target_compile_definitions(ImperfectMeshesBenchmark PRIVATE
  "SHAPESIM_SHARED_DATA=\"${SHAPESIM_SHARED_DATA}\"")
vtk_module_autoinit(TARGETS ImperfectMeshesBenchmark MODULES ShapeSim::Similarity
  ShapeSim::DistanceField ShapeSim::DistanceFieldOpenGL ShapeSim::IO VTK::RenderingOpenGL2)
