shapesim_add_gtest(TestShapeSource
  SOURCES TestShapeSource.cxx
  LIBRARIES ShapeSim::Sources VTK::CommonTransforms VTK::FiltersCore VTK::FiltersGeneral VTK::IOXML
  LABELS Sources)
