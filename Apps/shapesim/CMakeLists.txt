find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Each subcommand lives in Command<Name>.cxx and registers itself in main.cxx.
file(GLOB shapesim_command_sources CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/Command*.cxx")
add_executable(shapesim
  main.cxx
  ShapeSimApp.cxx
  ${shapesim_command_sources})
target_link_libraries(shapesim PRIVATE
  ${shapesim_modules}
  CLI11::CLI11
  nlohmann_json::nlohmann_json
  VTK::CommonCore
  VTK::CommonTransforms
  VTK::FiltersGeneral
  VTK::IOGeometry
  VTK::IOImage
  VTK::IOLegacy
  VTK::IOPLY
  VTK::IOXML
  VTK::RenderingOpenGL2
  VTK::RenderingFreeType
  VTK::RenderingContextOpenGL2)
vtk_module_autoinit(TARGETS shapesim MODULES ${shapesim_modules} VTK::RenderingOpenGL2
  VTK::RenderingFreeType VTK::RenderingContextOpenGL2)
install(TARGETS shapesim RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
