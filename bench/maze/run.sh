#!/usr/bin/env bash
# raycast maze's frame time at 1920x1080 (textured walls, floor, ceiling,
# 50 sprites; PNG writing excluded) against the time to write the frame's
# pixels once (a memset of the frame on the same threads), both in the same
# run. Prints one JSON line a run; the median frame time of ROUNDS runs.
#   bench/maze/run.sh [build/raycast] [THREADS] [FRAMES] [ROUNDS]
set -euo pipefail
cd "$(dirname "$0")/../.."
raycast=${1:-build/raycast}
threads=${2:-2}
frames=${3:-100}
rounds=${4:-5}
for _ in $(seq "$rounds"); do
  "$raycast" maze bench/maze/arena.txt --size 1920x1080 --threads "$threads" --frames "$frames" --json
done | python3 -c '
import json, statistics, sys
runs = [json.loads(l) for l in sys.stdin]
for r in runs:
    print(json.dumps(r))
ms = statistics.median(r["ms_per_frame"] for r in runs)
fill = statistics.median(r["fill_ms"] for r in runs)
ratio = statistics.median(r["ratio_to_fill"] for r in runs)
cpu = statistics.median(r["cpu_ms_per_frame"] for r in runs)
fill_cpu = statistics.median(r["fill_cpu_ms"] for r in runs)
cpu_ratio = statistics.median(r["cpu_ratio_to_fill"] for r in runs)
print(f"median: {1e3 / ms:.1f} frames/s, {ms:.2f} ms a frame, {ms * 1e6 / 1920:.0f} ns a column, "
      f"{ms * 1e6 / (1920 * 1080):.2f} ns a pixel; the frame written once {fill:.3f} ms: {ratio:.0f}x that; "
      f"CPU time {cpu:.2f} ms a frame (all threads), the memset {fill_cpu:.3f} ms: {cpu_ratio:.1f}x that")
'
