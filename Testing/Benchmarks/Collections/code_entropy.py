#!/usr/bin/python3
"""Entropy of an index's exterior codes under other codings than format 2's (Documentation/scaling.md,
"Compact re-rank data"): predictors (planar across y and z as stored, 3D Lorenzo, delta along x,
median), their residuals' order-0 entropy and zstd 9 / 19 size, and the planar residuals' entropy
conditioned on the causal neighbours' residuals and the previous code's class (what a
context-modelling arithmetic coder could reach).

    /usr/bin/python3 Testing/Benchmarks/Collections/code_entropy.py X.db [--entries 6]

X.db: an index of format version 2. Uses numpy and libzstd through ctypes
(Testing/Fuzz/make_collection_corpus.py's helpers).
"""
import argparse
import os
import sqlite3
import sys

import numpy

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "Fuzz"))
import make_collection_corpus as coding  # noqa: E402


def bits(values):
    _, counts = numpy.unique(values, return_counts=True)
    p = counts / counts.sum()
    return -(p * numpy.log2(p)).sum() * values.size


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("index")
    parser.add_argument("--entries", type=int, default=6)
    args = parser.parse_args()
    db = sqlite3.connect(args.index)
    rows = db.execute("SELECT nx, ny, nz, codes FROM shapes ORDER BY id LIMIT ?", (args.entries,)).fetchall()
    total = {}
    voxels = saturated = inside = 0
    bins = int(db.execute("SELECT value FROM meta WHERE key = 'bins'").fetchone()[0])

    def add(key, value):
        total[key] = total.get(key, 0.0) + value

    for nx, ny, nz, blob in rows:
        codes = coding.decode_v2(bytes(blob), (nx, ny, nz))
        c = numpy.frombuffer(codes, dtype=numpy.uint8).reshape(nz, ny, nx).astype(numpy.int32)
        voxels += c.size
        saturated += int((c == bins).sum())
        inside += int((c == 255).sum())
        p = numpy.zeros((nz + 1, ny + 1, nx + 1), dtype=numpy.int32)
        p[1:, 1:, 1:] = c
        C, X, Y, Z = p[1:, 1:, 1:], p[1:, 1:, :-1], p[1:, :-1, 1:], p[:-1, 1:, 1:]
        XY, XZ, YZ, XYZ = p[1:, :-1, :-1], p[:-1, 1:, :-1], p[:-1, :-1, 1:], p[:-1, :-1, :-1]
        lo, hi = numpy.minimum(Y, Z), numpy.maximum(Y, Z)
        predictors = {
            "planar y z (format 2)": Y + Z - YZ,
            "3D Lorenzo": X + Y + Z - XY - XZ - YZ + XYZ,
            "delta along x": X,
            "median (LOCO-I) in y z": numpy.where(YZ >= hi, lo, numpy.where(YZ <= lo, hi, Y + Z - YZ)),
        }
        for name, predicted in predictors.items():
            r = ((C - predicted) % 256).astype(numpy.uint8)
            add(name + ": order-0 entropy", bits(r.ravel()) / 8)
            add(name + ": zstd 9", len(coding.zstd_frame(r.tobytes(), level=9)))
            add(name + ": zstd 19", len(coding.zstd_frame(r.tobytes(), level=19)))
        r = ((C - predictors["planar y z (format 2)"]) % 256).astype(numpy.int32)
        r = numpy.where(r > 127, r - 256, r)
        q = numpy.zeros((nz + 1, ny + 1, nx + 1), dtype=numpy.int32)
        q[1:, 1:, 1:] = numpy.clip(r, -2, 2)
        neighbours = (q[1:, 1:, :-1] + 2) * 25 + (q[1:, :-1, 1:] + 2) * 5 + (q[:-1, 1:, 1:] + 2)
        previous = X
        kind = numpy.select([previous == 255, previous >= bins, previous >= bins // 2, previous >= bins // 8],
                            [0, 1, 2, 3], 4)
        for name, context in (("planar residuals given 3 causal residuals", neighbours),
                              ("planar residuals given 3 causal residuals and the previous code's class",
                               neighbours * 5 + kind)):
            value = 0.0
            for k in numpy.unique(context):
                value += bits(r[context == k])
            add(name + ": conditional entropy", value / 8)
    n = len(rows)
    print("%s: %d entries, %.0f voxels per entry, %.1f %% saturated (code %d), %.2f %% inside" % (
        args.index, n, voxels / n, 100.0 * saturated / voxels, bins, 100.0 * inside / voxels))
    for key in sorted(total):
        print("  %-95s %8.0f bytes per entry (%.3f bits per voxel)" % (key, total[key] / n, 8 * total[key] / voxels))


if __name__ == "__main__":
    sys.exit(main())
