# The OpenGL implementation of ShapeSim::DistanceField's
# vtkShapeSimSliceDepthRenderer, registered as an object factory override when
# a consumer's autoinit (vtk_module_autoinit, or importing the Python module)
# loads this module.
vtk_object_factory_declare(
  BASE     vtkShapeSimSliceDepthRenderer
  OVERRIDE vtkShapeSimOpenGLSliceDepthRenderer)
vtk_object_factory_configure(
  SOURCE_FILE  shapesim_distance_field_opengl_factory_source
  HEADER_FILE  shapesim_distance_field_opengl_factory_header
  EXPORT_MACRO SHAPESIMDISTANCEFIELDOPENGL_EXPORT)

vtk_module_add_module(ShapeSim::DistanceFieldOpenGL
  CLASSES vtkShapeSimOpenGLSliceDepthRenderer
  SOURCES "${shapesim_distance_field_opengl_factory_source}"
  PRIVATE_HEADERS "${shapesim_distance_field_opengl_factory_header}")
