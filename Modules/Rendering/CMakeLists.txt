# Off-screen render windows (OSMesa, EGL) for Debian's X-only VTK 9.1.
#
# Link order matters here (see vtkShapeSimGLCompatibility.h): every target
# linking ShapeSim::Rendering must load libShapeSimRendering before libGLEW and
# libGL/libOpenGL, so that our glewInit/glXGetProcAddressARB wrappers and our
# forwarders of the GL 1.x functions VTK calls directly win. The library is
# therefore placed at the front of ShapeSim::Rendering's link interface, ahead
# of VTK's rendering libraries. libOSMesa is not linked at all: it is dlopen'ed
# when the first OSMesa window makes its context (it pulls libLLVM, 0.07 s of
# every process's start-up when it was a dependency).

# EGL: CMake's own FindOpenGL (OpenGL::EGL, glvnd's libEGL).
vtk_module_find_package(PACKAGE OpenGL COMPONENTS EGL)

# OSMesa is optional (Mesa 25.1 removed it): SHAPESIM_ENABLE_OSMESA defaults to
# ON when libOSMesa and GL/osmesa.h are found. Without it the module has the
# EGL window only, and the factory reports "osmesa" as not built.
# OSMesa has no CMake package; pkg-config names the library, find_library
# gives its file, whose SONAME the module dlopen's at run time (the header
# gives the types and constants; nothing links libOSMesa).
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
set(_shapesim_osmesa_found OFF)
if (SHAPESIM_OSMESA_LIBRARY AND SHAPESIM_OSMESA_INCLUDE_DIR)
  set(_shapesim_osmesa_found ON)
endif ()
option(SHAPESIM_ENABLE_OSMESA
  "Build the OSMesa render window (needs libOSMesa; Mesa 25.1 removed it)"
  ${_shapesim_osmesa_found})
if (SHAPESIM_ENABLE_OSMESA AND NOT _shapesim_osmesa_found)
  message(FATAL_ERROR "SHAPESIM_ENABLE_OSMESA is ON but OSMesa was not found "
    "(Debian: apt-get install libosmesa6-dev), or configure with -DSHAPESIM_ENABLE_OSMESA=OFF "
    "for EGL only")
endif ()
unset(_shapesim_osmesa_found)
if (SHAPESIM_ENABLE_OSMESA)
  # The name dlopen asks for: the SONAME (libOSMesa.so.8, in the runtime
  # package), else the file found.
  get_filename_component(_shapesim_osmesa_file "${SHAPESIM_OSMESA_LIBRARY}" REALPATH)
  get_filename_component(_shapesim_osmesa_soname "${_shapesim_osmesa_file}" NAME)
  if (CMAKE_OBJDUMP)
    execute_process(COMMAND "${CMAKE_OBJDUMP}" -p "${_shapesim_osmesa_file}"
      OUTPUT_VARIABLE _shapesim_osmesa_dump ERROR_QUIET RESULT_VARIABLE _shapesim_osmesa_result)
    if (_shapesim_osmesa_result EQUAL 0 AND _shapesim_osmesa_dump MATCHES "SONAME +([^ \t\r\n]+)")
      set(_shapesim_osmesa_soname "${CMAKE_MATCH_1}")
    endif ()
  endif ()
  message(STATUS "ShapeSim::Rendering: EGL and OSMesa (${_shapesim_osmesa_soname}, loaded at run time)")
  set(_shapesim_osmesa_classes vtkShapeSimOSMesaRenderWindow)
else ()
  message(STATUS "ShapeSim::Rendering: EGL only (SHAPESIM_ENABLE_OSMESA is OFF)")
  set(_shapesim_osmesa_classes)
endif ()
set_property(GLOBAL PROPERTY SHAPESIM_HAVE_OSMESA ${SHAPESIM_ENABLE_OSMESA})

vtk_module_add_module(ShapeSim::Rendering
  CLASSES
    vtkShapeSimHeadlessRenderWindow
    vtkShapeSimEGLRenderWindow
    ${_shapesim_osmesa_classes}
    vtkShapeSimRenderWindowFactory
  SOURCES
    vtkShapeSimGLCompatibility.cxx
  # Internal plumbing of the windows: not installed, not wrapped.
  PRIVATE_HEADERS
    vtkShapeSimGLCompatibility.h
    vtkShapeSimGLEntryPoints.h)

if (SHAPESIM_ENABLE_OSMESA)
  vtk_module_include(ShapeSim::Rendering PRIVATE "${SHAPESIM_OSMESA_INCLUDE_DIR}")
  vtk_module_definitions(ShapeSim::Rendering PRIVATE SHAPESIM_HAVE_OSMESA=1
    "SHAPESIM_OSMESA_SONAME=\"${_shapesim_osmesa_soname}\""
    "SHAPESIM_OSMESA_FILE=\"${_shapesim_osmesa_file}\"")
  unset(_shapesim_osmesa_soname)
  unset(_shapesim_osmesa_file)
  unset(_shapesim_osmesa_dump)
  unset(_shapesim_osmesa_result)
else ()
  vtk_module_definitions(ShapeSim::Rendering PRIVATE SHAPESIM_HAVE_OSMESA=0)
endif ()

# Link interface for every consumer (build tree and installed package):
#  1. a linker flag that records libShapeSimRendering as a direct DT_NEEDED
#     entry of the consumer even under Debian's default --as-needed, so at run
#     time it is searched before libGLEW, libGL and libOpenGL, which are only
#     pulled in as dependencies of VTK's libraries. (Measured: without it,
#     `shapesim` got libOpenGL as a direct dependency ahead of it, and every GL
#     call under OSMesa was a no-op.)
#  2. EGL before the VTK rendering libraries vtk_module_add_module put there.
get_property(_shapesim_rendering_target GLOBAL PROPERTY "_vtk_module_ShapeSim::Rendering_target_name")
target_link_libraries(${_shapesim_rendering_target} PRIVATE ${CMAKE_DL_LIBS})
get_target_property(_shapesim_rendering_link ${_shapesim_rendering_target} LINK_LIBRARIES)
get_target_property(_shapesim_rendering_interface ${_shapesim_rendering_target} INTERFACE_LINK_LIBRARIES)
set_property(TARGET ${_shapesim_rendering_target} PROPERTY LINK_LIBRARIES
  "OpenGL::EGL;${_shapesim_rendering_link}")
set(_shapesim_rendering_first
  "-Wl,--push-state,--no-as-needed,$<TARGET_FILE:ShapeSim::Rendering>,--pop-state")
set_property(TARGET ${_shapesim_rendering_target} PROPERTY INTERFACE_LINK_LIBRARIES
  "${_shapesim_rendering_first};OpenGL::EGL;${_shapesim_rendering_interface}")
unset(_shapesim_rendering_first)
unset(_shapesim_rendering_link)
unset(_shapesim_rendering_interface)
unset(_shapesim_rendering_target)
unset(_shapesim_osmesa_classes)
