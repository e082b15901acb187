"""ShapeSim::DistanceField from Python: the exact field of a sphere against |p| - r, and the
z-buffer field through EGL and through OSMesa against the exact one, as numpy arrays."""

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy

import shapesim  # before any vtkmodules.vtkRenderingOpenGL2 import (see test_glloadorder.py)
from shapesim_testing import Checks, check, osmesa_built, output_dir

output_dir("distancefield")
checks = Checks()
NO_GRAPHICS_CONTEXT = shapesim.vtkShapeSimErrorCode.NoGraphicsContext
RADIUS = 0.5

sphere = shapesim.vtkShapeSimShapeSource()
sphere.SetShapeByName("sphere")
sphere.SetRadius(RADIUS)
sphere.SetResolution(64)
sphere.Update()


def field(backend, reference=None, gl=""):
    sdf = shapesim.vtkShapeSimSignedDistanceField()
    sdf.SetInputConnection(sphere.GetOutputPort())
    sdf.SetResolution(32)
    sdf.SetBackend(backend)
    if reference is not None:
        sdf.SetReferenceGridData(reference)
    sdf.SetRenderBackend(gl)
    sdf.SetPropagationToEuclidean()
    sdf.Update()
    return sdf


def values(image):
    return vtk_to_numpy(image.GetPointData().GetArray("SignedDistance"))


def grid_points(image):
    nx, ny, nz = image.GetDimensions()
    ox, oy, oz = image.GetOrigin()
    sx, sy, sz = image.GetSpacing()
    z, y, x = np.meshgrid(oz + sz * np.arange(nz), oy + sy * np.arange(ny),
                          ox + sx * np.arange(nx), indexing="ij")
    return np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)  # x fastest, as VTK


exact = field(shapesim.vtkShapeSimSignedDistanceField.Exact)


def test_exact_is_the_sphere_distance():
    check(exact.GetErrorCode() == 0, "exact field succeeds")
    image = exact.GetOutput()
    d = values(image)
    check(d.dtype == np.float32 and d.size == np.prod(image.GetDimensions()), "one float per point")
    truth = np.linalg.norm(grid_points(image), axis=1) - RADIUS
    worst = np.abs(d - truth).max()
    # The tessellated sphere lies within about 1e-3 of the true one.
    check(worst < 2e-3, f"exact field within 2e-3 of |p| - r, worst {worst}")
    check(d.min() < -0.4 and abs(d.min() - truth.min()) < 2e-3, "negative inside, -r at the centre")


def zbuffer_against_exact(gl):
    zb = field(shapesim.vtkShapeSimSignedDistanceField.ZBuffer, exact.GetOutput(), gl)
    check(zb.GetErrorCode() == 0, f"{gl}: z-buffer field succeeds (code {zb.GetErrorCode()})")
    d, e = values(zb.GetOutput()), values(exact.GetOutput())
    check(d.shape == e.shape, "same grid as the reference")
    h = exact.GetOutput().GetSpacing()[0]
    near = np.abs(e) < 3 * h
    mean = np.abs(d[near] - e[near]).mean()
    check(mean < 0.25 * h, f"{gl}: mean deviation near the surface {mean / h:.3f} voxel")
    check((np.sign(d) == np.sign(e)).mean() > 0.995, f"{gl}: inside/outside as the exact field")
    check(zb.GetNumberOfRenders() > 0, "rendered")


def test_zbuffer_egl():
    zbuffer_against_exact("egl")


def test_zbuffer_osmesa():
    if osmesa_built():
        zbuffer_against_exact("osmesa")
        return
    # A build without OSMesa: a clean graphics error saying so, no field.
    zb = field(shapesim.vtkShapeSimSignedDistanceField.ZBuffer, exact.GetOutput(), "osmesa")
    check(zb.GetErrorCode() == NO_GRAPHICS_CONTEXT, f"NoGraphicsContext, got {zb.GetErrorCode()}")
    check(zb.GetOutput().GetPointData().GetArray("SignedDistance") is None, "no field")


def test_zbuffer_renderer_is_registered():
    # `import shapesim` imported ShapeSimDistanceFieldOpenGL, whose factory override is the
    # z-buffer field's renderer.
    check(shapesim.vtkShapeSimSliceDepthRenderer.HasImplementation(), "renderer registered")
    from vtkmodules.vtkCommonCore import vtkObjectFactory
    renderer = vtkObjectFactory.CreateInstance("vtkShapeSimSliceDepthRenderer")
    check(renderer is not None and renderer.GetClassName() == "vtkShapeSimOpenGLSliceDepthRenderer",
          f"the OpenGL renderer, got {renderer}")


def test_bad_backend_is_a_clean_error():
    zb = field(shapesim.vtkShapeSimSignedDistanceField.ZBuffer, exact.GetOutput(), "vulkan")
    check(zb.GetErrorCode() == NO_GRAPHICS_CONTEXT, f"NoGraphicsContext, got {zb.GetErrorCode()}")
    check(zb.GetOutput().GetPointData().GetArray("SignedDistance") is None, "no field")


def test_progress_of_both_backends():
    # The backends report progress as ProgressEvent; the field filter forwards it.
    from vtkmodules.vtkCommonCore import vtkCommand
    for backend, gl in ((shapesim.vtkShapeSimSignedDistanceField.Exact, ""),
                        (shapesim.vtkShapeSimSignedDistanceField.ZBuffer, "egl")):
        sdf = shapesim.vtkShapeSimSignedDistanceField()
        sdf.SetInputConnection(sphere.GetOutputPort())
        sdf.SetResolution(32)
        sdf.SetBackend(backend)
        sdf.SetRenderBackend(gl)
        seen = []
        sdf.AddObserver(vtkCommand.ProgressEvent, lambda o, e: seen.append(o.GetProgress()))
        sdf.Update()
        check(sdf.GetErrorCode() == 0, f"backend {backend}: computed")
        inner = [p for p in seen if 0.0 < p < 1.0]
        check(inner and seen == sorted(seen) and seen[-1] == 1.0,
              f"backend {backend}: progress from the backend {seen}")


def test_pipeline_information_does_not_run_the_upstream():
    # RequestInformation does not update the upstream: the grid (it follows
    # the surface's bounds) is published by RequestData, where a writer
    # downstream finds it; a descriptor does the same with its lattice box.
    from vtkmodules.vtkIOXML import vtkXMLImageDataWriter
    for make in (shapesim.vtkShapeSimSignedDistanceField, shapesim.vtkShapeSimShapeDescriptor):
        source = shapesim.vtkShapeSimShapeSource()
        source.SetShapeByName("sphere")
        source.SetRadius(RADIUS)
        filter = make()
        filter.SetInputConnection(source.GetOutputPort())
        filter.SetResolution(16)
        filter.UpdateInformation()
        check(source.GetOutput().GetNumberOfPoints() == 0,
              f"{make.__name__}: UpdateInformation leaves the source unrun")
        writer = vtkXMLImageDataWriter()
        writer.SetInputConnection(filter.GetOutputPort())
        writer.WriteToOutputStringOn()
        writer.Write()
        dims = filter.GetOutput().GetDimensions()
        extent = " ".join(str(e) for d in dims for e in (0, d - 1))
        check(min(dims) > 1 and f'WholeExtent="{extent}"' in writer.GetOutputString(),
              f"{make.__name__}: the writer gets the grid {dims}")


for test in (test_pipeline_information_does_not_run_the_upstream, test_exact_is_the_sphere_distance, test_zbuffer_egl, test_zbuffer_osmesa,
             test_zbuffer_renderer_is_registered, test_bad_backend_is_a_clean_error,
             test_progress_of_both_backends):
    checks.run(test)
checks.finish()
