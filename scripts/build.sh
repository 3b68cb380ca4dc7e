#!/usr/bin/env bash
# Installs what is missing (Debian 12 packages), builds raycast in build/,
# and with --test runs the whole test suite.
#   scripts/build.sh          set up and build
#   scripts/build.sh --test   set up, build and run every test
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake pkg-config libfmt-dev libtbb-dev libcli11-dev nlohmann-json3-dev libpng-dev zlib1g-dev
          libgtest-dev libgmock-dev libbenchmark-dev python3
          pybind11-dev python3-dev python3-numpy python3-pytest
          libsdl2-dev xvfb xauth x11-apps xdotool
          openscad fonts-liberation2  # text() in tests/data/openscad-compat: font = "Liberation Sans"
          zlib1g-dev libtinyxml2-dev  # raycast maze: Tiled maps
          libgdal-dev                 # raycast terrain: GeoTIFF and SRTM height maps
          libopenexr-dev              # OpenEXR outputs (depth, normals, ids, AOVs)
          libgdcm-dev                 # raycast volume: DICOM series
          man-db bash-completion zsh bsdutils)  # tests of the man pages, completions, progress bar (script)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "raycast: installing ${missing[*]}" >&2
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >/dev/null
fi

jobs=$(nproc 2>/dev/null || echo 2)
# Debian's interpreter (it has python3-numpy): python3 first on PATH may be another.
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=/usr/bin/python3 >/dev/null
cmake --build build -j "$jobs"

if [ "${1:-}" = "--test" ]; then
  ctest --test-dir build --output-on-failure -j "$jobs"
fi
