find_package(nlohmann_json 3 REQUIRED)

shapesim_add_gtest(TestShapeSimMeshReader
  SOURCES TestMeshReader.cxx
  LIBRARIES ShapeSim::IO VTK::FiltersCore VTK::FiltersSources VTK::IOPLY VTK::IOLegacy VTK::IOXML
  LABELS IO)

shapesim_add_gtest(TestShapeSimSurfaceValidator
  SOURCES TestSurfaceValidator.cxx
  LIBRARIES ShapeSim::IO VTK::FiltersCore VTK::FiltersSources
  LABELS IO)

# Runs the shapesim program on every shared mesh and bone.
shapesim_add_gtest(TestShapeSimPropsCli
  SOURCES TestPropsCli.cxx
  LIBRARIES ShapeSim::IO VTK::FiltersCore VTK::CommonTransforms VTK::FiltersGeneral VTK::IOXML
    nlohmann_json::nlohmann_json
  LABELS IO)
add_dependencies(TestShapeSimPropsCli shapesim)

shapesim_add_gtest(TestShapeSimSurfaceDebris
  SOURCES TestSurfaceDebris.cxx
  LIBRARIES ShapeSim::IO ShapeSim::Sources
  LABELS IO)

# Surfaces not certified closed: winding-number inside/outside end to end.
shapesim_add_gtest(TestShapeSimImperfectMeshes
  SOURCES TestImperfectMeshes.cxx
  LIBRARIES ShapeSim::IO ShapeSim::DistanceField ShapeSim::Geometry ShapeSim::Similarity
    VTK::FiltersCore VTK::FiltersSources
  LABELS IO)

# The z-buffer field on surfaces signed by winding number (needs an OpenGL
# context through ShapeSim::DistanceFieldOpenGL; skips itself without one).
if (TARGET ShapeSim::DistanceFieldOpenGL)
  shapesim_add_gtest(TestShapeSimImperfectZBuffer
    SOURCES TestImperfectZBuffer.cxx
    LIBRARIES ShapeSim::IO ShapeSim::DistanceField ShapeSim::DistanceFieldOpenGL
      VTK::IOXML nlohmann_json::nlohmann_json
    LABELS IO)
  add_dependencies(TestShapeSimImperfectZBuffer shapesim)
endif ()
