#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The Slurm array script of `meshsimp job script slurm` on fandisk (9 regions,
# 4 array tasks) against the single-process `meshsimp simplify --job` bytes.
#   --sbatch   a real single-node Slurm: starts munged, slurmctld and slurmd
#              (root, private config, sockets and ports under a temp dir),
#              submits the script with sbatch, waits for the array and the
#              dependent stitch+finish job, stops the daemons. .ci/run calls this.
#   --emulate  no scheduler: runs the script's array tasks in parallel with
#              SLURM_ARRAY_TASK_ID set, then its finish step (ctest
#              cluster.slurm_script_emulated).
# Usage: run_slurm_test.sh --sbatch|--emulate MESHSIMP DATA_DIR. Exit 77 = skipped.
set -uo pipefail
mode=$1 meshsimp=$2 data=$3
tmp=$(mktemp -d "${TMPDIR:-/tmp}/meshsimp_slurm_test.XXXXXX")
daemons=()
cleanup() {
  for pid in "${daemons[@]}"; do kill "$pid" 2>/dev/null; done
  sleep 1
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; for f in "$tmp"/job/slurm-*.log "$tmp"/slurm/log/*; do [ -f "$f" ] && { echo "--- $f"; tail -20 "$f"; }; done; exit 1; }
input="$data/fandisk.off" options=(--ratio 0.1 --region-faces 1500)

"$meshsimp" simplify "$input" "$tmp/ref.ply" "${options[@]}" --job "$tmp/ref_job" --threads 1 -q || fail "reference run"
"$meshsimp" job partition "$input" "$tmp/job" "${options[@]}" -q || fail "partition"
"$meshsimp" job script slurm "$tmp/job" --array-size 4 --time 00:10:00 --cpus-per-task 1 --output "$tmp/out.ply" \
  > "$tmp/job.sbatch" || fail "job script slurm"
grep -q '^#SBATCH --array=0-3$' "$tmp/job.sbatch" || fail "no 4-task array in the script"

case "$mode" in
  --emulate)
    pids=()
    for t in 0 1 2 3; do SLURM_ARRAY_TASK_ID=$t bash "$tmp/job.sbatch" >"$tmp/task$t.log" 2>&1 & pids+=($!); done
    for i in "${!pids[@]}"; do wait "${pids[$i]}" || { cat "$tmp/task$i.log"; fail "task $i exit $?"; }; done
    "$meshsimp" job status "$tmp/job" | grep -q "regions 9/9 done" || fail "the 4 tasks did not cover the 9 regions"
    bash "$tmp/job.sbatch" finish >"$tmp/finish.log" 2>&1 || { cat "$tmp/finish.log"; fail "finish step"; } ;;
  --sbatch)
    for tool in munged slurmctld slurmd sbatch squeue; do
      command -v "$tool" >/dev/null || { echo "SKIP: $tool not installed (bash scripts/install-deps.sh --with-slurm installs Slurm and munge)"; exit 77; }
    done
    [ "$(id -u)" = 0 ] || { echo "SKIP: starting Slurm daemons needs root"; exit 77; }
    s="$tmp/slurm"; mkdir -p "$s/state" "$s/spool" "$s/log"; chmod 700 "$s"
    dd if=/dev/urandom of="$s/munge.key" bs=1024 count=1 status=none; chmod 400 "$s/munge.key"
    munged --force --socket="$s/munge.sock" --key-file="$s/munge.key" --pid-file="$s/munged.pid" \
      --log-file="$s/log/munged.log" --seed-file="$s/munged.seed" || fail "munged did not start"
    daemons+=("$(cat "$s/munged.pid")")
    host=$(hostname -s) port=$((20000 + $$ % 20000))
    cat > "$s/slurm.conf" <<CONF
ClusterName=meshsimptest
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
AuthType=auth/munge
AuthInfo=socket=$s/munge.sock
StateSaveLocation=$s/state
SlurmdSpoolDir=$s/spool
SlurmctldPidFile=$s/slurmctld.pid
SlurmdPidFile=$s/slurmd.pid
SlurmctldLogFile=$s/log/slurmctld.log
SlurmdLogFile=$s/log/slurmd.log
SlurmctldPort=$port
SlurmdPort=$((port + 1))
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
    export SLURM_CONF="$s/slurm.conf"
    slurmctld || fail "slurmctld did not start"
    sleep 1; daemons+=("$(cat "$s/slurmctld.pid")")
    slurmd || fail "slurmd did not start"
    sleep 1; daemons+=("$(cat "$s/slurmd.pid")")
    for _ in $(seq 60); do sinfo -h -o %T 2>/dev/null | grep -q idle && break; sleep 1; done
    sinfo -h -o %T | grep -q idle || fail "the node did not become idle: $(sinfo 2>&1)"
    job=$(cd "$tmp" && sbatch --parsable "$tmp/job.sbatch") || fail "sbatch"
    echo "submitted array job $job"
    for _ in $(seq 600); do [ -z "$(squeue -h -o %i)" ] && break; sleep 1; done
    [ -z "$(squeue -h -o %i)" ] && [ -e "$tmp/out.ply" ] || fail "jobs still queued or no output after 600 s: $(squeue)"
    ls "$tmp"/job/slurm-*_[0-3].log >/dev/null && ls "$tmp"/job/slurm-*-finish.log >/dev/null || fail "missing task logs" ;;
  *) echo "usage: $0 --sbatch|--emulate MESHSIMP DATA_DIR"; exit 2 ;;
esac
cmp "$tmp/ref.ply" "$tmp/out.ply" || fail "the array job's output differs from the single-process output"
echo "PASS ($mode)"
