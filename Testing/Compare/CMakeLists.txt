shapesim_add_gtest(TestShapeComparison
  SOURCES TestShapeComparison.cxx
  LIBRARIES ShapeSim::Similarity ShapeSim::Sources ShapeSim::Geometry VTK::CommonTransforms
    VTK::FiltersCore VTK::FiltersGeneral
  LABELS Compare)
shapesim_add_gtest(TestCompareCommand
  SOURCES TestCompareCommand.cxx
  LIBRARIES ShapeSim::Sources VTK::IOXML VTK::IOImage VTK::CommonDataModel
  LABELS Compare)
shapesim_add_gtest(TestCompareBones
  SOURCES TestCompareBones.cxx
  LIBRARIES ShapeSim::Similarity ShapeSim::IO
  LABELS Data)
