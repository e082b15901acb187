"""ShapeSim::IO from Python: read, validate, the loader as a source, errors as codes."""

import math
import os

from vtkmodules.vtkCommonCore import vtkCommand
from vtkmodules.vtkCommonMisc import vtkErrorCode
from vtkmodules.vtkIOGeometry import vtkSTLWriter
from vtkmodules.util.numpy_support import vtk_to_numpy

import shapesim
from shapesim_testing import Checks, check, cli, close, output_dir

out = output_dir("io")
BAD_INPUT = shapesim.vtkShapeSimErrorCode.BadInput
checks = Checks()


def write_sphere(path, radius=0.5):
    source = shapesim.vtkShapeSimShapeSource()
    source.SetShapeByName("sphere")
    source.SetRadius(radius)
    writer = vtkSTLWriter()
    writer.SetFileName(path)
    writer.SetFileTypeToBinary()
    writer.SetInputConnection(source.GetOutputPort())
    writer.Write()
    return path


sphere_stl = write_sphere(os.path.join(out, "sphere.stl"))


def test_package_namespaces():
    check(shapesim.vtkShapeSimMeshReader is shapesim.ShapeSimIO.vtkShapeSimMeshReader,
          "flat and per-module names are one class")
    for module in shapesim.MODULES:
        check(hasattr(shapesim, module), f"shapesim.{module} is imported")


def test_reader_then_validator():
    reader = shapesim.vtkShapeSimMeshReader()
    reader.SetFileName(sphere_stl)
    validator = shapesim.vtkShapeSimSurfaceValidator()
    validator.SetInputConnection(reader.GetOutputPort())
    validator.Update()
    check(reader.GetErrorCode() == vtkErrorCode.NoError, "reader error code")
    check(validator.GetErrorCode() == vtkErrorCode.NoError, "validator error code")
    surface = validator.GetOutput()
    check(surface.GetNumberOfCells() > 100, "a tessellated sphere")
    points = vtk_to_numpy(surface.GetPoints().GetData())
    radii = (points ** 2).sum(axis=1) ** 0.5
    close(radii.max(), 0.5, 1e-6, "vertices on the sphere")


def test_loader_is_a_source():
    loader = shapesim.vtkShapeSimSurfaceLoader()
    loader.SetFileName(sphere_stl)
    loader.Update()
    check(loader.GetErrorCode() == 0, "no error")
    check(loader.GetFormat() == "stl-binary", f"format {loader.GetFormat()!r}")
    surface = loader.GetOutput()
    props = cli("props", sphere_stl)
    check(surface.GetNumberOfPolys() == props["faces"], "as many faces as the CLI's props")
    # A downstream filter takes the loader's port.
    mass = shapesim.vtkShapeSimMassProperties()
    mass.SetInputConnection(loader.GetOutputPort())
    mass.Update()
    close(mass.GetVolume(), props["volume"], 1e-12, "volume as the CLI's")
    close(mass.GetVolume(), 4.0 / 3.0 * math.pi * 0.5 ** 3, 0.01, "volume of the sphere")


def test_loader_errors_are_codes():
    events = []
    loader = shapesim.vtkShapeSimSurfaceLoader()
    loader.SetFileName(os.path.join(out, "missing.stl"))
    loader.AddObserver(vtkCommand.ErrorEvent, lambda caller, event: events.append(event))
    # The message of the ErrorEvent, as a program reads it (one line).
    errors = shapesim.vtkShapeSimErrorObserver()
    errors.ObserveErrorsOf(loader)
    loader.Update()
    # The reader's code: VTK's FileNotFoundError (an input defect, CLI exit 2).
    check(loader.GetErrorCode() == vtkErrorCode.FileNotFoundError,
          f"FileNotFoundError, got {loader.GetErrorCode()}")
    check(events, "an ErrorEvent")
    check(errors.GetFirstError() == "no such file", errors.GetFirstError())
    check(loader.GetFileName().endswith("missing.stl"), "the file is the loader's FileName")
    check(loader.GetOutput().GetNumberOfCells() == 0, "empty output")

    # An open surface that encloses nothing is refused by the validator.
    flat = os.path.join(out, "flat.obj")
    with open(flat, "w") as f:
        f.write("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    loader.SetFileName(flat)
    errors.Clear()
    loader.Update()
    check(loader.GetErrorCode() == BAD_INPUT, f"a lone triangle is BadInput, got {loader.GetErrorCode()}")
    check(errors.GetFirstError() != "", "with the defect named")
    # And the same loader reads a good file again afterwards.
    loader.SetFileName(sphere_stl)
    loader.Update()
    check(loader.GetErrorCode() == 0 and loader.GetOutput().GetNumberOfCells() > 0,
          "recovers after an error")


for test in (test_package_namespaces, test_reader_then_validator, test_loader_is_a_source,
             test_loader_errors_are_codes):
    checks.run(test)
checks.finish()
