#!/usr/bin/python3
"""How far a lossless coding of an index entry's exterior codes could go.

Describes one mesh (vtkShapeSimShapeDescriptor at --resolution) and prints the
order-0 entropy of the residuals of several predictors of its ExteriorBin
codes, as kilobytes for the whole box: the planar predictor index format 2
stores (c - c[y-1] - c[z-1] + c[y-1][z-1]), the 3D Lorenzo predictor, the mean
of three planar predictors, the planar residual given its causal neighbours'
residuals (a context model's estimate) and a least-squares linear predictor
over the 28 causal neighbours within city-block distance 3 (fitted on 2 10^5
voxels of the same box: an optimistic bound for a fixed linear predictor).

  /usr/bin/python3 Testing/Benchmarks/Collections/code_entropy.py MESH [--resolution 32]
    [--module-path build/lib/python3/dist-packages]
"""
import argparse
import sys
import time

import numpy as np


def entropy(values):
    _, counts = np.unique(values, return_counts=True)
    p = counts / counts.sum()
    return float(-(p * np.log2(p)).sum())


def conditional_entropy(values, context):
    total = 0.0
    for c in np.unique(context):
        mask = context == c
        total += entropy(values[mask]) * mask.sum()
    return total / values.size


def shifted(a, dz, dy, dx):
    """a[z - dz, y - dy, x - dx], 0 outside the box."""
    out = np.zeros_like(a)
    Z, Y, X = a.shape
    dst = tuple(slice(max(d, 0), n + min(d, 0)) for d, n in zip((dz, dy, dx), (Z, Y, X)))
    src = tuple(slice(max(-d, 0), n - max(d, 0)) for d, n in zip((dz, dy, dx), (Z, Y, X)))
    out[dst] = a[src]
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mesh")
    parser.add_argument("--resolution", type=int, default=32)
    parser.add_argument("--module-path", default="build/lib/python3/dist-packages")
    args = parser.parse_args()
    sys.path.insert(0, args.module_path)
    import shapesim
    from vtkmodules.util.numpy_support import vtk_to_numpy

    reader = shapesim.vtkShapeSimMeshReader()
    reader.SetFileName(args.mesh)
    describe = shapesim.vtkShapeSimShapeDescriptor()
    describe.SetInputConnection(reader.GetOutputPort())
    describe.SetResolution(args.resolution)
    start = time.time()
    describe.Update()
    image = describe.GetOutput()
    nx, ny, nz = image.GetDimensions()
    codes = vtk_to_numpy(image.GetPointData().GetArray("ExteriorBin"))
    c = codes.reshape(nz, ny, nx).astype(np.int64)
    n = c.size
    saturated = describe.GetNumberOfBins()
    print(f"{args.mesh} at resolution {args.resolution}: box {nx}x{ny}x{nz} = {n} voxels "
          f"(described in {time.time() - start:.2f} s); inside {np.mean(c == 255):.3f}, "
          f"saturated {np.mean(c == saturated):.3f}, between {np.mean((c != 255) & (c != saturated)):.3f}")

    def report(name, bits_per_voxel):
        print(f"  {name}: {bits_per_voxel:.3f} bits per voxel -> {bits_per_voxel * n / 8 / 1024:.0f} KB")

    planar = c - shifted(c, 0, 1, 0) - shifted(c, 1, 0, 0) + shifted(c, 1, 1, 0)
    report("planar across y, z (format 2's predictor), order 0", entropy(planar % 256))
    lorenzo = (c - shifted(c, 0, 0, 1) - shifted(c, 0, 1, 0) - shifted(c, 1, 0, 0) + shifted(c, 0, 1, 1)
               + shifted(c, 1, 0, 1) + shifted(c, 1, 1, 0) - shifted(c, 1, 1, 1))
    report("3D Lorenzo, order 0", entropy(lorenzo % 256))
    p1 = shifted(c, 0, 1, 0) + shifted(c, 1, 0, 0) - shifted(c, 1, 1, 0)
    p2 = shifted(c, 0, 0, 1) + shifted(c, 1, 0, 0) - shifted(c, 1, 0, 1)
    p3 = shifted(c, 0, 0, 1) + shifted(c, 0, 1, 0) - shifted(c, 0, 1, 1)
    mean3 = c - np.round((p1 + p2 + p3) / 3).astype(np.int64)
    report("mean of the three planar predictors, order 0", entropy(mean3 % 256))
    context = np.clip(shifted(planar, 0, 0, 1), -2, 2) * 5 + np.clip(shifted(planar, 0, 1, 0), -2, 2)
    report("planar, given the x and y neighbours' residuals", conditional_entropy(planar % 256, context))
    context3 = np.clip(shifted(mean3, 0, 0, 1), -2, 2) * 5 + np.clip(shifted(mean3, 0, 1, 0), -2, 2)
    report("mean of three, given the neighbours' residuals", conditional_entropy(mean3 % 256, context3))

    # A fixed linear predictor over 28 causal neighbours, least squares, on
    # the voxels between inside and saturated (the others cost ~nothing).
    between = (c != 255) & (c != saturated)
    offsets = [(dz, dy, dx) for dz in range(3) for dy in range(-2, 3) for dx in range(-2, 3)
               if (dz, dy, dx) > (0, 0, 0) and abs(dz) + abs(dy) + abs(dx) <= 3]
    values = c.astype(np.float64)
    values[c == 255] = -5.0
    columns = np.stack([shifted(values, *o)[between] for o in offsets], 1)
    target = values[between]
    rows = np.random.default_rng(0).choice(target.size, min(200000, target.size), replace=False)
    weights, *_ = np.linalg.lstsq(columns[rows], target[rows], rcond=None)
    residual = c[between] - np.round(columns @ weights).astype(np.int64)
    bits = entropy(residual)
    print(f"  least squares over {len(offsets)} causal neighbours, order 0, the 'between' voxels "
          f"alone: {bits:.3f} bits each -> {bits * between.sum() / 8 / 1024:.0f} KB")
    print(f"  planar on the 'between' voxels alone: {entropy(planar[between] % 256):.3f} bits each -> "
          f"{entropy(planar[between] % 256) * between.sum() / 8 / 1024:.0f} KB")


if __name__ == "__main__":
    main()
