vtk_module_add_module(ShapeSim::Visualization
  CLASSES
    vtkShapeSimHistogramChart
    vtkShapeSimDeviationView)
