vtk_module_find_package(
  PACKAGE Eigen3
  VERSION 3.3)

vtk_module_add_module(ShapeSim::Geometry
  CLASSES
    vtkShapeSimMassProperties
    vtkShapeSimCanonicalPose
    vtkShapeSimPoseCandidates
    vtkShapeSimPoseAlignment)
# Eigen stays out of the public headers, so it is a private dependency.
vtk_module_link(ShapeSim::Geometry PRIVATE Eigen3::Eigen)
