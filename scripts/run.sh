#!/usr/bin/env bash
# The main job on the embedded default: installs what is missing, builds, then runs `fabkit demo`
# (a bundled procedural shape) and prints its `fabkit info` report.
# Usage: scripts/run.sh [OUT_DIR]   (default: out/demo)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
out=${1:-"$here/out/demo"}
bash scripts/setup.sh
bash scripts/build.sh "$here/build" >/dev/null
mkdir -p "$(dirname "$out")"
"$here/build/apps/fabkit/fabkit" demo -o "$out"
"$here/build/apps/fabkit/fabkit" info "$out/demo.off"
# Elastic textures: enumerate the 1 205 printable-candidate truss topologies of thesis §5.3.
"$here/build/apps/fabkit/fabkit" texture enumerate -q -o "$out/texture"
echo "texture: $(grep -o '"topologies": [0-9]*' "$out/texture/report.json" | head -1) in $out/texture"
