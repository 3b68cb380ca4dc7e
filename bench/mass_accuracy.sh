#!/usr/bin/env bash
# Rays, seconds and the true relative volume error of `raycast mass` at
# tolerances 1e-3, 1e-5 and 1e-7, for a torus (2π²Rr²) and for the U-joint
# example, whose volume has a closed form too (docs/benchmarks.md derives it):
# two yokes 2·(36 + 21.78π) plus the cross 4.096 + 3.2π = 76.096 + 46.76π.
#   bench/mass_accuracy.sh
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/raycast ] || scripts/build.sh
torus=$(mktemp --suffix=.csg)
trap 'rm -f "$torus"' EXIT
echo 'torus(R = 3, r = 1);' >"$torus"
printf '| model | tolerance | volume | estimated error | true relative error | rays | seconds |\n|---|---:|---:|---:|---:|---:|---:|\n'
for case in "torus:$torus" "U-joint:examples/ujoint.csg"; do
  name=${case%%:*}
  file=${case#*:}
  for tol in 1e-3 1e-5 1e-7; do
    build/raycast mass "$file" --tolerance "$tol" --json --quiet | /usr/bin/python3 -c '
import json, math, sys
j = json.load(sys.stdin)
name, tol = sys.argv[1], sys.argv[2]
truth = 2 * math.pi**2 * 3 if name == "torus" else 76.096 + 46.76 * math.pi
value, error = j["volume"]["value"], j["volume"]["error"]
rays, secs = j["rays"], j["seconds"]
print(f"| {name} | {tol} | {value:.10f} | {error:.2e} | {abs(value - truth) / truth:.2e} | {rays:,} | {secs:.3f} |")
' "$name" "$tol"
  done
done
