#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Fault injection on partitioned jobs (issue 5): kills, byte flips, full disk.
#
#   bash scripts/check/fault_injection.sh                 # 24 kills, 12 flips, disk-full if root
#   KILLS=5 FLIPS=3 bash scripts/check/fault_injection.sh # the quick version ctest runs
#
# 1. Kills: one uninterrupted run gives the reference bytes and its duration T.
#    Each trial starts the same `meshsimp simplify --job` command, SIGKILLs it
#    after a random delay in [0, T] (so every stage gets hit), sometimes kills
#    the resumed run once more, then reruns to completion; the output must be
#    byte-identical to the reference, and after a kill there is either no
#    output or the complete one (killed after its rename).
# 1b. Seam kills (issue 16): SEAM_KILLS trials of the same on `job finish`
#    alone, from the stitched job (the reference job without seam/), killed
#    after a random delay in [0, T_finish]: the seam rounds keep their cells,
#    curves and pieces on disk and must resume to the reference bytes.
# 2. Flips: after a complete job, random bytes of a random region or result
#    file are overwritten; `job status` must report damage (or the file must
#    still verify, when the flip hit unused bytes), and rerunning the stages
#    must give the reference bytes again.
# 3. Disk full: the job directory on a tmpfs of half a job's size (root only): the run must
#    fail with exit 4 and "No space left on device", then resume to the
#    reference bytes once the directory is moved to a roomy disk.
# 4. Bit flips (issue 13): BITFLIPS single-bit flips, each in a copy of a
#    finished small job (BITFLIP_INPUT, BITFLIP_OPTIONS): a file chosen
#    uniformly among every job file (manifest, regions, results, stitched),
#    a bit uniformly among its metadata bits: every byte outside the chunks
#    of its datasets (superblock, object headers, attributes, B-trees, heaps,
#    free space, the checksum trailer), which HDF5's fletcher32 does not
#    cover. RANGES (default build/h5_raw_ranges) maps the chunks;
#    BITFLIP_WHERE=all flips anywhere in the file (chunks too) instead.
#    `job finish` must exit 0 with the reference bytes
#    or exit 3 naming the flipped file; the resumed `simplify --job` must
#    give the reference bytes (or exit 3 naming the manifest, which nothing
#    can rebuild). Any other outcome counts: a different output with exit 0
#    is a silent difference, any other exit code a wrong error.
# Prints one line per trial and a summary; exits 1 on any failure.
# Environment: BIN (default build/meshsimp), INPUT (default
# tests/data/fandisk.off), OPTIONS, SEED, WORK (default a mktemp dir).
set -uo pipefail
cd "$(dirname "$0")/../.."
BIN=${BIN:-$PWD/build/meshsimp}
INPUT=${INPUT:-$PWD/tests/data/fandisk.off}
OPTIONS=${OPTIONS:---ratio 0.1 --region-faces 1500 --threads 2}
KILLS=${KILLS:-24}
SEAM_KILLS=${SEAM_KILLS:-12}
FLIPS=${FLIPS:-12}
BITFLIPS=${BITFLIPS:-2000}
BITFLIP_INPUT=${BITFLIP_INPUT:-$PWD/tests/data/bun_zipper_res4.ply}
BITFLIP_OPTIONS=${BITFLIP_OPTIONS:---ratio 0.3 --region-faces 300 --threads 1}
BITFLIP_WHERE=${BITFLIP_WHERE:-metadata}
RANGES=${RANGES:-$PWD/build/h5_raw_ranges}
SEED=${SEED:-20261215}
WORK=${WORK:-$(mktemp -d /tmp/meshsimp-faults.XXXXXX)}
RANDOM=$SEED
failures=0
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }
now_ms() { date +%s%3N; }

run_job() {  # run_job DIR OUT [--quiet]: the command every trial uses
  # shellcheck disable=SC2086
  "$BIN" simplify "$INPUT" "$2" $OPTIONS --job "$1" --overwrite ${3:-}
}
# The same, replacing the calling (sub)shell: `start_job ... &` makes $! the
# meshsimp process itself, so the SIGKILL reaches it (killing a subshell that
# runs it would leave meshsimp running on).
start_job() {
  # shellcheck disable=SC2086
  exec "$BIN" simplify "$INPUT" "$2" $OPTIONS --job "$1" --overwrite --quiet 2>/dev/null
}

mkdir -p "$WORK"
ref="$WORK/reference.ply"
t0=$(now_ms)
run_job "$WORK/ref_job" "$ref" --quiet || { echo "reference run failed" >&2; exit 1; }
T=$(( $(now_ms) - t0 ))
echo "reference: $(stat -c %s "$ref") bytes in $T ms ($INPUT, $OPTIONS)" >&2

# 1. Kills.
killed=0
for ((i = 1; i <= KILLS; i++)); do
  dir="$WORK/kill_$i" out="$WORK/kill_$i.ply"
  rm -rf "$dir" "$out"
  delay=$(( RANDOM * 32768 + RANDOM ))
  delay=$(( delay % (T + 1) ))
  kills=0
  for round in 1 2; do
    start_job "$dir" "$out" &
    pid=$!
    sleep "$(printf '%d.%03d' $((delay / 1000)) $((delay % 1000)))"
    if kill -KILL "$pid" 2>/dev/null; then
      wait "$pid" 2>/dev/null
      kills=$((kills + 1))
      # Killed after the rename (while exiting), the output is complete.
      [ -e "$out" ] && ! cmp -s "$out" "$ref" && fail "trial $i: a partial output exists after a kill at $delay ms"
    else
      wait "$pid"
      break
    fi
    # A second kill in half the trials, early in the resumed run.
    [ $((RANDOM % 2)) -eq 0 ] || break
    delay=$(( delay / 3 ))
  done
  stage=$("$BIN" job status "$dir" 2>/dev/null | grep -E "^  (stage|regions)" | tr -s " " | paste -sd, -)
  cp -r "$dir" "$WORK/kill_$i.before_resume" 2>/dev/null
  run_job "$dir" "$out" --quiet 2>"$WORK/kill_$i.err"
  rc=$?
  killed=$((killed + kills))
  if [ $rc -ne 0 ]; then
    fail "trial $i: resume exit $rc: $(tail -1 "$WORK/kill_$i.err")"
  elif ! cmp -s "$out" "$ref"; then
    fail "trial $i: resumed output differs from the reference"
  else
    echo "kill trial $i: $kills kill(s), last at $delay ms of $T; ${stage:-no job yet}; resumed output identical" >&2
    rm -rf "$WORK/kill_$i.before_resume"
  fi
  rm -rf "$dir"
done

# 1b. Kills in the seam stage.
seam_killed=0
if [ "$SEAM_KILLS" -gt 0 ]; then
  stitched="$WORK/stitched_job"
  rm -rf "$stitched" && cp -r "$WORK/ref_job" "$stitched" && rm -rf "$stitched/seam"
  cp -r "$stitched" "$WORK/seam_t_job"
  t0=$(now_ms)
  "$BIN" job finish "$WORK/seam_t_job" "$WORK/seam_t.ply" --overwrite --quiet || fail "seam reference: job finish failed"
  T2=$(( $(now_ms) - t0 ))
  cmp -s "$WORK/seam_t.ply" "$ref" || fail "seam reference: job finish differs from the one-shot run"
  rounds=$(find "$WORK/seam_t_job/seam" -name 'round_*_piece_*' 2>/dev/null | wc -l)
  echo "seam stage: $T2 ms, $rounds cell pieces" >&2
  for ((i = 1; i <= SEAM_KILLS; i++)); do
    dir="$WORK/seam_kill_$i" out="$WORK/seam_kill_$i.ply"
    rm -rf "$dir" "$out" && cp -r "$stitched" "$dir"
    delay=$(( (RANDOM * 32768 + RANDOM) % (T2 + 1) ))
    kills=0
    for round in 1 2; do
      ( exec "$BIN" job finish "$dir" "$out" --overwrite --quiet 2>/dev/null ) &
      pid=$!
      sleep "$(printf '%d.%03d' $((delay / 1000)) $((delay % 1000)))"
      if kill -KILL "$pid" 2>/dev/null; then
        wait "$pid" 2>/dev/null
        kills=$((kills + 1))
        [ -e "$out" ] && ! cmp -s "$out" "$ref" && fail "seam trial $i: a partial output exists after a kill at $delay ms"
      else
        wait "$pid"
        break
      fi
      [ $((RANDOM % 2)) -eq 0 ] || break
      delay=$(( delay / 3 ))
    done
    left=$(find "$dir/seam" -name '*.h5' 2>/dev/null | wc -l)
    "$BIN" job finish "$dir" "$out" --overwrite --quiet 2>"$WORK/seam_kill_$i.err"
    rc=$?
    seam_killed=$((seam_killed + kills))
    if [ $rc -ne 0 ]; then
      fail "seam trial $i: resume exit $rc: $(tail -1 "$WORK/seam_kill_$i.err")"
    elif ! cmp -s "$out" "$ref"; then
      fail "seam trial $i: resumed output differs from the reference"
    else
      echo "seam kill trial $i: $kills kill(s), last at $delay ms of $T2; $left seam files kept; resumed output identical" >&2
    fi
    rm -rf "$dir"
  done
fi

# 2. Byte flips in region and result files.
detected=0 harmless=0
for ((i = 1; i <= FLIPS; i++)); do
  dir="$WORK/flip_$i" out="$WORK/flip_$i.ply"
  rm -rf "$dir"
  cp -r "$WORK/ref_job" "$dir"
  mapfile -t files < <(find "$dir/regions" "$dir/results" -name '*.h5' | sort)
  f=${files[$((RANDOM % ${#files[@]}))]}
  size=$(stat -c %s "$f")
  for k in 1 2 3 4; do
    off=$(( (RANDOM * 32768 + RANDOM) % size ))
    printf "\\x$(printf %02x $((RANDOM % 256)))" | dd of="$f" bs=1 seek="$off" conv=notrunc status=none
  done
  status=$("$BIN" job status "$dir" 2>&1)
  run_job "$dir" "$out" 2>"$WORK/flip_$i.err"
  rc=$?
  if echo "$status" | grep -q damaged || grep -Eq "damaged|partitioning again" "$WORK/flip_$i.err"; then
    detected=$((detected + 1)) verdict="damage detected"
  else
    harmless=$((harmless + 1)) verdict="still verifies (flip in unused bytes)"
  fi
  if [ $rc -ne 0 ]; then
    fail "flip $i ($f): rerun exit $rc: $(tail -1 "$WORK/flip_$i.err")"
  elif ! cmp -s "$out" "$ref"; then
    fail "flip $i ($f): output differs from the reference ($verdict)"
  else
    echo "flip trial $i: ${f#"$dir"/}: $verdict; rerun output identical" >&2
  fi
  rm -rf "$dir"
done

# 3. Disk full (root only: needs mount).
disk="not run (needs root)"
if [ "$(id -u)" -eq 0 ] && command -v mount >/dev/null; then
  mnt="$WORK/tmpfs"
  mkdir -p "$mnt"
  half_kb=$(( $(du -sk "$WORK/ref_job" | cut -f1) / 2 ))  # room for half of a complete job
  if mount -t tmpfs -o size=${half_kb}k tmpfs "$mnt" 2>/dev/null; then
    run_job "$mnt/job" "$WORK/full.ply" 2>"$WORK/full.err"
    rc=$?
    if [ $rc -eq 4 ] && grep -q "No space left on device" "$WORK/full.err" && [ ! -e "$WORK/full.ply" ]; then
      cp -r "$mnt/job" "$WORK/full_job"
      umount "$mnt"
      if run_job "$WORK/full_job" "$WORK/full.ply" 2>/dev/null && cmp -s "$WORK/full.ply" "$ref"; then
        disk="exit 4 with 'No space left on device', resumed to identical output"
      else
        fail "disk full: resume after freeing space did not give the reference"
        disk="resume failed"
      fi
    elif [ $rc -eq 0 ]; then
      umount "$mnt"
      disk="not triggered (the job fit in ${half_kb} KiB)"
    else
      umount "$mnt"
      fail "disk full: exit $rc: $(tail -1 "$WORK/full.err")"
      disk="wrong error"
    fi
  else
    disk="not run (mount failed)"
  fi
fi

# 4. Single-bit flips in every kind of job file.
bits_ref="$WORK/bits_reference.ply" bits_job="$WORK/bits_job"
bit_caught=0 bit_identical=0 bit_silent=0 bit_wrong=0
bits_run() {  # bits_run DIR OUT: the resumed one-shot command
  # shellcheck disable=SC2086
  "$BIN" simplify "$BITFLIP_INPUT" "$2" $BITFLIP_OPTIONS --job "$1" --overwrite --quiet
}
declare -A raw_ranges  # file -> "OFFSET LENGTH ..." of its chunks (empty: none, or not mapped)
metadata_bytes=0 all_bytes=0
if [ "$BITFLIPS" -gt 0 ]; then
  bits_run "$bits_job" "$bits_ref" || { echo "bit-flip reference run failed" >&2; exit 1; }
  mapfile -t bit_files < <(cd "$bits_job" && find . -name '*.h5' | sed 's|^\./||' | sort)
  if [ "$BITFLIP_WHERE" = metadata ]; then
    [ -x "$RANGES" ] || { echo "RANGES=$RANGES is not built (cmake --build build --target h5_raw_ranges)" >&2; exit 1; }
    for rel in "${bit_files[@]}"; do
      raw_ranges[$rel]=$("$RANGES" "$bits_job/$rel" | tr '\n' ' ') || { echo "cannot map $rel" >&2; exit 1; }
      size=$(stat -c %s "$bits_job/$rel") raw=0
      read -ra r <<<"${raw_ranges[$rel]}"
      for ((k = 1; k < ${#r[@]}; k += 2)); do raw=$((raw + r[k])); done
      all_bytes=$((all_bytes + size)) metadata_bytes=$((metadata_bytes + size - raw))
    done
  fi
fi
in_raw() {  # in_raw REL OFFSET: whether OFFSET lies in a chunk of REL
  local -a r
  read -ra r <<<"${raw_ranges[$1]:-}"
  for ((k = 0; k < ${#r[@]}; k += 2)); do
    [ "$2" -ge "${r[k]}" ] && [ "$2" -lt $((r[k] + r[k + 1])) ] && return 0
  done
  return 1
}
for ((i = 1; i <= BITFLIPS; i++)); do
  dir="$WORK/bit_$i"
  rm -rf "$dir"
  cp -r "$bits_job" "$dir"
  rel=${bit_files[$((RANDOM % ${#bit_files[@]}))]}
  f="$dir/$rel" name=${rel##*/}
  size=$(stat -c %s "$f")
  off=$(( (RANDOM * 32768 + RANDOM) % size )) bit=$((RANDOM % 8))
  while [ "$BITFLIP_WHERE" = metadata ] && in_raw "$rel" "$off"; do off=$(( (RANDOM * 32768 + RANDOM) % size )); done
  byte=$(od -An -tu1 -j "$off" -N1 "$f" | tr -d ' ')
  # shellcheck disable=SC2059
  printf "\\x$(printf %02x $((byte ^ (1 << bit))))" | dd of="$f" bs=1 seek="$off" conv=notrunc status=none
  where="flip $i: $rel byte $off bit $bit"
  "$BIN" job finish "$dir" "$dir/finish.ply" --quiet 2>"$dir/finish.err"
  rc=$?
  if [ $rc -eq 0 ] && cmp -s "$dir/finish.ply" "$bits_ref"; then
    bit_identical=$((bit_identical + 1))
  elif [ $rc -eq 0 ]; then
    bit_silent=$((bit_silent + 1)) && fail "$where: job finish exit 0 with a different output"
  elif [ $rc -eq 3 ] && grep -q "$name" "$dir/finish.err"; then
    bit_caught=$((bit_caught + 1))
  else
    bit_wrong=$((bit_wrong + 1)) && fail "$where: job finish exit $rc: $(tail -1 "$dir/finish.err")"
  fi
  bits_run "$dir" "$dir/resumed.ply" 2>"$dir/resume.err"
  rc=$?
  if [ $rc -eq 0 ] && ! cmp -s "$dir/resumed.ply" "$bits_ref"; then
    bit_silent=$((bit_silent + 1)) && fail "$where: resumed run exit 0 with a different output"
  elif [ $rc -ne 0 ] && ! { [ $rc -eq 3 ] && [ "$name" = manifest.h5 ] && grep -q "$name" "$dir/resume.err"; }; then
    bit_wrong=$((bit_wrong + 1)) && fail "$where: resumed run exit $rc: $(tail -1 "$dir/resume.err")"
  fi
  rm -rf "$dir"
done
where_text="anywhere in the file"
[ "$BITFLIP_WHERE" = metadata ] && where_text="in the metadata (outside the datasets' chunks: $metadata_bytes of the $all_bytes bytes)"
[ "$BITFLIPS" -gt 0 ] && echo "bit flips: $BITFLIPS single-bit flips $where_text over ${#bit_files[@]} files of $BITFLIP_INPUT ($BITFLIP_OPTIONS): job finish: $bit_caught exit 3 naming the file, $bit_identical identical output; $bit_silent silent differences, $bit_wrong wrong errors (finish or resume)" >&2

echo "fault injection: $KILLS kill trials ($killed kills), $SEAM_KILLS seam-stage kill trials ($seam_killed kills), $FLIPS flip trials ($detected detected, $harmless harmless), $BITFLIPS bit flips ($bit_silent silent, $bit_wrong wrong errors), disk full: $disk; $failures failure(s); work dir $WORK" >&2
[ $failures -eq 0 ] && rm -rf "$WORK"
[ $failures -eq 0 ]
