# SPDX-License-Identifier: Apache-2.0
# The Python module against the command line: the same mesh and options give
# the same bytes and numbers. Run by ctest (python.pytest) with MESHSIMP_BINARY
# (the CLI) and MESHSIMP_SOURCE (the repository) set and the built module
# first on PYTHONPATH.
import json
import os
import subprocess
import sys
import threading

import numpy as np
import pytest

import meshsimp

SOURCE = os.environ.get("MESHSIMP_SOURCE", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("MESHSIMP_BINARY", "meshsimp")
BUNNY_RES4 = os.path.join(SOURCE, "tests", "data", "bun_zipper_res4.ply")  # 453 vertices
FANDISK = os.path.join(SOURCE, "tests", "data", "fandisk.off")

# An octahedron: 6 vertices, 8 faces, closed, outward.
OCTA_V = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=np.float64)
OCTA_F = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]],
                  dtype=np.int64)


def cli(*args):
    return subprocess.run([BINARY, *args], check=True, capture_output=True, text=True).stdout


def test_version_is_the_cli_version():
    assert cli("--version").strip() == "meshsimp " + meshsimp.__version__


def test_write_read_round_trip_keeps_the_arrays(tmp_path):
    for ext in ("ply", "obj", "off"):
        path = tmp_path / ("octa." + ext)
        meshsimp.write(path, OCTA_V, OCTA_F)
        V, F, repairs = meshsimp.read(path)
        assert V.dtype == np.float64 and V.shape == (6, 3)
        assert F.dtype == np.int64 and F.shape == (8, 3)
        np.testing.assert_array_equal(V, OCTA_V)
        np.testing.assert_array_equal(F, OCTA_F)
        assert all(count == 0 for count in repairs.values()), repairs


def test_trimesh_style_arrays_round_trip_through_simplify(tmp_path):
    # trimesh holds float64 vertices and int64 faces; Open3D float64 and int32;
    # float32 meshes are common too. The same surface gives the same result.
    V, F, _ = meshsimp.read(BUNNY_RES4)
    V2, F2, report = meshsimp.simplify(V, F, vertices=150)
    assert report["output"] == {"vertices": 150, "faces": len(F2)} and V2.shape == (150, 3)
    assert F2.min() >= 0 and F2.max() < 150
    V3, F3, _ = meshsimp.simplify(V, F.astype(np.int32), vertices=150)
    np.testing.assert_array_equal(V2, V3)
    np.testing.assert_array_equal(F2, F3)
    V32 = V.astype(np.float32)
    V4, F4, _ = meshsimp.simplify(V32, F, vertices=150)
    V5, F5, _ = meshsimp.simplify(V32.astype(np.float64), F, vertices=150)
    np.testing.assert_array_equal(V4, V5)
    np.testing.assert_array_equal(F4, F5)
    # Written and read back: the same arrays.
    meshsimp.write(tmp_path / "out.ply", V2, F2)
    V6, F6, _ = meshsimp.read(tmp_path / "out.ply")
    np.testing.assert_array_equal(V2, V6)
    np.testing.assert_array_equal(F2, F6)


def test_simplify_gives_the_cli_bytes_and_report(tmp_path):
    # OFF: the command carries the input's confidence and intensity into a
    # PLY; arrays hold positions and faces only.
    cli_out, cli_report = tmp_path / "cli.off", tmp_path / "cli.json"
    cli("simplify", BUNNY_RES4, str(cli_out), "--vertices", "120", "--measure", "--quiet", "--report", str(cli_report))
    V, F, _ = meshsimp.read(BUNNY_RES4)
    V2, F2, report = meshsimp.simplify(V, F, vertices=120, measure=True)
    meshsimp.write(tmp_path / "py.off", V2, F2)
    assert (tmp_path / "py.off").read_bytes() == cli_out.read_bytes()
    expected = json.loads(cli_report.read_text())
    for key in ("input", "output"):
        assert report[key] == {k: v for k, v in expected[key].items() if k != "path"}, key
    for key in ("collapses", "rejected_candidates", "estimated_rms", "stop_reason", "target_reached", "refused",
                "metric", "preset", "qem_until", "fit", "flip_rounds", "flips"):
        assert report[key] == expected[key], key
    for key in ("hausdorff", "rms", "mean", "max_rms", "bbox_diagonal", "quadratic_error"):
        assert report["distance"][key] == expected["distance"][key], key
    # simplify_file is the command itself, attributes included.
    file_report = meshsimp.simplify_file(BUNNY_RES4, tmp_path / "file.off", vertices=120)
    assert (tmp_path / "file.off").read_bytes() == cli_out.read_bytes()
    cli("simplify", BUNNY_RES4, str(tmp_path / "cli.ply"), "--vertices", "120", "--quiet")
    meshsimp.simplify_file(BUNNY_RES4, tmp_path / "file.ply", vertices=120)
    assert (tmp_path / "file.ply").read_bytes() == (tmp_path / "cli.ply").read_bytes()
    assert b"property float confidence" in (tmp_path / "file.ply").read_bytes()
    assert file_report["output"] == report["output"]


def test_preset_and_max_deviation_give_the_cli_bytes_and_report(tmp_path):
    # --preset fast (an option given overrides the preset's) and
    # --max-deviation: the command's bytes and report; each run differs.
    V, F, _ = meshsimp.read(BUNNY_RES4)
    runs = [(["--vertices", "120", "--preset", "fast"], dict(vertices=120, preset="fast")),
            (["--vertices", "120", "--preset", "fast", "--fit", "5"], dict(vertices=120, preset="fast", fit=5)),
            (["--max-deviation", "0.5%"], dict(max_deviation="0.5%"))]
    outputs = set()
    for args, kwargs in runs:
        cli_out, cli_report = tmp_path / "cli.off", tmp_path / "cli.json"
        cli("simplify", BUNNY_RES4, str(cli_out), *args, "--quiet", "--overwrite", "--report", str(cli_report))
        V2, F2, report = meshsimp.simplify(V, F, **kwargs)
        meshsimp.write(tmp_path / "py.off", V2, F2)
        assert (tmp_path / "py.off").read_bytes() == cli_out.read_bytes(), args
        expected = json.loads(cli_report.read_text())
        del expected["output"]["path"]
        for key in ("preset", "qem_until", "fit", "flip_rounds", "flips", "collapses", "stop_reason",
                    "target_reached", "output"):
            assert report[key] == expected[key], (args, key)
        outputs.add(cli_out.read_bytes())
    assert report["stop_reason"] == "max deviation"
    d = meshsimp.measure(V, F, V2, F2)
    assert 0 < d["hausdorff"] <= 0.005 * d["bbox_diagonal"]
    assert len(outputs) == len(runs)
    with pytest.raises(meshsimp.OptionError, match="preset"):
        meshsimp.simplify(V, F, vertices=120, preset="quick")


def test_measure_gives_the_cli_numbers(tmp_path):
    out = tmp_path / "fandisk_10.ply"
    cli("simplify", FANDISK, str(out), "--ratio", "0.1", "--quiet")
    expected = json.loads(cli("measure", FANDISK, str(out), "--json", "--quiet"))
    V1, F1, _ = meshsimp.read(FANDISK)
    V2, F2, _ = meshsimp.read(out)
    d = meshsimp.measure(V1, F1, V2, F2)
    for key in ("hausdorff", "rms", "mean", "max_rms", "bbox_diagonal", "quadratic_error"):
        assert d[key] == expected[key], key
    for side in ("forward", "backward"):
        for key in ("max", "mean", "rms"):
            assert d[side][key] == expected[side][key], (side, key)
    assert meshsimp.measure(V1, F1, V1, F1)["hausdorff"] < 1e-12 * d["bbox_diagonal"]


def test_errors_are_python_exceptions_with_the_cli_messages(tmp_path):
    missing = str(tmp_path / "missing.ply")
    with pytest.raises(meshsimp.InputError, match="missing.ply"):
        meshsimp.read(missing)
    with pytest.raises(ValueError):  # InputError is a ValueError
        meshsimp.read(missing)
    with pytest.raises(meshsimp.InputError, match="refers to vertex 6 but the mesh has only 6 vertices"):
        meshsimp.simplify(OCTA_V, np.array([[0, 1, 6]]), ratio=0.5)
    with pytest.raises(meshsimp.InputError, match="refers to vertex -1"):
        meshsimp.simplify(OCTA_V, np.array([[0, 1, -1]]), ratio=0.5)
    bad = OCTA_V.copy()
    bad[2, 1] = np.nan
    with pytest.raises(meshsimp.InputError, match="mesh arrays: vertex 2"):
        meshsimp.simplify(bad, OCTA_F, ratio=0.5)
    with pytest.raises(meshsimp.OptionError, match="metric"):
        meshsimp.simplify(OCTA_V, OCTA_F, ratio=0.5, metric="fast")
    with pytest.raises(meshsimp.OptionError, match="no stop condition"):
        meshsimp.simplify(OCTA_V, OCTA_F)
    with pytest.raises(meshsimp.OutputError, match="nowhere"):
        meshsimp.write(tmp_path / "nowhere" / "out.ply", OCTA_V, OCTA_F)
    with pytest.raises(OSError):  # OutputError is an OSError
        meshsimp.write(tmp_path / "out.xyz", OCTA_V, OCTA_F)
    with pytest.raises(ValueError, match=r"shape \(n, 3\), got \(6, 2\)"):
        meshsimp.simplify(OCTA_V[:, :2], OCTA_F, ratio=0.5)
    with pytest.raises(TypeError, match="integer"):
        meshsimp.simplify(OCTA_V, OCTA_F.astype(np.float64), ratio=0.5)


def coloured_grid(path, cells=24):
    """A wavy grid whose colour steps from dark to light across x = 0.5 (ASCII PLY, uchar RGB)."""
    n = cells + 1
    lines = ["ply", "format ascii 1.0", "element vertex %d" % (n * n)]
    lines += ["property double %s" % c for c in "xyz"] + ["property uchar %s" % c for c in ("red", "green", "blue")]
    lines += ["element face %d" % (2 * cells * cells), "property list uchar int vertex_indices", "end_header"]
    for j in range(n):
        for i in range(n):
            x, y = i / cells, j / cells
            c = 20 if x < 0.5 else 235
            lines.append("%r %r %r %d %d %d" % (x, y, 0.05 * np.sin(5 * x) * np.cos(4 * y), c, c, c))
    for j in range(cells):
        for i in range(cells):
            a = j * n + i
            lines += ["3 %d %d %d" % (a, a + 1, a + n + 1), "3 %d %d %d" % (a, a + n + 1, a + n)]
    path.write_text("\n".join(lines) + "\n")
    return str(path)


def test_attribute_weight_gives_the_cli_bytes(tmp_path):
    # attribute_weight is --attribute-weight, in core and out of core; what
    # the input lacks is refused before any work, with the command's message.
    grid = coloured_grid(tmp_path / "coloured.ply")
    cli("simplify", grid, str(tmp_path / "cli.ply"), "--vertices", "60", "--attribute-weight", "color=0.01", "-q")
    report = meshsimp.simplify_file(grid, tmp_path / "py.ply", vertices=60, attribute_weight="color=0.01")
    assert (tmp_path / "py.ply").read_bytes() == (tmp_path / "cli.ply").read_bytes()
    assert report["output"]["vertices"] == 60
    meshsimp.simplify_file(grid, tmp_path / "plain.ply", vertices=60)
    assert (tmp_path / "plain.ply").read_bytes() != (tmp_path / "py.ply").read_bytes()
    cli("simplify", grid, str(tmp_path / "cli_job.ply"), "--vertices", "60", "--attribute-weight", "color=0.01",
        "--job", str(tmp_path / "cli_job"), "--region-faces", "300", "-q")
    meshsimp.run_job(grid, tmp_path / "job", tmp_path / "job.ply", vertices=60, region_faces=300,
                     attribute_weight="color=0.01")
    assert (tmp_path / "job.ply").read_bytes() == (tmp_path / "cli_job.ply").read_bytes()
    with pytest.raises(meshsimp.OptionError, match="coloured.ply has no normals"):
        meshsimp.simplify_file(grid, tmp_path / "n.ply", vertices=60, attribute_weight="normal=1")
    with pytest.raises(meshsimp.OptionError, match="coloured.ply has no texture coordinates"):
        meshsimp.run_job(grid, tmp_path / "uv_job", tmp_path / "uv.ply", vertices=60, attribute_weight="uv=1")
    assert not (tmp_path / "uv_job").exists()
    with pytest.raises(meshsimp.OptionError, match="needs a finite number"):
        meshsimp.simplify_file(grid, tmp_path / "bad.ply", vertices=60, attribute_weight="color=x")


def test_progress_is_called_and_its_exception_stops_the_run():
    V, F, _ = meshsimp.read(BUNNY_RES4)
    seen = []
    meshsimp.simplify(V, F, vertices=150, progress=seen.append)
    assert seen == sorted(seen) and seen[-1] == 1.0 and len(seen) >= 2

    class Stop(Exception):
        pass

    def stop(fraction):
        if fraction > 0.3:
            raise Stop()

    with pytest.raises(Stop):
        meshsimp.simplify(V, F, vertices=150, progress=stop)


def test_the_gil_is_released_while_simplifying():
    # With a long switch interval a thread holding the GIL is never preempted,
    # so the main thread runs during the simplification only if the module
    # released it; the last progress call (after all the work) sees the flag.
    V, F, _ = meshsimp.read(os.path.join(SOURCE, "data", "bun_zipper.ply.gz"))
    main_ran, seen_at_end = [], []

    def progress(fraction):
        if fraction == 1.0:
            seen_at_end.append(bool(main_ran))

    worker = threading.Thread(
        target=lambda: meshsimp.simplify(V, F, ratio=0.2, metric="qem", fit=0, qem_until=0, progress=progress))
    interval = sys.getswitchinterval()
    sys.setswitchinterval(1000)
    try:
        worker.start()
        main_ran.append(True)
        worker.join()
    finally:
        sys.setswitchinterval(interval)
    assert seen_at_end and seen_at_end[-1]


def test_open3d_triangle_mesh_round_trip():
    o3d = pytest.importorskip("open3d", reason="python3-open3d is not installed")
    V, F, _ = meshsimp.read(BUNNY_RES4)
    mesh = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(V), o3d.utility.Vector3iVector(F.astype(np.int32)))
    V2, F2, _ = meshsimp.simplify(np.asarray(mesh.vertices), np.asarray(mesh.triangles), vertices=150)
    V3, F3, _ = meshsimp.simplify(V, F, vertices=150)
    np.testing.assert_array_equal(V2, V3)
    np.testing.assert_array_equal(F2, F3)
    out = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(V2), o3d.utility.Vector3iVector(F2.astype(np.int32)))
    # The input's non-manifold edges stay joined (twins, mesh/twin_vertices.h): no new ones.
    assert len(out.triangles) == len(F2)
    assert len(np.asarray(out.get_non_manifold_edges())) <= len(np.asarray(mesh.get_non_manifold_edges()))
