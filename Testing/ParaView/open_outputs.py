"""Opens shapesim's output files in ParaView (run by pvpython) and checks what it reads.

    pvpython open_outputs.py OUT

OUT is what MakeOutputs.cmake wrote: banana.vtp, apple.vtp, compare/ (from
`shapesim compare banana apple --out`) and apple_sdf.vti (from `shapesim sdf apple`).
Every check that fails is reported; the exit status is 1 if any did. No rendering:
only readers, so no display or OpenGL context is needed.
"""
import json
import os
import re
import sys

import numpy
from paraview import servermanager
from paraview.simple import CSVReader, OpenDataFile, PNGSeriesReader
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.util.vtkConstants import VTK_FLOAT, VTK_UNSIGNED_CHAR

failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL: " + message, file=sys.stderr)
    return condition


def open_file(path, expected_reader):
    """OpenDataFile as ParaView's File > Open does; returns (proxy, fetched data) or None."""
    if not check(os.path.isfile(path), "%s: missing" % path):
        return None
    reader = OpenDataFile(path)
    if not check(reader is not None, "%s: ParaView found no reader for it" % path):
        return None
    check(reader.GetXMLName() == expected_reader,
          "%s: opened with %s, expected %s" % (path, reader.GetXMLName(), expected_reader))
    reader.UpdatePipeline()
    data = servermanager.Fetch(reader)
    if not check(data is not None, "%s: the reader produced no data" % path):
        return None
    return reader, data


def point_array(path, data, name, components=1, vtk_type=None):
    """The named point array as numpy after checking its shape, type and finiteness."""
    array = data.GetPointData().GetArray(name)
    if not check(array is not None, "%s: no point array %s (has %s)" % (
            path, name, [data.GetPointData().GetArrayName(i)
                         for i in range(data.GetPointData().GetNumberOfArrays())])):
        return None
    check(array.GetNumberOfComponents() == components, "%s: %s has %d components, expected %d"
          % (path, name, array.GetNumberOfComponents(), components))
    check(array.GetNumberOfTuples() == data.GetNumberOfPoints(), "%s: %s has %d tuples for %d points"
          % (path, name, array.GetNumberOfTuples(), data.GetNumberOfPoints()))
    if vtk_type is not None:
        check(array.GetDataType() == vtk_type, "%s: %s is %s, expected %s" % (
            path, name, array.GetDataTypeAsString(), "float" if vtk_type == VTK_FLOAT else "uint8"))
    values = vtk_to_numpy(array).astype(numpy.float64)
    if not check(values.size > 0 and bool(numpy.all(numpy.isfinite(values))),
                 "%s: %s is empty or has NaN/Inf values" % (path, name)):
        return None
    return values


def check_signed(path, name, values):
    """A signed distance to a closed surface is negative inside and positive outside."""
    if values is not None:
        check(values.min() < 0.0 < values.max(), "%s: %s range [%g, %g] lacks both signs"
              % (path, name, values.min(), values.max()))


def bounds_contain(outer, inner, tolerance):
    return all(outer[2 * i] - tolerance <= inner[2 * i] and inner[2 * i + 1] <= outer[2 * i + 1] + tolerance
               for i in range(3))


def check_surface(path):
    opened = open_file(path, "XMLPolyDataReader")
    if opened is None:
        return None
    reader, data = opened
    info = reader.GetDataInformation()
    check(info.GetNumberOfPoints() > 0 and info.GetNumberOfCells() > 0,
          "%s: %d points, %d cells" % (path, info.GetNumberOfPoints(), info.GetNumberOfCells()))
    check(data.GetNumberOfPolys() == data.GetNumberOfCells(), "%s: %d of %d cells are polygons"
          % (path, data.GetNumberOfPolys(), data.GetNumberOfCells()))
    return reader, data


def file_direction(path):
    """The Direction attribute written in the .vti's XML header (row-major 3x3)."""
    with open(path, "rb") as f:
        header = f.read(4096).decode("latin-1")
    match = re.search(r'<ImageData[^>]*\sDirection="([^"]*)"', header)
    return [float(v) for v in match.group(1).split()] if match else [1, 0, 0, 0, 1, 0, 0, 0, 1]


def check_image_geometry(path, reader, data, must_contain):
    """ParaView must place the grid as the file says (direction matrix included) and the
    grid must cover the surfaces it was sampled for."""
    matrix = data.GetDirectionMatrix()
    read = [matrix.GetElement(i, j) for i in range(3) for j in range(3)]
    written = file_direction(path)
    honoured = all(abs(a - b) < 1e-9 for a, b in zip(read, written))
    if not check(honoured, "%s: ParaView's direction matrix %s differs from the file's %s"
                 % (path, read, written)):
        return
    bounds = reader.GetDataInformation().GetBounds()
    tolerance = 1e-6 * max(data.GetSpacing())
    for surface_path, surface_bounds in must_contain:
        check(bounds_contain(bounds, surface_bounds, tolerance),
              "%s: bounds %s do not contain the bounds %s of %s"
              % (path, list(bounds), list(surface_bounds), surface_path))


def check_png(path):
    if not check(os.path.isfile(path), "%s: missing" % path):
        return
    reader = PNGSeriesReader(FileNames=[path])
    reader.UpdatePipeline()
    data = servermanager.Fetch(reader)
    if not check(data is not None and data.IsA("vtkImageData"), "%s: PNG reader gave no image" % path):
        return
    dims = data.GetDimensions()
    check(dims[0] > 0 and dims[1] > 0, "%s: dimensions %s" % (path, dims))
    pixels = data.GetPointData().GetScalars()
    if check(pixels is not None and pixels.GetNumberOfComponents() in (3, 4),
             "%s: no RGB(A) pixels" % path):
        rgb = vtk_to_numpy(pixels)[:, :3]
        check(rgb.min() < rgb.max(), "%s: the picture is blank (one colour)" % path)
    print("%s: %d x %d pixels" % (path, dims[0], dims[1]))


def check_histograms(path, bins):
    if not check(os.path.isfile(path), "%s: missing" % path):
        return
    reader = CSVReader(FileName=[path])
    reader.UpdatePipeline()
    table = servermanager.Fetch(reader)
    if not check(table is not None and table.IsA("vtkTable"), "%s: CSV reader gave no table" % path):
        return
    names = [table.GetColumnName(i) for i in range(table.GetNumberOfColumns())]
    if not check(names == ["offset", "h_A", "h_B"], "%s: columns %s, expected offset, h_A, h_B"
                 % (path, names)):
        return
    check(table.GetNumberOfRows() == bins, "%s: %d rows, report.json has %d bins"
          % (path, table.GetNumberOfRows(), bins))
    columns = {}
    for name in names:
        column = table.GetColumnByName(name)
        if not check(column.IsA("vtkDataArray"), "%s: column %s is not numeric" % (path, name)):
            return
        columns[name] = vtk_to_numpy(column).astype(numpy.float64)
        check(bool(numpy.all(numpy.isfinite(columns[name]))), "%s: column %s has NaN/Inf" % (path, name))
    check(bool(numpy.all(numpy.diff(columns["offset"]) > 0)), "%s: offsets not increasing" % path)
    for name in ("h_A", "h_B"):
        h = columns[name]
        # Cumulative volume fractions.
        check(bool(numpy.all((h >= 0) & (h <= 1 + 1e-12))), "%s: %s outside [0, 1]" % (path, name))
        check(bool(numpy.all(numpy.diff(h) >= -1e-12)), "%s: %s not cumulative (decreases)" % (path, name))
    print("%s: %d rows x %d columns" % (path, table.GetNumberOfRows(), table.GetNumberOfColumns()))


def main(out):
    compare = os.path.join(out, "compare")
    report_path = os.path.join(compare, "report.json")
    if not check(os.path.isfile(report_path), "%s: missing" % report_path):
        return
    with open(report_path) as f:
        report = json.load(f)
    for name in report.get("files", []):
        check(os.path.isfile(os.path.join(compare, name)), "%s lists %s, which is missing" % (report_path, name))

    surfaces = {}
    for name in ("A_aligned.vtp", "B.vtp"):
        path = os.path.join(compare, name)
        opened = check_surface(path)
        if opened is not None:
            reader, data = opened
            check_signed(path, "SignedDistance", point_array(path, data, "SignedDistance"))
            surfaces[path] = reader.GetDataInformation().GetBounds()
            print("%s: %d points, %d cells" % (path, data.GetNumberOfPoints(), data.GetNumberOfCells()))

    path = os.path.join(compare, "fields.vti")
    opened = open_file(path, "XMLImageDataReader")
    if opened is not None:
        reader, data = opened
        dims = list(data.GetDimensions())
        check(dims == list(report["grid"]), "%s: dimensions %s, report.json's grid is %s"
              % (path, dims, report["grid"]))
        check(data.GetNumberOfPoints() > 0 and data.GetNumberOfCells() > 0, "%s: empty grid" % path)
        for side in "AB":
            name = "SignedDistance" + side
            check_signed(path, name, point_array(path, data, name, vtk_type=VTK_FLOAT))
            name = "Occupancy" + side
            occupancy = point_array(path, data, name, vtk_type=VTK_UNSIGNED_CHAR)
            if occupancy is not None:
                check(set(numpy.unique(occupancy).tolist()) == {0.0, 1.0},
                      "%s: %s takes values %s, expected 0 and 1" % (path, name, numpy.unique(occupancy)[:10]))
        check_image_geometry(path, reader, data, surfaces.items())
        print("%s: %s points" % (path, "x".join(map(str, dims))))

    check_histograms(os.path.join(compare, "histograms.csv"), report["bins"])
    for name in ("histograms.png", "compare.png"):
        check_png(os.path.join(compare, name))

    # `shapesim sdf` on its own: the field of apple.vtp, 32 points along its longest side.
    apple = check_surface(os.path.join(out, "apple.vtp"))
    path = os.path.join(out, "apple_sdf.vti")
    opened = open_file(path, "XMLImageDataReader")
    if opened is not None:
        reader, data = opened
        dims = data.GetDimensions()
        check(max(dims) == 32, "%s: dimensions %s, expected 32 along the longest side" % (path, dims))
        check_signed(path, "SignedDistance", point_array(path, data, "SignedDistance"))
        if apple is not None:
            check_image_geometry(path, reader, data,
                                 [(os.path.join(out, "apple.vtp"), apple[0].GetDataInformation().GetBounds())])
        print("%s: %s points" % (path, "x".join(map(str, dims))))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print("usage: pvpython open_outputs.py OUT", file=sys.stderr)
        sys.exit(2)
    try:
        main(sys.argv[1])
    except Exception as error:  # a crash in a check is a failure too, with its reason
        failures.append("%s: %s" % (type(error).__name__, error))
        print("FAIL: %s: %s" % (type(error).__name__, error), file=sys.stderr)
    if failures:
        print("%d check(s) failed" % len(failures), file=sys.stderr)
        sys.exit(1)
    print("all ParaView checks passed")
