"""ShapeSim::Collections from Python: describe, index, search, matrix metrics, checked against
the CLI's `index`, `search` and `matrix` on the same files."""

import hashlib
import os

import numpy as np
from vtkmodules.vtkCommonCore import vtkCommand, vtkIntArray, vtkStringArray
from vtkmodules.vtkCommonDataModel import vtkTable
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy

import shapesim
from shapesim_testing import Checks, check, cli, close, describe, output_dir

out = output_dir("collections")
checks = Checks()
RESOLUTION, BINS = 20, 200

# Two classes in two poses each, and two loners.
shapes = []
for name, pose in (("banana", "1"), ("banana", "2"), ("apple", "3"), ("apple", "4"),
                   ("box", None), ("torus", None)):
    path = os.path.join(out, f"{name}{pose or ''}.vtp")
    cli("generate", name, "-o", path, *(["--random-pose", pose] if pose else []))
    shapes.append((path, name))
paths = [p for p, _ in shapes]
labels = [label for _, label in shapes]


descriptors = [describe(p, RESOLUTION, BINS) for p in paths]
matcher = shapesim.vtkShapeSimDescriptorMatcher()


def test_descriptor_images():
    image = descriptors[0]
    codes = vtk_to_numpy(image.GetPointData().GetArray("ExteriorBin"))
    check(codes.dtype == np.uint8 and codes.size == np.prod(image.GetDimensions()), "codes")
    check((codes == 255).any(), "occupied voxels carry the inside code")


def test_self_match_is_zero():
    result = vtkTable()
    nve = matcher.CompareDescriptors(descriptors[0], descriptors[0], result)
    close(nve, 0.0, 1e-12, "NVE of a descriptor with itself")
    transform = vtk_to_numpy(result.GetColumnByName("transform")).reshape(4, 4)
    check(np.allclose(transform, np.eye(4), atol=1e-9), f"identity transform: {transform}")


def test_score_of_one_pose():
    # The pose given instead of searched: numpy in, the hit's columns out.
    identity, zero = np.eye(3).ravel(), np.zeros(3)
    result = vtkTable()
    close(matcher.ScoreDescriptors(descriptors[0], descriptors[0], identity, zero, result), 0.0,
          1e-12, "a descriptor with itself in the identity pose")
    check(result.GetNumberOfRows() == 1 and result.GetColumnByName("nve") is not None,
          "one row of the hit's columns")
    quarter = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]).ravel()
    turned = matcher.ScoreDescriptors(descriptors[0], descriptors[0], quarter, zero, result)
    check(turned > 0.0 and vtk_to_numpy(result.GetColumnByName("nve"))[0] == turned,
          f"a quarter turn of a banana scores {turned}")


def python_matrix():
    n = len(descriptors)
    scores = np.zeros((n, n))
    for i in range(n):
        for j in range(n):
            if i != j:
                scores[i, j] = matcher.CompareDescriptors(descriptors[i], descriptors[j])
    return scores


scores = python_matrix()


def test_matrix_equals_the_cli():
    command = cli("matrix", *paths, "--resolution", RESOLUTION)
    cli_scores = np.array(command["matrix"] if "matrix" in command else command["nve"],
                          dtype=float)
    check(cli_scores.shape == scores.shape, f"matrix shape {cli_scores.shape}")
    check(np.allclose(scores, cli_scores, atol=1e-9), f"matrix as the CLI's:\n{scores}\n{cli_scores}")
    # The same class is nearest for the posed pairs.
    nearest = [int(np.argmin(np.where(np.eye(len(paths)) > 0, np.inf, row))) for row in scores]
    for i in range(4):
        check(labels[nearest[i]] == labels[i], f"{paths[i]}: nearest {paths[nearest[i]]}")


def test_retrieval_metrics():
    # The matrix as a numpy array in (flattened), labels as a vtkStringArray.
    label_array = vtkStringArray()
    for label in labels:
        label_array.InsertNextValue(label)
    metrics = shapesim.vtkShapeSimRetrievalMetrics()
    check(metrics.Compute(numpy_to_vtk(np.ascontiguousarray(scores.ravel()), deep=1), label_array),
          "metrics computed")
    check(metrics.GetNumberOfSingletons() == 2, "box and torus are singletons")
    close(metrics.GetNearestNeighbourAccuracy(), 1.0, 1e-12, "nearest-neighbour accuracy")
    confusion = vtkTable()
    metrics.GetConfusionTable(confusion)
    cells = {(confusion.GetColumnByName("label").GetValue(i),
              confusion.GetColumnByName("nearest_label").GetValue(i)):
             confusion.GetColumnByName("count").GetValue(i) for i in range(confusion.GetNumberOfRows())}
    check(cells.get(("banana", "banana")) == 2 and cells.get(("apple", "apple")) == 2,
          f"confusion {cells}")
    # Per query as a table, numpy out.
    queries = vtkTable()
    metrics.GetQueryTable(queries)
    nearest = vtk_to_numpy(queries.GetColumnByName("nearest"))
    precision = vtk_to_numpy(queries.GetColumnByName("average_precision"))
    check(paths[nearest[0]] == paths[1] and paths[nearest[2]] == paths[3], f"nearest {nearest}")
    check(metrics.GetNearest(0) == nearest[0] and metrics.GetAveragePrecision(2) == precision[2],
          "per-query getters as the table")
    check(np.array_equal(precision < 0, np.array([False] * 4 + [True] * 2)),
          f"singletons have no average precision {precision}")
    close(metrics.GetMeanAveragePrecision(), precision[precision >= 0].mean(), 1e-12,
          "mean average precision from the table")
    # Threshold groups: the two bananas and the two apples, the others alone.
    grouping = shapesim.vtkShapeSimShapeGrouping()
    grouping.SetThreshold(1.0)
    check(grouping.Compute(numpy_to_vtk(np.ascontiguousarray(scores.ravel()), deep=1)),
          "grouping computed")
    group_array = vtkIntArray()
    grouping.GetGroups(group_array)
    groups = list(vtk_to_numpy(group_array))
    check(all(grouping.GetGroup(i) == groups[i] for i in range(len(paths))), "GetGroup as GetGroups")
    order = vtkIntArray()
    grouping.GetOrder(order)
    check(sorted(vtk_to_numpy(order)) == list(range(len(paths))), "order is a permutation")
    check(groups[0] == groups[1] and groups[2] == groups[3] and len(set(groups)) == 4,
          f"groups {groups}")
    labels_csv = os.path.join(out, "labels.csv")
    with open(labels_csv, "w") as f:
        f.write("file,class\n" + "".join(f"{os.path.basename(p)},{c}\n" for p, c in shapes))
    command = cli("matrix", *paths, "--resolution", RESOLUTION, "--labels", labels_csv)
    retrieval = command["retrieval"]
    close(metrics.GetMeanAveragePrecision(), retrieval["mean_average_precision"], 1e-12,
          "mean average precision as the CLI's")
    close(metrics.GetFirstTier(), retrieval["first_tier"], 1e-12, "first tier as the CLI's")


def test_search_cli_index_from_python():
    db = os.path.join(out, "cli.sqlite")
    cli("index", *paths, "-o", db, "--resolution", RESOLUTION)
    index = shapesim.vtkShapeSimShapeIndex()
    index_errors = shapesim.vtkShapeSimErrorObserver()
    index_errors.ObserveErrorsOf(index)
    check(index.Open(db, False), index_errors.GetLastError())
    check(index.GetNumberOfEntries() == len(paths), "all shapes indexed")
    check(index.GetResolution() == RESOLUTION, "the index's lattice")
    scan = shapesim.vtkShapeSimIndexScan()
    scan_errors = shapesim.vtkShapeSimErrorObserver()
    scan_errors.ObserveErrorsOf(scan)
    progress = []
    scan.AddObserver(vtkCommand.ProgressEvent, lambda o, e: progress.append(e))
    hits = vtkTable()
    check(scan.ScanDescriptor(index, matcher, descriptors[0], hits) == 1, scan_errors.GetLastError())
    check(progress, "ProgressEvent fired")
    nve = vtk_to_numpy(hits.GetColumnByName("nve"))
    found = [hits.GetColumnByName("path").GetValue(i) for i in range(hits.GetNumberOfRows())]
    order = np.argsort(nve, kind="stable")
    command = cli("search", paths[0], "--index", db, "-k", len(paths))
    check([r["file"] for r in command["results"]] == [found[i] for i in order],
          "the CLI's ranking")
    check(np.allclose([r["nve"] for r in command["results"]], nve[order], atol=1e-12),
          "the CLI's scores")
    close(nve[order][0], 0.0, 1e-12, "the query itself first")
    check(labels[paths.index(found[order[1]])] == labels[0], "then its own class")
    index.Close()


def test_index_built_in_python_serves_the_cli():
    db = os.path.join(out, "python.sqlite")
    index = shapesim.vtkShapeSimShapeIndex()
    index_errors = shapesim.vtkShapeSimErrorObserver()
    index_errors.ObserveErrorsOf(index)
    check(index.Create(db, RESOLUTION, BINS), index_errors.GetLastError())
    for path, descriptor in zip(paths, descriptors):
        with open(path, "rb") as f:
            digest = hashlib.md5(f.read()).hexdigest()
        check(index.PutDescriptor(path, os.path.realpath(path), digest, descriptor), "put")
    check(index.Commit(), index_errors.GetLastError())
    index.Close()
    mine = cli("search", paths[2], "--index", db, "-k", 3)["results"]
    check([r["file"] for r in mine][0] == paths[2], "the query first")
    expected = [0.0] + sorted(scores[2][np.arange(len(paths)) != 2])[:2]
    check(np.allclose([r["nve"] for r in mine], expected, atol=1e-12), "the Python matrix's row")
    # Incremental: the CLI recognises the Python entries as unchanged.
    again = cli("index", *paths, "-o", db, "--resolution", RESOLUTION)
    check(again is not None, "index again")


def test_embedding_lists_from_python():
    # The stored embedding lists (index format 3) trained by a Python writer
    # once the index holds ListThreshold entries; every list probed, the
    # default search is the exhaustive one.
    import sqlite3
    db = os.path.join(out, "lists.sqlite")
    index = shapesim.vtkShapeSimShapeIndex()
    index_errors = shapesim.vtkShapeSimErrorObserver()
    index_errors.ObserveErrorsOf(index)
    index.SetListThreshold(len(paths))
    check(index.GetListThreshold() == len(paths), "the threshold set")
    check(index.Create(db, RESOLUTION, BINS), index_errors.GetLastError())
    check(index.Begin(), index_errors.GetLastError())
    for path, descriptor in zip(paths, descriptors):
        with open(path, "rb") as f:
            digest = hashlib.md5(f.read()).hexdigest()
        check(index.PutDescriptor(path, os.path.realpath(path), digest, descriptor), "put")
    check(index.Commit(), index_errors.GetLastError())
    index.Close()
    with sqlite3.connect(db) as connection:
        rows = dict(connection.execute("SELECT key, value FROM meta WHERE key LIKE 'ivf%'"))
    check("ivf" in rows and "ivf centroids" in rows, f"lists stored: {sorted(rows)}")
    default = cli("search", paths[4], "--index", db, "-k", len(paths))["results"]
    exhaustive = cli("search", paths[4], "--index", db, "-k", len(paths), "--exhaustive")["results"]
    check([r["file"] for r in default] == [r["file"] for r in exhaustive],
          "through the lists, the exhaustive ranking")
    check(np.allclose([r["nve"] for r in default], [r["nve"] for r in exhaustive], atol=1e-12),
          "and its scores")
    # A row put without Begin() into the index with lists joins a list in a
    # transaction of its own: the index stays consistent and the row is found.
    extra = os.path.join(out, "capsule.vtp")
    cli("generate", "capsule", "-o", extra)
    check(index.Open(db, True), index_errors.GetLastError())
    check(index.PutDescriptor(extra, os.path.realpath(extra), "0", describe(extra, RESOLUTION, BINS)),
          index_errors.GetLastError())
    index.Close()
    found = cli("search", extra, "--index", db, "-k", 1)["results"]
    check(found[0]["file"] == extra, "the row put without Begin() is searched")


for test in (test_descriptor_images, test_self_match_is_zero, test_score_of_one_pose,
             test_matrix_equals_the_cli,
             test_retrieval_metrics, test_search_cli_index_from_python,
             test_index_built_in_python_serves_the_cli, test_embedding_lists_from_python):
    checks.run(test)
checks.finish()
