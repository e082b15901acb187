# The embedding pre-filter of collection search (issue 13): recall of the
# embedding's shortlist against the exhaustive exact top 10, and the FAISS
# index's query time against its size. Run by hand (not a ctest test):
#   build/bin/BenchmarkEmbedding generate --count 1000 --resolution 16 -o gen.db
#   build/bin/BenchmarkEmbedding recall --index bones.db --variants "10,6,6,0.5,1"
#   build/bin/BenchmarkEmbedding ann --index bones.db --index gen.db --sizes 1000,1000000
#   build/bin/BenchmarkEmbedding scale --index gen10k.db --sizes 1000,10000,100000,1000000
get_property(_shapesim_have_faiss GLOBAL PROPERTY SHAPESIM_HAVE_FAISS)
if (_shapesim_have_faiss)
  add_executable(BenchmarkEmbedding BenchmarkEmbedding.cxx)
  target_link_libraries(BenchmarkEmbedding PRIVATE ShapeSim::Collections ShapeSim::Sources
    VTK::CommonCore VTK::CommonDataModel VTK::CommonTransforms VTK::FiltersGeneral)
  # scale: builds the large indexes with SQL directly.
  find_package(SQLite3 REQUIRED)
  target_link_libraries(BenchmarkEmbedding PRIVATE SQLite::SQLite3)
  vtk_module_autoinit(TARGETS BenchmarkEmbedding MODULES ShapeSim::Collections ShapeSim::Sources)
endif ()
unset(_shapesim_have_faiss)
