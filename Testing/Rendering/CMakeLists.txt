# Off-screen render windows: depth/colour read-back with no X display, backend
# selection, and the `shapesim glinfo` command.
shapesim_add_gtest(RenderingTests
  SOURCES TestRenderWindows.cxx
  LIBRARIES ShapeSim::Rendering VTK::FiltersSources VTK::RenderingCore VTK::RenderingOpenGL2
  LABELS Rendering)

find_package(nlohmann_json 3 REQUIRED)
shapesim_add_gtest(RenderingGlInfoCommandTests
  SOURCES TestGlInfoCommand.cxx
  LIBRARIES ShapeSim::Rendering
  LABELS Rendering)
target_link_libraries(RenderingGlInfoCommandTests PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(RenderingGlInfoCommandTests shapesim)
