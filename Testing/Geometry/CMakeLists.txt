find_package(nlohmann_json 3 REQUIRED)

set(geometry_test_libraries ShapeSim::Geometry ShapeSim::IO ShapeSim::Core VTK::FiltersSources
  VTK::FiltersCore VTK::FiltersGeneral VTK::IOPLY VTK::CommonTransforms)

shapesim_add_gtest(GeometryMassPropertiesTest
  SOURCES TestMassProperties.cxx
  LIBRARIES ${geometry_test_libraries}
  LABELS Geometry)

shapesim_add_gtest(GeometryPoseCandidatesTest
  SOURCES TestPoseCandidates.cxx
  LIBRARIES ${geometry_test_libraries}
  LABELS Geometry)

shapesim_add_gtest(GeometryPoseAlignmentTest
  SOURCES TestPoseAlignment.cxx
  LIBRARIES ${geometry_test_libraries}
  LABELS Geometry)

# Every shared bone, plain and mirrored (slow: minutes on a loaded machine).
# Only one label: shapesim_add_gtest passes LABELS through gtest_discover_tests
# PROPERTIES, where a list would split into separate properties.
shapesim_add_gtest(GeometryPoseAlignmentBonesTest
  SOURCES TestPoseAlignmentBones.cxx
  LIBRARIES ${geometry_test_libraries}
  LABELS Data)

shapesim_add_gtest(GeometryAlignCommandTest
  SOURCES TestAlignCommand.cxx
  LIBRARIES ${geometry_test_libraries} VTK::IOXML nlohmann_json::nlohmann_json
  LABELS Geometry)
add_dependencies(GeometryAlignCommandTest shapesim)

shapesim_add_gtest(GeometryCadPartsTest
  SOURCES TestCadParts.cxx
  LIBRARIES ${geometry_test_libraries}
  LABELS Data)
