#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Core engine benchmark: meshsimp (qem, amqe, smqe) against peer simplifiers.

Run through bench/core_bench.sh (which installs/builds the peers first).
Python 3 standard library only.

For every mesh x target x tool it runs the tool under /usr/bin/time
(wall seconds, peak RSS), counts the output with peer_info (referenced
vertices, triangles), and measures it against the ORIGINAL input file with
`meshsimp measure ORIGINAL OUT --json`. Results go to
bench/out/core_bench.csv and bench/out/core_bench.json (written after every
run, so a partial run leaves partial results); bench/make_results.py turns
them into docs/RESULTS.md.
"""
import argparse
import csv
import datetime
import gzip
import json
import os
import shlex
import shutil
import signal
import subprocess
import sys
import time

BENCH = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(BENCH)
OUT = os.path.join(BENCH, "out")

# (name, path under shared/meshes)
MESHES = [
    ("bunny", "scans/bun_zipper.ply"),
    ("horse", "scans/horse.off"),
    ("fandisk", "cad/fandisk.off"),
    ("kitten", "scans/kitten.obj"),
    ("dragon_res2", "scans/dragon_vrip_res2.ply.gz"),
]
TARGETS = [10.0, 2.0, 1.0]  # % of the input file's vertex count
OURS = ["meshsimp-qem", "meshsimp-amqe", "meshsimp-smqe"]
PEERS = ["meshopt", "cgal-gh", "cgal-lt", "openmesh", "meshlab"]
TOOLS = OURS + PEERS
ALIASES = {"meshsimp": OURS, "ours": OURS, "peers": PEERS, "all": TOOLS,
           "qem": ["meshsimp-qem"], "amqe": ["meshsimp-amqe"], "smqe": ["meshsimp-smqe"]}

CSV_FIELDS = [
    "mesh", "input", "input_vertices", "input_faces", "target_pct", "target_vertices", "tool",
    "status", "seconds", "rss_kb", "tool_seconds", "out_vertices", "out_faces", "vertex_error_pct",
    "fwd_max", "fwd_mean", "fwd_rms", "bwd_max", "bwd_mean", "bwd_rms",
    "rms", "mean", "hausdorff", "bbox_diagonal", "quadratic_error", "note", "output", "date", "load1",
]


def target_count(t, file_vertices):
    """A target is a % of the input's vertex count ("2") or an absolute
    vertex count ("411v", the thesis experiments)."""
    t = str(t)
    if t.endswith("v"):
        return int(t[:-1])
    return max(4, int(round(file_vertices * float(t) / 100.0)))


def target_sort_key(t):
    t = str(t)
    return (1, -float(t[:-1])) if t.endswith("v") else (0, -float(t))


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def run(cmd, timeout=None, env=None, capture=True):
    """Run cmd in its own process group; return (rc, stdout, stderr), rc None
    on timeout (the whole group is killed: meshlab runs under xvfb-run)."""
    try:
        p = subprocess.Popen(cmd, stdout=subprocess.PIPE if capture else None,
                             stderr=subprocess.PIPE if capture else None,
                             env=env, text=True, start_new_session=True)
    except OSError as e:
        return 127, "", str(e)
    try:
        so, se = p.communicate(timeout=timeout)
        return p.returncode, so or "", se or ""
    except subprocess.TimeoutExpired:
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except OSError:
            pass
        so, se = p.communicate()
        return None, so or "", "timeout"


def first_json_object(text):
    """Parse the first top-level JSON object in text (tools may print more)."""
    start = text.find("{")
    while start >= 0:
        try:
            obj, _ = json.JSONDecoder().raw_decode(text[start:])
            if isinstance(obj, dict):
                return obj
        except ValueError:
            pass
        start = text.find("{", start + 1)
    return None


def num(d, *keys):
    """d[k1][k2]... as float, or '' when missing (schema-tolerant)."""
    cur = d
    for k in keys:
        if not isinstance(cur, dict):
            return ""
        cur = cur.get(k)
    if isinstance(cur, bool) or cur is None:
        return ""
    try:
        return float(cur)
    except (TypeError, ValueError):
        return ""


def peer_info(exe, path):
    rc, out, err = run([exe, path], timeout=600)
    if rc != 0:
        return None
    parts = out.split()
    if len(parts) != 3:
        return None
    return {"file_vertices": int(parts[0]), "vertices": int(parts[1]), "faces": int(parts[2])}


def parse_measure(m):
    """Map the `meshsimp measure --json` object onto CSV columns."""
    if m is None:
        return {}
    # tolerate {"distance": {...}} wrapping, or forward/backward under other names
    if "forward" not in m and isinstance(m.get("distance"), dict):
        m = m["distance"]
    fwd = m.get("forward") or m.get("a_to_b") or m.get("input_to_output") or {}
    bwd = m.get("backward") or m.get("b_to_a") or m.get("output_to_input") or {}
    r = {
        "fwd_max": num(fwd, "max"), "fwd_mean": num(fwd, "mean"), "fwd_rms": num(fwd, "rms"),
        "bwd_max": num(bwd, "max"), "bwd_mean": num(bwd, "mean"), "bwd_rms": num(bwd, "rms"),
        "rms": num(m, "rms"), "mean": num(m, "mean"), "hausdorff": num(m, "hausdorff"),
        "bbox_diagonal": num(m, "bbox_diagonal"), "quadratic_error": num(m, "quadratic_error"),
    }
    if r["hausdorff"] == "" and r["fwd_max"] != "" and r["bwd_max"] != "":
        r["hausdorff"] = max(r["fwd_max"], r["bwd_max"])
    return r


class Bench:
    def __init__(self, a):
        self.a = a
        self.meshsimp = a.meshsimp
        self.peers_dir = a.peers_build
        self.info = os.path.join(self.peers_dir, "peer_info")
        self.work = a.work
        self.inputs = os.path.join(self.work, "inputs")
        self.runs = os.path.join(self.work, "runs")
        os.makedirs(self.inputs, exist_ok=True)
        os.makedirs(self.runs, exist_ok=True)
        self.rows = []
        self.raw = []
        if a.merge and os.path.exists(a.csv):
            with open(a.csv, newline="") as f:
                self.rows = list(csv.DictReader(f))
            if os.path.exists(a.json):
                try:
                    with open(a.json) as f:
                        self.raw = json.load(f).get("runs", [])
                except ValueError:
                    self.raw = []
        self.meta = self.machine()

    # ---------------------------------------------------------------- metadata
    def machine(self):
        def sh(cmd):
            rc, out, _ = run(["bash", "-c", cmd], timeout=30)
            return out.strip() if rc == 0 else ""
        versions = {}
        for pkg in ["libmeshoptimizer-dev", "libcgal-dev", "libopenmesh-dev", "meshlab"]:
            versions[pkg] = sh("dpkg-query -W -f='${Version}' %s 2>/dev/null" % pkg)
        ms_version = ""
        if os.access(self.meshsimp, os.X_OK):
            ms_version = sh("%s --version 2>&1 | head -1" % shlex.quote(self.meshsimp))
        return {
            "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
            "nproc": sh("nproc"),
            "cpu": sh("lscpu | grep 'Model name' | sed 's/Model name: *//'"),
            "memory": sh("awk '/MemTotal/ {printf \"%.1f GiB\", $2/1048576}' /proc/meminfo"),
            "kernel": sh("uname -sr"),
            "os": sh(". /etc/os-release && echo \"$PRETTY_NAME\""),
            "meshsimp": self.a.meshsimp_source,
            "meshsimp_run_as": self.meshsimp,
            "meshsimp_sha256": self.a.meshsimp_sha256,
            "meshsimp_mtime": (datetime.datetime.fromtimestamp(os.path.getmtime(self.a.meshsimp_source))
                               .astimezone().isoformat(timespec="seconds")
                               if os.path.exists(self.a.meshsimp_source) else ""),
            "meshsimp_version": ms_version,
            "measure_command": " ".join(self.a.measure_cmd),
            "git_commit": sh("git -C %s rev-parse --short HEAD 2>/dev/null" % shlex.quote(ROOT)),
            "git_dirty": sh("git -C %s status --porcelain -uno 2>/dev/null | head -1" % shlex.quote(ROOT)) != "",
            "peer_versions": versions,
            "threads": self.a.threads or "default (all cores)",
            "loadavg_at_start": "%.2f %.2f %.2f" % os.getloadavg(),
            "command": self.a.command_line,
        }

    # ------------------------------------------------------------------ inputs
    def prepare(self, name, rel):
        orig = os.path.join(self.a.meshes_dir, rel)
        if not os.path.exists(orig):
            return None
        src = orig
        if orig.endswith(".gz"):
            # peers cannot read .gz: decompress once (byte-identical content)
            src = os.path.join(self.inputs, os.path.basename(orig)[:-3])
            if not os.path.exists(src) or os.path.getmtime(src) < os.path.getmtime(orig):
                with gzip.open(orig, "rb") as fi, open(src + ".tmp", "wb") as fo:
                    shutil.copyfileobj(fi, fo)
                os.replace(src + ".tmp", src)
        info = peer_info(self.info, src)
        if info is None:
            log("  cannot read %s with peer_info; skipping" % src)
            return None
        return {"name": name, "orig": orig, "src": src, "info": info}

    def converted(self, mesh):
        dst = os.path.join(self.inputs, mesh["name"] + ".converted.ply")
        if not os.path.exists(dst) or os.path.getmtime(dst) < os.path.getmtime(mesh["src"]):
            rc, _, err = run([os.path.join(self.peers_dir, "peer_convert"), mesh["src"], dst], timeout=600)
            if rc != 0:
                log("  peer_convert failed: %s" % err.strip())
                return None
        return dst

    # -------------------------------------------------------------------- tools
    def command(self, tool, src, out, target, report):
        if tool.startswith("meshsimp-"):
            cmd = [self.meshsimp, "simplify", src, out, "--vertices", str(target),
                   "--metric", tool.split("-", 1)[1], "--quiet", "--overwrite", "--report", report]
            if self.a.threads:
                cmd += ["--threads", str(self.a.threads)]
            return cmd + self.a.simplify_args
        if tool == "meshlab":
            return [os.path.join(BENCH, "peers", "peer_meshlab.sh"), src, out, str(target)]
        exe = os.path.join(self.peers_dir, "peer_" + tool.replace("-", "_"))
        return [exe, src, out, str(target)]

    def available(self, tool):
        if tool.startswith("meshsimp-"):
            return os.access(self.meshsimp, os.X_OK), "meshsimp binary %s not found" % self.meshsimp
        if tool == "meshlab":
            ok = shutil.which("meshlabserver") and shutil.which("xvfb-run")
            return bool(ok), "meshlabserver/xvfb-run not installed"
        exe = os.path.join(self.peers_dir, "peer_" + tool.replace("-", "_"))
        return os.access(exe, os.X_OK), "%s not built" % exe

    def measure(self, mesh, out):
        """Two-sided distance of out to the ORIGINAL input (fallback: the
        decompressed copy, same content, if the original cannot be read)."""
        if not os.access(self.a.measure_cmd[0], os.X_OK):
            return None, "no binary %s to measure with" % self.a.measure_cmd[0]
        note = ""
        for ref in ([mesh["orig"], mesh["src"]] if mesh["src"] != mesh["orig"] else [mesh["orig"]]):
            cmd = self.a.measure_cmd + [ref, out, "--json"] + self.a.measure_args
            rc, so, se = run(cmd, timeout=self.a.timeout)
            m = first_json_object(so) if rc == 0 else None
            if m is not None:
                if ref != mesh["orig"]:
                    note = "measured against decompressed copy"
                return m, note
            last = (se or so).strip().splitlines()
            note = "measure failed (rc=%s): %s" % (rc, last[-1][:160] if last else "")
        return None, note

    def one(self, mesh, pct, tool):
        info = mesh["info"]
        target = target_count(pct, info["file_vertices"])
        tag = "%s_%s_%s" % (mesh["name"], pct, tool)
        out = os.path.join(self.runs, tag + ".ply")
        report = os.path.join(self.runs, tag + ".report.json")
        tfile = os.path.join(self.runs, tag + ".time")
        logf = os.path.join(self.runs, tag + ".log")
        for p in (out, report, tfile):
            if os.path.exists(p):
                os.remove(p)
        row = {k: "" for k in CSV_FIELDS}
        row.update({"mesh": mesh["name"], "input": os.path.relpath(mesh["orig"], self.a.meshes_dir),
                    "input_vertices": info["file_vertices"], "input_faces": info["faces"],
                    "target_pct": pct, "target_vertices": target, "tool": tool,
                    "output": os.path.relpath(out, BENCH),
                    "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
                    "load1": "%.2f" % os.getloadavg()[0]})
        raw = {"key": [mesh["name"], pct, tool]}
        if target < self.a.min_target:
            row["status"] = "skipped"
            row["note"] = "target below %d vertices" % self.a.min_target
            return row, raw
        ok, why = self.available(tool)
        if not ok:
            row["status"] = "skipped"
            row["note"] = why
            return row, raw
        src = mesh["src"]
        if tool == "meshlab" and os.path.splitext(src)[1].lower() not in (".ply", ".off", ".stl"):
            # MeshLab 2020.09's OBJ importer asserts on kitten.obj: hand it the
            # same soup as binary PLY (peer_convert keeps every vertex and face)
            src = self.converted(mesh)
            if src is None:
                row["status"] = "failed"
                row["note"] = "peer_convert could not convert the input for meshlab"
                return row, raw
            row["note"] = "input converted to PLY"
        cmd = self.command(tool, src, out, target, report)
        env = dict(os.environ)
        if tool == "meshlab":
            # time the kept meshlabserver run only (not calibration runs, not Xvfb)
            env["PEER_TIME_FILE"] = tfile
            env["PEER_INFO"] = self.info
            full = cmd
        else:
            full = ["/usr/bin/time", "-o", tfile, "-f", "%e %M"] + cmd
        raw["command"] = " ".join(shlex.quote(c) for c in cmd)
        t0 = time.monotonic()
        rc, so, se = run(full, timeout=self.a.timeout, env=env)
        wall = time.monotonic() - t0
        with open(logf, "w") as f:
            f.write("$ %s\n%s%s" % (raw["command"], so, se))
        if rc is None:
            row["status"] = "timeout"
            row["note"] = "killed after %ss" % self.a.timeout
            return row, raw
        if rc != 0 or not os.path.exists(out):
            row["status"] = "failed"
            last = (se or so).strip().splitlines()
            row["note"] = ("rc=%s %s" % (rc, last[-1] if last else "")).strip()[:200]
            return row, raw
        try:
            with open(tfile) as f:
                parts = f.read().split()
            row["seconds"] = float(parts[-2])
            row["rss_kb"] = int(parts[-1])
        except (OSError, ValueError, IndexError):
            row["seconds"] = round(wall, 3)
        if tool.startswith("meshsimp-") and os.path.exists(report):
            try:
                with open(report) as f:
                    rep = json.load(f)
                raw["report"] = rep
                row["tool_seconds"] = num(rep, "seconds")
                stop = rep.get("stop_reason")
                if stop:
                    row["note"] = "stop: %s" % stop
                rp = rep.get("repairs") or {}
                fixes = ["%s %s" % (k, v) for k, v in sorted(rp.items()) if isinstance(v, (int, float)) and v]
                if fixes:
                    row["note"] += "; read: " + ", ".join(fixes)
            except ValueError:
                pass
        oi = peer_info(self.info, out)
        if oi is None:
            row["status"] = "bad-output"
            row["note"] = "peer_info cannot read the output"
            return row, raw
        row["out_vertices"] = oi["vertices"]
        row["out_faces"] = oi["faces"]
        row["vertex_error_pct"] = round(100.0 * (oi["vertices"] - target) / target, 2)
        m, note = self.measure(mesh, out)
        raw["measure"] = m
        if m is None:
            row["status"] = "no-measure"
            row["note"] = "; ".join(x for x in (row["note"], note) if x)
            return row, raw
        row.update(parse_measure(m))
        row["status"] = "ok"
        if note:
            row["note"] = "; ".join(x for x in (row["note"], note) if x)
        return row, raw

    # ------------------------------------------------------------------ output
    def store(self, row, raw):
        key = (row["mesh"], row["target_pct"], row["tool"])
        self.rows = [r for r in self.rows if (r["mesh"], r["target_pct"], r["tool"]) != key]
        self.rows.append(row)
        self.raw = [r for r in self.raw if tuple(r.get("key", [])) != key]
        self.raw.append(raw)
        tool_order = {t: i for i, t in enumerate(TOOLS)}
        mesh_order = {m: i for i, (m, _) in enumerate(MESHES)}
        self.rows.sort(key=lambda r: (mesh_order.get(r["mesh"], 99), target_sort_key(r["target_pct"]),
                                      tool_order.get(r["tool"], 99)))
        tmp = self.a.csv + ".tmp"
        with open(tmp, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=CSV_FIELDS, extrasaction="ignore")
            w.writeheader()
            for r in self.rows:
                w.writerow(r)
        os.replace(tmp, self.a.csv)
        tmp = self.a.json + ".tmp"
        with open(tmp, "w") as f:
            json.dump({"machine": self.meta, "rows": self.rows, "runs": self.raw}, f, indent=1)
        os.replace(tmp, self.a.json)

    def go(self):
        meshes = [m for m in MESHES if m[0] in self.a.mesh_list]
        n = 0
        for name, rel in meshes:
            mesh = self.prepare(name, rel)
            if mesh is None:
                log("skip %s: %s not found or unreadable" % (name, os.path.join(self.a.meshes_dir, rel)))
                continue
            log("%s: %d vertices (%d referenced), %d faces" % (
                name, mesh["info"]["file_vertices"], mesh["info"]["vertices"], mesh["info"]["faces"]))
            for pct in self.a.target_list:
                for tool in self.a.tool_list:
                    row, raw = self.one(mesh, pct, tool)
                    self.store(row, raw)
                    n += 1
                    def f(k, fmt):
                        v = row.get(k, "")
                        return fmt % v if v not in ("", None) else "-"
                    diag = row.get("bbox_diagonal") or 0
                    rel_rms = (100.0 * row["rms"] / diag) if diag and row.get("rms") != "" else ""
                    rel_h = (100.0 * row["hausdorff"] / diag) if diag and row.get("hausdorff") != "" else ""
                    log("  %-12s %5s -> %6s V (target %d)  %7s s  %7s KB  rms %s%%  H %s%%  [%s] %s" % (
                        tool, row["target_pct"] + ("" if row["target_pct"].endswith("v") else "%"), row.get("out_vertices") or "-", row["target_vertices"],
                        f("seconds", "%.2f"), f("rss_kb", "%d"),
                        "%.4f" % rel_rms if rel_rms != "" else "-",
                        "%.4f" % rel_h if rel_h != "" else "-", row["status"], row.get("note", "")))
        log("%d runs; wrote %s and %s" % (n, self.a.csv, self.a.json))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true", help="only bunny and fandisk at 2%%")
    p.add_argument("--tools", default="all",
                   help="comma list of %s or aliases meshsimp/ours, peers, all" % ",".join(TOOLS))
    p.add_argument("--meshes", default="", help="comma list of %s" % ",".join(m for m, _ in MESHES))
    p.add_argument("--targets", default="",
                   help="comma list of %%%% of input vertices (default %s), or vertex counts as NNNv"
                        % ",".join("%g" % t for t in TARGETS))
    p.add_argument("--min-target", type=int, default=4,
                   help="skip (status skipped) targets below this many vertices")
    p.add_argument("--work", default=os.path.join(OUT, "core_bench"),
                   help="folder for decompressed inputs and the runs' outputs and logs")
    p.add_argument("--meshsimp", default=os.environ.get("MESHSIMP", os.path.join(ROOT, "build", "meshsimp")))
    p.add_argument("--meshes-dir", dest="meshes_dir",
                   default=os.environ.get("MESHSIMP_MESHES", os.path.join(os.path.dirname(ROOT), "shared", "meshes")))
    p.add_argument("--peers-build", default=os.path.join(OUT, "peers-build"))
    p.add_argument("--threads", type=int, default=0, help="pass --threads N to meshsimp simplify")
    p.add_argument("--simplify-args", default="", help="extra arguments for meshsimp simplify")
    p.add_argument("--measure-args", default="", help="extra arguments for meshsimp measure")
    p.add_argument("--measure-cmd", default=os.environ.get("MESHSIMP_MEASURE", ""),
                   help="command that measures: CMD ORIGINAL OUT --json (default: \"$MESHSIMP measure\"); "
                        "lets one fixed build measure the outputs of another")
    p.add_argument("--no-snapshot", action="store_true",
                   help="run MESHSIMP in place instead of a copy taken at start")
    p.add_argument("--timeout", type=int, default=3600, help="seconds per run")
    p.add_argument("--merge", action="store_true",
                   help="keep rows of an existing CSV/JSON, replacing only the runs done now")
    p.add_argument("--csv", default=os.path.join(OUT, "core_bench.csv"))
    p.add_argument("--json", default=os.path.join(OUT, "core_bench.json"))
    p.add_argument("--command-line", default="", help=argparse.SUPPRESS)
    a = p.parse_args(argv)

    a.meshsimp = os.path.abspath(a.meshsimp)
    a.meshsimp_source = a.meshsimp
    a.meshsimp_sha256 = ""
    if os.access(a.meshsimp, os.X_OK) and not a.no_snapshot:
        # Snapshot the binary: build/ may be rebuilt while a long run goes on,
        # and every row must come from one binary.
        import hashlib
        with open(a.meshsimp, "rb") as f:
            a.meshsimp_sha256 = hashlib.sha256(f.read()).hexdigest()
        snap_dir = os.path.join(a.work, "bin")
        os.makedirs(snap_dir, exist_ok=True)
        snap = os.path.join(snap_dir, "meshsimp-" + a.meshsimp_sha256[:12])
        if not os.path.exists(snap):
            shutil.copy2(a.meshsimp, snap + ".tmp")
            os.replace(snap + ".tmp", snap)
        a.meshsimp = snap
    a.simplify_args = shlex.split(a.simplify_args)
    a.measure_args = shlex.split(a.measure_args)
    a.measure_cmd = shlex.split(a.measure_cmd) if a.measure_cmd else [a.meshsimp, "measure"]
    tools = []
    for t in a.tools.split(","):
        t = t.strip()
        if not t:
            continue
        expand = ALIASES.get(t, [t])
        for x in expand:
            if x not in TOOLS:
                p.error("unknown tool %r (known: %s)" % (t, ", ".join(TOOLS)))
            if x not in tools:
                tools.append(x)
    a.tool_list = tools
    if a.quick:
        a.mesh_list = ["bunny", "fandisk"]
        a.target_list = ["2"]
    else:
        a.mesh_list = [m for m, _ in MESHES]
        a.target_list = ["%g" % t for t in TARGETS]
    if a.meshes:
        a.mesh_list = [m.strip() for m in a.meshes.split(",") if m.strip()]
        bad = [m for m in a.mesh_list if m not in dict(MESHES)]
        if bad:
            p.error("unknown mesh(es) %s" % ",".join(bad))
    if a.targets:
        a.target_list = []
        for x in a.targets.split(","):
            x = x.strip()
            if x:
                try:
                    target_count(x, 100)
                except ValueError:
                    p.error("bad target %r (a %% like 2 or 0.5, or a vertex count like 411v)" % x)
                a.target_list.append(x if x.endswith("v") else "%g" % float(x))
    if not a.command_line:
        entry = os.environ.get("CORE_BENCH_ENTRY", "python3 bench/core_bench.py")
        a.command_line = " ".join([entry] + [shlex.quote(x) for x in (sys.argv[1:] if argv is None else argv)])

    if not os.path.isdir(a.meshes_dir):
        log("core_bench: mesh folder %s absent (../shared not present); nothing to run" % a.meshes_dir)
        return 0
    if not os.access(os.path.join(a.peers_build, "peer_info"), os.X_OK):
        log("core_bench: %s/peer_info missing; run bench/peers/build.sh" % a.peers_build)
        return 1
    if not os.access(a.meshsimp, os.X_OK):
        log("core_bench: WARNING: %s not found: meshsimp runs are skipped and nothing can be measured"
            % a.meshsimp)
    os.makedirs(OUT, exist_ok=True)
    load1 = os.getloadavg()[0]
    if load1 > 0.5:
        log("core_bench: WARNING: load average %.2f: other work is running, timings will be inflated" % load1)
    Bench(a).go()
    return 0


if __name__ == "__main__":
    sys.exit(main())
