#!/usr/bin/env bash
# Rays, seconds and the true relative volume error of `raycast mass` at
# tolerances 1e-3 … 1e-10 on 2 threads, for a torus (2π²Rr²), the same torus
# tilted about two axes (its outline has horizontal tangents between the
# first samples) and the U-joint example, whose volume has a closed form
# too (docs/benchmarks.md derives it): two yokes 2·(36 + 21.78π) plus the
# cross 4.096 + 3.2π = 76.096 + 46.76π.
#   bench/mass_accuracy.sh
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/raycast ] || scripts/build.sh
torus=$(mktemp --suffix=.csg)
tilted=$(mktemp --suffix=.csg)
trap 'rm -f "$torus" "$tilted"' EXIT
echo 'torus(R = 3, r = 1);' >"$torus"
echo 'rotate([20, 30, 40]) torus(R = 3, r = 1);' >"$tilted"
printf '| model | tolerance | volume | estimated error | true relative error | converged | rays | seconds |\n|---|---:|---:|---:|---:|---|---:|---:|\n'
for case in "torus:$torus" "tilted torus:$tilted" "U-joint:examples/ujoint.csg"; do
  name=${case%%:*}
  file=${case#*:}
  for tol in 1e-3 1e-6 1e-8 1e-10; do
    build/raycast mass "$file" --tolerance "$tol" --threads 2 --json --quiet | /usr/bin/python3 -c '
import json, math, sys
j = json.load(sys.stdin)
name, tol = sys.argv[1], sys.argv[2]
truth = 2 * math.pi**2 * 3 if "torus" in name else 76.096 + 46.76 * math.pi
value, error = j["volume"]["value"], j["volume"]["error"]
rays, secs = j["rays"], j["seconds"]
conv = "yes" if j["converged"] else "no: " + j["reason"]
print(f"| {name} | {tol} | {value:.12f} | {error:.2e} | {abs(value - truth) / truth:.2e} | {conv} | {rays:,} | {secs:.3f} |")
' "$name" "$tol"
  done
done
