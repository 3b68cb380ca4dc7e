#!/usr/bin/env bash
# raycast volume against VTK's CPU ray cast mapper (vtkFixedPointVolumeRayCastMapper),
# side by side in one run (issue 21): the 256³ uint16 Shepp–Logan phantom at
# 512x512, compositing with the ct-bone transfer function, no shading, a step
# of one voxel (0.78125 mm), 2 threads, the same camera orbit (1° a frame).
# raycast runs with its early ray termination and empty-space skipping.
#   bench/volume/vtk_compare.sh [FRAMES] [ROUNDS]
# Needs build/raycast, python3-vtk9 and xvfb-run (Debian 12 packages).
set -euo pipefail
cd "$(dirname "$0")/../.."
frames=${1:-40}
rounds=${2:-3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
build/raycast volume --phantom 256 --save-volume "$work/phantom.nii" --save-type uint16
rc_fps=()
vtk_fps=()
for r in $(seq "$rounds"); do
  # The same file for both: raycast reads the uint16 NIfTI (HU + 1024, scl_inter -1024).
  build/raycast volume "$work/phantom.nii" --tf ct-bone --threads 2 --frames "$frames" --json >"$work/rc.json"
  rc=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['fps'])" "$work/rc.json")
  vtk=$(xvfb-run -a -s "-screen 0 1024x768x24" /usr/bin/python3 bench/volume/vtk_compare.py \
        "$work/phantom.nii" "$work/rc.json" "$frames" 1024 | python3 -c "import json,sys; print(json.load(sys.stdin)['fps'])")
  echo "round $r: raycast $rc fps, VTK $vtk fps, ratio $(python3 -c "print(f'{$rc/$vtk:.2f}')")"
  rc_fps+=("$rc")
  vtk_fps+=("$vtk")
done
python3 - "${rc_fps[*]}" "${vtk_fps[*]}" <<'PY'
import statistics, sys
a = [float(x) for x in sys.argv[1].split()]
b = [float(x) for x in sys.argv[2].split()]
print(f"median: raycast {statistics.median(a):.2f} fps, VTK {statistics.median(b):.2f} fps, "
      f"ratio of medians {statistics.median(a) / statistics.median(b):.2f}, "
      f"median of per-round ratios {statistics.median([x / y for x, y in zip(a, b)]):.2f}")
PY
