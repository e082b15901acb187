vtk_module_add_module(ShapeSim::Core
  CLASSES
    vtkShapeSimErrorObserver
  HEADERS
    vtkShapeSimErrorCode.h)
