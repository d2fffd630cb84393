#!/usr/bin/env bash
# Builds a texture library on a Slurm cluster: every stage (coarse sweep, fine sweep, lookup map,
# frontier rounds) runs as an N-task job array of `fabkit texture library build --shard K/N`, one
# array after the other, then one local run merges the shards into LIB/library.json.
#
# Usage: scripts/slurm/library.sh LIB N [build options, e.g. --variants 6 --grid 12 8]
#   FABKIT       the fabkit binary, reachable from the compute nodes (default: fabkit on PATH)
#   SBATCH_ARGS  extra sbatch arguments (partition, time limit, ...), e.g. "-p long -t 2:00:00"
# LIB must be on a file system every node sees. A task that dies (node failure, scancel, time
# limit) leaves no shard file; running this script again resubmits the arrays, and shards
# already on disk return at once, so only the missing work runs again.
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 LIB N [fabkit texture library build options]" >&2
  exit 2
fi
lib=$1
shards=$2
shift 2
fabkit=${FABKIT:-fabkit}
case $shards in '' | *[!0-9]* | 0) echo "$0: N must be a positive number, not '$shards'" >&2; exit 2 ;; esac
mkdir -p "$lib/slurm-logs"
# One array per stage (coarse, fine, map, frontier-1, ...: at most 3 + --frontier-rounds, 6 by
# default), plus rounds for tasks lost on the way.
for round in $(seq 1 10); do
  [ -f "$lib/library.json" ] && break
  # shellcheck disable=SC2086
  sbatch --wait --array=0-$((shards - 1)) --job-name=fabkit-library ${SBATCH_ARGS:-} \
    --output="$lib/slurm-logs/%A_%a.out" \
    --wrap="exec '$fabkit' texture library build -q -o '$lib' --shard \$SLURM_ARRAY_TASK_ID/$shards $*" ||
    echo "$0: round $round: some tasks failed; resubmitting what is missing" >&2
done
# Merge (and redo, here, anything still missing).
"$fabkit" texture library build -o "$lib" --shards "$shards" "$@"
