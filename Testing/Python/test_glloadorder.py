"""The OpenGL load-order case: a script that imported vtkmodules.vtkRenderingOpenGL2 before
shapesim (as every VTK script does) asks for the z-buffer field through EGL and through
OSMesa. Each must give a clean result or a clean VTK error, never a crash: each backend runs
in a child interpreter whose exit status is checked (a SIGSEGV is a negative status).
The z-buffer renderer lives in its own module (ShapeSimDistanceFieldOpenGL), so each child also
checks that `import shapesim` registered it: an error must be the load order's (or, in a build
without OSMesa, "not built"), never a missing renderer."""

import os
import subprocess
import sys

from shapesim_testing import Checks, check, osmesa_built, output_dir

output_dir("glloadorder")
checks = Checks()

CHILD = r"""
import sys
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  first, as in any VTK script
from vtkmodules.vtkCommonCore import vtkCommand
import shapesim

gl = sys.argv[1]
# Registered by `import shapesim` (ShapeSimDistanceFieldOpenGL), whatever came first.
assert shapesim.vtkShapeSimSliceDepthRenderer.HasImplementation(), "z-buffer renderer registered"
print("BUILT", "osmesa" if shapesim.vtkShapeSimRenderWindowFactory.IsBackendBuilt("osmesa") else "egl")
sphere = shapesim.vtkShapeSimShapeSource()
sphere.SetShapeByName("sphere")
errors = []
sdf = shapesim.vtkShapeSimSignedDistanceField()
errors_text = []


def on_error(caller, event, text=None):
    errors.append(caller.GetErrorCode())
    errors_text.append(str(text))


on_error.CallDataType = "string0"
sdf.AddObserver(vtkCommand.ErrorEvent, on_error)
sdf.SetInputConnection(sphere.GetOutputPort())
sdf.SetResolution(24)
sdf.SetBackend(shapesim.vtkShapeSimSignedDistanceField.ZBuffer)
sdf.SetRenderBackend(gl)
sdf.Update()
code = sdf.GetErrorCode()
field = sdf.GetOutput().GetPointData().GetArray("SignedDistance")
if code == 0:
    assert field is not None and field.GetRange()[0] < 0 < field.GetRange()[1], "a real field"
    print("RESULT ok")
else:
    assert code == shapesim.vtkShapeSimErrorCode.NoGraphicsContext, f"NoGraphicsContext, got {code}"
    assert field is None, "no field after an error"
    assert "DistanceFieldOpenGL" not in errors_text[0], errors_text[0]
    # The window's reason reaches the user through the factory.
    factory = shapesim.vtkShapeSimRenderWindowFactory()
    reasons = shapesim.vtkShapeSimErrorObserver()
    reasons.ObserveErrorsOf(factory)
    window = factory.NewRenderWindow(gl)
    assert window is None and reasons.HasErrors()
    print("RESULT error", reasons.GetFirstError())

# The other GL path, a picture, behaves alike: a picture or a clean error.
from vtkmodules.vtkCommonDataModel import vtkTable
from vtkmodules.vtkCommonCore import vtkDoubleArray
table = vtkTable()
for name in ("offset", "h_A", "h_B"):
    column = vtkDoubleArray()
    column.SetName(name)
    for i in range(10):
        column.InsertNextValue((i + 1) / 10.0)
    table.AddColumn(column)
chart = shapesim.vtkShapeSimHistogramChart()
chart.SetInputData(table)
chart.SetRenderBackend(gl)
chart.Update()
picture = chart.GetErrorCode()
assert picture in (0, shapesim.vtkShapeSimErrorCode.NoGraphicsContext), picture
assert (picture == 0) == (code == 0), "both GL paths agree"
print("PICTURE", "ok" if picture == 0 else "error")
"""


def run_backend(gl):
    child = subprocess.run([sys.executable, "-c", CHILD, gl], capture_output=True, text=True,
                           env=dict(os.environ, DISPLAY=""), timeout=300)
    print(f"--- {gl}: exit {child.returncode}\n{child.stdout}{child.stderr}", flush=True)
    check(child.returncode == 0, f"{gl}: the interpreter exited cleanly ({child.returncode})")
    result = [line for line in child.stdout.splitlines() if line.startswith("RESULT ")]
    check(len(result) == 1, f"{gl}: one result line")
    check(any(line.startswith("PICTURE ") for line in child.stdout.splitlines()),
          f"{gl}: the picture path ended cleanly too")
    if result[0].startswith("RESULT error"):
        if gl == "osmesa" and "BUILT egl" in child.stdout:
            # A build without OSMesa says so, before any load-order question.
            check("not built" in result[0], f"{gl}: the error says OSMesa is not built: {result[0]}")
        else:
            # A clean error names the cause and the remedy.
            check("load order" in result[0] and "import shapesim before" in result[0],
                  f"{gl}: the error says what to do: {result[0]}")
    return result[0]


def test_egl_after_vtk_opengl_import():
    run_backend("egl")


def test_osmesa_after_vtk_opengl_import():
    run_backend("osmesa")


def test_shapesim_first_renders():
    # The remedy the message names works: shapesim imported first renders through OSMesa
    # (EGL in a build without OSMesa).
    gl = "osmesa" if osmesa_built() else "egl"
    child = subprocess.run(
        [sys.executable, "-c", "import shapesim\n" + CHILD.replace(
            "import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  first, as in any VTK script",
            "import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  after shapesim"), gl],
        capture_output=True, text=True, env=dict(os.environ, DISPLAY=""), timeout=300)
    print(child.stdout, child.stderr, flush=True)
    check(child.returncode == 0 and "RESULT ok" in child.stdout, "renders when imported first")


for test in (test_egl_after_vtk_opengl_import, test_osmesa_after_vtk_opengl_import,
             test_shapesim_first_renders):
    checks.run(test)
checks.finish()
