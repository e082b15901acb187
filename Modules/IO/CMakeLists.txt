# Eigen is header-only and private. (OpenMesh is no longer used here: its OFF
# reader hung and misread files the own parser now handles; see
# Documentation/validation.md.)
vtk_module_find_package(PRIVATE
  PACKAGE Eigen3
  VERSION 3.3)
# CGAL (header-only since 5.0; Debian: libcgal-dev) fills large holes on the
# winding-number path: Polygon Mesh Processing's triangulate, refine and fair
# (vtkShapeSimHoleFiller), with Eigen's sparse solvers for the fairing.
vtk_module_find_package(PRIVATE
  PACKAGE CGAL
  VERSION 5.5)
vtk_module_add_module(ShapeSim::IO
  CLASSES
    vtkShapeSimMeshReader
    vtkShapeSimSurfaceValidator
    vtkShapeSimSurfaceLoader
  HEADERS
    vtkShapeSimSurfaceReport.h
  PRIVATE_CLASSES
    vtkShapeSimHoleFiller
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
    Eigen3::Eigen
    CGAL::CGAL)
# CGAL's fairing uses Eigen's sparse LU only when told Eigen is there.
vtk_module_definitions(ShapeSim::IO
  PRIVATE
    CGAL_EIGEN3_ENABLED)
