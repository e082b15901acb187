# A user's own project built against an installed ShapeSim.
cmake_minimum_required(VERSION 3.16)
project(ShapeSimConsumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(ShapeSim REQUIRED)
add_executable(shapesim_consumer consumer.cxx)
target_link_libraries(shapesim_consumer PRIVATE ShapeSim::Core)
vtk_module_autoinit(TARGETS shapesim_consumer MODULES ShapeSim::Core)
