# A second user's project against an installed ShapeSim: the collection work
# (index, search, matrix) from C++ with the installed modules alone.
cmake_minimum_required(VERSION 3.16)
project(ShapeSimCollectionsConsumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(ShapeSim REQUIRED)
add_executable(shapesim_collections_consumer collections_consumer.cxx)
target_link_libraries(shapesim_collections_consumer PRIVATE
  ShapeSim::Collections ShapeSim::Sources)
vtk_module_autoinit(TARGETS shapesim_collections_consumer MODULES ShapeSim::Collections
  ShapeSim::Sources)
