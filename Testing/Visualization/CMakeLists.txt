shapesim_add_gtest(TestVisualization
  SOURCES TestVisualization.cxx
  LIBRARIES ShapeSim::Visualization ShapeSim::Similarity ShapeSim::Sources VTK::CommonDataModel
    VTK::IOImage
  LABELS Visualization)

shapesim_add_gtest(TestMatrixHeatMap
  SOURCES TestMatrixHeatMap.cxx
  LIBRARIES ShapeSim::Visualization ShapeSim::Core VTK::CommonCore VTK::CommonDataModel VTK::IOImage
  LABELS Visualization)

shapesim_add_gtest(TestContactSheet
  SOURCES TestContactSheet.cxx
  LIBRARIES ShapeSim::Visualization ShapeSim::Core ShapeSim::Sources VTK::CommonCore
    VTK::CommonDataModel VTK::CommonTransforms VTK::FiltersGeneral VTK::IOImage VTK::IOPLY
  LABELS Visualization)
