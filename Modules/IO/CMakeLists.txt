# OpenMesh (OFF reading) and Eigen stay out of the public headers. OpenMesh is
# a shared library: the exported package finds it again for consumers. Eigen is
# header-only and private.
vtk_module_find_package(
  PACKAGE OpenMesh)
vtk_module_find_package(PRIVATE
  PACKAGE Eigen3
  VERSION 3.3)

vtk_module_add_module(ShapeSim::IO
  CLASSES
    vtkShapeSimMeshReader
    vtkShapeSimSurfaceValidator
    vtkShapeSimSurfaceLoader
  HEADERS
    vtkShapeSimSurfaceReport.h
  SOURCES
    vtkShapeSimMeshParsing.cxx
    vtkShapeSimPlyParser.cxx
    vtkShapeSimLegacyVtkParser.cxx
    vtkShapeSimOffParser.cxx
  PRIVATE_HEADERS
    vtkShapeSimMeshParsing.h
    vtkShapeSimTriangles.h)
vtk_module_link(ShapeSim::IO
  PRIVATE
    OpenMeshCore
    Eigen3::Eigen)
