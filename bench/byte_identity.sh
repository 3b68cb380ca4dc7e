#!/bin/bash
# Byte-identity check for refactoring without a change in behaviour (issue 18):
# runs a fixed set of commands and prints the SHA-256 of every output, so that
# two builds can be compared. bench/byte_identity.sha256 holds the list that
# commit 33a3b48 gives (Release, GCC 12, x86-64 without -march=native): 5528525's
# list but for the 24 renders and drawings of .csg scenes without a camera,
# which issue 28 frames with OpenSCAD's 22.5° field of view (at --fov 45 they
# are 5528525's bytes).
#
#   bench/byte_identity.sh [RAYCAST] > /tmp/now.sha256
#   diff bench/byte_identity.sha256 /tmp/now.sha256 && echo identical
#
# RAYCAST defaults to build/raycast. Run from the repository root; balls-4
# is read from ../shared/scenes/spd (as bench/spd-table does). The first
# three are the commands:
#   raycast render examples/ujoint.csg -o u.png --aa adaptive
#   raycast render ../shared/scenes/spd/balls-4.nff -o b.png
#   raycast edges examples/ujoint.csg -o u.svg
# then edges (visible and dashed hidden) and small renders of the other
# examples, an edge raster, and every mesh reader on the test meshes whole and
# cut short or altered (their error messages are outputs too).
set -euo pipefail
root=$(pwd)
B=$(realpath "${1:-build/raycast}")
spd=../shared/scenes/spd
[ -f "$spd/balls-4.nff" ] || { echo "byte_identity: $spd/balls-4.nff is not there" >&2; exit 66; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$B" render examples/ujoint.csg -o "$out/u.png" --aa adaptive
"$B" render "$spd/balls-4.nff" -o "$out/b.png"
"$B" edges examples/ujoint.csg -o "$out/u.svg"
for f in flange hex_bolt drilled_plate primitives; do
  "$B" edges "examples/$f.csg" -o "$out/e_$f.svg"
  "$B" edges "examples/$f.csg" --hidden dashed -o "$out/eh_$f.svg"
  "$B" render "examples/$f.csg" -o "$out/r_$f.png" --size 200x150
done
"$B" edges examples/ujoint.csg -o "$out/u_raster.png"
"$B" render tests/data/doc_examples/29_import.csg -o "$out/doc29.png" --size 160x120
# Meshes, named relative to their folder so that messages do not depend on it.
mkdir "$out/meshes"
for m in tests/data/meshes/*.{stl,obj,ply,off} tests/data/doc_examples/errors/open.stl; do
  b=$(basename "$m")
  s=$(stat -c %s "$m")
  cp "$m" "$out/meshes/ok_$b"
  head -c $((s / 2)) "$m" > "$out/meshes/half_$b"
  head -c 37 "$m" > "$out/meshes/h37_$b"
  head -c $((s - 3)) "$m" > "$out/meshes/m3_$b"
  sed 's/1/x/3' "$m" > "$out/meshes/sub_$b"
done
(
  cd "$out/meshes"
  for m in *_*; do
    echo "union() { import(\"$m\"); }" > imp.csg
    "$B" info imp.csg > "../info_$m.txt" 2>&1 || true
    "$B" render imp.csg --size 64x48 -o "../img_$m.png" > /dev/null 2>&1 || true
  done
)
cd "$out" && rm -rf meshes && sha256sum -- * | LC_ALL=C sort -k2
