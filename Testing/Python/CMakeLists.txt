# Python tests: each script runs one module's main use through the wrapped
# package from the build tree, under Debian's interpreter (the one python3-vtk9
# is built for; the first `python3` on PATH may lack VTK).
if (NOT SHAPESIM_WRAP_PYTHON)
  return ()
endif ()
# SHAPESIM_PYTHON_EXECUTABLE: see Wrapping/Python/CMakeLists.txt.

set(shapesim_python_tests
  IO           # read, validate, the loader as a source, errors as error codes
  Geometry     # mass properties against exact formulas, canonical pose, alignment
  DistanceField # exact field and z-buffer field (EGL, OSMesa) against the exact distance
  GLLoadOrder  # z-buffer after `import vtkmodules.vtkRenderingOpenGL2`: clean result or error
  Similarity   # histograms and NVE, the whole comparison, against the CLI
  Collections  # describe, index, search, matrix metrics, against the CLI
  CollectionAlgorithms # index -> search -> matrix through the collection algorithms, against the CLI
  CollectionDescriber # files -> descriptors with their status, against the CLI's index and matrix
  Visualization) # pictures as vtkImageData
foreach (name IN LISTS shapesim_python_tests)
  string(TOLOWER "${name}" file)
  add_test(NAME Python.${name}
    COMMAND "${SHAPESIM_PYTHON_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/test_${file}.py")
  # 77: the test's shared data is absent (skipped, not failed).
  set_tests_properties(Python.${name} PROPERTIES
    LABELS python
    SKIP_RETURN_CODE 77
    ENVIRONMENT "DISPLAY=;PYTHONPATH=${CMAKE_BINARY_DIR}/${SHAPESIM_PYTHON_DESTINATION};SHAPESIM_EXECUTABLE=$<TARGET_FILE:shapesim>;SHAPESIM_TEST_OUTPUT=${SHAPESIM_TEST_OUTPUT}/Python${name};SHAPESIM_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endforeach ()
