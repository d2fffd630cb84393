#!/usr/bin/env bash
# The main job on the embedded default: installs what is missing, builds, then runs `fabkit demo`
# (a bundled procedural shape) and prints its `fabkit info` report, then the elastic-texture steps:
# enumerate the pattern topologies, tile a pattern into a printable block, homogenize two patterns;
# then mesh joinery (field and waffle) and a FlexMold on hand.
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
# Inflate, mesh and tile the simple cubic "cross" pattern into a printable 3x3x1 block (STL, 3MF),
# then its homogenized elasticity and that of the bcc pattern (examples/patterns/).
"$here/build/apps/fabkit/fabkit" texture tile examples/patterns/cross.json --cells 3x3x1 -o "$out/tile-cross" 2>&1 |
  tail -n 1
for p in cross bcc; do
  "$here/build/apps/fabkit/fabkit" texture homogenize "examples/patterns/$p.json" -o "$out/homogenize-$p" 2>&1 |
    tail -n 1
done
# Mesh joinery: hand.off (from libcgal-demo) as laser-cut interlocking slices on 600x400 mm sheets
# (SVG + DXF) with the assembly order and a 3D preview: field-aligned ribbons, then the waffle
# baseline.
for m in field waffle; do
  "$here/build/apps/fabkit/fabkit" joinery data/meshes/hand.off --method "$m" -o "$out/joinery-hand-$m" 2>&1 | tail -n 1
done
# FlexMolds: hand.off as a 100 mm cast: a flexible TPU mold with cuts placed by simulated
# extraction, air vents and a pour hole (mold.stl/.3mf in casting orientation, cuts.obj,
# preview.glb, report.json).
"$here/build/apps/fabkit/fabkit" flexmold data/meshes/hand.off -o "$out/flexmold-hand" 2>&1 | tail -n 1
