#!/usr/bin/env bash
# Line drawing of the U-joint at 2048x2048: the coherent method (sparse rays,
# binary search, edges followed) against one ray per pixel. Prints the rays
# cast, the median time of raycast's own --json summary over RUNS runs, the
# ratio of rays, and whether the two rasters are the same pixel for pixel;
# then the same for the SVG (sub-pixel refinement and fitting) with and
# without hidden edges.
#   bench/edges_ujoint.sh [RUNS]     (default 5)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-5}
size=${SIZE:-2048x2048}
[ -x build/raycast ] || scripts/build.sh
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

run() {  # name, output file, flags...
  local name=$1 file=$2
  shift 2
  for _ in $(seq "$runs"); do
    build/raycast edges examples/ujoint.csg --size "$size" --json -o "$out/$file" "$@"
  done >"$out/$name.jsonl"
}
run coherent coherent.png
run per_pixel per_pixel.png --method per-pixel
run svg drawing.svg
run svg_hidden drawing_hidden.svg --hidden dashed

/usr/bin/python3 - "$out" <<'PY'
import json, statistics, struct, sys, zlib

out = sys.argv[1]

def summary(name):
    runs = [json.loads(line) for line in open(f"{out}/{name}.jsonl")]
    return runs[0], statistics.median(r["seconds"] for r in runs), len(runs)

def gray_png(path):
    """The pixels of an 8-bit gray, non-interlaced PNG (what raycast writes)."""
    data = open(path, "rb").read()
    pos, idat, w, h = 8, b"", 0, 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, color = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and color == 0, "expected 8-bit gray"
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw, rows, prev = zlib.decompress(idat), [], bytearray(w)
    for y in range(h):
        f, line = raw[y * (w + 1)], bytearray(raw[y * (w + 1) + 1:(y + 1) * (w + 1)])
        for x in range(w):
            a = line[x - 1] if x else 0
            b, c = prev[x], (prev[x - 1] if x else 0)
            if f == 1: line[x] = (line[x] + a) & 255
            elif f == 2: line[x] = (line[x] + b) & 255
            elif f == 3: line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return b"".join(rows)

c, c_s, n = summary("coherent")
p, p_s, _ = summary("per_pixel")
ca, pa = gray_png(f"{out}/coherent.png"), gray_png(f"{out}/per_pixel.png")
diff = sum(1 for a, b in zip(ca, pa) if a != b)
print(f"U-joint {c['size'][0]}x{c['size'][1]}, raster (PNG), {n} runs, all cores:")
print(f"  per-pixel: {p['rays']:>9,} rays  {p_s:.3f} s")
print(f"  coherent:  {c['rays']:>9,} rays  {c_s:.3f} s  (grid step {c['step']}: grid {c['grid_rays']:,}, "
      f"follow {c['follow_rays']:,})")
print(f"  ratio: {p['rays'] / c['rays']:.1f}x fewer rays, {p_s / c_s:.1f}x less time; "
      f"{c['edge_pixels']:,} edge pixels, rasters differ in {diff} pixels")
for name, label in (("svg", "SVG"), ("svg_hidden", "SVG --hidden dashed")):
    s, s_s, _ = summary(name)
    print(f"  {label}: {s['rays']:,} rays ({s['refine_rays']:,} in the binary searches across the edges), "
          f"{s_s:.3f} s, {s['lines']} lines, {s['arcs']} arcs ({s['hidden']} hidden), "
          f"{s['pixels'] / s['rays']:.1f}x fewer rays than pixels")
PY
