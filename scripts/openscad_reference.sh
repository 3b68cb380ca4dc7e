#!/usr/bin/env bash
# Regenerates tests/data/openscad-compat/: each MODEL.scad is exported with the
# installed openscad as MODEL.csg (what raycast reads) and as an STL, whose
# volume (the divergence theorem over its triangles, computed here in python3,
# not through raycast) goes into reference.tsv with openscad's render time.
# A model openscad draws as empty (it refuses to export it) weighs 0.
#
#   scripts/openscad_reference.sh [DIR]      (default tests/data/openscad-compat)
#
# Columns of reference.tsv: model, volume, triangles (of the STL),
# openscad_seconds (wall time of `openscad -o model.stl model.scad`, one run),
# reason (empty, or why raycast is not expected to agree within 0.1 %; at most
# three, listed in EXCEPTIONS below).
set -euo pipefail
dir=${1:-"$(cd "$(dirname "$0")/.." && pwd)/tests/data/openscad-compat"}
command -v openscad >/dev/null || { echo "openscad_reference: openscad is not installed" >&2; exit 1; }
command -v python3 >/dev/null || { echo "openscad_reference: python3 is needed" >&2; exit 1; }

declare -A EXCEPTIONS=(
  [polyhedron_inside_out]="faces listed counter-clockwise seen from outside: openscad's STL of a lone polyhedron keeps them, so its divergence-theorem volume is negative, while raycast weighs the solid they enclose (as CGAL does under any boolean) and warns"
)

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$dir"
table="$tmp/reference.tsv"
printf 'model\tvolume\ttriangles\topenscad_seconds\treason\n' >"$table"
openscad --version 2>&1 | head -1 >&2
for scad in *.scad; do
  model=${scad%.scad}
  openscad -o "$model.csg" "$scad" >"$tmp/csg.log" 2>&1 || { cat "$tmp/csg.log" >&2; exit 1; }
  rm -f "$tmp/model.stl"
  start=$(date +%s.%N)
  openscad -o "$tmp/model.stl" "$scad" >"$tmp/stl.log" 2>&1 || true
  end=$(date +%s.%N)
  if [[ -s "$tmp/model.stl" ]]; then
    read -r volume triangles < <(python3 - "$tmp/model.stl" <<'PY'
import struct, sys
data = open(sys.argv[1], 'rb').read()
tris = []
if data[:5] == b'solid' and b'facet' in data[:400]:
    v = [tuple(map(float, l.split()[1:4])) for l in data.decode().splitlines() if l.split()[:1] == ['vertex']]
    tris = [v[i:i + 3] for i in range(0, len(v), 3)]
else:
    n = struct.unpack('<I', data[80:84])[0]
    for i in range(n):
        f = struct.unpack('<12f', data[84 + 50 * i:84 + 50 * i + 48])
        tris.append((f[3:6], f[6:9], f[9:12]))
s = 0.0
for a, b, c in tris:  # the divergence theorem: the sum of a . (b x c) / 6
    s += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])
print(repr(s / 6), len(tris))
PY
)
  elif grep -q "top level object is empty" "$tmp/stl.log"; then
    volume=0 triangles=0
  else
    cat "$tmp/stl.log" >&2
    echo "openscad_reference: $scad: openscad wrote no STL" >&2
    exit 1
  fi
  seconds=$(python3 -c "print(f'{$end - $start:.3f}')")
  printf '%s\t%s\t%s\t%s\t%s\n' "$model" "$volume" "$triangles" "$seconds" "${EXCEPTIONS[$model]:-}" >>"$table"
  printf '%-40s %16s %7s %7ss\n' "$model" "$volume" "$triangles" "$seconds" >&2
done
cp "$table" reference.tsv
echo "openscad_reference: wrote $dir/reference.tsv ($(($(wc -l <reference.tsv) - 1)) models)" >&2
