#!/usr/bin/env bash
# Slow test: a texture library built as Slurm job arrays equals the single-process build entry
# for entry, even when a task is killed midway and resubmitted. Starts a single-node Slurm on
# this machine (munged, slurmctld, slurmd as root, private configuration, sockets and state in
# a temporary folder), runs the coarse sweep of a small library as a 4-task array, cancels task 1
# while it runs, resubmits it, lets scripts/slurm/library.sh do the remaining stages, and
# compares library.json with `texture library build --threads 1`.
# Usage: test_library_array.sh FABKIT SOURCE_DIR. Exit 77 (skipped) without root or Slurm,
# unless CI is set, when that is a failure.
set -euo pipefail
fabkit=$1
src=$2
missing() {
  echo "test_library_array: $1" >&2
  if [ -n "${CI:-}" ]; then exit 1; fi
  exit 77
}
[ "$(id -u)" = 0 ] || missing "needs root to start slurmd"
for p in munged slurmctld slurmd sbatch squeue scancel; do
  command -v $p >/dev/null || missing "$p not found (Debian packages slurm-wlm and munge, scripts/setup.sh)"
done

t=$(mktemp -d /tmp/fabkit-slurm.XXXXXX)
chmod 755 "$t"
cleanup() {
  [ -f "$t/slurmd.pid" ] && kill "$(cat "$t/slurmd.pid")" 2>/dev/null || true
  [ -f "$t/slurmctld.pid" ] && kill "$(cat "$t/slurmctld.pid")" 2>/dev/null || true
  [ -f "$t/munged.pid" ] && kill "$(cat "$t/munged.pid")" 2>/dev/null || true
  sleep 1
  rm -rf "$t"
}
trap cleanup EXIT

# munge with its own key, socket and files.
mkdir -p "$t/munge"
chmod 700 "$t/munge"
dd if=/dev/urandom of="$t/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$t/munge/munge.key"
munged --force --socket="$t/munge/socket" --key-file="$t/munge/munge.key" --pid-file="$t/munged.pid" \
  --log-file="$t/munge/munged.log" --seed-file="$t/munge/seed"

# A free port pair for slurmctld and slurmd.
port=$(( 20000 + RANDOM % 20000 ))
node=$(hostname -s)
cpus=$(nproc)
mkdir -p "$t/state" "$t/spool"
cat > "$t/slurm.conf" <<CONF
ClusterName=fabkittest
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$t/munge/socket
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$t/state
SlurmdSpoolDir=$t/spool
SlurmctldPidFile=$t/slurmctld.pid
SlurmdPidFile=$t/slurmd.pid
SlurmctldLogFile=$t/slurmctld.log
SlurmdLogFile=$t/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
SwitchType=switch/none
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$node Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
CONF
export SLURM_CONF=$t/slurm.conf
slurmctld -f "$t/slurm.conf"
slurmd -f "$t/slurm.conf"
for i in $(seq 1 60); do
  sinfo -h -o %T 2>/dev/null | grep -q idle && break
  sleep 1
done
sinfo -h -o %T | grep -q idle || { cat "$t/slurmctld.log" "$t/slurmd.log" >&2; echo "slurm did not come up" >&2; exit 1; }

small="--topologies 4,36,39,50,53,61,73 --variants 6 --fine-variants 12 --sweep-resolution 10 --fine-resolution 10
       --grid 6 6 --max-iterations 10 --fit-resolution 12 --resolution 12 --seeds 2 --frontier-rounds 1"
lib=$t/lib
mkdir -p "$lib"
# shellcheck disable=SC2086
task="exec '$fabkit' texture library build -q -o '$lib' --shard \$SLURM_ARRAY_TASK_ID/4 $(echo $small)"

# 1. The coarse sweep as a 4-task array; task 1 is cancelled while it runs.
job=$(sbatch --parsable --array=0-3 --output="$t/%A_%a.out" --wrap="$task")
for i in $(seq 1 600); do
  state=$(squeue -h -j "${job}_1" -o %T 2>/dev/null || true)
  [ "$state" = RUNNING ] && break
  sleep 0.05
done
[ "$state" = RUNNING ] || { echo "task 1 never ran (state '$state')" >&2; exit 1; }
scancel "${job}_1"
while [ -n "$(squeue -h -j "$job" 2>/dev/null)" ]; do sleep 0.2; done
if [ -f "$lib/shards/coarse/shard-1-of-4.json" ]; then
  echo "task 1 finished before it was cancelled: the test did not kill it midway" >&2
  exit 1
fi
for k in 0 2 3; do
  [ -f "$lib/shards/coarse/shard-$k-of-4.json" ] || { cat "$t/${job}_$k.out" >&2; echo "shard $k missing" >&2; exit 1; }
done
echo "cancelled task 1 of job $job midway; shards 0, 2, 3 are on disk"

# 2. Resubmit the killed task alone.
sbatch --wait --array=1 --output="$t/%A_%a.out" --wrap="$task" >/dev/null
[ -f "$lib/shards/coarse/shard-1-of-4.json" ] || { echo "the resubmitted task left no shard" >&2; exit 1; }

# 3. The remaining stages as arrays through the repository's submit script.
# shellcheck disable=SC2086
FABKIT=$fabkit bash "$src/scripts/slurm/library.sh" "$lib" 4 $small

# 4. The single-process build, and the comparison entry for entry.
# shellcheck disable=SC2086
"$fabkit" texture library build -q -o "$t/one" --threads 1 $small
/usr/bin/python3 - "$lib/library.json" "$t/one/library.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
assert a["entries"], "the library has no entries"
for key in ("entries", "coverage", "grid_step"):
    assert a[key] == b[key], f"{key} differ between the Slurm and the single-process build"
for key in ("E_min", "E_max", "nu_min", "nu_max", "topologies", "entries", "targets", "family"):
    assert a["stats"][key] == b["stats"][key], key
print(f"Slurm build equals the single-process build: {len(a['entries'])} entries")
PY
