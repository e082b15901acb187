set(distance_field_test_libraries
  ShapeSim::DistanceField ShapeSim::Core VTK::FiltersCore VTK::FiltersSources
  VTK::FiltersGeneral VTK::CommonComputationalGeometry VTK::IOPLY VTK::CommonDataModel)

shapesim_add_gtest(TestExactDistance
  SOURCES TestExactDistance.cxx
  LIBRARIES ${distance_field_test_libraries}
  LABELS DistanceField)

shapesim_add_gtest(TestWindingNumber
  SOURCES TestWindingNumber.cxx
  LIBRARIES ${distance_field_test_libraries} VTK::CommonTransforms
  LABELS DistanceField)

# The z-buffer field without its rendering module: a clean error, no GL loaded.
shapesim_add_gtest(TestZBufferWithoutOpenGL
  SOURCES TestZBufferWithoutOpenGL.cxx
  LIBRARIES ${distance_field_test_libraries}
  LABELS DistanceField)

# Renders off-screen through OSMesa and EGL (ShapeSim::DistanceFieldOpenGL).
if (TARGET ShapeSim::DistanceFieldOpenGL)
  shapesim_add_gtest(TestZBufferDistance
    SOURCES TestZBufferDistance.cxx
    LIBRARIES ${distance_field_test_libraries} ShapeSim::DistanceFieldOpenGL
    LABELS DistanceField)
endif ()

# The sdf subcommand, run as a program.
find_package(nlohmann_json 3 REQUIRED)
shapesim_add_gtest(TestSdfCli
  SOURCES TestSdfCli.cxx
  LIBRARIES VTK::FiltersSources VTK::FiltersCore VTK::IOGeometry VTK::IOXML
    VTK::CommonDataModel nlohmann_json::nlohmann_json
  LABELS DistanceField)
add_dependencies(TestSdfCli shapesim)

# The packet searches against the one-point search (both lane widths where
# the CPU has them); the tree's header is the module's private one.
shapesim_add_gtest(TestTriangleBVHPackets
  SOURCES TestTriangleBVHPackets.cxx
  LIBRARIES ${distance_field_test_libraries}
  LABELS DistanceField)
