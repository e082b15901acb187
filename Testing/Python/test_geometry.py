"""ShapeSim::Geometry from Python: mass properties against exact formulas, canonical
pose, pose alignment; numpy in and out."""

import math
import os

import numpy as np
from vtkmodules.vtkCommonDataModel import vtkTable
from vtkmodules.vtkCommonTransforms import vtkTransform
from vtkmodules.vtkFiltersGeneral import vtkTransformPolyDataFilter
from vtkmodules.vtkIOXML import vtkXMLPolyDataWriter
from vtkmodules.util.numpy_support import vtk_to_numpy

import shapesim
from shapesim_testing import Checks, check, cli, close, output_dir

out = output_dir("geometry")
checks = Checks()


def shape(name, **settings):
    source = shapesim.vtkShapeSimShapeSource()
    source.SetShapeByName(name)
    for key, value in settings.items():
        getattr(source, "Set" + key)(value)
    source.Update()
    return source


def mass_of(port):
    # A pipeline does not keep its upstream alive: the caller holds the producer of `port`.
    mass = shapesim.vtkShapeSimMassProperties()
    mass.SetInputConnection(port)
    mass.Update()
    check(mass.GetErrorCode() == 0, "mass properties succeed")
    return mass


def test_box_exact():
    a, b, c = 2.0, 3.0, 4.0
    box = shape("box", Size=(a, b, c))
    mass = mass_of(box.GetOutputPort())
    close(mass.GetVolume(), a * b * c, 1e-12, "box volume")
    close(mass.GetArea(), 2 * (a * b + b * c + a * c), 1e-12, "box area")
    centroid = mass.GetCentroid()
    check(isinstance(centroid, tuple) and len(centroid) == 3, f"centroid is a tuple: {centroid!r}")
    check(np.allclose(centroid, 0.0, atol=1e-12), "centred box")
    moments = np.array(mass.GetPrincipalMoments())
    volume = a * b * c
    expected = sorted([volume / 12 * (b * b + c * c), volume / 12 * (a * a + c * c),
                       volume / 12 * (a * a + b * b)])
    check(np.allclose(moments, expected, rtol=1e-12), f"moments {moments} vs {expected}")
    tensor = np.array(mass.GetInertiaTensor()).reshape(3, 3)
    check(np.allclose(np.sort(np.linalg.eigvalsh(tensor)), expected, rtol=1e-12),
          "tensor eigenvalues are the principal moments")
    axes = np.array(mass.GetPrincipalAxes()).reshape(3, 3)
    check(np.allclose(np.abs(axes), np.eye(3)[[2, 1, 0]], atol=1e-9), f"axes along z, y, x: {axes}")


def test_sphere_against_formula_and_cli():
    radius = 0.7
    source = shape("sphere", Radius=radius)
    path = os.path.join(out, "sphere.vtp")
    writer = vtkXMLPolyDataWriter()
    writer.SetFileName(path)
    writer.SetInputConnection(source.GetOutputPort())
    writer.Write()
    mass = mass_of(source.GetOutputPort())
    exact = 4.0 / 3.0 * math.pi * radius ** 3
    # A tessellated sphere is inscribed: slightly less, within half a percent.
    check(0.995 * exact < mass.GetVolume() < exact, f"volume {mass.GetVolume()} vs {exact}")
    props = cli("props", path)
    close(mass.GetVolume(), props["volume"], 1e-12, "volume as the CLI's props")
    check(np.allclose(mass.GetPrincipalMoments(), props["principal_moments"], rtol=1e-12),
          "moments as the CLI's")


def rotated(port, angles, translation):
    transform = vtkTransform()
    transform.Translate(*translation)
    transform.RotateX(angles[0])
    transform.RotateY(angles[1])
    transform.RotateZ(angles[2])
    moved = vtkTransformPolyDataFilter()
    moved.SetTransform(transform)
    moved.SetInputConnection(port)
    moved.Update()
    return moved, transform


def test_canonical_pose():
    banana = shape("banana")
    moved, _ = rotated(banana.GetOutputPort(), (30, 50, 70), (1, 2, 3))
    pose = shapesim.vtkShapeSimCanonicalPose()
    pose.SetInputConnection(moved.GetOutputPort())
    pose.Update()
    close(pose.GetCentroid()[0], mass_of(moved.GetOutputPort()).GetCentroid()[0], 1e-9,
          "centroid as the mass properties'")
    canonical = mass_of(pose.GetOutputPort())
    close(canonical.GetVolume(), 1.0, 1e-9, "canonical volume is 1")
    check(np.allclose(canonical.GetCentroid(), 0.0, atol=1e-9), "canonical centroid at 0")
    tensor = np.array(canonical.GetInertiaTensor()).reshape(3, 3)
    check(np.allclose(tensor, np.diag(np.diag(tensor)), atol=1e-9), "principal axes on x, y, z")


def test_alignment_recovers_a_pose():
    banana = shape("banana")
    moved, transform = rotated(banana.GetOutputPort(), (10, 120, -40), (0.5, -1, 2))
    align = shapesim.vtkShapeSimPoseAlignment()
    align.SetInputConnection(0, moved.GetOutputPort())
    align.SetInputConnection(1, banana.GetOutputPort())
    align.Update()
    check(align.GetErrorCode() == 0, "alignment succeeds")
    matrix = np.array([[align.GetMatrix().GetElement(i, j) for j in range(4)] for i in range(4)])
    truth = np.array([[transform.GetMatrix().GetElement(i, j) for j in range(4)]
                      for i in range(4)])
    # A's coordinates -> B's undo the pose that made A, up to a symmetry of the banana
    # (it has a mirror plane, so a turn by 180 degrees fits as well: the filter warns).
    residual = matrix @ truth
    check(np.allclose(residual[:3, :3] @ residual[:3, :3].T, np.eye(3), atol=1e-9), "a rotation")
    close(np.linalg.det(residual[:3, :3]), 1.0, 1e-9, "a proper one")
    check(np.allclose(np.abs(residual[:3, :3]), np.eye(3), atol=1e-6), f"identity or a half turn: {residual}")
    check(np.allclose(residual[:3, 3], 0.0, atol=1e-6), "no residual shift")
    check(align.GetSymmetricDifference() < 0.05, f"dV {align.GetSymmetricDifference()}")
    candidates = vtkTable()
    align.GetCandidatesTable(candidates)
    differences = vtk_to_numpy(candidates.GetColumnByName("symmetric_difference"))
    check(candidates.GetNumberOfRows() >= 4, "at least the four proper sign flips")
    close(differences.min(), align.GetSymmetricDifference(), 1e-12, "the best candidate chosen")
    rotations = vtk_to_numpy(candidates.GetColumnByName("rotation")).reshape(-1, 3, 3)
    check(np.allclose(np.abs(np.linalg.det(rotations)), 1.0), "candidates are rotations")
    check(len(align.GetGridDimensions()) == 3, "grid dimensions are a tuple")
    original = vtk_to_numpy(banana.GetOutput().GetPoints().GetData())
    aligned = vtk_to_numpy(align.GetOutput().GetPoints().GetData())
    check(np.allclose(aligned, original @ residual[:3, :3].T, atol=1e-6),
          "aligned points are the original's under that symmetry")
    fit, target = mass_of(align.GetOutputPort()), mass_of(banana.GetOutputPort())
    check(np.allclose(fit.GetInertiaTensor(), target.GetInertiaTensor(), atol=1e-9),
          "the aligned banana has B's inertia tensor")


def test_pose_candidates_from_numpy_moments():
    generator = shapesim.vtkShapeSimPoseCandidates()
    check(generator.GetSweepStep() == 5.0 and generator.GetSymmetryTolerance() == 0.05,
          "the alignment's defaults")
    table = vtkTable()

    def rotations(a, b):
        generator.Generate(a, b, table)
        return vtk_to_numpy(table.GetColumnByName("rotation")).reshape(-1, 3, 3)

    distinct = np.array([1.0, 2.0, 3.0])
    cylinder = np.array([1.0, 1.01, 2.0])
    check(generator.GetCase(distinct, distinct) == generator.Distinct, "distinct case")
    flips = rotations(distinct, distinct)
    check(len(flips) == 4, f"4 proper flips, got {len(flips)}")
    check(np.allclose(flips[0], np.eye(3)), "the identity first")
    check(np.allclose(np.linalg.det(flips), 1.0), "proper")
    generator.AllowReflectionOn()
    flips = rotations(distinct, distinct)
    proper = vtk_to_numpy(table.GetColumnByName("proper"))
    check(len(flips) == 8 and proper.sum() == 4, "8 flips with reflections, 4 proper")
    check(np.allclose(np.linalg.det(flips), np.where(proper == 1, 1.0, -1.0)), "det as flagged")
    generator.AllowReflectionOff()
    check(generator.GetCase(cylinder, distinct) == generator.Cylindrical
          and generator.GetSymmetryAxis(cylinder, distinct) == 2, "cylindrical about z")
    sweep = rotations(cylinder, distinct)
    check(len(sweep) == 144, f"72 angles, both ends of the axis: {len(sweep)}")
    check(np.allclose(sweep @ sweep.transpose(0, 2, 1), np.eye(3), atol=1e-12), "orthonormal")
    check(np.allclose(np.abs(sweep[:, 2, 2]), 1.0), "z stays on its axis")
    angles = vtk_to_numpy(table.GetColumnByName("sweep_angle"))
    check(np.all(np.isfinite(angles)), "sweep angles given")
    generator.SetOrder(generator.SweepOutermost)
    generator.SetSweepStep(30.0)
    check(len(rotations(cylinder, distinct)) == 48, "the matcher's layout at 30 degrees")
    ball = [1.0, 1.01, 1.02]
    generator.SetOrder(generator.FlipsInnermost)
    generator.SetSphericalSamples(8)
    check(len(rotations(ball, ball)) == 24 + 4 * 8, "axis permutations and 8 samples")


for test in (test_box_exact, test_sphere_against_formula_and_cli, test_canonical_pose,
             test_alignment_recovers_a_pose, test_pose_candidates_from_numpy_moments):
    checks.run(test)
checks.finish()
