#!/usr/bin/env bash
# Shows that a change left fabkit's outputs unchanged: builds BASE (a commit, default HEAD) in a
# git worktree beside the checkout and the working tree as it is, runs the README's demo models
# (scripts/run.sh: demo, texture enumerate / tile / homogenize, joinery field and waffle and
# flexmold on hand) with both binaries, and compares every output file byte for byte; report.json
# is compared as JSON without what a run cannot repeat (timings, memory, commit, command line).
# Usage: scripts/same-outputs.sh [BASE]      (exit 0: identical; 1: they differ)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
base=${1:-HEAD}
work=${FABKIT_SAME_OUTPUTS_DIR:-"$here/.same-outputs"}
mkdir -p "$work"
bash scripts/setup.sh
rev=$(git rev-parse --short=12 "$base")
if [ ! -d "$work/base-src" ]; then git worktree add --detach "$work/base-src" "$rev" >/dev/null; fi
git -C "$work/base-src" checkout -q --detach "$rev"
ln -sfn "$here/data" "$work/base-src/data"
echo "same-outputs: building $rev and the working tree" >&2
bash "$work/base-src/scripts/build.sh" "$work/base-build" -DFABKIT_BUILD_TESTS=OFF >/dev/null
bash scripts/build.sh "$work/new-build" -DFABKIT_BUILD_TESTS=OFF >/dev/null
runs=(
  "demo"
  "texture enumerate"
  "texture tile examples/patterns/cross.json --cells 3x3x1"
  "texture homogenize examples/patterns/cross.json"
  "texture homogenize examples/patterns/bcc.json"
  "joinery data/meshes/hand.off --method field"
  "joinery data/meshes/hand.off --method waffle"
  "flexmold data/meshes/hand.off"
)
for side in base new; do
  rm -rf "${work:?}/$side-out"
  mkdir -p "$work/$side-out"
  for k in "${!runs[@]}"; do
    echo "same-outputs: $side: fabkit ${runs[$k]}" >&2
    # shellcheck disable=SC2086
    "$work/$side-build/apps/fabkit/fabkit" ${runs[$k]} -q -o "$work/$side-out/run$k" >/dev/null
  done
done
python3 "$here/scripts/compare_outputs.py" "$work/base-out" "$work/new-out"
