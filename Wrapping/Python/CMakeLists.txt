# The Python package `shapesim`: one extension module per ShapeSim VTK module
# (shapesim.ShapeSimIO, shapesim.ShapeSimGeometry, ...), made by VTK's own
# wrapper tools (Debian: python3-vtk9, pulled in by libvtk9-dev), plus
# shapesim/__init__.py, which imports them all into one flat namespace.
#
# Build tree: PYTHONPATH=<build>/lib/python3/dist-packages
# Installed:  PYTHONPATH=<prefix>/lib/python3/dist-packages
# (VTK's default destination for Debian's python3; see Documentation/python.md).
vtk_module_python_default_destination(SHAPESIM_PYTHON_DESTINATION)
set(SHAPESIM_PYTHON_DESTINATION "${SHAPESIM_PYTHON_DESTINATION}" PARENT_SCOPE)

vtk_module_wrap_python(
  MODULES             ${shapesim_modules}
  TARGET              ShapeSim::Python
  PYTHON_PACKAGE      shapesim
  MODULE_DESTINATION  "${SHAPESIM_PYTHON_DESTINATION}"
  LIBRARY_DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  INSTALL_HEADERS     OFF
  WRAPPED_MODULES     shapesim_python_wrapped_modules)

# __init__.py beside the extension modules, in the build tree and installed.
set(shapesim_python_init "${CMAKE_BINARY_DIR}/${SHAPESIM_PYTHON_DESTINATION}/shapesim/__init__.py")
add_custom_command(
  OUTPUT  "${shapesim_python_init}"
  DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/shapesim/__init__.py"
  COMMAND "${CMAKE_COMMAND}" -E copy_if_different
          "${CMAKE_CURRENT_SOURCE_DIR}/shapesim/__init__.py" "${shapesim_python_init}"
  COMMENT "Copying shapesim/__init__.py to the build tree")
add_custom_target(shapesim_python_package ALL DEPENDS "${shapesim_python_init}")
install(FILES "${CMAKE_CURRENT_SOURCE_DIR}/shapesim/__init__.py"
  DESTINATION "${SHAPESIM_PYTHON_DESTINATION}/shapesim"
  COMPONENT python)

# The interpreter the tests run the package with (Testing/Python, Testing/Install).
set(SHAPESIM_PYTHON_EXECUTABLE "${Python3_EXECUTABLE}" CACHE FILEPATH
  "Interpreter for the Python tests (must have VTK's vtkmodules and numpy)")
