"""ShapeSim::Similarity from Python: distance histograms and NVE from numpy fields against
the definition computed in numpy, NVE of a shape with itself, and the whole comparison
filter against the CLI's `compare` on the same files."""

import os

import numpy as np
from vtkmodules.vtkCommonDataModel import vtkImageData, vtkTable
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy

import shapesim
from shapesim_testing import Checks, check, cli, close, output_dir

out = output_dir("similarity")
checks = Checks()


def image_from(values, n, spacing):
    """A vtkImageData with the numpy array as its SignedDistance point array."""
    image = vtkImageData()
    image.SetDimensions(n, n, n)
    image.SetSpacing(spacing, spacing, spacing)
    image.SetOrigin(-0.5 * spacing * (n - 1), -0.5 * spacing * (n - 1), -0.5 * spacing * (n - 1))
    array = numpy_to_vtk(np.ascontiguousarray(values.ravel(), dtype=np.float32), deep=True)
    array.SetName("SignedDistance")
    image.GetPointData().AddArray(array)
    return image


n, spacing = 40, 0.05
axis = spacing * (np.arange(n) - 0.5 * (n - 1))
z, y, x = np.meshgrid(axis, axis, axis, indexing="ij")
distance = np.sqrt(x * x + y * y + z * z)
field_a = distance - 0.5        # sphere of radius 0.5
field_b = distance - 0.8        # a larger, concentric one: A lies inside B


def histogram(a, b, bins=50, dmax=0.6):
    h = shapesim.vtkShapeSimDistanceHistogram()
    h.SetFieldA(image_from(a, n, spacing))
    h.SetFieldB(image_from(b, n, spacing))
    h.SetNumberOfBins(bins)
    h.SetDMaximum(dmax)
    h.Update()
    check(h.GetErrorCode() == 0, "histogram succeeds")
    return h


def test_nve_of_a_field_with_itself_is_zero():
    h = histogram(field_a, field_a)
    check(h.GetNormalizedVolumeError() == 0.0, f"NVE {h.GetNormalizedVolumeError()}")
    table = h.GetOutput()
    check(np.all(vtk_to_numpy(table.GetColumnByName("h_A")) == 1.0), "h_A = 1 in every bin")


def test_nve_against_the_definition():
    bins, dmax = 50, 0.6
    h = histogram(field_a, field_b, bins, dmax)
    eps = dmax / bins
    a, b = field_a.astype(np.float32).ravel(), field_b.astype(np.float32).ravel()
    inside_a, inside_b = a < 0, b < 0
    offsets = eps * np.arange(1, bins + 1)
    # h_A(j): fraction of B's volume inside the offset hull of A at (j+1) eps, and h_B.
    h_a = np.array([(a[inside_b] <= t).mean() for t in offsets])
    h_b = np.array([(b[inside_a] <= t).mean() for t in offsets])
    close(h.GetNormalizedVolumeErrorAB(), (1 - h_b).sum(), 1e-12, "NVE_AB: A inside B")
    close(h.GetNormalizedVolumeErrorAB(), 0.0, 0.0, "A lies inside B")
    close(h.GetNormalizedVolumeErrorBA(), (1 - h_a).sum(), 1e-3, "NVE_BA as in numpy")
    close(h.GetNormalizedVolumeError(), (1 - h_a).sum() + (1 - h_b).sum(), 1e-3, "NVE")
    close(h.GetMeanExteriorDistanceBA(), np.maximum(a[inside_b], 0).mean(), 1e-6,
          "mean exterior distance of B from A")
    check(h.GetVoxelsA() == inside_a.sum() and h.GetVoxelsB() == inside_b.sum(), "voxel counts")
    table = h.GetOutput()
    check(np.allclose(vtk_to_numpy(table.GetColumnByName("h_A")), h_a, atol=1e-3), "h_A column")
    check(np.allclose(vtk_to_numpy(table.GetColumnByName("offset")), offsets), "offset column")
    check(table.GetFieldData().GetNumberOfArrays() > 0, "scores in the table's field data")


def generate(name, pose=None):
    path = os.path.join(out, f"{name}{pose or ''}.vtp")
    cli("generate", name, "-o", path, *(["--random-pose", pose] if pose else []))
    return path


def load(path):
    loader = shapesim.vtkShapeSimSurfaceLoader()
    loader.SetFileName(path)
    loader.Update()
    check(loader.GetErrorCode() == 0, f"{path}: error code {loader.GetErrorCode()}")
    return loader


def compare(a, b, resolution):
    loaders = load(a), load(b)  # held while the pipeline runs
    comparison = shapesim.vtkShapeSimShapeComparison()
    comparison.SetInputConnection(0, loaders[0].GetOutputPort())
    comparison.SetInputConnection(1, loaders[1].GetOutputPort())
    comparison.SetResolution(resolution)
    comparison.Update()
    check(comparison.GetErrorCode() == 0, "comparison succeeds")
    return comparison


banana = generate("banana")
banana_posed = generate("banana", "7")


def test_comparison_equals_the_cli():
    python = compare(banana_posed, banana, 48)
    command = cli("compare", banana_posed, banana, "--resolution", 48)
    close(python.GetNormalizedVolumeError(), command["nve"], 1e-12, "NVE as the CLI's")
    close(python.GetNormalizedVolumeErrorAB(), command["nve_ab"], 1e-12, "NVE_AB as the CLI's")
    check(python.GetNormalizedVolumeError() < 3.0, f"a pose recovered: {command['nve']}")
    check(len(python.GetGridDimensions()) == 3, "grid dimensions as a tuple")
    timings = vtkTable()
    python.GetTimingsTable(timings)
    steps = [timings.GetColumnByName("step").GetValue(i) for i in range(timings.GetNumberOfRows())]
    check(len(steps) >= 3 and all(s for s in steps), f"timed steps {steps}")
    check((vtk_to_numpy(timings.GetColumnByName("seconds")) >= 0).all(), "seconds")


def test_comparison_of_a_shape_with_itself():
    python = compare(banana, banana, 48)
    close(python.GetNormalizedVolumeError(), 0.0, 1e-9, "NVE of a shape with itself")


for test in (test_nve_of_a_field_with_itself_is_zero, test_nve_against_the_definition,
             test_comparison_equals_the_cli, test_comparison_of_a_shape_with_itself):
    checks.run(test)
checks.finish()
