find_package(SQLite3 REQUIRED)

shapesim_add_gtest(TestCollections
  SOURCES TestCollections.cxx
  LIBRARIES ShapeSim::Collections ShapeSim::Sources ShapeSim::Similarity ShapeSim::Geometry
    ShapeSim::DistanceField VTK::CommonTransforms VTK::FiltersGeneral VTK::FiltersCore VTK::IOCore
    SQLite::SQLite3
  LABELS Collections)
shapesim_add_gtest(TestCollectionCommands
  SOURCES TestCollectionCommands.cxx
  LIBRARIES VTK::IOImage VTK::CommonDataModel
  LABELS Collections)
shapesim_add_gtest(TestRetrievalQuality
  SOURCES TestRetrievalQuality.cxx
  LIBRARIES VTK::CommonCore
  LABELS Data)
shapesim_add_gtest(TestIndexFaults
  SOURCES TestIndexFaults.cxx
  LIBRARIES ShapeSim::Collections VTK::IOCore SQLite::SQLite3
  LABELS Collections)
shapesim_add_gtest(TestCollectionValidator
  SOURCES TestCollectionValidator.cxx
  LIBRARIES ShapeSim::Collections ShapeSim::IO ShapeSim::DistanceField
  LABELS Collections)
shapesim_add_gtest(TestCollectionAlgorithms
  SOURCES TestCollectionAlgorithms.cxx
  LIBRARIES ShapeSim::Collections ShapeSim::Sources
  LABELS Collections)
get_property(_shapesim_have_faiss GLOBAL PROPERTY SHAPESIM_HAVE_FAISS)
if (_shapesim_have_faiss)
  shapesim_add_gtest(TestEmbedding
    SOURCES TestEmbedding.cxx
    LIBRARIES ShapeSim::Collections ShapeSim::Sources
    LABELS Collections)
endif ()
unset(_shapesim_have_faiss)
shapesim_add_gtest(TestSearchPrefilter
  SOURCES TestSearchPrefilter.cxx
  LIBRARIES ShapeSim::Collections ShapeSim::Sources ShapeSim::Similarity SQLite::SQLite3
  LABELS Collections)
