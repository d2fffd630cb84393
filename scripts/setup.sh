#!/usr/bin/env bash
# Idempotent set-up for a fresh Debian 12 machine: installs only the Debian packages that are
# missing (pybind11 builds the Python module `fabkit` into build/python, which the tests import
# with Debian's numpy and pytest; prusa-slicer, python3-ezdxf and librsvg2-bin check outputs in
# tests; slurm-wlm and munge run the job-array test of the texture library), then extracts the test models from libcgal-demo into data/ (git-ignored).
# Usage: scripts/setup.sh            (packages + data)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)

packages=(
  build-essential cmake ninja-build ccache pkg-config git python3
  libcgal-dev libcgal-demo libgmp-dev libmpfr-dev libboost-dev
  libeigen3-dev libsuitesparse-dev libopenblas-dev libtbb-dev libceres-dev
  libpolyclipping-dev lib3mf-dev libzip-dev zlib1g-dev libtinygltf-dev nlohmann-json3-dev libcli11-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  pybind11-dev python3-dev python3-numpy python3-pytest
  prusa-slicer python3-ezdxf librsvg2-bin
  slurm-wlm munge
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  sudo_cmd=()
  if [ "$(id -u)" != 0 ]; then sudo_cmd=(sudo); fi
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# Test models (never committed): data/meshes/*.off from libcgal-demo's data.tar.gz.
data_dir="$here/data"
archive=/usr/share/doc/libcgal-dev/data.tar.gz
if [ ! -f "$data_dir/meshes/bunny00.off" ]; then
  if [ ! -f "$archive" ]; then
    echo "setup: $archive not found (is libcgal-demo installed?)" >&2
    exit 2
  fi
  mkdir -p "$data_dir"
  tar -xzf "$archive" -C "$data_dir" --strip-components=1 data/meshes
  echo "setup: extracted $(ls "$data_dir/meshes" | wc -l) meshes into $data_dir/meshes" >&2
fi
