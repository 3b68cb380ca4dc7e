#!/usr/bin/env bash
# Issue 18 (no change in behaviour or speed): the PNG bytes of two renders
# against commit 5528525's, and with --callgrind the instruction counts of
# three benches (valgrind's callgrind, Release, one thread, 256x256) against
# that commit's, within +-2 %.
#
#   bench/identity-18.sh [--callgrind]
#
# The SPD scenes are looked up in ../shared/scenes/spd (SPD=DIR overrides);
# the drilled plates are made by bench/make_drilled_plates.py. Exits 1 when
# a hash differs or a count is off by more than 2 %.
set -euo pipefail
cd "$(dirname "$0")/.."
spd=${SPD:-../shared/scenes/spd}
bin=${RAYCAST:-build/raycast}
[ -x "$bin" ] || scripts/build.sh
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
status=0

# The commands and commit 5528525's SHA-256 of their PNGs.
check_png() {  # name, expected sha256, raycast arguments...
  local name=$1 want=$2
  shift 2
  "$bin" "$@" -o "$out/$name.png" >/dev/null
  local got
  got=$(sha256sum "$out/$name.png" | cut -d' ' -f1)
  if [ "$got" = "$want" ]; then echo "$name: same bytes ($got)"; else echo "$name: DIFFERENT ($got, want $want)"; status=1; fi
}
check_png ujoint 86f69a1d4dbf1a35f9ee0a3f18a22bd139d369d80f718b69085b20bba474d2e2 \
  render examples/ujoint.csg --aa adaptive
check_png balls-4 be3025c26213d4888ec41199c35a90a45e4b3539a470109a63a6368df89954d7 \
  render "$spd/balls-4.nff"

if [ "${1:-}" = --callgrind ]; then
  python3 bench/make_drilled_plates.py "$out" >/dev/null
  # Commit 5528525's totals (GCC 12, Release, x86-64 without -march=native).
  for entry in "balls-4 $spd/balls-4.nff 651648446" "teapot-12 $spd/teapot-12.nff 675720560" \
    "drilled-plates $out/drilled_plates.csg 287949006"; do
    read -r name scene want <<<"$entry"
    valgrind --tool=callgrind --callgrind-out-file="$out/cg.$name" \
      "$bin" bench "$scene" --size 256x256 --threads 1 --repeat 1 >/dev/null 2>&1
    got=$(callgrind_annotate "$out/cg.$name" | awk '/PROGRAM TOTALS/ {gsub(",", "", $1); print $1}')
    pct=$(python3 -c "print(f'{100 * ($got - $want) / $want:+.2f}')")
    ok=$(python3 -c "print(int(abs($got - $want) <= 0.02 * $want))")
    echo "$name: $got instructions, $want at 5528525 ($pct %)"
    [ "$ok" = 1 ] || status=1
  done
fi
exit $status
