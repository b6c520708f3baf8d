# SPDX-License-Identifier: Apache-2.0
"""PEP 517 backend for `pip install --no-build-isolation .` (docs/api.md).

Configures the repository's CMake build for the interpreter running pip
(-DPython_EXECUTABLE=sys.executable), builds only the module's target and
zips the package build/python/meshsimp/ into a wheel. Needs nothing from
PyPI. `--config-settings build-dir=DIR` reuses a configured build directory
(the ctest python.pip_install passes the suite's own); the default is a
fresh one under the system's temporary directory, removed after.
"""
import base64
import hashlib
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import zipfile

SOURCE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _version():
    with open(os.path.join(SOURCE, "CMakeLists.txt")) as f:
        return re.search(r"project\(meshsimp VERSION ([0-9.]+)", f.read()).group(1)


def _tag():
    python = "cp%d%d" % sys.version_info[:2]
    platform = sysconfig.get_platform().replace("-", "_").replace(".", "_")
    return "%s-%s-%s" % (python, python, platform)


def _build(build_dir):
    if not os.path.exists(os.path.join(build_dir, "CMakeCache.txt")):
        subprocess.run(["cmake", "-S", SOURCE, "-B", build_dir, "-DCMAKE_BUILD_TYPE=Release",
                        "-DMESHSIMP_PYTHON=ON", "-DMESHSIMP_BUILD_TESTS=OFF",
                        "-DPython_EXECUTABLE=" + sys.executable], check=True, stdout=sys.stderr)
    jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", "2")
    subprocess.run(["cmake", "--build", build_dir, "--target", "_meshsimp", "-j", jobs], check=True,
                   stdout=sys.stderr)
    return os.path.join(build_dir, "python", "meshsimp")


def _metadata(version):
    return ("Metadata-Version: 2.1\nName: meshsimp\nVersion: %s\n"
            "Summary: Accurate triangle-mesh simplification (AMQE/SMQE) and two-sided distance\n"
            "License: Apache-2.0\nRequires-Python: ==%d.%d.*\nRequires-Dist: numpy\n"
            % ((version,) + sys.version_info[:2]))


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    build_dir = (config_settings or {}).get("build-dir")
    if build_dir:
        return _wheel(wheel_directory, _build(os.path.abspath(build_dir)))
    build_dir = tempfile.mkdtemp(prefix="meshsimp_wheel_")
    try:
        return _wheel(wheel_directory, _build(build_dir))
    finally:
        shutil.rmtree(build_dir, ignore_errors=True)


def _wheel(wheel_directory, package):
    version = _version()
    name = "meshsimp-%s-%s.whl" % (version, _tag())
    dist_info = "meshsimp-%s.dist-info" % version
    files = {}
    for entry in sorted(os.listdir(package)):
        if entry == "__init__.py" or (entry.startswith("_meshsimp") and entry.endswith(".so")):
            with open(os.path.join(package, entry), "rb") as f:
                files["meshsimp/" + entry] = f.read()
    if not any(path.endswith(".so") for path in files):
        raise RuntimeError("the build made no meshsimp/_meshsimp*.so in " + package)
    with open(os.path.join(SOURCE, "LICENSE"), "rb") as f:
        files[dist_info + "/LICENSE"] = f.read()
    files[dist_info + "/METADATA"] = _metadata(version).encode()
    files[dist_info + "/WHEEL"] = ("Wheel-Version: 1.0\nGenerator: meshsimp build_backend\n"
                                   "Root-Is-Purelib: false\nTag: %s\n" % _tag()).encode()
    record = []
    for path, data in files.items():
        digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
        record.append("%s,sha256=%s,%d" % (path, digest, len(data)))
    record.append(dist_info + "/RECORD,,")
    files[dist_info + "/RECORD"] = ("\n".join(record) + "\n").encode()
    with zipfile.ZipFile(os.path.join(wheel_directory, name), "w", zipfile.ZIP_DEFLATED) as wheel:
        for path, data in files.items():
            wheel.writestr(path, data)
    return name


def get_requires_for_build_wheel(config_settings=None):
    return []
