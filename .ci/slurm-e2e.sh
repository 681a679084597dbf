#!/usr/bin/env bash
# A real one-node Slurm cluster, end to end (issue #13): starts munged, slurmctld and slurmd,
# submits the job array of docs/cluster.md (`gimbal verify --shard I/N`) and the
# `--dependency=afterok` merge job, and checks that the merge equals an unsharded run, byte for
# byte. Then kills one array task mid-run, resubmits that index alone, merges again and checks
# again. Stops the daemons it started by their PIDs.
#
# Usage: GIMBAL=/path/to/gimbal .ci/slurm-e2e.sh   (run by
#   `cargo test -p gimbal-cli --test cli -- --ignored slurm`, which .ci/run calls)
# Needs root and Debian's slurm-wlm and munge (.ci/run installs them). Without them it exits 77
# (skipped), except under CI=true, where it fails. Configuration after
# /work/shared/notes/slurm-single-node.md (Debian 12, Slurm 22.05).
set -euo pipefail

GIMBAL=${GIMBAL:?set GIMBAL to the gimbal binary}
GIMBAL=$(readlink -f "$GIMBAL")
N=3            # shards
# 600 runs: a shard of 200 takes several CPU seconds even on an idle machine, so the task killed
# below is still running when scancel reaches it.
RUNS=${SLURM_E2E_RUNS:-600}

skip() {
  if [ "${CI:-}" = "true" ]; then
    echo "slurm-e2e: FAIL (CI=true, cannot run): $*" >&2
    exit 1
  fi
  echo "slurm-e2e: skipped: $*" >&2
  exit 77
}
[ "$(id -u)" = 0 ] || skip "needs root to start munged, slurmctld and slurmd"
for t in munged slurmctld slurmd sbatch squeue sinfo scancel; do
  command -v "$t" >/dev/null || [ -x "/usr/sbin/$t" ] || skip "$t not installed (apt-get install slurm-wlm munge)"
done
export PATH="$PATH:/usr/sbin"
for d in munged slurmctld slurmd; do
  if pgrep -x "$d" >/dev/null; then skip "a $d is already running (not started by this test)"; fi
done

WORK=$(mktemp -d /tmp/gimbal-slurm-e2e.XXXXXX)
H=$(hostname -s)
STARTED=()          # PIDs of the daemons this script started
cleanup() {
  local rc=$?
  for pid in "${STARTED[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${STARTED[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  if [ $rc -ne 0 ]; then
    echo "--- slurmctld.log"; tail -n 30 "$WORK/log/slurmctld.log" 2>/dev/null || true
    echo "--- slurmd.log"; tail -n 30 "$WORK/log/slurmd.log" 2>/dev/null || true
    for f in "$WORK"/run/logs/*; do echo "--- $f"; tail -n 20 "$f"; done 2>/dev/null || true
  else
    rm -rf "$WORK"
  fi
  exit $rc
}
trap cleanup EXIT
fail() { echo "slurm-e2e: FAIL: $*" >&2; exit 1; }
wait_for() { # wait_for SECONDS DESCRIPTION COMMAND...
  local secs=$1 what=$2; shift 2
  for _ in $(seq $((secs * 5))); do "$@" && return 0; sleep 0.2; done
  fail "timed out after ${secs} s waiting for $what"
}

# --- munge
mkdir -p /run/munge "$WORK/log" "$WORK/spool/ctld" "$WORK/spool/d"
[ -f /etc/munge/munge.key ] || mungekey -c
chown munge:munge /etc/munge/munge.key /run/munge
chmod 400 /etc/munge/munge.key
rm -f /run/munge/munged.pid
su -s /bin/sh munge -c "munged --pid-file=/run/munge/munged.pid"
wait_for 10 "munged's PID file" test -s /run/munge/munged.pid
STARTED+=("$(cat /run/munge/munged.pid)")
munge -n | unmunge >/dev/null || fail "munge does not work"

# --- slurm, configured in $WORK (the system's /etc/slurm is left alone)
export SLURM_CONF="$WORK/slurm.conf"
cat > "$SLURM_CONF" <<CONF
ClusterName=gimbal-ci
SlurmctldHost=$H
SlurmUser=root
AuthType=auth/munge
StateSaveLocation=$WORK/spool/ctld
SlurmdSpoolDir=$WORK/spool/d
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MinJobAge=600
SlurmctldLogFile=$WORK/log/slurmctld.log
SlurmdLogFile=$WORK/log/slurmd.log
NodeName=$H CPUs=$(nproc) RealMemory=4000 State=UNKNOWN
PartitionName=debug Nodes=$H Default=YES MaxTime=INFINITE State=UP
CONF
printf 'CgroupPlugin=cgroup/v1\nIgnoreSystemd=yes\n' > "$WORK/cgroup.conf"
slurmctld -f "$SLURM_CONF"
wait_for 20 "slurmctld's PID file" test -s "$WORK/slurmctld.pid"
STARTED+=("$(cat "$WORK/slurmctld.pid")")
slurmd -f "$SLURM_CONF"
wait_for 20 "slurmd's PID file" test -s "$WORK/slurmd.pid"
STARTED+=("$(cat "$WORK/slurmd.pid")")
node_idle() { sinfo -h -o %T 2>/dev/null | grep -qx idle; }
wait_for 60 "the node to be idle (sinfo)" node_idle
echo "slurm-e2e: one-node cluster up on $H ($(nproc) CPUs), daemons ${STARTED[*]}"

# --- the documented job: an array of verify shards, then the afterok merge
RUN="$WORK/run"
mkdir -p "$RUN/logs"
cd "$RUN"
"$GIMBAL" design --out design.json >/dev/null
VERIFY=(verify --design design.json --runs "$RUNS" --seed 42 --grid 5 --theta-grid 1)
cat > verify.sbatch <<SB
#!/bin/bash
#SBATCH --job-name=gimbal-verify
#SBATCH --array=1-$N
#SBATCH --cpus-per-task=1
#SBATCH --time=00:10:00
#SBATCH --output=logs/verify-%A_%a.out
set -euo pipefail
N=$N
OUT=\${SHARDS:-shards}
"$GIMBAL" ${VERIFY[*]} \\
    --shard "\${SLURM_ARRAY_TASK_ID}/\${N}" --threads "\${SLURM_CPUS_PER_TASK}" \\
    --out "\$OUT/\${SLURM_ARRAY_TASK_ID}"
SB

gone() { [ -z "$(squeue -h -j "$1" 2>/dev/null)" ]; }

jid=$(sbatch --parsable verify.sbatch)
mid=$(sbatch --parsable --dependency=afterok:"$jid" --job-name=gimbal-merge --output=logs/merge-%j.out \
  --wrap "\"$GIMBAL\" merge shards/* --out merged || [ \$? -eq 3 ]")
echo "slurm-e2e: array job $jid ($N tasks), merge job $mid (afterok:$jid)"
# the unsharded reference, run here while Slurm works
"$GIMBAL" "${VERIFY[@]}" --out single >/dev/null || [ $? -eq 3 ]
wait_for 300 "job $mid" gone "$mid"
[ -f merged/manifest.json ] || fail "the merge job wrote no merged/manifest.json (logs/merge-$mid.out: $(cat logs/merge-"$mid".out 2>/dev/null))"
for f in runs.csv grid.csv manifest.json summary.json; do
  cmp single/$f merged/$f || fail "merged/$f differs from the unsharded run's"
done
echo "slurm-e2e: merge of the $N array tasks equals the unsharded run (runs.csv, grid.csv, manifest.json, summary.json)"

# --- kill one task mid-run, resubmit that index alone, merge again
jid2=$(SHARDS=shards2 sbatch --parsable --export=ALL,SHARDS=shards2 verify.sbatch)
running() { squeue -h -j "${jid2}_2" -t R 2>/dev/null | grep -q .; }
wait_for 120 "task ${jid2}_2 to run" running
scancel "${jid2}_2"
wait_for 120 "job $jid2" gone "$jid2"
echo "slurm-e2e: killed task ${jid2}_2 while running (scancel)"
if [ -f shards2/2/runs.csv ] && [ -f shards2/2/manifest.json ]; then
  fail "task 2 finished before it was killed: make the runs longer (SLURM_E2E_RUNS)"
fi
# an attempt to merge now must be refused
if "$GIMBAL" merge shards2/* --out merged2 2>/dev/null; then fail "merge accepted a killed shard"; fi
jid3=$(sbatch --parsable --array=2 --export=ALL,SHARDS=shards2 verify.sbatch)
mid2=$(sbatch --parsable --dependency=afterok:"$jid3" --job-name=gimbal-merge --output=logs/merge-%j.out \
  --wrap "\"$GIMBAL\" merge shards2/* --out merged2 || [ \$? -eq 3 ]")
echo "slurm-e2e: resubmitted index 2 as job $jid3, merge job $mid2 (afterok:$jid3)"
wait_for 300 "job $mid2" gone "$mid2"
for f in runs.csv grid.csv manifest.json summary.json; do
  cmp single/$f merged2/$f || fail "after the resubmission, merged2/$f differs from the unsharded run's"
done
echo "slurm-e2e: after killing task 2 and resubmitting it alone, the merge still equals the unsharded run"
echo "slurm-e2e: PASS"
