vtk_module_find_package(PRIVATE
  PACKAGE SQLite3)
vtk_module_find_package(PRIVATE
  PACKAGE Eigen3
  VERSION 3.3)
# zstd (Debian's libzstd-dev): the index's coding of the exterior codes
# (vtkShapeSimExteriorCodeCoding).
vtk_module_find_package(PRIVATE
  PACKAGE zstd)

# FAISS (Debian's libfaiss-dev: a static libfaiss.a with a CMake package that
# needs OpenMP::OpenMP_CXX defined first) is optional: SHAPESIM_ENABLE_FAISS
# defaults to ON when it is found; without it the module has the embedding but
# no embedding index. hnswlib (libhnswlib-dev, header-only) would be the
# alternative ANN library.
find_package(OpenMP QUIET COMPONENTS CXX)
set(_shapesim_faiss_found OFF)
if (OpenMP_CXX_FOUND)
  find_package(faiss CONFIG QUIET)
  if (TARGET faiss)
    set(_shapesim_faiss_found ON)
  endif ()
endif ()
option(SHAPESIM_ENABLE_FAISS
  "Build the embedding index on FAISS (Debian: libfaiss-dev)" ${_shapesim_faiss_found})
if (SHAPESIM_ENABLE_FAISS AND NOT _shapesim_faiss_found)
  message(FATAL_ERROR "SHAPESIM_ENABLE_FAISS is ON but FAISS (or OpenMP) was not found "
    "(Debian: apt-get install libfaiss-dev), or configure with -DSHAPESIM_ENABLE_FAISS=OFF")
endif ()
unset(_shapesim_faiss_found)
if (SHAPESIM_ENABLE_FAISS)
  message(STATUS "ShapeSim::Collections: embedding index on FAISS")
  set(_shapesim_faiss_classes vtkShapeSimEmbeddingIndex)
else ()
  message(STATUS "ShapeSim::Collections: no embedding index (SHAPESIM_ENABLE_FAISS is OFF)")
  set(_shapesim_faiss_classes)
endif ()
set_property(GLOBAL PROPERTY SHAPESIM_HAVE_FAISS ${SHAPESIM_ENABLE_FAISS})

vtk_module_add_module(ShapeSim::Collections
  CLASSES
    vtkShapeSimShapeDescriptor
    vtkShapeSimDescriptorMatcher
    vtkShapeSimShapeIndex
    vtkShapeSimIndexScan
    vtkShapeSimShardedIndex
    vtkShapeSimCollectionAlgorithm
    vtkShapeSimIndexSearch
    vtkShapeSimScoreMatrix
    vtkShapeSimCollectionLabels
    vtkShapeSimRetrievalMetrics
    vtkShapeSimShapeGrouping
    vtkShapeSimCollectionValidator
    vtkShapeSimCollectionDescriber
    vtkShapeSimShapeEmbedding
    ${_shapesim_faiss_classes}
  SOURCES
    vtkShapeSimExteriorCodeCoding.cxx
    vtkShapeSimEmbeddingLists.cxx
  # C++ views of the index rows, the scan, prepared shapes and score values
  # for the module and its tests only (not wrapped, not installed).
  PRIVATE_HEADERS
    vtkShapeSimShapeIndexRows.h
    vtkShapeSimIndexScanHits.h
    vtkShapeSimDescriptorMatching.h
    vtkShapeSimScoreValues.h
    vtkShapeSimPublicCall.h
    vtkShapeSimExteriorCodeCoding.h
    vtkShapeSimEmbeddingLists.h
    vtkShapeSimSqliteStatement.h)
# The matcher's voxel passes have an AVX2 loop, eight voxels at a time
# (target attribute, chosen at run time: the library still runs without
# AVX2), giving the scalar loop's counts bit for bit.
include(CheckCXXSourceCompiles)
check_cxx_source_compiles("
#include <immintrin.h>
__attribute__((target(\"avx2\"))) int f() { return _mm256_movemask_ps(_mm256_setzero_ps()); }
int main() { return __builtin_cpu_supports(\"avx2\") ? f() : 0; }" SHAPESIM_HAVE_AVX2_TARGET)
if (SHAPESIM_HAVE_AVX2_TARGET)
  set_property(SOURCE vtkShapeSimDescriptorMatcher.cxx
    APPEND PROPERTY COMPILE_DEFINITIONS SHAPESIM_MATCHER_AVX2)
endif ()
# And sixteen at a time with AVX-512F. AVX-512F implies FMA, and GCC fuses a
# multiply and an add (even of intrinsics) where FMA is on: never in this
# file, whose vector loops must round as the scalar one does.
if (CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_property(SOURCE vtkShapeSimDescriptorMatcher.cxx
    APPEND PROPERTY COMPILE_OPTIONS -ffp-contract=off)
endif ()
check_cxx_source_compiles("
#include <immintrin.h>
__attribute__((target(\"avx512f\"))) int f() { return _mm512_cmp_ps_mask(_mm512_setzero_ps(), _mm512_setzero_ps(), _CMP_LT_OQ); }
int main() { return __builtin_cpu_supports(\"avx512f\") ? f() : 0; }" SHAPESIM_HAVE_AVX512_TARGET)
if (SHAPESIM_HAVE_AVX512_TARGET)
  set_property(SOURCE vtkShapeSimDescriptorMatcher.cxx
    APPEND PROPERTY COMPILE_DEFINITIONS SHAPESIM_MATCHER_AVX512)
endif ()
# SQLite, Eigen and zstd stay out of the public headers.
vtk_module_link(ShapeSim::Collections PRIVATE SQLite::SQLite3 Eigen3::Eigen zstd::libzstd_shared)
if (SHAPESIM_ENABLE_FAISS)
  # FAISS stays out of the public headers too.
  vtk_module_link(ShapeSim::Collections PRIVATE faiss OpenMP::OpenMP_CXX)
endif ()
if (SHAPESIM_ENABLE_FAISS)
  vtk_module_definitions(ShapeSim::Collections PRIVATE SHAPESIM_HAVE_FAISS=1)
else ()
  vtk_module_definitions(ShapeSim::Collections PRIVATE SHAPESIM_HAVE_FAISS=0)
endif ()
