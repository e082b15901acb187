# Benchmark programs: ordinary executables, never registered with add_test
# (speed is measured here, not asserted in the unit tests). One folder each.
file(GLOB shapesim_benchmark_dirs LIST_DIRECTORIES true "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach (dir IN LISTS shapesim_benchmark_dirs)
  if (IS_DIRECTORY "${dir}" AND EXISTS "${dir}/CMakeLists.txt")
    add_subdirectory("${dir}")
  endif ()
endforeach ()
