# Off-screen render windows: depth/colour read-back with no X display, backend
# selection, and the `shapesim glinfo` command.
shapesim_add_gtest(RenderingTests
  SOURCES TestRenderWindows.cxx
  LIBRARIES ShapeSim::Rendering ShapeSim::Core VTK::FiltersSources VTK::RenderingCore VTK::RenderingOpenGL2
  LABELS Rendering)

find_package(nlohmann_json 3 REQUIRED)
shapesim_add_gtest(RenderingGlInfoCommandTests
  SOURCES TestGlInfoCommand.cxx
  LIBRARIES ShapeSim::Rendering
  LABELS Rendering)
target_link_libraries(RenderingGlInfoCommandTests PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(RenderingGlInfoCommandTests shapesim)

# The interposition forced to fail by preloading a system GL library ahead of
# libShapeSimRendering (TestInterpositionFailure.cxx); one ctest test per case.
if (TARGET ShapeSim::DistanceFieldOpenGL)
  add_executable(RenderingInterpositionFailureTests TestInterpositionFailure.cxx)
  target_link_libraries(RenderingInterpositionFailureTests PRIVATE ShapeSim::Rendering
    ShapeSim::DistanceField ShapeSim::DistanceFieldOpenGL ShapeSim::Core VTK::FiltersCore
    VTK::FiltersSources VTK::RenderingCore GTest::gtest GTest::gtest_main ${CMAKE_DL_LIBS})
  target_compile_definitions(RenderingInterpositionFailureTests PRIVATE
    "SHAPESIM_HAVE_OSMESA=$<BOOL:${shapesim_have_osmesa}>")
  target_include_directories(RenderingInterpositionFailureTests PRIVATE "${shapesim_testing_dir}")
  vtk_module_autoinit(TARGETS RenderingInterpositionFailureTests MODULES ShapeSim::Rendering
    ShapeSim::DistanceField ShapeSim::DistanceFieldOpenGL VTK::RenderingCore)
  find_library(SHAPESIM_TEST_GLEW_LIBRARY NAMES libGLEW.so.2.2 GLEW
    DOC "The system libGLEW VTK uses (preloaded by a Rendering test)")
  find_library(SHAPESIM_TEST_OPENGL_LIBRARY NAMES libOpenGL.so.0 OpenGL
    DOC "glvnd's libOpenGL (preloaded by a Rendering test)")
  foreach (case IN ITEMS glew opengl)
    string(TOUPPER "${case}" upper)
    if (NOT SHAPESIM_TEST_${upper}_LIBRARY)
      continue ()
    endif ()
    add_test(NAME Rendering.InterpositionFailure.${case}
      COMMAND RenderingInterpositionFailureTests)
    set_tests_properties(Rendering.InterpositionFailure.${case} PROPERTIES
      LABELS Rendering
      ENVIRONMENT "DISPLAY=;SHAPESIM_TEST_PRELOADED=${case};LD_PRELOAD=${SHAPESIM_TEST_${upper}_LIBRARY}")
  endforeach ()
endif ()
