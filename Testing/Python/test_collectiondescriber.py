"""vtkShapeSimCollectionDescriber from Python on a few bones (and one file that is no
surface): its status table, its progress and events, and its descriptors, which are those
`shapesim index` stores and `shapesim matrix` scores, to the bit. Also what the index and
scan classes offer a wrapped language now that their C++-only views are private."""

import hashlib
import os
import sys

import numpy as np
from vtkmodules.vtkCommonCore import (vtkCommand, vtkDoubleArray, vtkIdList, vtkIntArray,
                                      vtkStringArray)
from vtkmodules.vtkCommonDataModel import vtkMultiBlockDataSet, vtkPolyData, vtkTable
from vtkmodules.util.numpy_support import vtk_to_numpy

import shapesim
from shapesim_testing import Checks, check, cli, output_dir

out = output_dir("collection-describer")
checks = Checks()
RESOLUTION, BINS = 16, 200
DATA = os.path.join(os.environ.get("SHAPESIM_SOURCE_DIR", "."), "..", "shared", "data")
bones = [os.path.join(DATA, "bones", "JIA_MRI", name)
         for name in ("patella_l.ply", "patella_r.ply", "talus_l.ply", "talus_r.ply")]
bad = os.path.join(out, "sheet.obj")  # a flat square: encloses nothing
with open(bad, "w") as f:
    f.write("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n")
files = bones[:2] + [bad] + bones[2:]
if not all(os.path.exists(b) for b in bones):
    print("shared data absent:", DATA)
    sys.exit(77)


def names(paths):
    array = vtkStringArray()
    for path in paths:
        array.InsertNextValue(path)
    return array


def describer_of(paths, skip_bad):
    describer = shapesim.vtkShapeSimCollectionDescriber()
    describer.SetFileNames(names(paths))
    describer.SetResolution(RESOLUTION)
    describer.SetNumberOfBins(BINS)
    describer.SetSkipBad(skip_bad)
    # The CLI's validator settings: inside/outside by winding number unless --strict.
    describer.GetValidator().SetWindingNumberFallback(True)
    return describer


def column(table, name):
    array = table.GetColumnByName(name)
    return [array.GetValue(i) for i in range(array.GetNumberOfValues())]


def codes(image):
    return vtk_to_numpy(image.GetPointData().GetArray("ExteriorBin"))


def field(image, name):
    return vtk_to_numpy(image.GetFieldData().GetArray(name))


def test_describer_skips_the_bad_file_and_reports_it():
    describer = describer_of(files, True)
    seen, validated = [], []
    describer.AddObserver(vtkCommand.ProgressEvent, lambda o, e: seen.append(
        (o.GetPhase(), o.GetCurrentFile(), o.GetProgressText())))
    describer.AddObserver(shapesim.vtkShapeSimCollectionDescriber.ValidatedEvent,
                          lambda o, e: validated.append(column(o.GetStatusTable(), "status")))
    describer.Update()
    check(describer.GetErrorCode() == 0, "described")
    table = describer.GetStatusTable()
    check(column(table, "path") == files, "one row per file, in input order")
    check(column(table, "ok") == [1, 1, 0, 1, 1], f"ok {column(table, 'ok')}")
    status = column(table, "status")
    check(status[2] == shapesim.vtkShapeSimCollectionDescriber.Invalid and
          status.count(shapesim.vtkShapeSimCollectionDescriber.Described) == 4, f"status {status}")
    error = column(table, "error")[2]
    check(error.startswith(bad + ": ") and column(table, "error_code")[2] != 0, error)
    check(table.GetFieldData().GetArray("FirstFailure").GetValue(0) == -1, "nothing stopped it")
    check(len(validated) == 1 and validated[0][2] == shapesim.vtkShapeSimCollectionDescriber.Invalid,
          f"ValidatedEvent once, with every validation result: {validated}")
    # A progress event per file validated (5), then per file described (4), in input order.
    per_file = [s for s in seen if s[1] >= 0]
    check([s[0] for s in per_file] == [0] * 5 + [1] * 4, f"phases {per_file}")
    check([s[1] for s in per_file] == [0, 1, 2, 3, 4, 0, 1, 3, 4], f"files {per_file}")
    check(per_file[0][2] == files[0], "the progress text names the file")
    blocks = describer.GetOutput()
    check(blocks.GetNumberOfBlocks() == 5 and blocks.GetBlock(2) is None and
          all(blocks.GetBlock(i) is not None for i in (0, 1, 3, 4)), "a block per file")

    # Scored, the descriptors are the CLI's matrix (which skips the same file), to the bit.
    matrix = shapesim.vtkShapeSimScoreMatrix()
    for i in (0, 1, 3, 4):
        matrix.AddInputData(blocks.GetBlock(i))
    matrix.Update()
    scores = np.array([vtk_to_numpy(matrix.GetOutput().GetColumn(j)) for j in range(4)]).T
    command = cli("matrix", *files, "--resolution", RESOLUTION, "--bins", BINS, "--skip-bad")
    check(command["files"] == bones, f"the CLI's files {command['files']}")
    check(command["skipped"] == [{"file": bad, "error": error}], f"skipped {command['skipped']}")
    check(np.array_equal(scores, np.array(command["nve"])), "the CLI's matrix, to the bit")

    # The CLI's index holds the same descriptors, byte for byte.
    db = os.path.join(out, "bones.db")
    report = cli("index", *files, "-o", db, "--resolution", RESOLUTION, "--skip-bad")
    check(report["skipped"] == [{"file": bad, "error": error}], f"index skipped {report}")
    index = shapesim.vtkShapeSimShardedIndex()
    index_errors = shapesim.vtkShapeSimErrorObserver()
    index_errors.ObserveErrorsOf(index)
    index.AddFileName(db)
    check(index.OpenForReading() == 1, index_errors.GetLastError())
    entries, stored = vtkTable(), vtkMultiBlockDataSet()
    check(index.ReadEntries(entries, stored), index_errors.GetLastError())
    check(column(entries, "path") == bones, f"indexed {column(entries, 'path')}")
    for e, i in enumerate((0, 1, 3, 4)):
        mine, theirs = blocks.GetBlock(i), stored.GetBlock(e)
        check(np.array_equal(codes(mine), codes(theirs)), f"{files[i]}: the stored codes")
        check(mine.GetDimensions() == theirs.GetDimensions(), f"{files[i]}: the box")
        for name in ("CanonicalMatrix", "CanonicalMoments", "Volume", "OccupiedVoxels"):
            check(np.array_equal(field(mine, name), field(theirs, name)), f"{files[i]}: {name}")

    # The index's public views from Python: one shard's entries as a table, and a scan.
    shard = shapesim.vtkShapeSimShapeIndex()
    shard_errors = shapesim.vtkShapeSimErrorObserver()
    shard_errors.ObserveErrorsOf(shard)
    check(shard.Open(db, False), shard_errors.GetLastError())
    names_only = vtkTable()
    check(shard.ReadEntries(names_only) and column(names_only, "path") == bones, "ReadEntries")
    hits = vtkTable()
    scan = shapesim.vtkShapeSimIndexScan()
    scan_errors = shapesim.vtkShapeSimErrorObserver()
    scan_errors.ObserveErrorsOf(scan)
    fractions = []
    scan.AddObserver(vtkCommand.ProgressEvent, lambda o, e: fractions.append(e))
    check(scan.ScanDescriptor(shard, shapesim.vtkShapeSimDescriptorMatcher(), blocks.GetBlock(0),
                              hits) == 1, scan_errors.GetLastError())
    check(column(hits, "path") == bones and fractions, "a scan of every entry")
    check(list(vtk_to_numpy(hits.GetColumnByName("nve"))) == list(scores[0]),
          "the scan scores the matrix row, to the bit")


def test_describer_stops_at_the_first_bad_file():
    describer = describer_of(files, False)
    errors = []
    describer.AddObserver(vtkCommand.ErrorEvent, lambda o, e: errors.append(e))
    describer.Update()
    check(describer.GetErrorCode() != 0 and errors, "a bad file stops it")
    table = describer.GetStatusTable()
    check(table.GetFieldData().GetArray("FirstFailure").GetValue(0) == 2, "named in the table")
    check(column(table, "error")[2].startswith(bad + ": "), "with its defect")
    check(all(describer.GetOutput().GetBlock(i) is None
              for i in range(describer.GetOutput().GetNumberOfBlocks())), "no descriptors")


def test_owners_and_dealing_by_cost():
    costs, owners = vtkDoubleArray(), vtkIntArray()
    for cost in (1.0, 5.0, 2.0, 4.0):
        costs.InsertNextValue(cost)
    shapesim.vtkShapeSimCollectionDescriber.DealByCost(costs, 2, owners)
    check([owners.GetValue(i) for i in range(4)] == [0, 0, 1, 1],
          "largest first to the least loaded")
    # Owners: a file of no process is not read.
    describer = describer_of(bones, False)
    mine = vtkIntArray()
    for owner in (0, -1, 0, -1):
        mine.InsertNextValue(owner)
    describer.SetOwners(mine)
    describer.Update()
    table = describer.GetStatusTable()
    check(column(table, "ok") == [1, 0, 1, 0] and column(table, "owner") == [0, -1, 0, -1],
          f"only the owned files: {column(table, 'ok')}")


def test_wrapped_surface():
    # What the wrapped classes offer, and that the C++-only views are gone from them.
    for cls, methods in ((shapesim.vtkShapeSimShapeIndex, ("ReadEntries", "PutDescriptor",
                                                            "FindHash", "GetNumberOfEntries")),
                         (shapesim.vtkShapeSimIndexScan, ("ScanDescriptor", "SetBatchSize")),
                         (shapesim.vtkShapeSimCollectionDescriber,
                          ("SetFileNames", "SetOwners", "SetController", "GetStatusTable",
                           "GetSurfaces", "DealByCost", "GetValidator"))):
        for method in methods:
            check(callable(getattr(cls, method, None)), f"{cls.__name__}.{method}")
    check(not hasattr(shapesim.vtkShapeSimIndexScan, "Scan"), "Scan(Shape, hits) is private")
    # One error convention: no message getters, a code, and HashFile without an out-parameter.
    for name in ("vtkShapeSimShapeIndex", "vtkShapeSimShardedIndex", "vtkShapeSimIndexScan",
                 "vtkShapeSimEmbeddingIndex", "vtkShapeSimCollectionValidator"):
        cls = getattr(shapesim, name, None)  # the embedding index only with FAISS
        check(cls is None and name == "vtkShapeSimEmbeddingIndex" or(not hasattr(cls, "GetErrorMessage") and
              callable(getattr(cls, "GetErrorCode", None))), f"{name}: GetErrorCode, no GetErrorMessage")
    mesh = os.path.join(DATA, "meshes", "cube.OBJ")
    with open(mesh, "rb") as data:
        digest = hashlib.md5(data.read()).hexdigest()
    check(shapesim.vtkShapeSimShapeIndex.HashFile(mesh) == digest, "HashFile is MD5")
    check(shapesim.vtkShapeSimShapeIndex.HashFile(mesh + ".missing") == "", "unreadable: empty")
    check(not hasattr(shapesim.vtkShapeSimShapeIndex, "ReadPacked") and
          not hasattr(shapesim.vtkShapeSimShapeIndex, "Unpack"), "packed rows are private")


def test_collection_validator():
    # The validator the describer runs first, on its own: names in, progress per file, the bad
    # ones as a vtkIdList, the validated surfaces as vtkPolyData.
    validator = shapesim.vtkShapeSimCollectionValidator()
    validator.StopAtFirstBadOff()
    validator.SetFileNames(names(files))
    check(validator.GetNumberOfFiles() == len(files) and validator.GetFileName(2) == bad,
          "file names from a vtkStringArray")
    seen = []
    validator.AddObserver(vtkCommand.ProgressEvent,
                          lambda o, e: seen.append(o.GetCurrentFile()))
    check(validator.Validate(), "validated every file")
    check(seen == list(range(len(files))), f"a ProgressEvent per file, naming it: {seen}")
    bad_files = vtkIdList()
    validator.GetBadFiles(bad_files)
    check([bad_files.GetId(i) for i in range(bad_files.GetNumberOfIds())] == [2],
          "the sheet is the bad file")
    check(validator.GetFirstBad() == 2 and validator.GetStatus(2) == validator.Bad and
          validator.GetFileErrorMessage(2).startswith(bad + ": "), validator.GetFileErrorMessage(2))
    check(validator.GetNumberOfGoodFiles() == 4, "four good bones")
    surface = validator.GetSurface(0)
    check(isinstance(surface, vtkPolyData) and surface.GetNumberOfPolys() > 0,
          "the validated surface as vtkPolyData")
    check(validator.GetSurface(2) is None, "no surface for the bad file")
    # Read again when none is kept: the same surface.
    again = shapesim.vtkShapeSimCollectionValidator()
    again.SetMaximumKeptMegabytes(0.0)
    again.SetFileNames(names(bones[:1]))
    check(again.Validate() and again.GetKeptMegabytes() == 0.0, "nothing kept")
    reread = again.GetSurface(0)
    check(reread is not None and reread.GetNumberOfPolys() == surface.GetNumberOfPolys(),
          "read again on demand")
    for name in ("Prepare", "Compare", "Score", "BuildVoxelLists", "InitializeResultTable"):
        check(not hasattr(shapesim.vtkShapeSimDescriptorMatcher, name),
              f"matcher's C++ view {name} is private")
    for name in ("CompareDescriptors", "ScoreDescriptors", "SetSweepStep", "GetSweepStep"):
        check(callable(getattr(shapesim.vtkShapeSimDescriptorMatcher, name, None)),
              f"vtkShapeSimDescriptorMatcher.{name}")


for test in (test_describer_skips_the_bad_file_and_reports_it,
             test_describer_stops_at_the_first_bad_file, test_owners_and_dealing_by_cost,
             test_wrapped_surface, test_collection_validator):
    checks.run(test)
checks.finish()
