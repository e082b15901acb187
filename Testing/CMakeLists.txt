find_package(GTest REQUIRED)
include(GoogleTest)

# Real meshes beside the project (never copied into it); data tests skip
# themselves when the folder is absent.
get_filename_component(SHAPESIM_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" ABSOLUTE)
set(SHAPESIM_TEST_OUTPUT "${CMAKE_BINARY_DIR}/Testing/Output")
set(shapesim_testing_dir "${CMAKE_CURRENT_SOURCE_DIR}")
file(MAKE_DIRECTORY "${SHAPESIM_TEST_OUTPUT}")

# Whether ShapeSim::Rendering was built with OSMesa (SHAPESIM_ENABLE_OSMESA);
# tests that need it skip themselves or run on EGL alone without it.
get_property(shapesim_have_osmesa GLOBAL PROPERTY SHAPESIM_HAVE_OSMESA)
if (NOT shapesim_have_osmesa)
  set(shapesim_have_osmesa OFF)
endif ()

# shapesim_add_gtest(<name> SOURCES ... LIBRARIES ...)
function(shapesim_add_gtest name)
  cmake_parse_arguments(arg "" "" "SOURCES;LIBRARIES;LABELS" ${ARGN})
  add_executable(${name} ${arg_SOURCES})
  target_link_libraries(${name} PRIVATE ${arg_LIBRARIES} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    "SHAPESIM_SHARED_DATA=\"${SHAPESIM_SHARED_DATA}\""
    "SHAPESIM_TEST_OUTPUT=\"${SHAPESIM_TEST_OUTPUT}\""
    "SHAPESIM_SOURCE_DIR=\"${CMAKE_SOURCE_DIR}\""
    "SHAPESIM_EXECUTABLE=\"$<TARGET_FILE:shapesim>\""
    "SHAPESIM_HAVE_OSMESA=$<BOOL:${shapesim_have_osmesa}>")
  # ShapeSimTestGLBackends.h: the GL backends this build has.
  target_include_directories(${name} PRIVATE "${shapesim_testing_dir}")
  vtk_module_autoinit(TARGETS ${name} MODULES ${arg_LIBRARIES})
  # No test may need an X display. One label per test: gtest_discover_tests
  # writes PROPERTIES unquoted, so a list would split into separate properties.
  list(LENGTH arg_LABELS label_count)
  if (label_count GREATER 1)
    message(FATAL_ERROR "shapesim_add_gtest(${name}): one label only")
  endif ()
  gtest_discover_tests(${name}
    PROPERTIES ENVIRONMENT "DISPLAY=" LABELS "${arg_LABELS}"
    DISCOVERY_TIMEOUT 60)
endfunction()

file(GLOB shapesim_test_dirs LIST_DIRECTORIES true "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach (dir IN LISTS shapesim_test_dirs)
  if (IS_DIRECTORY "${dir}" AND EXISTS "${dir}/CMakeLists.txt")
    add_subdirectory("${dir}")
  endif ()
endforeach ()
