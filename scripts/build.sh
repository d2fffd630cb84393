#!/usr/bin/env bash
# Configure and build fabkit (Release, ccache, Ninja). Usage: scripts/build.sh [BUILD_DIR] [cmake args...]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-"$here/build"}
shift || true
jobs=${FABKIT_JOBS:-$(nproc)}
export CCACHE_DIR=${CCACHE_DIR:-"$HOME/.cache/ccache"}
# Paths relative to the checkout, so every clone (CI clones anew) shares one cache.
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-"$here"}
# With -g (the sanitizer build) ccache also hashes the working directory, which differs per clone
# and made every fresh clone rebuild the sanitizer tree from nothing; the CMake flags map the
# checkout's path out of the debug info instead (-fdebug-prefix-map).
export CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-1}
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$build" -j "$jobs"
