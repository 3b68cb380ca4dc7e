#!/usr/bin/env bash
# Renders the U-joint example at 1920x1080 with shadows and adaptive
# anti-aliasing, several times, and prints the median time and rays/s
# (from raycast's own --json summary) plus hyperfine's whole-process timing.
#   bench/render_ujoint.sh [RUNS]     (default 7)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-7}
[ -x build/raycast ] || scripts/build.sh
if ! command -v hyperfine >/dev/null; then
  sudo=""; [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get install -y -qq hyperfine >/dev/null
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cmd="build/raycast render examples/ujoint.csg --size 1920x1080 --shadows on --aa adaptive --samples 16 --quiet --json -o $out/ujoint.png"
for _ in $(seq "$runs"); do $cmd; done >"$out/runs.jsonl"
/usr/bin/python3 - "$out/runs.jsonl" <<'PY'
import json, statistics, sys
runs = [json.loads(line) for line in open(sys.argv[1])]
secs = statistics.median(r["seconds"] for r in runs)
rate = statistics.median(r["rays_per_second"] for r in runs)
r = runs[0]
print(f"U-joint 1920x1080, shadows, adaptive AA (16): {len(runs)} runs, median {secs:.3f} s render, "
      f"{rate / 1e6:.2f} Mrays/s, {r['rays']} rays ({r['primary_rays']} primary), threads: all")
PY
hyperfine --warmup 1 --runs "$runs" --style basic "$cmd" 2>/dev/null | grep -E "Time|Range"
