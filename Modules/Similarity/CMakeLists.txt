vtk_module_add_module(ShapeSim::Similarity
  CLASSES
    vtkShapeSimDistanceHistogram
    vtkShapeSimShapeComparison)
