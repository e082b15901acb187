vtk_module_find_package(PRIVATE
  PACKAGE SQLite3)
vtk_module_find_package(PRIVATE
  PACKAGE Eigen3
  VERSION 3.3)

vtk_module_add_module(ShapeSim::Collections
  CLASSES
    vtkShapeSimShapeDescriptor
    vtkShapeSimDescriptorMatcher
    vtkShapeSimShapeIndex
    vtkShapeSimIndexScan
    vtkShapeSimShardedIndex
    vtkShapeSimCollectionAlgorithm
    vtkShapeSimIndexSearch
    vtkShapeSimScoreMatrix
    vtkShapeSimCollectionLabels
    vtkShapeSimRetrievalMetrics
    vtkShapeSimShapeGrouping
    vtkShapeSimCollectionValidator
    vtkShapeSimCollectionDescriber
  # C++ views of the index rows, the scan, prepared shapes and score values
  # for the module and its tests only (not wrapped, not installed).
  PRIVATE_HEADERS
    vtkShapeSimShapeIndexRows.h
    vtkShapeSimIndexScanHits.h
    vtkShapeSimDescriptorMatching.h
    vtkShapeSimScoreValues.h)
# SQLite and Eigen stay out of the public headers.
vtk_module_link(ShapeSim::Collections PRIVATE SQLite::SQLite3 Eigen3::Eigen)
