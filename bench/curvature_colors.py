#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""A scan coloured by its curvature, for the colour comparison (docs/RESULTS.md,
"Colour"): every vertex's mean curvature |H| (the cotangent Laplacian of the
positions over the vertex's mixed area, Meyer et al. 2003 without the obtuse
case) mapped through matplotlib's viridis, clipped at the 2nd and 98th
percentiles. A scan's curvature varies from vertex to vertex like its albedo
does (noise, ridges), so it is a detailed colour field from real data.

usage: bench/curvature_colors.py IN OUT.ply [--no-colors]
IN is read with Open3D (PLY, OBJ, OFF); OUT is a binary PLY (double x y z,
uchar RGB), vertices and faces as read. --no-colors: the same without colours.
"""
import struct
import sys

import numpy as np


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    if len(args) != 2:
        sys.exit(__doc__)
    import open3d as o3d
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib import cm
    mesh = o3d.io.read_triangle_mesh(args[0])
    mesh.remove_unreferenced_vertices()
    p = np.asarray(mesh.vertices, dtype=np.float64)
    t = np.asarray(mesh.triangles, dtype=np.int64)
    n = len(p)
    lap = np.zeros((n, 3))
    area = np.zeros(n)
    for k in range(3):
        i, j, l = t[:, k], t[:, (k + 1) % 3], t[:, (k + 2) % 3]
        # the angle at l faces edge i-j: its cotangent weighs that edge
        a, b = p[i] - p[l], p[j] - p[l]
        cross = np.linalg.norm(np.cross(a, b), axis=1)
        cot = np.einsum("ij,ij->i", a, b) / np.maximum(cross, 1e-300)
        d = p[j] - p[i]
        np.add.at(lap, i, cot[:, None] * d)
        np.add.at(lap, j, -cot[:, None] * d)
        np.add.at(area, l, cross / 6)  # a third of the face's area to each corner
    h = 0.5 * np.linalg.norm(lap, axis=1) / np.maximum(2 * area, 1e-300)
    lo, hi = np.percentile(h, 2), np.percentile(h, 98)
    rgb = (255 * cm.viridis(np.clip((h - lo) / max(hi - lo, 1e-300), 0, 1))[:, :3]).round().astype(np.uint8)
    colors = "--no-colors" not in sys.argv
    with open(args[1], "wb") as out:
        header = ["ply", "format binary_little_endian 1.0", "comment mean curvature colours, bench/curvature_colors.py",
                  "element vertex %d" % n, "property double x", "property double y", "property double z"]
        if colors:
            header += ["property uchar red", "property uchar green", "property uchar blue"]
        header += ["element face %d" % len(t), "property list uchar int vertex_indices", "end_header"]
        out.write(("\n".join(header) + "\n").encode())
        for v in range(n):
            out.write(struct.pack("<3d", *p[v]))
            if colors:
                out.write(struct.pack("<3B", *rgb[v]))
        for f in t:
            out.write(struct.pack("<B3i", 3, *f))
    print("%s: %d vertices, %d triangles, |H| %.3g..%.3g (2nd..98th percentile)" % (args[1], n, len(t), lo, hi))


if __name__ == "__main__":
    main()
