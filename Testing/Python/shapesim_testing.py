"""Helpers shared by ShapeSim's Python tests (run by ctest, see CMakeLists.txt)."""

import json
import os
import shutil
import subprocess
import sys

EXECUTABLE = os.environ.get("SHAPESIM_EXECUTABLE", "shapesim")


def output_dir(name):
    """An empty scratch folder for one test."""
    base = os.environ.get("SHAPESIM_TEST_OUTPUT") or os.path.join(os.getcwd(), "python-" + name)
    shutil.rmtree(base, ignore_errors=True)
    os.makedirs(base)
    return base


def cli(*args, expect=0):
    """Runs the shapesim program with --json; its parsed stdout."""
    run = subprocess.run([EXECUTABLE, *map(str, args), "--json", "-q"],
                         capture_output=True, text=True, env=dict(os.environ, DISPLAY=""))
    if run.returncode != expect:
        raise AssertionError(f"shapesim {' '.join(map(str, args))}: exit {run.returncode}, "
                             f"stderr {run.stderr.strip()!r}")
    return json.loads(run.stdout) if run.stdout.strip() else None


def osmesa_built():
    """Whether this ShapeSim was built with OSMesa (SHAPESIM_ENABLE_OSMESA); imports shapesim."""
    import shapesim
    return bool(shapesim.vtkShapeSimRenderWindowFactory.IsBackendBuilt("osmesa"))


def built_gl_backends():
    """The off-screen GL backends of this build: EGL always, OSMesa when built."""
    return ("egl", "osmesa") if osmesa_built() else ("egl",)


def close(a, b, tolerance, what):
    if not abs(a - b) <= tolerance:
        raise AssertionError(f"{what}: {a!r} differs from {b!r} by more than {tolerance!r}")


def check(condition, what):
    if not condition:
        raise AssertionError(what)


class Checks:
    """Counts named checks and prints one 'N passed, N failed' line."""

    def __init__(self):
        self.passed = 0
        self.failed = []

    def run(self, function):
        try:
            function()
        except Exception as error:  # report and go on with the others
            import traceback
            traceback.print_exc()
            self.failed.append(function.__name__)
            print(f"FAIL {function.__name__}: {error}", flush=True)
        else:
            self.passed += 1
            print(f"ok   {function.__name__}", flush=True)

    def finish(self):
        print(f"{self.passed} passed, {len(self.failed)} failed", flush=True)
        sys.exit(1 if self.failed else 0)


def describe(path, resolution, bins):
    """The descriptor of a mesh file (vtkShapeSimShapeDescriptor), as an image of its own."""
    import shapesim
    from vtkmodules.vtkCommonDataModel import vtkImageData
    loader = shapesim.vtkShapeSimSurfaceLoader()
    loader.SetFileName(path)
    descriptor = shapesim.vtkShapeSimShapeDescriptor()
    descriptor.SetInputConnection(loader.GetOutputPort())
    descriptor.SetResolution(resolution)
    descriptor.SetNumberOfBins(bins)
    descriptor.Update()
    check(descriptor.GetErrorCode() == 0, f"{path}: described")
    image = vtkImageData()
    image.DeepCopy(descriptor.GetOutput())
    return image
