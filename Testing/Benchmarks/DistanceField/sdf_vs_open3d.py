"""The whole `shapesim sdf` process against Open3D's scene build + distance
query on the same grid points, in one run (issue 15).

    /usr/bin/python3 sdf_vs_open3d.py MESH --shapesim BIN [--old BIN]
                     [--resolutions 128,256] [--runs 3] [--work DIR]

Open3D gets the mesh already in memory (read once before the timed runs); its
time is RaycastingScene construction + add_triangles + compute_distance on
the grid points of the field `shapesim sdf` wrote. shapesim's time is the
whole process (start, read and validate, field, write), measured from here;
its own `--json` timings give the distance step alone. Runs alternate
(new, old, Open3D) per resolution, so all three see the same machine load.
Prints one table row per run: wall seconds, CPU seconds (user + sys, all
threads), the ratios and the largest |difference| of |field| from Open3D's
unsigned distance, in voxels. Needs python3-vtk9, numpy and python3-open3d.
"""
import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np
import open3d as o3d
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLImageDataReader


def children_cpu():
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run_shapesim(binary, mesh, resolution, out):
    cpu = children_cpu()
    start = time.perf_counter()
    result = subprocess.run([binary, "sdf", mesh, "-o", out, "--resolution", str(resolution),
                             "--json", "--quiet"], capture_output=True, text=True, check=True)
    wall = time.perf_counter() - start
    return wall, children_cpu() - cpu, json.loads(result.stdout)


def read_field(path):
    reader = vtkXMLImageDataReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    values = vtk_to_numpy(image.GetPointData().GetArray("SignedDistance"))
    return image.GetDimensions(), image.GetOrigin(), image.GetSpacing()[0], values


def grid_points(dims, origin, h):
    nx, ny, nz = dims
    z, y, x = np.meshgrid(origin[2] + h * np.arange(nz), origin[1] + h * np.arange(ny),
                          origin[0] + h * np.arange(nx), indexing="ij")
    return np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1).astype(np.float32)


def run_open3d(legacy_mesh, points):
    cpu = time.process_time()
    start = time.perf_counter()
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.t.geometry.TriangleMesh.from_legacy(legacy_mesh))
    distance = scene.compute_distance(o3d.core.Tensor(points)).numpy()
    wall = time.perf_counter() - start
    return wall, time.process_time() - cpu, distance


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("mesh")
    parser.add_argument("--shapesim", required=True)
    parser.add_argument("--old")
    parser.add_argument("--resolutions", default="128,256")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--work", default=None)
    args = parser.parse_args()
    work = args.work or tempfile.mkdtemp(prefix="sdf_vs_open3d_")
    legacy = o3d.io.read_triangle_mesh(args.mesh)
    print(f"# {args.mesh}: {len(legacy.triangles)} triangles; load {os.getloadavg()[0]:.1f}; "
          f"{time.strftime('%H:%M:%S UTC', time.gmtime())}")
    print("| N | grid | run | new wall (s) | new CPU | new distance (s) | old wall | old CPU "
          "| old distance | Open3D wall | Open3D CPU | Open3D / new wall | Open3D / old wall "
          "| max diff (voxel) | load |")
    print("|" + "---|" * 15)
    for resolution in (int(r) for r in args.resolutions.split(",")):
        for run in range(1, args.runs + 1):
            new_out = os.path.join(work, f"new{resolution}.vti")
            new_wall, new_cpu, new_json = run_shapesim(args.shapesim, args.mesh, resolution,
                                                       new_out)
            old = ("", "", "")
            old_wall = None
            if args.old:
                old_out = os.path.join(work, f"old{resolution}.vti")
                old_wall, old_cpu, old_json = run_shapesim(args.old, args.mesh, resolution,
                                                           old_out)
                old = (f"{old_wall:.3f}", f"{old_cpu:.2f}",
                       f"{old_json['timings']['distance']:.3f}")
            dims, origin, h, values = read_field(new_out)
            points = grid_points(dims, origin, h)
            o3d_wall, o3d_cpu, distance = run_open3d(legacy, points)
            diff = float(np.max(np.abs(np.abs(values.astype(np.float64)) - distance))) / h
            if args.old:
                old_values = read_field(old_out)[3]
                if not np.array_equal(old_values, values):
                    worst = float(np.max(np.abs(old_values.astype(np.float64) - values))) / h
                    print(f"# N = {resolution} run {run}: new field differs from old by up to "
                          f"{worst:.3g} voxel", file=sys.stderr)
            grid = "x".join(str(d) for d in dims)
            print(f"| {resolution} | {grid} | {run} | {new_wall:.3f} | {new_cpu:.2f} "
                  f"| {new_json['timings']['distance']:.3f} | {old[0]} | {old[1]} | {old[2]} "
                  f"| {o3d_wall:.3f} | {o3d_cpu:.2f} | **{o3d_wall / new_wall:.2f}x** "
                  f"| {'' if old_wall is None else f'{o3d_wall / old_wall:.2f}x'} "
                  f"| {diff:.2g} | {os.getloadavg()[0]:.1f} |", flush=True)


if __name__ == "__main__":
    main()
