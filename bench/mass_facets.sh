#!/usr/bin/env bash
# Mass of faceted OpenSCAD models (issue 23): `raycast mass --facets openscad`
# at the default tolerance on 2 threads against openscad's own CGAL render
# (`openscad -o model.stl model.scad`), with the STL's volume by the
# divergence theorem (in this script, not through raycast), for spheres and
# cylinders from $fn = 30 to 400, a gear, 200 cubes in a for loop, a hull
# and a plate with holes. With a directory argument, every .scad in it
# instead (e.g. the issue-23 corpus, tests/data/openscad-compat).
#   bench/mass_facets.sh [DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/raycast ] || scripts/build.sh
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if [ $# -gt 0 ]; then
  models=("$1"/*.scad)
else
  for fn in 30 100 200 400; do
    echo "sphere(r = 10, \$fn = $fn);" >"$work/sphere_fn$fn.scad"
    echo "cylinder(r = 10, h = 20, \$fn = $fn);" >"$work/cylinder_fn$fn.scad"
  done
  cat >"$work/gear.scad" <<'SCAD'
teeth = 40; r = 20; d = 2.5;
function tooth(i) = [for (k = [0:7]) let(a = (i + k / 8) * 360 / teeth, rr = r + (k >= 2 && k <= 5 ? d : -d)) [rr * cos(a), rr * sin(a)]];
difference() {
  linear_extrude(height = 8) polygon([for (i = [0:teeth - 1]) each tooth(i)]);
  translate([0, 0, -1]) cylinder(r = 5, h = 10, $fn = 64);
}
SCAD
  echo 'for (i = [0:199]) translate([(i % 20) * 3, floor(i / 20) * 3, 0]) cube([2, 2, 1 + (i % 7) * 0.25]);' \
    >"$work/cubes200.scad"
  echo 'hull() { sphere(5, $fn = 48); translate([20, 0, 0]) sphere(3, $fn = 48); translate([0, 15, 5]) sphere(2, $fn = 48); }' \
    >"$work/hull.scad"
  echo 'difference() { cube([60, 40, 4]); for (x = [5:10:55], y = [5:10:35]) translate([x, y, -1]) cylinder(r = 2, h = 6, $fn = 32); }' \
    >"$work/plate24holes.scad"
  models=("$work"/*.scad)
fi
printf '| model | STL facets | openscad CGAL s | raycast mass s | rays | converged | relative volume difference to the STL |\n|---|---:|---:|---:|---:|---|---:|\n'
for m in "${models[@]}"; do
  name=$(basename "$m" .scad)
  stl="$work/$name.stl"
  t0=$(date +%s.%N)
  if ! openscad -o "$stl" "$m" >/dev/null 2>&1; then
    echo "| $name | openscad failed | | | | | |"
    continue
  fi
  t1=$(date +%s.%N)
  json=$(build/raycast mass "$m" --facets openscad --threads 2 --json --quiet 2>/dev/null) || json='{}'
  t2=$(date +%s.%N)
  /usr/bin/python3 - "$name" "$stl" "$t0" "$t1" "$t2" "$json" <<'PY'
import json, struct, sys
name, stl, t0, t1, t2, js = sys.argv[1:7]
data = open(stl, 'rb').read()
tris = []
if data[:5] == b'solid':
    pts = []
    for line in data.decode(errors='replace').splitlines():
        w = line.split()
        if w and w[0] == 'vertex':
            pts.append(tuple(map(float, w[1:4])))
            if len(pts) == 3:
                tris.append(pts); pts = []
else:
    n = struct.unpack('<I', data[80:84])[0]
    for i in range(n):
        v = struct.unpack('<12f', data[84 + 50 * i:84 + 50 * i + 48])
        tris.append([v[3:6], v[6:9], v[9:12]])
vol = 0.0
for a, b, c in tris:  # the divergence theorem: signed tetrahedra from the origin
    vol += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])) / 6
j = json.loads(js)
cg, rc = float(t1) - float(t0), float(t2) - float(t1)
if 'volume' not in j:
    print(f"| {name} | {len(tris)} | {cg:.2f} | failed | | | |")
else:
    v = j['volume']['value']
    conv = 'yes' if j.get('converged') else 'no: ' + j.get('reason', '?')
    print(f"| {name} | {len(tris)} | {cg:.2f} | {rc:.2f} | {j['rays']:,} | {conv} | {abs(v - vol) / max(abs(vol), 1e-300):.1e} |")
PY
done
