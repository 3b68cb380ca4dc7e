#!/usr/bin/env bash
# raycast against POV-Ray 3.7 on the generated CSG family (issue 24): writes
# the family with bench/csg_family/make_family.py, then for each scene renders
# the POV-Ray version with povray and the same scene with `raycast render`
# alternately, A B A B ..., both at full quality (shadows from every light,
# reflections to depth 5, no anti-aliasing), timing each whole process (parse
# and load included); prints the medians, POV-Ray time / raycast time per
# scene and the geometric mean of the ratios. Then it renders each scene once
# more with both without the ground block (untimed: NAME.mask.csg/.pov, so the
# background shows between the pieces) and compares the background/object masks: raycast's
# from its depth map (+inf where a ray misses), POV-Ray's from its PPM picture
# (a pixel exactly the background colour, read off the picture's border).
#
#   bench/csg_family/compare.sh [--kinds K,K] [--sizes s,m,l] [--seed N]
#        [--size WxH] [--threads N] [--runs N] [--keep DIR] [--no-masks]
#
# Defaults: every kind, sizes s,m,l, seed 24, 1024x1024, 2 threads, 5 runs.
# --keep DIR keeps the scenes, the last pictures and the masks' difference
# images (NAME.maskdiff.ppm: white where only raycast sees an object, red
# where only POV-Ray does). Builds in build/ (RAYCAST_BUILD_DIR overrides), or
# runs the binary RAYCAST names as it is.
# Exit 1 when a scene's masks agree on less than 99.5 % of the pixels.
set -euo pipefail
cd "$(dirname "$0")/../.."

usage() {
  echo "usage: bench/csg_family/compare.sh [--kinds K,K] [--sizes s,m,l] [--seed N] [--size WxH]" \
       "[--threads N] [--runs N] [--keep DIR] [--no-masks]" >&2
  exit 64
}

kinds="" sizes=s,m,l seed=24 size=1024x1024 threads=2 runs=5 keep="" masks=1
while [ $# -gt 0 ]; do
  case "$1" in
    --kinds) [ $# -ge 2 ] || usage; kinds=$2; shift 2 ;;
    --sizes) [ $# -ge 2 ] || usage; sizes=$2; shift 2 ;;
    --seed) [ $# -ge 2 ] || usage; seed=$2; shift 2 ;;
    --size) [ $# -ge 2 ] || usage; size=$2; shift 2 ;;
    --threads) [ $# -ge 2 ] || usage; threads=$2; shift 2 ;;
    --runs) [ $# -ge 2 ] || usage; runs=$2; shift 2 ;;
    --keep) [ $# -ge 2 ] || usage; keep=$2; shift 2 ;;
    --no-masks) masks=0; shift ;;
    -h | --help) usage ;;
    *) echo "compare.sh: unknown argument $1" >&2; usage ;;
  esac
done
[[ $size =~ ^([0-9]+)x([0-9]+)$ ]] || { echo "compare.sh: --size: expected WIDTHxHEIGHT" >&2; usage; }
width=${BASH_REMATCH[1]} height=${BASH_REMATCH[2]}
[[ $threads =~ ^[1-9][0-9]*$ ]] || { echo "compare.sh: --threads: expected a positive count" >&2; usage; }
[[ $runs =~ ^[1-9][0-9]*$ ]] || { echo "compare.sh: --runs: expected a positive count" >&2; usage; }
command -v povray >/dev/null || { echo "compare.sh: needs povray (Debian package povray)" >&2; exit 69; }

out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
gen=(python3 bench/csg_family/make_family.py "$out/scenes" --sizes "$sizes" --seed "$seed" --aspect "$width/$height")
[ -n "$kinds" ] && gen+=(--kinds "$kinds")
"${gen[@]}"

if [ -n "${RAYCAST:-}" ]; then
  rc=$RAYCAST
else
  build=${RAYCAST_BUILD_DIR:-build}
  [ -f "$build/CMakeCache.txt" ] || cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$build" -j "$(nproc 2>/dev/null || echo 2)" --target raycast_cli >/dev/null
  rc=$build/raycast
fi

now() { date +%s.%N; }
while read -r name objects; do
  echo "compare.sh: $name ($objects primitives): $runs runs each, ${width}x$height, $threads threads" >&2
  for _ in $(seq "$runs"); do
    # A: POV-Ray, no display (-D), no anti-aliasing (-A), no pause (-P), PNG (+FN).
    # Its output stays under /tmp: povray.conf restricts writes to /tmp and the current folder.
    t0=$(now)
    if ! povray "+I$out/scenes/$name.pov" "+O$out/$name.povray.png" "+W$width" "+H$height" "+WT$threads" \
      -A -D -P +FN 2>"$out/povray.log"; then
      tail -20 "$out/povray.log" >&2
      echo "compare.sh: povray failed on $name.pov" >&2
      exit 1
    fi
    t1=$(now)
    # B: raycast, shadows on (its default), reflections to depth 5 like POV-Ray's default.
    "$rc" render "$out/scenes/$name.csg" --size "$size" --threads "$threads" --max-depth 5 --quiet \
      -o "$out/$name.raycast.png"
    t2=$(now)
    awk -v s="$name" -v n="$objects" -v a="$t0" -v b="$t1" -v c="$t2" \
      'BEGIN { printf "%s %s %.4f %.4f\n", s, n, b - a, c - b }' >>"$out/times"
  done
  if [ "$masks" = 1 ]; then
    povray "+I$out/scenes/$name.mask.pov" "+O$out/$name.povray.ppm" "+W$width" "+H$height" "+WT$threads" \
      -A -D -P +FP 2>/dev/null
    "$rc" render "$out/scenes/$name.mask.csg" --size "$size" --threads "$threads" --max-depth 5 --quiet \
      -o "$out/$name.mask.png" --depth "$out/$name.depth.pfm"
  fi
  if [ -n "$keep" ]; then
    mkdir -p "$keep"
    cp "$out/scenes/$name.csg" "$out/scenes/$name.pov" "$out/$name.povray.png" "$out/$name.raycast.png" "$keep/"
  fi
done <"$out/scenes/family.txt"

python3 bench/csg_family/report.py "$out" "$size" "$threads" "$runs" "$masks" "$keep"
