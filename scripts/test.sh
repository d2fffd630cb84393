#!/usr/bin/env bash
# The whole fast test suite, from nothing: installs what is missing, builds (Release) and runs the
# tests, then builds again with ASan+UBSan and runs the same fast suite under the sanitizers (that
# tree leaves out the numerically heavy checks, tests/CMakeLists.txt, and the Python module; the
# run leaves out the longest end-to-end runs, below).
# Usage: scripts/test.sh            (FABKIT_SKIP_SANITIZE=1 to skip the sanitizer pass)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
start=$(date +%s)
bash scripts/setup.sh
bash scripts/build.sh "$here/build"
echo "== fast suite (Release) =="
ctest --test-dir "$here/build" -L fast -j "$(nproc)" --output-on-failure --timeout 600
if [ "${FABKIT_SKIP_SANITIZE:-0}" != 1 ]; then
  echo "== fast suite (ASan+UBSan) =="
  bash scripts/build.sh "$here/build-asan" -DFABKIT_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1"
  # The longest end-to-end runs (5-7 min each instrumented, 2/3 of the sanitizer pass) are left to
  # the Release pass above; a lighter run of each of those pipelines stays here
  # (Cli.FlexmoldMoldStlIsManifoldWithFourPatches, CutOptimizer.SameResultTwiceAndOnAnyThreadCount,
  # Repair.FillsAHoleAndRemovesDebrisAndFlipsInsideOut).
  heavy='^(Cli\.Flexmold(SameInputSameFiles|WithFieldAlignedPatches|OnASphereWritesAClosedMoldAndACompleteReport)'
  heavy+='|CutOptimizer\.(SplitCutsLetTheCubeComeOffInFewerPieces|SphereEndsAsOnePieceWithAShortCut'
  heavy+='|CubeKeepsItsCutsOnTheEdges|CappedCylinderEndsAsOnePiece)|Repair\.CowLosesItsSelfIntersections)$'
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir "$here/build-asan" -L fast -E "$heavy" -j "$(nproc)" --output-on-failure --timeout 1200
fi
echo "test.sh: all green in $(( $(date +%s) - start )) s"
