vtk_module_add_module(ShapeSim::Visualization
  CLASSES
    vtkShapeSimPictureAlgorithm
    vtkShapeSimHistogramChart
    vtkShapeSimDeviationView
    vtkShapeSimMatrixHeatMap
    vtkShapeSimContactSheet)
