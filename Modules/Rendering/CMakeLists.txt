# Off-screen render windows (OSMesa, EGL) for Debian's X-only VTK 9.1.
#
# Link order matters here (see vtkShapeSimGLCompatibility.h): every target
# linking ShapeSim::Rendering must load libShapeSimRendering before libGLEW and
# libGL (so our glewInit/glXGetProcAddressARB wrappers win) and libOSMesa before
# libGL/libOpenGL (so VTK's direct GL 1.x calls reach Mesa's libglapi). The
# libraries are therefore placed at the front of ShapeSim::Rendering's link
# interface, ahead of VTK's rendering libraries.

# EGL: CMake's own FindOpenGL (OpenGL::EGL, glvnd's libEGL).
vtk_module_find_package(PACKAGE OpenGL COMPONENTS EGL)

# OSMesa has no CMake package; pkg-config names the library, find_library
# gives an absolute path that an installed ShapeSim's export can carry.
find_package(PkgConfig QUIET)
if (PkgConfig_FOUND)
  pkg_check_modules(SHAPESIM_PC_OSMESA QUIET osmesa)
endif ()
find_library(SHAPESIM_OSMESA_LIBRARY NAMES OSMesa OSMesa8
  HINTS ${SHAPESIM_PC_OSMESA_LIBRARY_DIRS}
  DOC "libOSMesa (Debian: libosmesa6-dev)")
find_path(SHAPESIM_OSMESA_INCLUDE_DIR NAMES GL/osmesa.h
  HINTS ${SHAPESIM_PC_OSMESA_INCLUDE_DIRS}
  DOC "Directory holding GL/osmesa.h (Debian: libosmesa6-dev)")
if (NOT SHAPESIM_OSMESA_LIBRARY OR NOT SHAPESIM_OSMESA_INCLUDE_DIR)
  message(FATAL_ERROR "ShapeSim::Rendering needs OSMesa (Debian: apt-get install libosmesa6-dev)")
endif ()

vtk_module_add_module(ShapeSim::Rendering
  CLASSES
    vtkShapeSimHeadlessRenderWindow
    vtkShapeSimEGLRenderWindow
    vtkShapeSimOSMesaRenderWindow
    vtkShapeSimRenderWindowFactory
  SOURCES
    vtkShapeSimGLCompatibility.cxx
  HEADERS
    vtkShapeSimGLCompatibility.h)

vtk_module_include(ShapeSim::Rendering PRIVATE "${SHAPESIM_OSMESA_INCLUDE_DIR}")

# Link interface for every consumer (build tree and installed package):
#  1. a linker flag that records libShapeSimRendering and libOSMesa as direct
#     DT_NEEDED entries of the consumer even under Debian's default
#     --as-needed, so at run time they are searched before libGLEW, libGL and
#     libOpenGL, which are only pulled in as dependencies of VTK's libraries.
#     (Measured: without it, `shapesim` got libOpenGL as a direct dependency
#     ahead of libOSMesa, and every GL call under OSMesa was a no-op.)
#  2. libOSMesa and EGL before the VTK rendering libraries vtk_module_add_module
#     put there.
get_property(_shapesim_rendering_target GLOBAL PROPERTY "_vtk_module_ShapeSim::Rendering_target_name")
target_link_libraries(${_shapesim_rendering_target} PRIVATE ${CMAKE_DL_LIBS})
get_target_property(_shapesim_rendering_link ${_shapesim_rendering_target} LINK_LIBRARIES)
get_target_property(_shapesim_rendering_interface ${_shapesim_rendering_target} INTERFACE_LINK_LIBRARIES)
set_property(TARGET ${_shapesim_rendering_target} PROPERTY LINK_LIBRARIES
  "${SHAPESIM_OSMESA_LIBRARY};OpenGL::EGL;${_shapesim_rendering_link}")
set(_shapesim_rendering_first
  "-Wl,--push-state,--no-as-needed,$<TARGET_FILE:ShapeSim::Rendering>,${SHAPESIM_OSMESA_LIBRARY},--pop-state")
set_property(TARGET ${_shapesim_rendering_target} PROPERTY INTERFACE_LINK_LIBRARIES
  "${_shapesim_rendering_first};${SHAPESIM_OSMESA_LIBRARY};OpenGL::EGL;${_shapesim_rendering_interface}")
unset(_shapesim_rendering_first)
unset(_shapesim_rendering_link)
unset(_shapesim_rendering_interface)
unset(_shapesim_rendering_target)
