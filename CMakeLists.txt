cmake_minimum_required(VERSION 3.16)
project(ShapeSim VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if (NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif ()

include(GNUInstallDirs)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
# Installed binaries find the installed modules without LD_LIBRARY_PATH.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

add_compile_options(-Wall -Wextra)

option(BUILD_SHARED_LIBS "Build the modules as shared libraries" ON)
option(SHAPESIM_BUILD_TESTING "Build the ShapeSim tests" ON)
# Set only by Testing/Fuzz for its sanitizer build tree: the modules the
# libFuzzer targets need (IO, Geometry, Collections, Sources and their
# dependencies) and the targets, nothing else.
option(SHAPESIM_FUZZ_TREE "Build only the fuzz targets and the modules they need" OFF)
mark_as_advanced(SHAPESIM_FUZZ_TREE)

# The VTK modules ShapeSim's own modules depend on; vtk_module_scan checks the
# per-module DEPENDS against what is found here.
set(ShapeSim_VTK_COMPONENTS
  CommonCore CommonDataModel CommonExecutionModel CommonMath CommonTransforms
  CommonSystem FiltersCore FiltersGeneral FiltersSources FiltersModeling
  FiltersGeometry IOCore IOGeometry IOPLY IOLegacy IOXML IOImage ImagingCore ImagingStencil
  RenderingCore RenderingOpenGL2 RenderingAnnotation RenderingFreeType
  RenderingContext2D RenderingContextOpenGL2 ChartsCore ViewsContext2D InteractionStyle
  CommonColor ParallelCore)
# VTK's Python modules are built for the system interpreter: find that one (not
# a python3 that comes first on PATH, e.g. pyenv's) for the wrapping's headers
# and the Python tests. Override with -DPython3_EXECUTABLE=...
if (NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter VTK was built for")
endif ()
find_package(VTK 9.1 REQUIRED COMPONENTS ${ShapeSim_VTK_COMPONENTS})

file(GLOB_RECURSE shapesim_module_files CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/Modules/*/vtk.module")
if (SHAPESIM_FUZZ_TREE)
  set(shapesim_want_all OFF)
  set(shapesim_requested_modules ShapeSim::IO ShapeSim::Geometry ShapeSim::Collections ShapeSim::Sources)
else ()
  set(shapesim_want_all ON)
  set(shapesim_requested_modules)
endif ()
vtk_module_scan(
  MODULE_FILES      ${shapesim_module_files}
  REQUEST_MODULES   ${shapesim_requested_modules}
  WANT_BY_DEFAULT   ${shapesim_want_all}
  PROVIDES_MODULES  shapesim_modules
  HIDE_MODULES_FROM_CACHE ON)

# ShapeSim::DistanceField is IMPLEMENTABLE (ShapeSim::DistanceFieldOpenGL
# registers the z-buffer renderer through VTK's object factory): its module
# header expands VTK_MODULE_AUTOINIT, which this header defines. VTK 9.1's
# vtk_module_add_module does not parse its documented AUTOINIT_INCLUDE
# argument, so the global property it falls back to is set instead.
set_property(GLOBAL PROPERTY _vtk_module_autoinit_include "\"vtkAutoInit.h\"")

vtk_module_build(
  MODULES             ${shapesim_modules}
  INSTALL_EXPORT      ShapeSim
  CMAKE_DESTINATION   "${CMAKE_INSTALL_LIBDIR}/cmake/ShapeSim"
  HEADERS_DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/ShapeSim"
  LIBRARY_NAME_SUFFIX ""
  VERSION             "${PROJECT_VERSION}"
  SOVERSION           "1")

vtk_module_export_find_packages(
  CMAKE_DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/ShapeSim"
  FILE_NAME         "ShapeSim-vtk-module-find-packages.cmake"
  MODULES           ${shapesim_modules})

include(CMakePackageConfigHelpers)
configure_package_config_file(
  cmake/ShapeSimConfig.cmake.in
  "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/cmake/ShapeSim/ShapeSimConfig.cmake"
  INSTALL_DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/ShapeSim")
write_basic_package_version_file(
  "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/cmake/ShapeSim/ShapeSimConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES
  "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/cmake/ShapeSim/ShapeSimConfig.cmake"
  "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/cmake/ShapeSim/ShapeSimConfigVersion.cmake"
  DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/ShapeSim")

if (SHAPESIM_FUZZ_TREE)
  add_subdirectory(Testing/Fuzz)
  return()
endif ()

# The Python package `shapesim` (Wrapping/Python), on by default when VTK was
# built with Python wrapping and its wrapper tools and Python's headers are
# here (Debian: libvtk9-dev brings python3-vtk9 and libpython3-dev).
set(shapesim_python_default OFF)
if (VTK_WRAP_PYTHON AND TARGET VTK::WrapPython AND TARGET VTK::WrapPythonInit)
  find_package(Python3 QUIET COMPONENTS Interpreter Development.Module)
  if (Python3_Development.Module_FOUND)
    set(shapesim_python_default ON)
  endif ()
endif ()
option(SHAPESIM_WRAP_PYTHON "Build the Python package shapesim" ${shapesim_python_default})
unset(shapesim_python_default)
if (SHAPESIM_WRAP_PYTHON)
  add_subdirectory(Wrapping/Python)
endif ()

add_subdirectory(Apps)

if (SHAPESIM_BUILD_TESTING)
  enable_testing()
  add_subdirectory(Testing)
endif ()
