#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Bakes a textured OBJ's diffuse textures (map_Kd, or Kd without a map) to
vertex colours: a vertex-coloured PLY made from real data for the colour
comparison (docs/RESULTS.md, "Colour"). Every face corner samples its
material's texture at its texture coordinate (bilinear, wrapping); a position
takes the mean of its corners' colours, so coincident `v` rows are welded
into one vertex with one colour, as a scan's vertex colours are (a per-wedge
bake would leave differently coloured copies at every seam).

usage: bench/bake_colors.py IN.obj OUT.ply [--no-colors]
       bench/bake_colors.py IN.obj OUT.obj
  --no-colors  the same PLY without the colour properties (the geometry-only run)
  OUT.obj      IN.obj as it is (texture coordinates, materials, mtllib) with each
               `v` row's welded position's colour appended (`v x y z r g b`, 0..1):
               a textured mesh that carries vertex colours too
Needs numpy and matplotlib (python3-matplotlib) for the PNG textures.
"""
import os
import struct
import sys

import numpy as np


def load_texture(path):
    import matplotlib.image as mpimg
    img = mpimg.imread(path)
    if img.dtype != np.float32 and img.dtype != np.float64:
        img = img.astype(np.float64) / 255.0
    if img.ndim == 2:
        img = np.stack([img] * 3, axis=-1)
    return np.asarray(img[:, :, :3], dtype=np.float64)


def sample(img, u, v):
    h, w = img.shape[:2]
    x = (u % 1.0) * (w - 1)
    y = (1.0 - (v % 1.0)) * (h - 1)  # OBJ v = 0 is the image's bottom row
    x0, y0 = int(np.floor(x)), int(np.floor(y))
    x1, y1 = min(x0 + 1, w - 1), min(y0 + 1, h - 1)
    fx, fy = x - x0, y - y0
    top = img[y0, x0] * (1 - fx) + img[y0, x1] * fx
    bottom = img[y1, x0] * (1 - fx) + img[y1, x1] * fx
    return top * (1 - fy) + bottom * fy


def read_mtl(path):
    materials, name = {}, None
    for line in open(path):
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "newmtl":
            name = parts[1]
            materials[name] = {"Kd": (0.64, 0.64, 0.64), "map": None}
        elif name and parts[0] == "Kd":
            materials[name]["Kd"] = tuple(float(x) for x in parts[1:4])
        elif name and parts[0] == "map_Kd":
            materials[name]["map"] = os.path.join(os.path.dirname(path), parts[-1])
    return materials


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    colors = "--no-colors" not in sys.argv
    if len(args) != 2:
        sys.exit(__doc__)
    src, dst = args
    here = os.path.dirname(src)
    positions, texcoords, faces = [], [], []  # faces: (material, [(v, vt)])
    materials, current = {}, None
    for line in open(src):
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v":
            positions.append(tuple(float(x) for x in parts[1:4]))
        elif parts[0] == "vt":
            texcoords.append((float(parts[1]), float(parts[2])))
        elif parts[0] == "mtllib":
            materials.update(read_mtl(os.path.join(here, parts[1])))
        elif parts[0] == "usemtl":
            current = parts[1]
        elif parts[0] == "f":
            corners = []
            for c in parts[1:]:
                f = c.split("/")
                v = int(f[0])
                t = int(f[1]) if len(f) > 1 and f[1] else 0
                corners.append((v - 1 if v > 0 else len(positions) + v,
                                (t - 1 if t > 0 else len(texcoords) + t) if t else -1))
            faces.append((current, corners))
    textures = {}
    # Weld coincident rows: one vertex per distinct position, in order of first use.
    index, welded = {}, []
    for p in positions:
        if p not in index:
            index[p] = len(welded)
            welded.append(p)
    sums = np.zeros((len(welded), 3))
    counts = np.zeros(len(welded))
    triangles = []
    for material, corners in faces:
        m = materials.get(material, {"Kd": (0.64, 0.64, 0.64), "map": None})
        if m["map"] and m["map"] not in textures:
            textures[m["map"]] = load_texture(m["map"])
        ids = [index[positions[v]] for v, _ in corners]
        for k in range(1, len(ids) - 1):
            t = (ids[0], ids[k], ids[k + 1])
            if len(set(t)) == 3:
                triangles.append(t)
        for (v, t), w in zip(corners, ids):
            c = sample(textures[m["map"]], *texcoords[t]) if m["map"] and t >= 0 else np.array(m["Kd"])
            sums[w] += c
            counts[w] += 1
    rgb = np.clip(np.rint(255 * sums / np.maximum(counts, 1)[:, None]), 0, 255).astype(np.uint8)
    if dst.endswith(".obj"):
        row = 0
        with open(dst, "w") as out:
            for line in open(src):
                parts = line.split()
                if parts and parts[0] == "v":
                    c = rgb[index[positions[row]]] / 255.0
                    line = "v %s %s %s %.6g %.6g %.6g\n" % (parts[1], parts[2], parts[3], c[0], c[1], c[2])
                    row += 1
                out.write(line)
        print("%s: %d v rows coloured (%d positions), %d textures" % (dst, row, len(welded), len(textures)))
        return
    with open(dst, "wb") as out:
        header = ["ply", "format binary_little_endian 1.0", "comment baked by bench/bake_colors.py from " +
                  os.path.basename(src), "element vertex %d" % len(welded),
                  "property double x", "property double y", "property double z"]
        if colors:
            header += ["property uchar red", "property uchar green", "property uchar blue"]
        header += ["element face %d" % len(triangles), "property list uchar int vertex_indices", "end_header"]
        out.write(("\n".join(header) + "\n").encode())
        for p, c in zip(welded, rgb):
            out.write(struct.pack("<3d", *p))
            if colors:
                out.write(struct.pack("<3B", *c))
        for t in triangles:
            out.write(struct.pack("<B3i", 3, *t))
    print("%s: %d vertices (%d v rows), %d triangles, %d textures" %
          (dst, len(welded), len(positions), len(triangles), len(textures)))


if __name__ == "__main__":
    main()
