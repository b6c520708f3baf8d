#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Region-stage scaling of meshsimp-mpi (docs/cluster.md, "Benchmark"): the
# same partitioned job's region stage run as
#   tbb      meshsimp job simplify DIR --all --threads 2   (single process, TBB)
#   mpi1     mpirun -np 1 meshsimp-mpi DIR --threads 2     (MPI overhead vs tbb)
#   mpi2     mpirun -np 2 meshsimp-mpi DIR --threads 1
#   mpi4     mpirun -np 4 --oversubscribe meshsimp-mpi DIR --threads 1
# each from empty results (the partition is reused), logging wall, user+sys
# CPU, per-rank regions and busy seconds (meshsimp-mpi --report), the load
# before and after, and whether the results' collapse records equal the tbb run's.
# Usage: bench/mpi_bench.sh [s1|s2] (env: SCRATCH, BIN, REGION_FACES, METRIC, RUNS, JOB)
#   JOB: job directory (default SCRATCH/job_mpi_INPUT); pointing it at the
#   finished job of `bench/pipeline_bench.sh full` (same options) reuses its
#   partition, and when RUNS leaves out tbb, its region results (that
#   script's `job simplify --all --threads 2`) are the reference the MPI
#   runs' results are compared with.
#   s1 = dragon_s1.ply 3.5M triangles (default), s2 = dragon_s2.ply 14M,
#   both made by bench/make_large_inputs.sh from dragon_vrip.
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
SCRATCH="${SCRATCH:-/tmp/meshsimp-bench}"
BIN="${BIN:-$here/../build}"
RF="${REGION_FACES:-250000}"
METRIC="${METRIC:-amqe}"
RUNS="${RUNS:-tbb mpi1 mpi2 mpi4}"
input="${1:-s1}"
LOG="$SCRATCH/mpi_bench.log"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
"$here/make_large_inputs.sh" "$SCRATCH" >/dev/null
in="$SCRATCH/dragon_$input.ply" dir="${JOB:-$SCRATCH/job_mpi_$input}"
"$BIN/meshsimp" job partition "$in" "$dir" --region-faces "$RF" --ratio 0.01 --metric "$METRIC" -q || exit 1
regions=$("$BIN/meshsimp" job status "$dir" --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["regions"])')
echo "# $(date -u +%FT%TZ) $input ($in), $regions regions of <= $RF faces, $METRIC to 1%, $(nproc) cores," \
     "$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), commit $(git -C "$here" rev-parse --short HEAD)" | tee -a "$LOG"
load() { cut -d' ' -f1-3 /proc/loadavg | tr ' ' ,; }
# The results' collapse records (not the files: their stats attribute holds the
# region's seconds). Needs h5dump (apt install hdf5-tools).
digest() {
  command -v h5dump >/dev/null || { echo "no-h5dump"; return; }
  for f in "$dir"/results/result_*.h5; do
    h5dump -a free_vertices "$f" | grep -A1 DATA
    for d in removed kept positions costs; do
      h5dump -d "/$d" -b LE -o "$SCRATCH/.digest.bin" "$f" >/dev/null && cat "$SCRATCH/.digest.bin"
    done
  done | md5sum | cut -c1-12
}
case " $RUNS " in
  *" tbb "*) ;;
  *) [ "$(ls "$dir"/results/result_*.h5 2>/dev/null | wc -l)" = "$regions" ] &&
       digest > "$SCRATCH/.mpi_bench_ref" && echo "reference: the existing results in $dir ($(cat "$SCRATCH/.mpi_bench_ref"))" | tee -a "$LOG" ;;
esac
for run in $RUNS; do
  rm -f "$dir"/results/* "$dir"/stitched/* "$dir"/seam/*
  report="$SCRATCH/mpi_bench_$run.json"; rm -f "$report"
  case "$run" in
    tbb)  cmd=("$BIN/meshsimp" job simplify "$dir" --all --threads 2 -q --report "$report") ;;
    mpi1) cmd=(mpirun -np 1 "$BIN/meshsimp-mpi" "$dir" --threads 2 -q --report "$report") ;;
    mpi2) cmd=(mpirun -np 2 "$BIN/meshsimp-mpi" "$dir" --threads 1 -q --report "$report") ;;
    mpi4) cmd=(mpirun -np 4 --oversubscribe "$BIN/meshsimp-mpi" "$dir" --threads 1 -q --report "$report") ;;
    *) echo "unknown run $run"; exit 2 ;;
  esac
  before=$(load)
  /usr/bin/time -f "%e %U %S %M" -o "$SCRATCH/.time" "${cmd[@]}"; code=$?
  read -r wall user sys rss < <(tail -1 "$SCRATCH/.time")
  sums=$(digest)
  [ "$run" = tbb ] && echo "$sums" > "$SCRATCH/.mpi_bench_ref"
  same=$([ "$sums" = "$(cat "$SCRATCH/.mpi_bench_ref" 2>/dev/null)" ] && echo yes || echo no)
  ranks=$(python3 -c 'import json,sys; r=json.load(open(sys.argv[1]))["regions"]; print(" ".join("r%d:%d/%.0fs" % (x["rank"], x["regions"], x["busy_seconds"]) for x in r.get("per_rank", [])) or "-")' "$report")
  echo "$run exit=$code wall=${wall}s cpu=$(echo "$user + $sys" | bc)s rss=${rss}KB ranks[regions/busy]=$ranks results_equal_tbb=$same load_before=$before load_after=$(load)" | tee -a "$LOG"
done
