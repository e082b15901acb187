vtk_module_add_module(ShapeSim::Sources
  CLASSES
    vtkShapeSimShapeSource)
