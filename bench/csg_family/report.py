#!/usr/bin/env python3
"""The report of bench/csg_family/compare.sh: medians, ratios, their geometric
mean and the background/object masks' agreement (see compare.sh).

    report.py OUT SIZE THREADS RUNS MASKS KEEP      (as compare.sh calls it)
    report.py --masks DEPTH.pfm POVRAY.ppm [DIFF.ppm]  (one pair of pictures)
"""
import math, os, statistics, struct, sys

def read_ppm(path):
    data = open(path, "rb").read()
    fields, pos = [], 0
    while len(fields) < 4:  # magic, width, height, maxval; '#' comments
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            pos = data.index(b"\n", pos)
            continue
        end = pos
        while not data[end:end + 1].isspace():
            end += 1
        fields.append(data[pos:end])
        pos = end
    pos += 1
    assert fields[0] == b"P6", path
    w, h, maxval = int(fields[1]), int(fields[2]), int(fields[3])
    bpc = 1 if maxval < 256 else 2
    px = data[pos:pos + w * h * 3 * bpc]
    if bpc == 1:
        return w, h, [px[i * 3:i * 3 + 3] for i in range(w * h)]
    return w, h, [px[i * 6:i * 6 + 6] for i in range(w * h)]

def read_pfm_mask(path):
    """True where the depth is finite (an object), rows top first."""
    data = open(path, "rb").read()
    lines, pos = [], 0
    while len(lines) < 3:
        end = data.index(b"\n", pos)
        lines.append(data[pos:end].strip())
        pos = end + 1
    w, h = map(int, lines[1].split())
    scale = float(lines[2])
    fmt = ("<" if scale < 0 else ">") + "%df" % (w * h)
    vals = struct.unpack(fmt, data[pos:pos + 4 * w * h])
    rows = [vals[r * w:(r + 1) * w] for r in range(h)]
    rows.reverse()  # PFM is bottom row first
    return w, h, [math.isfinite(v) for row in rows for v in row]

def pov_mask(path):
    w, h, px = read_ppm(path)
    border = [px[i] for i in range(w)] + [px[(h - 1) * w + i] for i in range(w)] + \
             [px[r * w] for r in range(h)] + [px[r * w + w - 1] for r in range(h)]
    bg = statistics.mode(border)
    return w, h, [p != bg for p in px]


def agreement(depth_pfm, pov_ppm, diff=None):
    w, h, a = read_pfm_mask(depth_pfm)
    w2, h2, b = pov_mask(pov_ppm)
    if (w, h) != (w2, h2):
        raise SystemExit("report.py: %s is %dx%d, %s %dx%d" % (depth_pfm, w, h, pov_ppm, w2, h2))
    if diff:
        with open(diff, "wb") as f:
            f.write(b"P6\n%d %d\n255\n" % (w, h))
            f.write(b"".join(b"\xff\xff\xff" if x and not y else b"\xff\x00\x00" if y and not x
                             else b"\x40\x40\x40" if x else b"\x00\x00\x00" for x, y in zip(a, b)))
    return sum(x == y for x, y in zip(a, b)) / (w * h)


def main():
    if len(sys.argv) >= 4 and sys.argv[1] == "--masks":
        print("%.6f" % agreement(sys.argv[2], sys.argv[3], sys.argv[4] if len(sys.argv) > 4 else None))
        return
    out, size, threads, runs, masks, keep = sys.argv[1:]
    rows = {}
    for line in open(os.path.join(out, "times")):
        name, n, pov, rc = line.split()
        r = rows.setdefault(name, [int(n), [], []])
        r[1].append(float(pov)); r[2].append(float(rc))

    print(f"\nGenerated CSG family (bench/csg_family), whole process wall time, {size}, {threads} threads, "
          f"shadows, reflections to depth 5, no AA; median of {runs} alternating runs; ratio = POV-Ray / raycast\n")
    head = "| scene | primitives | POV-Ray s | raycast s | POV-Ray / raycast |"
    if masks == "1":
        head += " masks agree |"
    print(head)
    print("|---" * (head.count("|") - 1) + "|")
    ratios, worst, bad = [], None, []
    for name, (n, pov, rc) in rows.items():
        p, r = statistics.median(pov), statistics.median(rc)
        ratio = p / r
        ratios.append(ratio)
        if worst is None or ratio < worst[1]:
            worst = (name, ratio)
        cells = f"| {name} | {n} | {p:.3f} | {r:.3f} | {ratio:.2f} |"
        if masks == "1":
            diff = os.path.join(keep, name + ".maskdiff.ppm") if keep else None
            agree = agreement(os.path.join(out, name + ".depth.pfm"), os.path.join(out, name + ".povray.ppm"), diff)
            cells += f" {100 * agree:.2f} %{'' if agree >= 0.995 else ' (below 99.5 %)'} |"
            if agree < 0.995:
                bad.append(name)
        print(cells)
    geo = math.exp(sum(math.log(x) for x in ratios) / len(ratios))
    print(f"\ngeometric mean of the ratios: {geo:.2f} over {len(ratios)} scenes (target ≥ 10); "
          f"lowest {worst[0]} {worst[1]:.2f} (target ≥ 6)")
    if bad:
        print("masks disagree on more than 0.5 % of the pixels: " + ", ".join(bad))
        sys.exit(1)


if __name__ == "__main__":
    main()
