# Hostile conditions for the program's outputs: a full and a read-only file
# system (small tmpfs mounts; skipped where mounting is not permitted), a
# killed run's temporaries, file names that are not UTF-8, and VTK's own
# message text.
find_package(nlohmann_json 3 REQUIRED)
shapesim_add_gtest(TestOutputFaults
  SOURCES TestOutputFaults.cxx
  LIBRARIES VTK::CommonCore nlohmann_json::nlohmann_json
  LABELS Faults)
add_dependencies(TestOutputFaults shapesim)

# The program's output window, compiled in from the app.
shapesim_add_gtest(TestOutputWindow
  SOURCES TestOutputWindow.cxx "${CMAKE_SOURCE_DIR}/Apps/shapesim/vtkShapeSimOutputWindow.cxx"
  LIBRARIES VTK::CommonCore VTK::CommonExecutionModel VTK::IOXML
  LABELS Faults)
target_include_directories(TestOutputWindow PRIVATE "${CMAKE_SOURCE_DIR}/Apps/shapesim")
