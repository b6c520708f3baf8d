#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Colour error of meshsimp against MeshLab QECD, Open3D and meshoptimizer at
equal vertex count (docs/RESULTS.md, "Colour").

usage: bench/color_compare.py COLOURED.ply GEOMETRY_ONLY.ply OUTDIR [--ratios 0.1,0.02]

COLOURED.ply: a vertex-coloured mesh (bench/bake_colors.py makes one from a
textured OBJ); GEOMETRY_ONLY.ply: the same mesh without colours (our
geometry-only run). Per ratio R:
  ours      meshsimp simplify COLOURED OUT --ratio R (default options): V vertices
  geometry  meshsimp simplify GEOMETRY_ONLY OUT --ratio R
  meshlab   meshlabserver (xvfb-run -a) "Quadric Edge Collapse Decimation" with
            bench/meshlab/qec.mlx, saving vertex colours (-m vc); the face target
            corrected until the vertex count is within 0.5% of V (at most 4 runs)
  open3d    simplify_quadric_decimation (colours averaged), same face-target search
  meshopt   the peer driver (bench/peers, meshopt_simplify) to V vertices; its
            vertices are a subset of the input's, each takes the colour of the input
            vertex at its position (nearest, exact up to float rounding)
Every output is measured by `meshsimp measure COLOURED OUT --attributes --json`:
colour RMS (two-sided, 0..255 RGB distance), geometric two-sided RMS and
Hausdorff (% of the diagonal). Prints a markdown table; OUTDIR/results.json.
Environment: MESHSIMP (default build/meshsimp), PEER_MESHOPT (default
/work/exp/peers-build/peer_meshopt or bench/out/peers-build/peer_meshopt).
"""
import json
import os
import re
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
MESHSIMP = os.environ.get("MESHSIMP", os.path.join(HERE, "..", "build", "meshsimp"))


def peer_meshopt():
    for p in (os.environ.get("PEER_MESHOPT", ""), "/work/exp/peers-build/peer_meshopt",
              os.path.join(HERE, "out", "peers-build", "peer_meshopt")):
        if p and os.access(p, os.X_OK):
            return p
    sys.exit("peer_meshopt not found: run bench/peers/build.sh or set PEER_MESHOPT")


def run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        sys.exit("failed (%d): %s\n%s" % (r.returncode, " ".join(cmd), r.stderr[-2000:]))
    return r


def ply_vertices(path):
    with open(path, "rb") as f:
        head = f.read(4096).decode("latin-1")
    return int(re.search(r"element vertex (\d+)", head).group(1))


def measure(a, b, colours=True):
    j = json.loads(run([MESHSIMP, "measure", a, b, "--json"] + (["--attributes"] if colours else [])).stdout)
    d = j["bbox_diagonal"]
    return {"color_rms": j["color"]["rms"] if colours else None, "color_max": j["color"]["max"] if colours else None,
            "rms_pct": 100 * j["rms"] / d, "hausdorff_pct": 100 * j["hausdorff"] / d}


def search_faces(target_v, simplify, faces0):
    """Runs simplify(faces) -> vertices, correcting the face target by
    2 (target - V) until V is within 0.5% of the target (at most 4 runs);
    keeps the closest run."""
    faces, best = faces0, None
    for _ in range(4):
        v = simplify(faces)
        if best is None or abs(v - target_v) < abs(best[1] - target_v):
            best = (faces, v)
        if abs(v - target_v) <= 0.005 * target_v:
            break
        faces = max(4, faces + 2 * (target_v - v))
    if best[0] != faces:
        simplify(best[0])  # leave the kept run's file in place
    return best


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    ratios = [0.1, 0.02]
    if "--ratios" in sys.argv:
        ratios = [float(x) for x in sys.argv[sys.argv.index("--ratios") + 1].split(",")]
        args = [a for a in args if a != sys.argv[sys.argv.index("--ratios") + 1]]
    if len(args) != 3:
        sys.exit(__doc__)
    coloured, geometry, outdir = args
    os.makedirs(outdir, exist_ok=True)
    import open3d as o3d
    from scipy.spatial import cKDTree
    src = o3d.io.read_triangle_mesh(coloured)
    src_points = np.asarray(src.vertices)
    src_colors = np.asarray(src.vertex_colors)
    tree = cKDTree(src_points)
    mlx = open(os.path.join(HERE, "meshlab", "qec.mlx")).read()
    results = []
    for ratio in ratios:
        tag = ("%g" % ratio).replace(".", "p")
        rows = {}
        ours = os.path.join(outdir, "ours_%s.ply" % tag)
        t = time.process_time()
        run([MESHSIMP, "simplify", coloured, ours, "--ratio", str(ratio), "--overwrite", "-q"])
        target = ply_vertices(ours)
        rows["meshsimp (colours)"] = ours
        geo = os.path.join(outdir, "geometry_%s.ply" % tag)
        run([MESHSIMP, "simplify", geometry, geo, "--ratio", str(ratio), "--overwrite", "-q"])

        ml = os.path.join(outdir, "meshlab_%s.ply" % tag)
        script = os.path.join(outdir, "qec.mlx")

        def meshlab(faces):
            open(script, "w").write(mlx.replace("@TARGET_FACES@", str(int(faces))))
            run(["xvfb-run", "-a", "meshlabserver", "-i", coloured, "-o", ml, "-m", "vc", "-s", script])
            return ply_vertices(ml)
        search_faces(target, meshlab, 2 * target)
        rows["MeshLab QECD"] = ml

        o3 = os.path.join(outdir, "open3d_%s.ply" % tag)

        def open3d(faces):
            m = src.simplify_quadric_decimation(target_number_of_triangles=int(faces))
            m.remove_unreferenced_vertices()
            o3d.io.write_triangle_mesh(o3, m, write_ascii=False)
            return len(m.vertices)
        search_faces(target, open3d, 2 * target)
        rows["Open3D simplify_quadric_decimation"] = o3

        mo = os.path.join(outdir, "meshopt_%s.ply" % tag)
        mo_geom = os.path.join(outdir, "meshopt_%s_geometry.ply" % tag)
        run([peer_meshopt(), coloured, mo_geom, str(target)])
        m = o3d.io.read_triangle_mesh(mo_geom)
        _, nearest = tree.query(np.asarray(m.vertices))
        m.vertex_colors = o3d.utility.Vector3dVector(src_colors[nearest])
        o3d.io.write_triangle_mesh(mo, m, write_ascii=False)
        rows["meshoptimizer (vertex subset)"] = mo

        for name, path in rows.items():
            r = measure(coloured, path)
            r.update({"ratio": ratio, "method": name, "vertices": ply_vertices(path), "file": path})
            results.append(r)
        g = measure(coloured, geo, colours=False)
        g.update({"ratio": ratio, "method": "meshsimp geometry only", "vertices": ply_vertices(geo), "file": geo})
        results.append(g)
    json.dump(results, open(os.path.join(outdir, "results.json"), "w"), indent=1)
    print("| ratio | method | vertices | colour RMS | colour max | two-sided RMS | Hausdorff |")
    print("| ---: | --- | ---: | ---: | ---: | ---: | ---: |")
    for r in results:
        c = "" if r["color_rms"] is None else "%.2f" % r["color_rms"]
        cm = "" if r["color_max"] is None else "%.1f" % r["color_max"]
        print("| %g | %s | %d | %s | %s | %.4f%% | %.3f%% |" %
              (r["ratio"], r["method"], r["vertices"], c, cm, r["rms_pct"], r["hausdorff_pct"]))


if __name__ == "__main__":
    main()
