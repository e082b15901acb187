shapesim_add_gtest(TestDistanceHistogram
  SOURCES TestDistanceHistogram.cxx
  LIBRARIES ShapeSim::Similarity ShapeSim::Core VTK::CommonDataModel
  LABELS Similarity)
