"""ShapeSim::Visualization and ShapeSim::Rendering from Python: an off-screen window from the
factory, and the histogram chart and deviation picture as vtkImageData read into numpy."""

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy

import shapesim  # first: its Rendering library must precede VTK's OpenGL libraries
from vtkmodules.vtkRenderingCore import vtkRenderWindow
from shapesim_testing import Checks, built_gl_backends, check, osmesa_built, output_dir

output_dir("visualization")
checks = Checks()


def test_factory_window():
    factory = shapesim.vtkShapeSimRenderWindowFactory()
    # The factory's failures are VTK errors (ErrorEvent), read here one line each.
    errors = shapesim.vtkShapeSimErrorObserver()
    errors.ObserveErrorsOf(factory)
    for backend in built_gl_backends():
        window = factory.NewRenderWindow(backend)
        check(isinstance(window, vtkRenderWindow), f"{backend}: a render window ({errors.GetFirstError()})")
        check(not errors.HasErrors(), "no error")
        check(shapesim.vtkShapeSimRenderWindowFactory.GetBackendOf(window) == backend, "its backend")
        info = shapesim.vtkShapeSimRenderWindowFactory.DescribeGL(window).split("|")
        check(info[0] == backend and info[4], f"GL info {info}")
        window.Finalize()
    check(factory.NewRenderWindow("vulkan") is None, "an unknown backend is refused")
    check(set(factory.GetBackendNames()) == {"egl", "osmesa", "auto"}, "backend names")
    check("allowed" in errors.GetFirstError(), errors.GetFirstError())


def comparison():
    sources = []
    for name in ("banana", "apple"):
        source = shapesim.vtkShapeSimShapeSource()
        source.SetShapeByName(name)
        sources.append(source)
    compare = shapesim.vtkShapeSimShapeComparison()
    compare.SetInputConnection(0, sources[0].GetOutputPort())
    compare.SetInputConnection(1, sources[1].GetOutputPort())
    compare.SetResolution(32)
    compare.Update()
    check(compare.GetErrorCode() == 0, "comparison succeeds")
    return compare


compare = comparison()


def picture(filter_):
    filter_.SetWidth(320)
    filter_.SetHeight(240)
    filter_.SetRenderBackend("osmesa" if osmesa_built() else "egl")
    filter_.Update()
    check(filter_.GetErrorCode() == 0, "rendered")
    image = filter_.GetOutput()
    check(image.GetDimensions()[:2] == (320, 240), f"size {image.GetDimensions()}")
    pixels = vtk_to_numpy(image.GetPointData().GetScalars())
    check(pixels.shape == (320 * 240, 3) and pixels.dtype == np.uint8, f"RGB {pixels.shape}")
    check(len(np.unique(pixels, axis=0)) > 10, "more than a blank picture")


def test_histogram_chart():
    chart = shapesim.vtkShapeSimHistogramChart()
    # The comparison's histogram table is its last output port.
    table = next(compare.GetOutput(p) for p in range(compare.GetNumberOfOutputPorts())
                 if compare.GetOutput(p).IsA("vtkTable"))
    chart.SetInputData(table)
    picture(chart)


def test_deviation_view():
    view = shapesim.vtkShapeSimDeviationView()
    view.SetInputData(0, compare.GetOutput(0))
    view.SetInputData(1, compare.GetOutput(1))
    picture(view)


for test in (test_factory_window, test_histogram_chart, test_deviation_view):
    checks.run(test)
checks.finish()
