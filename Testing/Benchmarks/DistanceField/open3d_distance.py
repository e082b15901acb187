"""Unsigned distance from the points of a VTK image grid to a mesh with
Open3D's RaycastingScene.compute_distance (the benchmark's reference).

    open3d_distance.py MESH NX NY NZ OX OY OZ H OUT.raw

Writes float32 distances in VTK point order (x fastest) to OUT.raw and the
seconds spent in compute_distance on stdout. The signed variant is not used:
it returns wrong signs on Debian's build."""
import sys
import time

import numpy as np
import open3d as o3d


def main():
    mesh_path = sys.argv[1]
    nx, ny, nz = (int(v) for v in sys.argv[2:5])
    ox, oy, oz, h = (float(v) for v in sys.argv[5:9])
    out = sys.argv[9]
    mesh = o3d.io.read_triangle_mesh(mesh_path)
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.t.geometry.TriangleMesh.from_legacy(mesh))
    z, y, x = np.meshgrid(oz + h * np.arange(nz), oy + h * np.arange(ny),
                          ox + h * np.arange(nx), indexing="ij")
    points = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1).astype(np.float32)
    start = time.perf_counter()
    distance = scene.compute_distance(o3d.core.Tensor(points)).numpy()
    seconds = time.perf_counter() - start
    distance.astype(np.float32).tofile(out)
    print(f"{seconds:.6f}")


if __name__ == "__main__":
    main()
