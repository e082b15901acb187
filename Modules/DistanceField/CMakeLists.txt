set(classes
  vtkShapeSimDistanceGrid
  vtkShapeSimExactDistance
  vtkShapeSimSignedDistanceField
  vtkShapeSimWindingNumber
  vtkShapeSimZBufferDistance)
set(private_sources
  vtkShapeSimTriangleBVH.cxx)
set(private_headers
  vtkShapeSimTriangleBVH.h)

vtk_module_add_module(ShapeSim::DistanceField
  CLASSES ${classes}
  SOURCES ${private_sources}
  PRIVATE_HEADERS ${private_headers})
