"""The collection algorithms from Python: index -> search -> matrix through
vtkShapeSimShardedIndex, vtkShapeSimIndexSearch and vtkShapeSimScoreMatrix (with
vtkShapeSimCollectionLabels for the retrieval metrics), each checked against the CLI's
`index`, `search` and `matrix` on the same files: the same numbers, to the bit."""

import hashlib
import os

import numpy as np
from vtkmodules.vtkCommonCore import VTK_STRING, vtkCommand, vtkStringArray
from vtkmodules.util.misc import calldata_type
from vtkmodules.vtkCommonMisc import vtkErrorCode
from vtkmodules.vtkCommonDataModel import vtkMultiBlockDataSet, vtkTable
from vtkmodules.util.numpy_support import vtk_to_numpy

import shapesim
from shapesim_testing import Checks, check, cli, describe, output_dir

out = output_dir("collection-algorithms")
checks = Checks()
RESOLUTION, BINS = 16, 200

shapes = []
for name, pose in (("banana", "1"), ("banana", "2"), ("apple", "3"), ("apple", "4"),
                   ("box", None)):
    path = os.path.join(out, f"{name}{pose or ''}.vtp")
    cli("generate", name, "-o", path, *(["--random-pose", pose] if pose else []))
    shapes.append((path, name))
paths = [p for p, _ in shapes]


def md5(path):
    with open(path, "rb") as f:
        return hashlib.md5(f.read()).hexdigest()


descriptors = [describe(p, RESOLUTION, BINS) for p in paths]
db = os.path.join(out, "shapes.sqlite")


def test_sharded_index_built_in_python():
    index = shapesim.vtkShapeSimShardedIndex()
    index_errors = shapesim.vtkShapeSimErrorObserver()
    index_errors.ObserveErrorsOf(index)
    index.AddFileName(db)
    index.SetRequestedNumberOfShards(2)
    check(index.OpenForWriting(RESOLUTION, BINS) == 1, index_errors.GetLastError())
    check(index.GetNumberOfShards() == 2, "two shards")
    check(index.GetShardFileName(1) == shapesim.vtkShapeSimShardedIndex.ShardFileName(db, 1, 2),
          "the shard naming")
    for path, descriptor in zip(paths, descriptors):
        key = shapesim.vtkShapeSimShardedIndex.CanonicalKey(path)
        check(index.GetShardOfKey(key) == shapesim.vtkShapeSimShardedIndex.ShardOfKey(key, 2),
              "an entry's shard")
        check(index.Put(path, key, md5(path), descriptor), index_errors.GetLastError())
    check(index.Commit(), index_errors.GetLastError())
    check(index.GetNumberOfLocalEntries() == len(paths), "every entry stored")
    index.Close()
    check(os.path.exists(index.GetShardFileName(0)) and not os.path.exists(db),
          "shard files, no file of the index's own name")
    # Incremental: the stored hashes say every file is unchanged, to Python and to the CLI.
    again = shapesim.vtkShapeSimShardedIndex()
    again_errors = shapesim.vtkShapeSimErrorObserver()
    again_errors.ObserveErrorsOf(again)
    again.AddFileName(db)
    check(again.OpenForWriting(RESOLUTION, BINS) == 1, again_errors.GetLastError())
    for path in paths:
        check(again.FindHash(shapesim.vtkShapeSimShardedIndex.CanonicalKey(path)) == md5(path),
              f"{path}: its stored hash")
    # The incremental bookkeeping of `shapesim index`: two new files, one put, one skipped
    # (no descriptor), then rolled back so the index stays as the CLI made it.
    Index = shapesim.vtkShapeSimShardedIndex
    new = [os.path.join(out, "torus.vtp"), os.path.join(out, "capsule.vtp")]
    for path, name in zip(new, ("torus", "capsule")):
        cli("generate", name, "-o", path)
    files = vtkStringArray()
    for path in paths + new:
        files.InsertNextValue(path)
    changes = vtkTable()
    check(again.FindChanges(files, changes), again_errors.GetLastError())
    kinds = list(vtk_to_numpy(changes.GetColumnByName("change")))
    check(kinds == [Index.Unchanged] * len(paths) + [Index.Added] * 2, f"changes {kinds}")
    check(changes.GetColumnByName("hash").GetValue(len(paths)) == md5(new[0]) and
          changes.GetColumnByName("key").GetValue(0) == Index.CanonicalKey(paths[0]),
          "hashes and keys")
    blocks = vtkMultiBlockDataSet()
    blocks.SetNumberOfBlocks(len(paths) + 2)
    blocks.SetBlock(len(paths), describe(new[0], RESOLUTION, BINS))
    status = vtkTable()
    reasons = vtkStringArray()
    reasons.SetName("error")
    for i in range(len(paths) + 2):
        reasons.InsertNextValue("capsule: refused" if i == len(paths) + 1 else "")
    status.AddColumn(reasons)
    check(again.PutChanges(changes, blocks, status), again_errors.GetLastError())
    kinds = list(vtk_to_numpy(changes.GetColumnByName("change")))
    check(kinds[-2:] == [Index.Added, Index.Skipped] and
          changes.GetColumnByName("error").GetValue(len(paths) + 1) == "capsule: refused",
          f"put and skipped {kinds}")
    check(again.FindHash(Index.CanonicalKey(new[0])) == md5(new[0]), "the new entry is stored")
    missing = vtkStringArray()
    missing.InsertNextValue(os.path.join(out, "no-such-file.stl"))
    check(not again.FindChanges(missing, changes) and again.GetFailedFile() == 0 and
          "no-such-file.stl" in again_errors.GetLastError() and
          again.GetErrorCode() == vtkErrorCode.CannotOpenFileError, again_errors.GetLastError())
    again.Rollback()
    check(again.FindHash(Index.CanonicalKey(new[0])) == "", "rolled back")
    again.Close()
    report = cli("index", *paths, "-o", db)
    check(len(report["unchanged"]) == len(paths) and report["shards"] == [
        again.GetShardFileName(0), again.GetShardFileName(1)], f"the CLI's view: {report}")


def test_search_algorithm_is_the_cli_search():
    index = shapesim.vtkShapeSimShardedIndex()
    index_errors = shapesim.vtkShapeSimErrorObserver()
    index_errors.ObserveErrorsOf(index)
    index.AddFileName(db)
    check(index.OpenForReading() == 1, index_errors.GetLastError())
    search = shapesim.vtkShapeSimIndexSearch()
    search.SetIndex(index)
    search.SetNumberOfResults(4)
    search.SetInputData(descriptors[2])
    progress = []
    search.AddObserver(vtkCommand.ProgressEvent, lambda o, e: progress.append(o.GetProgress()))
    search.Update()
    check(search.GetErrorCode() == 0, "searched")
    check(progress and progress[-1] == 1.0, f"progress {progress}")
    table = search.GetOutput()
    check(table.GetNumberOfRows() == 4, "the top 4")
    entries = table.GetFieldData().GetArray("NumberOfEntries").GetValue(0)
    check(entries == len(paths), f"entries {entries}")
    found = [table.GetColumnByName("path").GetValue(r) for r in range(4)]
    nve = vtk_to_numpy(table.GetColumnByName("nve"))
    ranks = list(vtk_to_numpy(table.GetColumnByName("rank")))
    command = cli("search", paths[2], "--index", db, "-k", 4)
    check([r["file"] for r in command["results"]] == found, f"the CLI's ranking {found}")
    check([r["nve"] for r in command["results"]] == list(nve), "the CLI's scores, to the bit")
    # The query and its own class first; the two score 0 (one apple in two poses), and ties
    # are ordered by (shard, entry), i.e. by the hash of the files' paths.
    check(ranks == [1, 2, 3, 4] and sorted(found[:2]) == sorted(paths[2:4]),
          f"the query and its own class first: {found}")


def test_matrix_algorithm_is_the_cli_matrix():
    matrix = shapesim.vtkShapeSimScoreMatrix()
    names = vtkStringArray()
    for path, descriptor in zip(paths, descriptors):
        matrix.AddInputData(descriptor)
        names.InsertNextValue(path)
    matrix.SetNames(names)
    check(matrix.GetNumberOfLocalRows() == len(paths), "one process scores every row")
    rows = []
    matrix.AddObserver(vtkCommand.ProgressEvent, lambda o, e: rows.append(o.GetProgress()))
    matrix.Update()
    check(matrix.GetErrorCode() == 0, "scored")
    table = matrix.GetOutput()
    n = len(paths)
    check(table.GetNumberOfColumns() == n and table.GetNumberOfRows() == n, "n x n")
    check(all(table.GetColumn(j).GetName() == paths[j] for j in range(n)), "columns named")
    scores = np.array([vtk_to_numpy(table.GetColumn(j)) for j in range(n)]).T
    check(len(rows) >= n, f"progress per row {rows}")
    command = cli("matrix", *paths, "--resolution", RESOLUTION)
    check(np.array_equal(scores, np.array(command["nve"])), f"the CLI's matrix, to the bit")
    from_index = cli("matrix", "--index", db)
    order = [from_index["files"].index(shapesim.vtkShapeSimShardedIndex.CanonicalKey(p))
             for p in paths]
    check(np.array_equal(scores, np.array(from_index["nve"])[np.ix_(order, order)]),
          "the CLI's matrix of the Python-built index")

    # Retrieval quality with the labels read by the library, as `matrix --labels`.
    labels_csv = os.path.join(out, "labels.csv")
    with open(labels_csv, "w") as f:
        f.write("file,class\n" + "".join(f"{os.path.basename(p)},{c}\n" for p, c in shapes))
    labels = shapesim.vtkShapeSimCollectionLabels()
    check(labels.ReadFile(labels_csv) == 1, "labels read")
    check(labels.GetLabel(paths[0]) == "banana" and labels.GetLabel("elsewhere.stl") is None,
          "labels by file")
    metrics = shapesim.vtkShapeSimRetrievalMetrics()
    label_array = vtkStringArray()
    for p in paths:
        label_array.InsertNextValue(labels.GetLabel(p))
    # The score matrix filter's table as it comes.
    check(metrics.Compute(table, label_array), "metrics")
    retrieval = cli("matrix", *paths, "--resolution", RESOLUTION, "--labels",
                    labels_csv)["retrieval"]
    check(metrics.GetMeanAveragePrecision() == retrieval["mean_average_precision"] and
          metrics.GetNearestNeighbourAccuracy() == retrieval["nearest_neighbour_accuracy"],
          f"the CLI's retrieval {retrieval}")
    bad = shapesim.vtkShapeSimCollectionLabels()
    errors = []

    @calldata_type(VTK_STRING)
    def on_error(caller, event, message):
        errors.append(message)
    bad.AddObserver("ErrorEvent", on_error)
    check(bad.ReadFile(os.path.join(out, "missing.csv")) == 0 and len(errors) == 1 and
          "missing.csv: cannot be read" in errors[0], f"a missing CSV is refused {errors}")


for test in (test_sharded_index_built_in_python, test_search_algorithm_is_the_cli_search,
             test_matrix_algorithm_is_the_cli_matrix):
    checks.run(test)
checks.finish()
