# A user's own project built against an installed ShapeSim: its own VTK
# pipeline on ShapeSim's filters, rendered off-screen with no display.
cmake_minimum_required(VERSION 3.16)
project(ShapeSimConsumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(ShapeSim REQUIRED)
find_package(VTK REQUIRED COMPONENTS RenderingCore RenderingOpenGL2)
add_executable(shapesim_consumer consumer.cxx)
# ShapeSim::DistanceFieldOpenGL: the z-buffer field's renderer, registered for
# ShapeSim::DistanceField by autoinit.
target_link_libraries(shapesim_consumer PRIVATE
  ShapeSim::Core ShapeSim::Sources ShapeSim::Rendering ShapeSim::DistanceField
  ShapeSim::DistanceFieldOpenGL VTK::RenderingCore VTK::RenderingOpenGL2)
vtk_module_autoinit(TARGETS shapesim_consumer MODULES ShapeSim::Rendering
  ShapeSim::DistanceField ShapeSim::DistanceFieldOpenGL VTK::RenderingOpenGL2)
