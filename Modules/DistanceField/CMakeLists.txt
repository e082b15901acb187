set(classes
  vtkShapeSimDistanceGrid
  vtkShapeSimExactDistance
  vtkShapeSimSignedDistanceField
  vtkShapeSimSliceDepthRenderer
  vtkShapeSimWindingNumber
  vtkShapeSimZBufferDistance)
set(private_sources
  vtkShapeSimTriangleBVH.cxx)
set(private_headers
  vtkShapeSimGridLineCrossings.h
  vtkShapeSimTriangleBVH.h)

vtk_module_add_module(ShapeSim::DistanceField
  CLASSES ${classes}
  SOURCES ${private_sources}
  PRIVATE_HEADERS ${private_headers})

if (SHAPESIM_FUZZ_TREE)
  # In the sanitizer tree: the winding number's inner loops are numerics, not
  # parsing. Coverage instrumentation there steers nothing and made an open
  # input (a sliver prism) take 40-70 s at -O1, 40 % of it libFuzzer's
  # comparison tracing; ASan and UBSan stay on, at -O2.
  vtk_module_compile_options(ShapeSim::DistanceField
    PRIVATE -O2 -fno-sanitize=fuzzer-no-link)
endif ()
