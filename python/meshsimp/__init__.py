# SPDX-License-Identifier: Apache-2.0
"""meshsimp: accurate triangle-mesh simplification and two-sided distance.

Meshes are numpy arrays as trimesh and Open3D hold them: V positions (n, 3)
float64 or float32, F triangles (m, 3) int32 or int64. Results come back as
float64 / int64 arrays. The options and the report are those of
``meshsimp simplify`` (README, docs/api.md); the work runs without the GIL.

    V, F, _ = meshsimp.read("data/bun_zipper.ply.gz")
    V2, F2, report = meshsimp.simplify(V, F, ratio=0.02, metric="smqe")
    meshsimp.write("bunny_2pct.ply", V2, F2)
    d = meshsimp.measure(V, F, V2, F2)   # d["hausdorff"], d["rms"]

Errors raise InputError / OptionError (ValueError) and OutputError (OSError)
with the command's messages.
"""
from ._meshsimp import InputError, OptionError, OutputError, __version__
from . import _meshsimp

__all__ = ["read", "write", "simplify", "simplify_file", "measure", "run_job",
           "InputError", "OptionError", "OutputError", "__version__"]


def read(path):
    """Reads .ply .obj .off .stl (also .gz) with the command's checks and
    repairs; returns (V, F, repairs) where repairs counts what was fixed."""
    return _meshsimp.read(str(path))


def write(path, V, F):
    """Writes V, F by extension (binary PLY/STL), atomically."""
    _meshsimp.write(str(path), V, F)


def simplify(V, F, *, ratio=None, vertices=None, faces=None, max_error=None, max_deviation=None,
             metric="smqe", preset="accurate", fit=None, qem_until=None, flip_rounds=None,
             optimize_placement=0, min_subdivision=1, max_subdivision=4, threads=0, measure=False,
             progress=None):
    """Simplifies in core as ``meshsimp simplify IN OUT``; returns (V2, F2, report).

    Stop conditions (at least one): ratio of the input vertex count,
    vertices, faces, max_error (model units, or "0.1%" of the bounding-box
    diagonal), max_deviation (``--max-deviation``: a proved two-sided bound,
    same syntax). preset "accurate" (qem_until 3, fit 8, flip_rounds 3) or
    "fast" (``--preset fast``: 1.3, 3, 1); fit, qem_until and flip_rounds
    given override the preset's. measure=True adds report["distance"] as
    ``--measure``. progress(fraction) is called now and then with the GIL
    held; an exception raised in it stops the run and is raised here.
    """
    return _meshsimp.simplify(V, F, progress, _options(locals()))


def simplify_file(input, output, *, ratio=None, vertices=None, faces=None, max_error=None,
                  max_deviation=None, metric="smqe", preset="accurate", fit=None, qem_until=None,
                  flip_rounds=None, optimize_placement=0, min_subdivision=1, max_subdivision=4,
                  threads=0, measure=False, attribute_weight=None, progress=None):
    """``meshsimp simplify input output`` (in core); returns the report.

    The file's colours, normals, texture coordinates and other vertex values
    are carried as by the command. attribute_weight="color=W,uv=W,normal=W"
    (any subset) is ``--attribute-weight``: the attribute-aware cost.
    """
    return _meshsimp.simplify_file(str(input), str(output), progress, _options(locals()))


def measure(V1, F1, V2, F2, *, samples=0, seed=1):
    """``meshsimp measure A B`` on arrays: the two-sided distance as a dict
    (hausdorff, rms, mean, max_rms, bbox_diagonal, quadratic_error, forward
    and backward max/mean/rms)."""
    return _meshsimp.measure(V1, F1, V2, F2, samples, seed)


def run_job(input, job_dir, output, *, ratio=None, vertices=None, faces=None, max_error=None,
            metric="smqe", optimize_placement=0, min_subdivision=1, max_subdivision=4,
            threads=0, region_faces=125000, attribute_weight=None, progress=None):
    """``meshsimp simplify input output --job job_dir``: out of core, resumable.
    attribute_weight as in simplify_file, weighed in the regions."""
    options = _options(locals())
    del options["region_faces"]
    return _meshsimp.run_job(str(input), str(job_dir), str(output), region_faces, progress, options)


def _options(arguments):
    return {k: v for k, v in arguments.items()
            if k not in ("V", "F", "input", "output", "job_dir", "progress")}
