# Opens every file `shapesim compare --out` (and `shapesim sdf`) writes in
# ParaView 5.11's pvpython, as a user would. ParaView is not a build dependency:
# Scripts/install-paraview.sh unpacks it into SHAPESIM_PARAVIEW_PREFIX (setup.sh
# test does so before ctest). The test is always registered; without pvpython it
# fails and says how to install it, since CI installs it and a miss is real.
set(SHAPESIM_PARAVIEW_PREFIX "${CMAKE_BINARY_DIR}/paraview-prefix" CACHE PATH
  "Where Scripts/install-paraview.sh unpacked ParaView (read by Scripts/pvpython.sh)")
set(SHAPESIM_PVPYTHON "${CMAKE_SOURCE_DIR}/Scripts/pvpython.sh" CACHE FILEPATH
  "pvpython, or a wrapper running it, for the ParaView tests")

set(out "${CMAKE_BINARY_DIR}/Testing/Output/ParaView")

add_test(NAME ParaView.MakeOutputs
  COMMAND "${CMAKE_COMMAND}" "-Dshapesim=$<TARGET_FILE:shapesim>" "-Dout=${out}"
    -P "${CMAKE_CURRENT_SOURCE_DIR}/MakeOutputs.cmake")
set_tests_properties(ParaView.MakeOutputs PROPERTIES
  FIXTURES_SETUP ShapeSimParaViewOutputs LABELS ParaView ENVIRONMENT "DISPLAY=" TIMEOUT 900)

add_test(NAME ParaView.OpenOutputs
  COMMAND "${SHAPESIM_PVPYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/open_outputs.py" "${out}")
set_tests_properties(ParaView.OpenOutputs PROPERTIES
  FIXTURES_REQUIRED ShapeSimParaViewOutputs LABELS ParaView TIMEOUT 300
  ENVIRONMENT "DISPLAY=;SHAPESIM_PARAVIEW_PREFIX=${SHAPESIM_PARAVIEW_PREFIX}")
