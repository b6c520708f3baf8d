#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Side-by-side renders for docs/COMPARE.md (called by bench/compare.py).

    xvfb-run -a /usr/bin/python3 bench/render.py SPEC.json OUT_DIR

For each mesh of SPEC (written by compare.py's render step) one PNG,
OUT_DIR/render_<mesh>.png: top row the original and each tool's result,
flat-shaded grey (facets show what the tool kept), boundary edges red; bottom row the ORIGINAL
surface coloured by each original vertex's distance to that tool's result
(the `quality` that `meshsimp measure RESULT ORIGINAL --colored` writes), on
one colour scale per mesh so the tools can be compared. Rendering is VTK
(Debian python3-vtk9, OpenGL through Mesa under Xvfb); the panels are laid
out with matplotlib and the PNG is reduced to a 256-colour palette.
"""
import json
import os
import sys

import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import vtk  # noqa: E402
from vtk.util import numpy_support as ns  # noqa: E402

PLY_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2", "int16": "i2",
             "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
             "float": "f4", "float32": "f4", "double": "f8", "float64": "f8"}
PANEL = 260  # pixels per rendered panel


def read_ply(path):
    """(points Nx3, triangles Mx3, quality N or None) from an ASCII or binary PLY
    (triangles only; a polygon is fanned)."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.find(b"end_header")
    if not data.startswith(b"ply") or end < 0:
        raise ValueError("%s: not a PLY file" % path)
    body_start = data.index(b"\n", end) + 1
    fmt, elements = None, []
    for line in data[:end].decode("ascii", "replace").splitlines():
        w = line.split()
        if not w:
            continue
        if w[0] == "format":
            fmt = w[1]
        elif w[0] == "element":
            elements.append({"name": w[1], "count": int(w[2]), "props": []})
        elif w[0] == "property":
            if w[1] == "list":
                elements[-1]["props"].append((w[4], "list", PLY_TYPES[w[2]], PLY_TYPES[w[3]]))
            else:
                elements[-1]["props"].append((w[2], PLY_TYPES[w[1]]))
    pts, tris, quality = None, None, None
    if fmt == "ascii":
        tokens = data[body_start:].split()
        pos = 0
        for el in elements:
            if el["name"] == "vertex":
                n = len(el["props"])
                vals = np.array(tokens[pos:pos + n * el["count"]], dtype=float).reshape(-1, n)
                pos += n * el["count"]
                names = [pr[0] for pr in el["props"]]
                pts = vals[:, [names.index(c) for c in "xyz"]]
                if "quality" in names:
                    quality = vals[:, names.index("quality")]
            else:
                faces = []
                for _ in range(el["count"]):
                    poly = None
                    for pr in el["props"]:
                        if len(pr) == 4:
                            k = int(tokens[pos])
                            poly = [int(t) for t in tokens[pos + 1:pos + 1 + k]]
                            pos += 1 + k
                        else:
                            pos += 1
                    if el["name"] == "face" and poly:
                        faces += [[poly[0], poly[i], poly[i + 1]] for i in range(1, len(poly) - 1)]
                if el["name"] == "face":
                    tris = np.array(faces, dtype=np.int64).reshape(-1, 3)
        return pts, tris, quality
    e = "<" if fmt == "binary_little_endian" else ">"
    pos = body_start
    for el in elements:
        if all(len(pr) == 2 for pr in el["props"]):
            dt = np.dtype([(pr[0], e + pr[1]) for pr in el["props"]])
            arr = np.frombuffer(data, dtype=dt, count=el["count"], offset=pos)
            pos += dt.itemsize * el["count"]
            if el["name"] == "vertex":
                pts = np.stack([arr[c].astype(float) for c in "xyz"], axis=1)
                if "quality" in arr.dtype.names:
                    quality = arr["quality"].astype(float)
            continue
        # a face element: try the common fixed layout (count 3 + indices), else walk it
        props = el["props"]
        if len(props) == 1 and len(props[0]) == 4:
            dt = np.dtype([("n", e + props[0][2]), ("i", e + props[0][3], 3)])
            if pos + dt.itemsize * el["count"] <= len(data):
                arr = np.frombuffer(data, dtype=dt, count=el["count"], offset=pos)
                if np.all(arr["n"] == 3):
                    pos += dt.itemsize * el["count"]
                    if el["name"] == "face":
                        tris = arr["i"].astype(np.int64)
                    continue
        faces = []
        for _ in range(el["count"]):
            poly = None
            for pr in props:
                if len(pr) == 4:
                    ct, it = np.dtype(e + pr[2]), np.dtype(e + pr[3])
                    k = int(np.frombuffer(data, ct, 1, pos)[0])
                    poly = np.frombuffer(data, it, k, pos + ct.itemsize).tolist()
                    pos += ct.itemsize + k * it.itemsize
                else:
                    pos += np.dtype(pr[1]).itemsize
            if el["name"] == "face" and poly:
                faces += [[poly[0], poly[i], poly[i + 1]] for i in range(1, len(poly) - 1)]
        if el["name"] == "face":
            tris = np.array(faces, dtype=np.int64).reshape(-1, 3)
    return pts, tris, quality


def polydata(pts, tris, rgb=None):
    pd = vtk.vtkPolyData()
    p = vtk.vtkPoints()
    p.SetData(ns.numpy_to_vtk(np.ascontiguousarray(pts, dtype=np.float64), deep=True))
    pd.SetPoints(p)
    cells = vtk.vtkCellArray()
    offsets = np.arange(0, 3 * len(tris) + 1, 3, dtype=np.int64)
    cells.SetData(ns.numpy_to_vtkIdTypeArray(offsets, deep=True),
                  ns.numpy_to_vtkIdTypeArray(np.ascontiguousarray(tris.ravel(), dtype=np.int64), deep=True))
    pd.SetPolys(cells)
    if rgb is not None:
        c = ns.numpy_to_vtk(np.ascontiguousarray(rgb, dtype=np.uint8), deep=True)
        c.SetName("rgb")
        pd.GetPointData().SetScalars(c)
    return pd


_WIN = []


def window():
    """One off-screen window for all panels (one X/GL context)."""
    if not _WIN:
        win = vtk.vtkRenderWindow()
        win.SetOffScreenRendering(1)
        win.SetSize(PANEL, PANEL)
        win.SetMultiSamples(8)
        _WIN.append(win)
    return _WIN[0]


def boundary_lines(pts, tris):
    """Edges used by one triangle only, as a line polydata (drawn red, as in the thesis's figures)."""
    e = np.sort(np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
    uniq, count = np.unique(e, axis=0, return_counts=True)
    b = uniq[count == 1]
    if len(b) == 0:
        return None
    pd = vtk.vtkPolyData()
    p = vtk.vtkPoints()
    p.SetData(ns.numpy_to_vtk(np.ascontiguousarray(pts, dtype=np.float64), deep=True))
    pd.SetPoints(p)
    cells = vtk.vtkCellArray()
    cells.SetData(ns.numpy_to_vtkIdTypeArray(np.arange(0, 2 * len(b) + 1, 2, dtype=np.int64), deep=True),
                  ns.numpy_to_vtkIdTypeArray(np.ascontiguousarray(b.ravel(), dtype=np.int64), deep=True))
    pd.SetLines(cells)
    return pd


def render(pd, cam, flat, colored, lines=None):
    mapper = vtk.vtkPolyDataMapper()
    mapper.SetInputData(pd)
    if colored:
        mapper.SetColorModeToDirectScalars()
        mapper.ScalarVisibilityOn()
    else:
        mapper.ScalarVisibilityOff()
    actor = vtk.vtkActor()
    actor.SetMapper(mapper)
    prop = actor.GetProperty()
    if not colored:
        prop.SetColor(0.80, 0.80, 0.78)
    if flat:
        prop.SetInterpolationToFlat()
    else:
        prop.SetInterpolationToGouraud()
    prop.SetAmbient(0.12 if not colored else 0.3)
    prop.SetDiffuse(0.88 if not colored else 0.7)
    prop.SetSpecular(0.08)
    ren = vtk.vtkRenderer()
    ren.SetBackground(1, 1, 1)
    ren.AddActor(actor)
    if lines is not None:
        lm = vtk.vtkPolyDataMapper()
        lm.SetInputData(lines)
        la = vtk.vtkActor()
        la.SetMapper(lm)
        la.GetProperty().SetColor(0.85, 0.05, 0.05)
        la.GetProperty().SetLineWidth(2.0)
        la.GetProperty().LightingOff()
        ren.AddActor(la)
    ren.SetActiveCamera(cam)
    # one key light above-left of the camera and a weak fill: facets and creases show
    for pos, inten in (((-0.6, 0.8, 1.0), 0.9), ((0.7, -0.3, 1.0), 0.3)):
        light = vtk.vtkLight()
        light.SetLightTypeToCameraLight()
        light.SetPosition(*pos)
        light.SetFocalPoint(0, 0, 0)
        light.SetIntensity(inten)
        ren.AddLight(light)
    win = window()
    win.AddRenderer(ren)
    win.Render()
    grab = vtk.vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.ReadFrontBufferOff()
    grab.Update()
    img = grab.GetOutput()
    w, h, _ = img.GetDimensions()
    arr = ns.vtk_to_numpy(img.GetPointData().GetScalars()).reshape(h, w, -1)[::-1, :, :3]
    win.RemoveRenderer(ren)
    return arr.copy()


def camera(pts, azim, elev, up):
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    center = (lo + hi) / 2
    radius = np.linalg.norm(hi - lo) / 2
    upv = {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1)}[up]
    # azimuth around the up axis from +z (y up) / +x (z up), then elevation towards up
    a, e = np.radians(azim), np.radians(elev)
    if up == "y":
        d = np.array([np.sin(a) * np.cos(e), np.sin(e), np.cos(a) * np.cos(e)])
    else:
        d = np.array([np.cos(a) * np.cos(e), np.sin(a) * np.cos(e), np.sin(e)])
    cam = vtk.vtkCamera()
    cam.SetViewAngle(25)
    dist = radius / np.sin(np.radians(25) / 2) * 0.75  # the bounding sphere is loose: fill the panel
    cam.SetFocalPoint(*center)
    cam.SetPosition(*(center + d * dist))
    cam.SetViewUp(*upv)
    cam.SetClippingRange(dist * 0.05, dist * 3)
    return cam


def main():
    spec_path, out_dir = sys.argv[1], sys.argv[2]
    with open(spec_path) as f:
        spec = json.load(f)
    os.makedirs(out_dir, exist_ok=True)
    cmap = plt.get_cmap("YlOrRd")
    for item in spec:
        opts, otris, _ = read_ply(item["original_ply"])
        cam = camera(opts, item["azim"], item["elev"], item["up"])
        tools = item["tools"]
        dists = []
        for t in tools:
            _, _, q = read_ply(t["colored"])
            dists.append(q)
        # one colour scale for the mesh: the largest of the tools' 99th percentiles
        scale = max(float(np.percentile(q, 99)) for q in dists)
        diag = item["bbox_diagonal"]
        ncol = 1 + len(tools)
        fig, axes = plt.subplots(2, ncol, figsize=(ncol * 1.45, 3.25), dpi=100)
        for ax in axes.ravel():
            ax.axis("off")
        axes[0, 0].imshow(render(polydata(opts, otris), cam, True, False, boundary_lines(opts, otris)))
        axes[0, 0].set_title("original\n%d V" % len(opts), fontsize=6.5)
        for i, t in enumerate(tools):
            pts, tris, _ = read_ply(t["result"])
            used = np.unique(tris)
            axes[0, i + 1].imshow(render(polydata(pts, tris), cam, True, False, boundary_lines(pts, tris)))
            axes[0, i + 1].set_title("%s\n%d V" % (t["tool"].replace("meshsimp-", "ours "), len(used)),
                                     fontsize=6.5)
            rgb = (np.array(cmap(np.clip(dists[i] / scale, 0, 1)))[:, :3] * 255).astype(np.uint8)
            axes[1, i + 1].imshow(render(polydata(opts, otris, rgb), cam, False, True))
            axes[1, i + 1].set_title("RMS %.3f%%  H %.2f%%" % (100 * t["rms"] / diag, 100 * t["hausdorff"] / diag),
                                     fontsize=5.5)
        # colour bar in the empty bottom-left cell
        cax = axes[1, 0].inset_axes([0.42, 0.08, 0.14, 0.84])
        sm = matplotlib.cm.ScalarMappable(cmap=cmap, norm=matplotlib.colors.Normalize(0, 100 * scale / diag))
        cb = fig.colorbar(sm, cax=cax)
        cb.ax.tick_params(labelsize=5)
        cb.set_label("distance of the original\nto the result, % bbox diag", fontsize=5)
        fig.subplots_adjust(left=0.005, right=0.995, top=0.9, bottom=0.01, wspace=0.02, hspace=0.2)
        out = os.path.join(out_dir, "render_%s.png" % item["mesh"])
        tmp = out + ".tmp.png"
        fig.savefig(tmp, dpi=140)
        plt.close(fig)
        from PIL import Image
        Image.open(tmp).convert("RGB").quantize(colors=256, method=Image.Quantize.MEDIANCUT).save(
            out + ".tmp2.png", optimize=True)
        os.remove(tmp)
        os.replace(out + ".tmp2.png", out)
        print("render: %s (scale 0..%.4g = %.3f%% of the bbox diagonal)" % (out, scale, 100 * scale / diag),
              file=sys.stderr)
        item["scale"] = scale
    # merged: a run that renders only some meshes keeps the others' entries
    sp = os.path.join(out_dir, "render_scales.json")
    scales = {}
    if os.path.exists(sp):
        with open(sp) as f:
            scales = json.load(f)
    scales.update({it["mesh"]: {"scale": it.get("scale"), "pct": it["pct"], "elev": it["elev"],
                                "bbox_diagonal": it["bbox_diagonal"]} for it in spec if "scale" in it})
    with open(sp + ".tmp", "w") as f:
        json.dump(scales, f, indent=1)
    os.replace(sp + ".tmp", sp)
    return 0


if __name__ == "__main__":
    sys.exit(main())
