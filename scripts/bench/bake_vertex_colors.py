#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
# bake_vertex_colors.py IN.obj OUT.ply: a vertex-coloured mesh from a textured
# OBJ: each position takes the diffuse texture (map_Kd of its first face's
# material) at its first corner's texture coordinate, nearest texel. Needs
# python3-open3d (image reading) and numpy. For docs/RESULTS.md's colour runs.
import os
import sys

import numpy as np
import open3d as o3d

src, dst = sys.argv[1], sys.argv[2]
base = os.path.dirname(src)
positions, uvs, faces = [], [], []
libraries, material, textures = [], None, {}
for line in open(src):
    w = line.split()
    if not w:
        continue
    if w[0] == "v":
        positions.append([float(x) for x in w[1:4]])
    elif w[0] == "vt":
        uvs.append([float(w[1]), float(w[2])])
    elif w[0] == "mtllib":
        libraries.append(line.split(None, 1)[1].strip())
    elif w[0] == "usemtl":
        material = w[1]
    elif w[0] == "f":
        corners = [c.split("/") for c in w[1:]]
        for k in range(1, len(corners) - 1):
            faces.append([(int(corners[i][0]) - 1, int(corners[i][1]) - 1, material) for i in (0, k, k + 1)])
maps, current = {}, None
for library in libraries:
    for line in open(os.path.join(base, library)):
        w = line.split()
        if w and w[0] == "newmtl":
            current = w[1]
        elif w and w[0] == "map_Kd":
            maps[current] = os.path.join(base, line.split(None, 1)[1].strip())
images = {m: np.asarray(o3d.io.read_image(p)) for m, p in maps.items()}
color = np.zeros((len(positions), 3), dtype=np.uint8)
done = np.zeros(len(positions), dtype=bool)
for face in faces:
    for v, t, m in face:
        if done[v] or m not in images:
            continue
        image = images[m]
        h, w = image.shape[:2]
        u, vv = uvs[t]
        x = min(w - 1, max(0, int((u % 1.0) * w)))
        y = min(h - 1, max(0, int((1 - (vv % 1.0)) * h)))
        color[v] = image[y, x, :3]
        done[v] = True
with open(dst, "w") as out:
    out.write("ply\nformat ascii 1.0\nelement vertex %d\n" % len(positions))
    out.write("property double x\nproperty double y\nproperty double z\n")
    out.write("property uchar red\nproperty uchar green\nproperty uchar blue\n")
    out.write("element face %d\nproperty list uchar int vertex_indices\nend_header\n" % len(faces))
    for p, c in zip(positions, color):
        out.write("%.17g %.17g %.17g %d %d %d\n" % (p[0], p[1], p[2], c[0], c[1], c[2]))
    for f in faces:
        out.write("3 %d %d %d\n" % (f[0][0], f[1][0], f[2][0]))
print("%s: %d vertices, %d faces, %d coloured" % (dst, len(positions), len(faces), done.sum()))
