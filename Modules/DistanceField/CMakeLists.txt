set(classes
  vtkShapeSimDistanceGrid
  vtkShapeSimExactDistance
  vtkShapeSimSignedDistanceField)
set(private_sources
  vtkShapeSimTriangleBVH.cxx)
set(private_headers
  vtkShapeSimTriangleBVH.h)

# The paper's z-buffer backend needs the headless render windows of
# ShapeSim::Rendering; without it the filter reports that the backend is absent.
set(have_zbuffer OFF)
if (TARGET ShapeSim::Rendering AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/vtkShapeSimZBufferDistance.cxx")
  set(have_zbuffer ON)
  list(APPEND classes vtkShapeSimZBufferDistance)
endif ()

vtk_module_add_module(ShapeSim::DistanceField
  CLASSES ${classes}
  SOURCES ${private_sources}
  PRIVATE_HEADERS ${private_headers})
if (have_zbuffer)
  vtk_module_definitions(ShapeSim::DistanceField PRIVATE SHAPESIM_HAVE_ZBUFFER)
endif ()
