#!/usr/bin/env bash
# Runs the micro-benchmarks (median of >= 5 repetitions) and the end-to-end CLI runs, and appends
# one section of rows to BENCHMARKS.md: commit, machine, BLAS, median, target and ratio.
# Usage: bench/run.sh [REPETITIONS]   (default 5). Run it on an otherwise idle machine.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
reps=${1:-5}
bash scripts/setup.sh
bash scripts/build.sh "$here/build-bench" -DFABKIT_BUILD_BENCH=ON -DFABKIT_BUILD_TESTS=OFF >/dev/null
load=$(cut -d" " -f1 /proc/loadavg)
results=$(mktemp -d)
for b in bench_io bench_field bench_geodesic bench_texture bench_joinery bench_linalg; do
  echo "bench: $b" >&2
  "$here/build-bench/bench/$b" --benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true \
    --benchmark_format=json >"$results/$b.json"
done
LOAD_BEFORE=$load python3 "$here/bench/report.py" "$results" "$here/build-bench/apps/fabkit/fabkit" "$reps" >>"$here/BENCHMARKS.md"
{
  echo
  echo "### Elastic-texture pipeline (inflate + mesh + homogenize, fabkit texture homogenize PATTERN)"
  echo
  python3 "$here/bench/texture_pipeline.py" "$here/build-bench/apps/fabkit/fabkit" "$reps" \
    "$here"/examples/patterns/{cross,bcc,bccz}.json
} >>"$here/BENCHMARKS.md"
{
  echo
  echo "### FlexMolds pipeline (fabkit flexmold MODEL, defaults)"
  echo
  python3 "$here/bench/flexmold_pipeline.py" "$here/build-bench/apps/fabkit/fabkit" "$reps" \
    "$here"/data/meshes/{hand,bunny00}.off
} >>"$here/BENCHMARKS.md"
echo "bench: appended to BENCHMARKS.md" >&2
