#!/usr/bin/env bash
# A short flight north over a generated island, one PNG a frame (frame0000.png, ...).
# Usage: examples/terrain/fly.sh [RAYCAST] [FRAMES] [OUT_DIR]
set -euo pipefail
raycast=${1:-build/raycast}
frames=${2:-24}
out=${3:-.}
for ((k = 0; k < frames; ++k)); do
  y=$(awk -v k="$k" 'BEGIN { printf "%.3f", 60 + 12 * k }')
  heading=$(awk -v k="$k" -v n="$frames" 'BEGIN { printf "%.3f", 90 + 15 * sin(6.2831853 * k / n) }')
  "$raycast" terrain --generate 1024 --seed 2 --size 480x270 --at "512,$y,240" --facing "$heading" \
    --pitch -9 --roll "$(awk -v h="$heading" 'BEGIN { printf "%.3f", (h - 90) * 0.5 }')" \
    -o "$out/$(printf 'frame%04d.png' "$k")"
done
