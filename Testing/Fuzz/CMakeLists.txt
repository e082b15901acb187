# libFuzzer targets of the mesh reader, one per input format, of the
# collection index (fuzz_index) and of the label CSV (fuzz_labels), built under AddressSanitizer and
# UndefinedBehaviorSanitizer with clang in a separate build tree
# (<build>/fuzz-asan: the same sources configured with SHAPESIM_FUZZ_TREE=ON,
# so only the modules these targets need), and their committed corpus run
# once as ctest tests. See README.md.
set(shapesim_fuzz_formats stl obj off ply vtp vtk)

if (SHAPESIM_FUZZ_TREE)
  # ---- inside the sanitizer tree: the targets themselves.
  foreach (format IN LISTS shapesim_fuzz_formats)
    add_executable(fuzz_${format} FuzzMeshReader.cxx)
    target_compile_definitions(fuzz_${format} PRIVATE "SHAPESIM_FUZZ_EXTENSION=\".${format}\"")
    target_link_libraries(fuzz_${format} PRIVATE
      ShapeSim::IO ShapeSim::Geometry VTK::CommonCore VTK::CommonDataModel)
    target_link_options(fuzz_${format} PRIVATE -fsanitize=fuzzer)
    vtk_module_autoinit(TARGETS fuzz_${format} MODULES ShapeSim::IO ShapeSim::Geometry)
  endforeach ()
  add_executable(fuzz_index FuzzShapeIndex.cxx)
  target_link_libraries(fuzz_index PRIVATE
    ShapeSim::Collections ShapeSim::Core ShapeSim::Sources
    VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel)
  target_link_options(fuzz_index PRIVATE -fsanitize=fuzzer)
  vtk_module_autoinit(TARGETS fuzz_index MODULES ShapeSim::Collections ShapeSim::Sources)
  add_executable(fuzz_labels FuzzCollectionLabels.cxx)
  target_link_libraries(fuzz_labels PRIVATE
    ShapeSim::Collections ShapeSim::Core VTK::CommonCore VTK::CommonDataModel)
  target_link_options(fuzz_labels PRIVATE -fsanitize=fuzzer)
  vtk_module_autoinit(TARGETS fuzz_labels MODULES ShapeSim::Collections)
  return()
endif ()

# ---- inside the normal tree: configure and build the sanitizer tree, run the corpus.
option(SHAPESIM_FUZZ
  "Build the fuzz targets under ASan/UBSan with clang (separate tree) and run their corpus as tests"
  ON)
if (NOT SHAPESIM_FUZZ)
  message(STATUS "Fuzz: off (SHAPESIM_FUZZ=OFF)")
  return()
endif ()
find_program(SHAPESIM_FUZZ_CXX NAMES clang++-14 clang++ DOC "clang++ for the sanitizer tree")
find_program(SHAPESIM_FUZZ_CC NAMES clang-14 clang DOC "clang for the sanitizer tree")
if (NOT SHAPESIM_FUZZ_CXX OR NOT SHAPESIM_FUZZ_CC)
  message(STATUS "Fuzz: skipped, no clang/clang++ (Debian: clang-14 libclang-rt-14-dev libfuzzer-14-dev)")
  return()
endif ()

# Can this clang link a libFuzzer target with both sanitizers?
set(probe_dir "${CMAKE_CURRENT_BINARY_DIR}/probe")
file(MAKE_DIRECTORY "${probe_dir}")
file(WRITE "${probe_dir}/probe.cxx"
  "#include <cstddef>\n#include <cstdint>\n"
  "extern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }\n")
execute_process(
  COMMAND "${SHAPESIM_FUZZ_CXX}" -fsanitize=fuzzer,address,undefined probe.cxx -o probe
  WORKING_DIRECTORY "${probe_dir}"
  RESULT_VARIABLE probe_result
  OUTPUT_VARIABLE probe_output
  ERROR_VARIABLE probe_output)
if (NOT probe_result EQUAL 0)
  message(STATUS "Fuzz: skipped, ${SHAPESIM_FUZZ_CXX} cannot link -fsanitize=fuzzer,address,undefined "
    "(Debian: libclang-rt-14-dev libfuzzer-14-dev)")
  return()
endif ()

set(SHAPESIM_FUZZ_SANITIZER_FLAGS
  "-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
  CACHE STRING "Sanitizer flags of the fuzz tree (coverage: -fsanitize=fuzzer-no-link is added)")
mark_as_advanced(SHAPESIM_FUZZ_SANITIZER_FLAGS)
include(ProcessorCount)
ProcessorCount(fuzz_jobs)
if (fuzz_jobs EQUAL 0)
  set(fuzz_jobs 2)
endif ()

set(fuzz_tree "${CMAKE_BINARY_DIR}/fuzz-asan")
set(fuzz_build_script "${CMAKE_CURRENT_BINARY_DIR}/FuzzBuild.cmake")
configure_file(FuzzBuild.cmake.in "${fuzz_build_script}" @ONLY)

# `cmake --build build --target fuzz_asan` builds the tree by hand; the
# FuzzBuild test does the same before the corpus tests.
add_custom_target(fuzz_asan
  COMMAND "${CMAKE_COMMAND}" -P "${fuzz_build_script}"
  USES_TERMINAL
  COMMENT "Configuring and building the sanitizer fuzz tree in ${fuzz_tree}")
add_test(NAME FuzzBuild COMMAND "${CMAKE_COMMAND}" -P "${fuzz_build_script}")
set_tests_properties(FuzzBuild PROPERTIES
  FIXTURES_SETUP ShapeSimFuzzTargets
  TIMEOUT 3600
  LABELS Fuzz)

# Each corpus file runs once (libFuzzer runs the files given as arguments);
# a crash, a sanitizer report, a run over 5 s or over 2 GiB fails the test.
set(fuzz_environment
  "ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:symbolize=1"
  "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1"
  "SHAPESIM_FUZZ_VERBOSE=0")
foreach (format IN LISTS shapesim_fuzz_formats ITEMS index labels)
  file(GLOB corpus_files CONFIGURE_DEPENDS
    "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${format}/*")
  list(SORT corpus_files)
  if (NOT corpus_files)
    message(FATAL_ERROR "Fuzz: no corpus in ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${format}")
  endif ()
  add_test(NAME FuzzCorpus_${format}
    COMMAND "${fuzz_tree}/bin/fuzz_${format}"
      -rss_limit_mb=2048 -timeout=5 -runs=1 ${corpus_files})
  set_tests_properties(FuzzCorpus_${format} PROPERTIES
    FIXTURES_REQUIRED ShapeSimFuzzTargets
    ENVIRONMENT "${fuzz_environment}"
    TIMEOUT 900
    LABELS Fuzz)
endforeach ()
