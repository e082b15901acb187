set(classes
  vtkShapeSimDistanceGrid
  vtkShapeSimExactDistance
  vtkShapeSimSignedDistanceField
  vtkShapeSimSliceDepthRenderer
  vtkShapeSimWindingNumber
  vtkShapeSimZBufferDistance)
set(private_sources
  vtkShapeSimTriangleBVH.cxx
  vtkShapeSimTriangleBVHPacket.cxx
  vtkShapeSimTriangleBVHPacket16.cxx)
set_source_files_properties(vtkShapeSimTriangleBVHPacket16.cxx PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
set(private_headers
  vtkShapeSimGridLineCrossings.h
  vtkShapeSimTriangleBVH.h)

vtk_module_add_module(ShapeSim::DistanceField
  CLASSES ${classes}
  SOURCES ${private_sources}
  PRIVATE_HEADERS ${private_headers})

# The BVH's packet queries are compiled for AVX2 (eight points) and AVX-512F
# (sixteen points) function by function (target attribute) and chosen at run
# time, so the library still runs on CPUs without them.
include(CheckCXXSourceCompiles)
check_cxx_source_compiles("
#include <immintrin.h>
__attribute__((target(\"avx2\"))) int f() { return _mm256_movemask_ps(_mm256_setzero_ps()); }
int main() { return __builtin_cpu_supports(\"avx2\") ? f() : 0; }" SHAPESIM_HAVE_AVX2_TARGET)
if (SHAPESIM_HAVE_AVX2_TARGET)
  set_property(SOURCE vtkShapeSimTriangleBVHPacket.cxx
    APPEND PROPERTY COMPILE_DEFINITIONS SHAPESIM_BVH_AVX2)
endif ()
# The sixteen-point search likewise for AVX-512F.
check_cxx_source_compiles("
#include <immintrin.h>
__attribute__((target(\"avx512f\"))) int f() { return _mm512_cmp_ps_mask(_mm512_setzero_ps(), _mm512_setzero_ps(), _CMP_LT_OQ); }
int main() { return __builtin_cpu_supports(\"avx512f\") ? f() : 0; }" SHAPESIM_HAVE_AVX512_TARGET)
if (SHAPESIM_HAVE_AVX512_TARGET)
  set_property(SOURCE vtkShapeSimTriangleBVHPacket16.cxx
    APPEND PROPERTY COMPILE_DEFINITIONS SHAPESIM_BVH_AVX512)
endif ()

if (SHAPESIM_FUZZ_TREE)
  # In the sanitizer tree: the winding number's inner loops are numerics, not
  # parsing. Coverage instrumentation there steers nothing and made an open
  # input (a sliver prism) take 40-70 s at -O1, 40 % of it libFuzzer's
  # comparison tracing; ASan and UBSan stay on, at -O2.
  vtk_module_compile_options(ShapeSim::DistanceField
    PRIVATE -O2 -fno-sanitize=fuzzer-no-link)
endif ()
