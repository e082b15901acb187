# Installs the build into a scratch prefix, then configures, builds and runs a
# tiny outside project that finds ShapeSim with find_package and uses a module.
set(prefix "${CMAKE_BINARY_DIR}/Testing/InstallPrefix")
set(consumer_build "${CMAKE_BINARY_DIR}/Testing/ConsumerBuild")
add_test(NAME Install.CMakeInstall
  COMMAND "${CMAKE_COMMAND}" --install "${CMAKE_BINARY_DIR}" --prefix "${prefix}")
add_test(NAME Install.ConsumerConfigure
  COMMAND "${CMAKE_COMMAND}" -S "${CMAKE_CURRENT_SOURCE_DIR}/Consumer" -B "${consumer_build}"
    "-DCMAKE_PREFIX_PATH=${prefix}" -DCMAKE_BUILD_TYPE=Release)
add_test(NAME Install.ConsumerBuild
  COMMAND "${CMAKE_COMMAND}" --build "${consumer_build}")
add_test(NAME Install.ConsumerRun COMMAND "${consumer_build}/shapesim_consumer")
set_tests_properties(Install.CMakeInstall PROPERTIES FIXTURES_SETUP ShapeSimInstalled)
set_tests_properties(Install.ConsumerConfigure PROPERTIES
  FIXTURES_REQUIRED ShapeSimInstalled FIXTURES_SETUP ShapeSimConsumerConfigured)
set_tests_properties(Install.ConsumerBuild PROPERTIES
  FIXTURES_REQUIRED ShapeSimConsumerConfigured FIXTURES_SETUP ShapeSimConsumerBuilt)
set_tests_properties(Install.ConsumerRun PROPERTIES
  FIXTURES_REQUIRED ShapeSimConsumerBuilt ENVIRONMENT "DISPLAY=")

# A second project: index, search and matrix from C++ with the installed
# collection modules alone.
set(collections_build "${CMAKE_BINARY_DIR}/Testing/CollectionsConsumerBuild")
add_test(NAME Install.CollectionsConsumerConfigure
  COMMAND "${CMAKE_COMMAND}" -S "${CMAKE_CURRENT_SOURCE_DIR}/CollectionsConsumer"
    -B "${collections_build}" "-DCMAKE_PREFIX_PATH=${prefix}" -DCMAKE_BUILD_TYPE=Release)
add_test(NAME Install.CollectionsConsumerBuild
  COMMAND "${CMAKE_COMMAND}" --build "${collections_build}")
add_test(NAME Install.CollectionsConsumerRun
  COMMAND "${collections_build}/shapesim_collections_consumer"
    "${CMAKE_BINARY_DIR}/Testing/CollectionsConsumerScratch")
set_tests_properties(Install.CollectionsConsumerConfigure PROPERTIES
  FIXTURES_REQUIRED ShapeSimInstalled FIXTURES_SETUP ShapeSimCollectionsConsumerConfigured)
set_tests_properties(Install.CollectionsConsumerBuild PROPERTIES
  FIXTURES_REQUIRED ShapeSimCollectionsConsumerConfigured
  FIXTURES_SETUP ShapeSimCollectionsConsumerBuilt)
set_tests_properties(Install.CollectionsConsumerRun PROPERTIES
  FIXTURES_REQUIRED ShapeSimCollectionsConsumerBuilt ENVIRONMENT "DISPLAY=")

# The installed Python package, from the prefix alone (no build-tree path).
if (SHAPESIM_WRAP_PYTHON)
  add_test(NAME Install.PythonImport
    COMMAND "${SHAPESIM_PYTHON_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/python_import.py" "${prefix}")
  set_tests_properties(Install.PythonImport PROPERTIES
    FIXTURES_REQUIRED ShapeSimInstalled
    ENVIRONMENT "DISPLAY=;PYTHONPATH=${prefix}/${SHAPESIM_PYTHON_DESTINATION}")
endif ()
