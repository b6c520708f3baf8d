#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# ctest cluster.mpi_runner: `mpirun --oversubscribe -np 3 meshsimp-mpi` on
# fandisk (9 regions) writes the same bytes as the single-process
# `meshsimp simplify --job`, with the region stage, the stitch's replays and
# the seam round's cells spread over the ranks; a run whose rank 1 is
# SIGKILLed mid-way through the region stage, rerun, finishes with the same
# bytes and keeps the regions finished before the kill; bun_zipper_res4's
# vertex scalars give the same bytes under mpirun too; -q on a non-manifold
# mesh prints nothing; a directory that is not a job is exit code 3.
# Usage: run_mpi_test.sh MESHSIMP MESHSIMP_MPI MPIEXEC DATA_DIR. Exit 77 = skipped.
set -uo pipefail
meshsimp=$1 mpi_bin=$2 mpiexec=${3:-} data=$4
if [ -z "$mpi_bin" ]; then echo "SKIP: meshsimp-mpi was not built (CMake found no MPI; apt install libopenmpi-dev openmpi-bin)"; exit 77; fi
[ -n "$mpiexec" ] && [ -x "$mpiexec" ] || mpiexec=$(command -v mpirun || true)
if [ -z "$mpiexec" ]; then echo "SKIP: mpirun not found (apt install openmpi-bin)"; exit 77; fi
# OpenMPI refuses root without these (CI and containers run as root).
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
tmp=$(mktemp -d "${TMPDIR:-/tmp}/meshsimp_mpi_test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
input="$data/fandisk.off" options=(--ratio 0.1 --region-faces 1500)
mpirun3() { "$mpiexec" --oversubscribe -np 3 "$@"; }

"$meshsimp" simplify "$input" "$tmp/ref.ply" "${options[@]}" --job "$tmp/ref_job" --threads 1 -q || fail "reference run"
"$meshsimp" job partition "$input" "$tmp/job" "${options[@]}" -q || fail "partition"
regions=$("$meshsimp" job status "$tmp/job" --json | sed -n 's/^  "regions": \([0-9]*\),*$/\1/p')
[ "${regions:-0}" -ge 8 ] || fail "expected at least 8 regions, got '$regions'"

echo "== mpirun -np 3 on $regions regions"
mpirun3 "$mpi_bin" "$tmp/job" "$tmp/mpi.ply" --threads 1 --report "$tmp/mpi.json" || fail "mpirun exit $?"
cmp "$tmp/ref.ply" "$tmp/mpi.ply" || fail "MPI output differs from the single-process output"
python3 - "$tmp/mpi.json" "$regions" <<'PY' || fail "report"
import json, sys
r = json.load(open(sys.argv[1])); n = int(sys.argv[2]); ranks = r["regions"]["per_rank"]
print("per rank:", [(x["rank"], x["regions"], round(x["busy_seconds"], 3)) for x in ranks])
assert r["ranks"] == 3 and len(ranks) == 3, r
assert sum(x["regions"] for x in ranks) == n and r["regions"]["computed"] == n, r
assert sum(1 for x in ranks if x["regions"] > 0) >= 2, "work was not spread over ranks: %s" % ranks
s = r["stitch"]["per_rank"]
print("stitch replays per rank:", [(x["rank"], x["regions"], round(x["busy_seconds"], 3)) for x in s])
assert sum(x["regions"] for x in s) == n, s
assert sum(1 for x in s if x["regions"] > 0) >= 2, "stitch replays were not spread over ranks: %s" % s
f = r["finish"]
print("seam rounds:", f["seam_rounds"], "cells per rank:", f["seam_cells_per_rank"])
assert f["seam_rounds"] >= 1 and sum(f["seam_cells_per_rank"]) >= 2, f
PY

echo "== SIGKILL rank 1 mid-run, then rerun"
killed=0
for attempt in 1 2 3; do
  rm -rf "$tmp/kjob" "$tmp/kill.ply"
  "$meshsimp" job partition "$input" "$tmp/kjob" "${options[@]}" -q || fail "partition"
  # Not through mpirun3: $! must be mpirun itself, whose children are the ranks.
  "$mpiexec" --oversubscribe -np 3 "$mpi_bin" "$tmp/kjob" "$tmp/kill.ply" --threads 1 -q >"$tmp/kill.log" 2>&1 &
  launcher=$!
  for _ in $(seq 600); do  # until 2 regions are done (60 s at most)
    [ "$(ls "$tmp/kjob/results" | grep -c '\.h5$')" -ge 2 ] && break
    sleep 0.1
  done
  victim=""
  for pid in $(pgrep -P "$launcher"); do
    tr '\0' '\n' < "/proc/$pid/environ" 2>/dev/null | grep -qx 'OMPI_COMM_WORLD_RANK=1' && victim=$pid
  done
  [ -n "$victim" ] && kill -KILL "$victim" && killed=1
  wait "$launcher"; code=$?
  if [ "$killed" = 1 ] && [ "$code" != 0 ] && [ ! -e "$tmp/kill.ply" ]; then break; fi
  killed=0  # the run finished before the kill: try again
done
[ "$killed" = 1 ] || { echo "SKIP: the run always finished before rank 1 could be killed"; exit 77; }
done_after=$("$meshsimp" job status "$tmp/kjob" --json | sed -n 's/^  "done": \([0-9]*\),*$/\1/p')
echo "mpirun exit $code after the kill; $done_after of $regions regions kept"
[ "$done_after" -ge 1 ] && [ "$done_after" -lt "$regions" ] || fail "expected a partial job after the kill, $done_after done"
mpirun3 "$mpi_bin" "$tmp/kjob" "$tmp/kill.ply" --threads 1 --report "$tmp/rerun.json" -q || fail "rerun exit $?"
cmp "$tmp/ref.ply" "$tmp/kill.ply" || fail "rerun after the kill differs from the single-process output"
python3 - "$tmp/rerun.json" "$done_after" "$regions" <<'PY' || fail "rerun report"
import json, sys
r = json.load(open(sys.argv[1]))["regions"]; kept, n = int(sys.argv[2]), int(sys.argv[3])
print("rerun: already_done", r["already_done"], "computed", r["computed"])
assert r["already_done"] == kept and r["computed"] == n - kept, r
PY

echo "== attributes (bun_zipper_res4's confidence and intensity): mpirun -np 3 = one process"
# Vertex scalars go through the partition, regions, stitch and seam pass and
# are fitted like colours (stitch/job_attributes.h), on any number of ranks.
a_in="$data/bun_zipper_res4.ply" a_opts=(--ratio 0.2 --region-faces 150)
"$meshsimp" simplify "$a_in" "$tmp/attr_ref.ply" "${a_opts[@]}" --job "$tmp/attr_ref_job" --threads 1 -q || fail "attributes reference run"
"$meshsimp" job partition "$a_in" "$tmp/attr_job" "${a_opts[@]}" -q || fail "attributes partition"
mpirun3 "$mpi_bin" "$tmp/attr_job" "$tmp/attr_mpi.ply" --threads 1 -q || fail "attributes mpirun exit $?"
grep -a -q "property float confidence" "$tmp/attr_mpi.ply" || fail "the MPI output lost the scalars"
cmp "$tmp/attr_ref.ply" "$tmp/attr_mpi.ply" || fail "MPI output with attributes differs from the single-process output"

echo "== --quiet on a non-manifold mesh prints nothing (no OpenMesh, HDF5 or MPI text)"
python3 - "$tmp/fins.ply" <<'PY' || fail "fins generator"
import sys
# A 24 x 24 grid with a fin (a third face) on every third square's diagonal:
# non-manifold edges in every region, as in the scans whose runs printed
# OpenMesh's "complex edge" thousands of times (issue 12).
n = 24; v = []; f = []
for j in range(n + 1):
    for i in range(n + 1):
        v.append((i, j, 0.1 * ((i * 7 + j * 3) % 5)))
at = lambda i, j: j * (n + 1) + i
for j in range(n):
    for i in range(n):
        f.append((at(i, j), at(i + 1, j), at(i + 1, j + 1)))
        f.append((at(i, j), at(i + 1, j + 1), at(i, j + 1)))
        if (i + j) % 3 == 0:
            v.append((i + 0.5, j + 0.5, 2)); f.append((at(i, j), at(i + 1, j + 1), len(v) - 1))
with open(sys.argv[1], "w") as out:
    out.write("ply\nformat ascii 1.0\nelement vertex %d\nproperty double x\nproperty double y\n"
              "property double z\nelement face %d\nproperty list uchar int vertex_indices\nend_header\n" % (len(v), len(f)))
    out.writelines("%g %g %g\n" % p for p in v)
    out.writelines("3 %d %d %d\n" % t for t in f)
PY
"$meshsimp" job partition "$tmp/fins.ply" "$tmp/fjob" --ratio 0.3 --region-faces 200 -q || fail "partition fins"
mpirun3 "$mpi_bin" "$tmp/fjob" "$tmp/fins_out.ply" --threads 1 -q >"$tmp/quiet.log" 2>&1 || { head -c 2000 "$tmp/quiet.log"; fail "quiet run exit $?"; }
[ -s "$tmp/fins_out.ply" ] || fail "quiet run wrote no output"
[ ! -s "$tmp/quiet.log" ] || { head -c 2000 "$tmp/quiet.log"; fail "meshsimp-mpi -q printed $(wc -l < "$tmp/quiet.log") lines"; }

echo "== not a job directory"
mkdir -p "$tmp/empty"
"$mpiexec" --oversubscribe -np 2 "$mpi_bin" "$tmp/empty" "$tmp/x.ply" >"$tmp/bad.log" 2>&1; code=$?
[ "$code" = 3 ] || { cat "$tmp/bad.log"; fail "expected exit 3 for a directory without a job, got $code"; }
grep -q "$tmp/empty" "$tmp/bad.log" || { cat "$tmp/bad.log"; fail "the error does not name the directory"; }
[ ! -e "$tmp/x.ply" ] || fail "output written for a bad job directory"
echo "PASS"
