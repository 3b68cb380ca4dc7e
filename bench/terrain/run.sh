#!/usr/bin/env bash
# Terrain benchmarks (docs/benchmarks.md, "Terrain"):
#   1. Voxel Space at 1920x1080 on 2 threads over a generated 2048² map,
#      against a 2-thread memset of the same frame in the same run;
#   2. the column method's depth error against exact mode (table + pictures);
#   3. exact mode's rays per second from 512² to 8192² maps of one extent.
# Usage: bench/terrain/run.sh [BUILD_DIR] [OUT_DIR]
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
out=${2:-bench/terrain/out}
mkdir -p "$out"
raycast=$build/raycast
tool=$build/raycast_terrain_bench

echo "## Voxel Space, 1920x1080, 2 threads, 2048² map (300 frames of a flight)"
for setting in "1 0.004" "1 0.008" "1 0.012" "1 0.016" "1 0.03"; do
  set -- $setting
  "$raycast" terrain --generate 2048 --seed 1 --size 1920x1080 --threads 2 --at 1024,60,330 --pitch -8 \
    --step "$1" --lod "$2" --frames 300 --json
done

echo "## Error table (480x270, pitch 0, generated 1024² maps)"
"$tool" error "$out/compare" 2

echo "## Exact mode scaling (640x360, primary rays, 2 threads)"
"$tool" scaling 2 2
