shapesim_add_gtest(TestVisualization
  SOURCES TestVisualization.cxx
  LIBRARIES ShapeSim::Visualization ShapeSim::Similarity ShapeSim::Sources VTK::CommonDataModel
    VTK::IOImage
  LABELS Visualization)
