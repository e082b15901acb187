# Eigen is header-only and private. (OpenMesh is no longer used here: its OFF
# reader hung and misread files the own parser now handles; see
# Documentation/validation.md.)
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
    vtkShapeSimVtpParser.cxx
  PRIVATE_HEADERS
    vtkShapeSimMeshParsing.h
    vtkShapeSimTriangles.h)
vtk_module_link(ShapeSim::IO
  PRIVATE
    Eigen3::Eigen)
