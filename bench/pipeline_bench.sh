#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Out-of-core pipeline benchmark (results go into docs/RESULTS-pipeline.md by
# hand from the log). Sections, run one at a time on a shared machine:
#   partition  partition throughput of s1/s2 vs just reading the file
#   speedup    region stage with 1 and 2 threads (dragon_vrip, SPEEDUP_REGIONS
#              regions of QUALITY_REGION_FACES faces)
#   memory     peak RSS: partition of s1 and s2, and the region stage on the
#              first MEMORY_REGIONS regions of each with 2 threads (a region
#              stage's peak is that of its largest concurrent regions)
#   full       s1 and s2 to 1% amqe, stage by stage: time and peak RSS
#   incore     in-core peak RSS on s1/s2 (setup: --ratio 0.999, amqe as full/memory) for comparison
#   regionsize the default --region-faces: s1 (SWEEP_MESH) to 1% amqe, whole job at each
#              of SWEEP_SIZES region sizes: stage times, peak RSS, two-sided error
#   quality    dragon_vrip 871k to 1%: pipeline (>= 8 regions) vs in core,
#              two-sided distances and error near former seams vs elsewhere
# Usage: bench/pipeline_bench.sh SECTION... (env: SCRATCH, BIN, REGION_FACES, MESHES="s1 s2")
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
SCRATCH="${SCRATCH:-/tmp/meshsimp-bench}"
BIN="${BIN:-$here/../build/meshsimp}"
RF="${REGION_FACES:-500000}"
LOG="$SCRATCH/pipeline_bench.log"
DRAGON="${MESHSIMP_DRAGON:-$here/../../shared/meshes/scans/dragon_vrip.ply.gz}"
mkdir -p "$SCRATCH"

# stage LABEL command...: runs it under /usr/bin/time, logs elapsed s, peak RSS KB, exit code, user and
# system CPU s (the machine is shared: CPU time is the less polluted number), load before and after.
stage() {
  local label=$1; shift
  local t="$SCRATCH/.time.$$" before
  before=$(cut -d' ' -f1-3 /proc/loadavg | tr ' ' ,)
  /usr/bin/time -f "%e %M %x user=%U sys=%S" -o "$t" "$@"
  local line="$label $(tail -1 "$t") load_before=$before load_after=$(cut -d' ' -f1-3 /proc/loadavg | tr ' ' ,)"
  echo "$line" | tee -a "$LOG" >&2
  rm -f "$t"
}

# The seam-error helper: an optional CMake target (MESHSIMP_BUILD_BENCH_TOOLS).
build_seam_error() {
  local build="$here/../build"
  cmake -S "$here/.." -B "$build" -DMESHSIMP_BUILD_BENCH_TOOLS=ON >/dev/null &&
    cmake --build "$build" --target seam_error >/dev/null && ln -sf "$build/seam_error" "$SCRATCH/seam_error"
}

inputs() { "$here/make_large_inputs.sh" "$SCRATCH" >/dev/null; }

for section in "$@"; do
  echo "# $(date -u +%FT%TZ) section $section (region faces $RF, $(nproc) cores)" >> "$LOG"
  case "$section" in
    partition)
      inputs
      for m in ${MESHES:-s1 s2}; do
        in="$SCRATCH/dragon_$m.ply"
        echo "size_$m $(stat -c %s "$in")" >> "$LOG"
        stage "read_cat_$m" sh -c "cat '$in' > /dev/null"
        stage "read_info_$m" "$BIN" info "$in"
        rm -rf "$SCRATCH/job_part_$m"
        stage "partition_$m" "$BIN" job partition "$in" "$SCRATCH/job_part_$m" --region-faces "$RF" --ratio 0.01 -q
      done ;;
    speedup)
      qrf="${QUALITY_REGION_FACES:-100000}"
      regions=""
      for ((r = 0; r < ${SPEEDUP_REGIONS:-4}; ++r)); do regions="$regions --region $r"; done
      rm -rf "$SCRATCH/job_speed"
      "$BIN" job partition "$DRAGON" "$SCRATCH/job_speed" --region-faces "$qrf" --ratio 0.01 -q
      for t in 1 2; do
        rm -f "$SCRATCH/job_speed/results/"*
        stage "regions_dragon_${SPEEDUP_REGIONS:-4}of_threads$t" "$BIN" job simplify "$SCRATCH/job_speed" $regions --threads "$t" -q
        mkdir -p "$SCRATCH/speed_t$t" && cp "$SCRATCH/job_speed/results/"*.h5 "$SCRATCH/speed_t$t/"
      done ;;
    memory)
      inputs
      regions=""
      for ((r = 0; r < ${MEMORY_REGIONS:-2}; ++r)); do regions="$regions --region $r"; done
      for m in ${MESHES:-s1 s2}; do
        in="$SCRATCH/dragon_$m.ply" job="$SCRATCH/job_mem_$m"
        rm -rf "$job"
        stage "memory_partition_$m" "$BIN" job partition "$in" "$job" --region-faces "$RF" --ratio 0.01 --metric amqe -q
        "$BIN" job status "$job" | grep regions >> "$LOG"
        stage "memory_regions_${MEMORY_REGIONS:-2}_$m" "$BIN" job simplify "$job" $regions --threads 2 -q
      done ;;
    full)
      inputs
      for m in ${MESHES:-s1 s2}; do
        in="$SCRATCH/dragon_$m.ply" job="$SCRATCH/job_full_$m" out="$SCRATCH/full_$m.ply"
        rm -rf "$job" "$out"
        stage "full_partition_$m" "$BIN" job partition "$in" "$job" --region-faces "$RF" --ratio 0.01 --metric amqe -q
        stage "full_regions_$m" "$BIN" job simplify "$job" --all --threads 2 -q
        stage "full_stitch_$m" "$BIN" job stitch "$job" --report "$SCRATCH/full_stitch_$m.json" --overwrite -q
        stage "full_finish_$m" "$BIN" job finish "$job" "$out" --report "$SCRATCH/full_finish_$m.json" --overwrite -q
      done ;;
    incore)
      inputs
      for m in ${MESHES:-s1 s2}; do
        stage "incore_setup_$m" "$BIN" simplify "$SCRATCH/dragon_$m.ply" "$SCRATCH/incore_setup_$m.ply" --ratio 0.999 \
          --metric amqe --overwrite -q
      done ;;
    regionsize)
      inputs
      m=${SWEEP_MESH:-s1}
      in="$SCRATCH/dragon_$m.ply"
      for rf in ${SWEEP_SIZES:-62500 125000 250000 500000 1000000}; do
        job="$SCRATCH/job_rf_${m}_$rf" out="$SCRATCH/rf_${m}_$rf.ply"
        rm -rf "$job" "$out"
        stage "rf_partition_${m}_$rf" "$BIN" job partition "$in" "$job" --region-faces "$rf" --ratio 0.01 --metric amqe -q
        "$BIN" job status "$job" | grep regions >> "$LOG"
        stage "rf_regions_${m}_$rf" "$BIN" job simplify "$job" --all --threads 2 -q
        stage "rf_stitch_${m}_$rf" "$BIN" job stitch "$job" --report "$SCRATCH/rf_stitch_${m}_$rf.json" --overwrite -q
        stage "rf_finish_${m}_$rf" "$BIN" job finish "$job" "$out" --report "$SCRATCH/rf_finish_${m}_$rf.json" --overwrite -q
        # 4M samples a side: every vertex of the input (1.75M for s1) plus edges and faces.
        "$BIN" measure "$in" "$out" --samples 4000000 --json -q > "$SCRATCH/rf_${m}_${rf}_measure.json"
        echo "rf_measure_${m}_$rf $(tr -d '\n ' < "$SCRATCH/rf_${m}_${rf}_measure.json" | head -c 600)" >> "$LOG"
      done ;;
    quality)
      qrf="${QUALITY_REGION_FACES:-100000}"
      rm -rf "$SCRATCH/job_quality"
      stage "quality_incore" "$BIN" simplify "$DRAGON" "$SCRATCH/q_incore.ply" --ratio 0.01 --overwrite -q \
        --report "$SCRATCH/q_incore.json"
      stage "quality_pipeline" "$BIN" simplify "$DRAGON" "$SCRATCH/q_pipeline.ply" --ratio 0.01 --overwrite -q \
        --job "$SCRATCH/job_quality" --region-faces "$qrf" --report "$SCRATCH/q_pipeline.json"
      for which in incore pipeline; do
        "$BIN" measure "$DRAGON" "$SCRATCH/q_$which.ply" --json > "$SCRATCH/q_${which}_measure.json"
        echo "measure_$which $(tr -d '\n ' < "$SCRATCH/q_${which}_measure.json" | head -c 600)" >> "$LOG"
      done
      build_seam_error && "$SCRATCH/seam_error" "$DRAGON" "$SCRATCH/job_quality" "$SCRATCH/q_incore.ply" \
        "$SCRATCH/q_pipeline.ply" | tee -a "$LOG" ;;
    *) echo "unknown section $section" >&2; exit 2 ;;
  esac
done
