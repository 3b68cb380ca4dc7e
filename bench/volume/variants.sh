#!/usr/bin/env bash
# What the speed-ups of issue 21 bought, each measured against the others in
# the same run (alternating, medians): the 256³ uint16 phantom at 512x512,
# ct-bone, step 1 voxel, 2 threads, as bench/volume/vtk_compare.sh renders it.
#   bench/volume/variants.sh [FRAMES] [ROUNDS]
# Variants (environment variables read by src/volume/render.cpp, for
# benchmarks only): the voxels in bricks of 8³ (the default) or in the file's
# order (RAYCAST_VOLUME_LINEAR=1); macro cells of 4³ voxels (the default) or
# 8³ (RAYCAST_VOLUME_CELL=8).
set -euo pipefail
cd "$(dirname "$0")/../.."
frames=${1:-30}
rounds=${2:-5}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
build/raycast volume --phantom 256 --save-volume "$work/phantom.nii" --save-type uint16
declare -A fps
names=("bricks,cells4" "bricks,cells8" "linear,cells4" "linear,cells8")
for r in $(seq "$rounds"); do
  line="round $r:"
  for v in "${names[@]}"; do
    envs=()
    [[ $v == linear* ]] && envs+=(RAYCAST_VOLUME_LINEAR=1)
    [[ $v == *cells8 ]] && envs+=(RAYCAST_VOLUME_CELL=8)
    f=$(env "${envs[@]}" build/raycast volume "$work/phantom.nii" --tf ct-bone --threads 2 --frames "$frames" --json |
        python3 -c "import json,sys; print(json.load(sys.stdin)['fps'])")
    fps[$v]="${fps[$v]:-} $f"
    line="$line $v $(printf %.2f "$f")"
  done
  echo "$line fps"
done
for v in "${names[@]}"; do
  python3 -c "import statistics,sys; a=[float(x) for x in sys.argv[2].split()]; print(f'{sys.argv[1]}: median {statistics.median(a):.2f} fps')" "$v" "${fps[$v]}"
done
