#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Side-by-side render of textured OBJs with their materials and textures
(docs/img/doorman_10pct.png).

    xvfb-run -a /usr/bin/python3 bench/render_textured.py OUT.png A.obj B.obj [...] [--labels "a,b,..."]
        [--closeup Y]

Each OBJ is loaded by VTK's OBJ importer with its .mtl and texture images
(looked up beside the OBJ), lit the same way and seen by the same camera
(front view of the first mesh's bounding box, y up), rendered off screen,
and the panels are joined left to right with their label and face count
(matplotlib). --closeup Y adds a second row: the same meshes from the front
at a sixth of the distance, aimed at height Y (doorman's head: 5.6).
Needs python3-vtk9 and python3-matplotlib.
"""
import os
import sys

import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import vtk  # noqa: E402
from vtk.util import numpy_support as ns  # noqa: E402

W, H = 480, 720


def mtl_of(obj):
    for line in open(obj):
        if line.startswith("mtllib"):
            return os.path.join(os.path.dirname(obj), line.split(None, 1)[1].strip())
    return ""


def render(obj, camera_from):
    window = vtk.vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.SetSize(W, H)
    renderer = vtk.vtkRenderer()
    renderer.SetBackground(1, 1, 1)
    window.AddRenderer(renderer)
    importer = vtk.vtkOBJImporter()
    importer.SetFileName(obj)
    importer.SetFileNameMTL(mtl_of(obj))
    importer.SetTexturePath(os.path.dirname(obj) or ".")
    importer.SetRenderWindow(window)
    importer.Update()
    faces = 0
    actors = renderer.GetActors()
    actors.InitTraversal()
    for _ in range(actors.GetNumberOfItems()):
        a = actors.GetNextActor()
        a.GetProperty().SetAmbient(0.25)
        a.GetProperty().SetDiffuse(0.8)
        a.GetProperty().SetSpecular(0.0)
        faces += a.GetMapper().GetInput().GetNumberOfPolys()
    camera_from(renderer)
    window.Render()
    grab = vtk.vtkWindowToImageFilter()
    grab.SetInput(window)
    grab.Update()
    image = grab.GetOutput()
    w, h, _ = image.GetDimensions()
    pixels = ns.vtk_to_numpy(image.GetPointData().GetScalars()).reshape(h, w, -1)[::-1, :, :3]
    return pixels, faces, renderer.ComputeVisiblePropBounds()


def main():
    args = sys.argv[1:]
    labels, closeup = None, None
    if "--closeup" in args:
        i = args.index("--closeup")
        closeup = float(args[i + 1])
        del args[i:i + 2]
    if "--labels" in args:
        i = args.index("--labels")
        labels = args[i + 1].split(",")
        del args[i:i + 2]
    if len(args) < 2:
        sys.exit(__doc__)
    out, objs = args[0], args[1:]
    bounds = []

    def front(renderer):
        if not bounds:
            renderer.ResetCamera()
            bounds.append(renderer.ComputeVisiblePropBounds())
        b = bounds[0]
        c = [(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2]
        height = b[3] - b[2]
        cam = renderer.GetActiveCamera()
        cam.SetFocalPoint(*c)
        cam.SetPosition(c[0], c[1], c[2] + 2.2 * height)
        cam.SetViewUp(0, 1, 0)
        cam.SetViewAngle(30)
        renderer.ResetCameraClippingRange()

    def near(renderer):
        b = bounds[0]
        c = [(b[0] + b[1]) / 2, closeup, (b[4] + b[5]) / 2]
        cam = renderer.GetActiveCamera()
        cam.SetFocalPoint(*c)
        cam.SetPosition(c[0], c[1], c[2] + 2.2 * (b[3] - b[2]) / 6)
        cam.SetViewUp(0, 1, 0)
        cam.SetViewAngle(30)
        renderer.ResetCameraClippingRange()

    panels = [render(o, front) for o in objs]
    rows = [panels] + ([[render(o, near) for o in objs]] if closeup is not None else [])
    fig, axes = plt.subplots(len(rows), len(panels), figsize=(len(panels) * W / 100, len(rows) * H / 100 + 0.5),
                             dpi=100, squeeze=False)
    for row, line in enumerate(rows):
        for k, (pixels, faces, _) in enumerate(line):
            ax = axes[row][k]
            ax.imshow(pixels[H // 6:H - H // 6] if row > 0 else pixels)
            ax.set_axis_off()
            if row == 0:
                name = labels[k] if labels and k < len(labels) else os.path.basename(objs[k])
                ax.set_title("%s: %d faces" % (name, faces), fontsize=12)
    fig.tight_layout()
    fig.savefig(out)
    print("wrote %s" % out)


if __name__ == "__main__":
    main()
