# Collection speed, whole processes: indexing throughput and size, search
# cost per index entry (slope over an index of replicated entries), and the
# all-pairs matrix end to end. Run by hand (not a ctest test):
#   build/bin/BenchmarkCollections [--bones DIR] [--resolutions 32,48] [--replicas 20]
add_executable(BenchmarkCollections BenchmarkCollections.cxx)
target_link_libraries(BenchmarkCollections PRIVATE ShapeSim::Collections ShapeSim::IO VTK::CommonCore
  VTK::CommonDataModel)
target_compile_definitions(BenchmarkCollections PRIVATE
  "SHAPESIM_SHARED_DATA=\"${SHAPESIM_SHARED_DATA}\""
  "SHAPESIM_EXECUTABLE=\"$<TARGET_FILE:shapesim>\"")
add_dependencies(BenchmarkCollections shapesim)
vtk_module_autoinit(TARGETS BenchmarkCollections MODULES ShapeSim::Collections ShapeSim::IO)

# The index's coding of the exterior codes (format 1 LZ4, format 2 zstd of
# planar residuals, bands): sizes, encode/decode times, and with --pairs
# what the re-rank reads. Run by hand:
#   build/bin/BenchmarkCodeCoding --index X.db [--repeats 20] [--pairs]
add_executable(BenchmarkCodeCoding BenchmarkCodeCoding.cxx)
target_link_libraries(BenchmarkCodeCoding PRIVATE ShapeSim::Collections VTK::CommonCore
  VTK::IOCore)
vtk_module_autoinit(TARGETS BenchmarkCodeCoding MODULES ShapeSim::Collections)

# The re-rank's CPU per entry (Unpack) and per pair (Compare), one thread,
# and every result in hexadecimal for comparing builds bit for bit. By hand:
#   build/bin/BenchmarkRerank --index X.db [--entries 300] [--queries 5] [--out FILE]
add_executable(BenchmarkRerank BenchmarkRerank.cxx)
target_link_libraries(BenchmarkRerank PRIVATE ShapeSim::Collections VTK::CommonCore)
vtk_module_autoinit(TARGETS BenchmarkRerank MODULES ShapeSim::Collections)
