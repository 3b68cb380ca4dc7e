#!/usr/bin/env bash
# Issue 18 (no change in behaviour or speed): the bytes of 71 outputs against
# commit 5528525's (bench/byte_identity.sh), and with --callgrind the instruction counts of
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

# The outputs' bytes against 5528525's (bench/byte_identity.sh: 71 of them).
if bench/byte_identity.sh "$bin" >"$out/now.sha256" && diff bench/byte_identity.sha256 "$out/now.sha256"; then
  echo "outputs: the same bytes as 5528525"
else
  echo "outputs: DIFFERENT from 5528525"
  status=1
fi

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
