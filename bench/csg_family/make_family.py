#!/usr/bin/env python3
"""A seeded family of CSG benchmark scenes (issue 24), each written twice: in
raycast's scene language (.csg) and as the same POV-Ray 3.7 scene (.pov):
the same camera, lights, geometry, ground, shadows and reflecting materials.

    bench/csg_family/make_family.py OUT_DIR [--kinds K,K,...] [--sizes S,S,...]
                                    [--seed N] [--aspect W/H] [--list]

writes OUT_DIR/KIND-SIZE.csg and OUT_DIR/KIND-SIZE.pov for every kind and
size, the same two without the ground block as KIND-SIZE.mask.csg/.pov (for
comparing the background/object masks), and OUT_DIR/family.txt listing NAME OBJECTS per line. Sizes are s, m, l
(about 150, 2,500 and 25,000 primitives; a kind's exact count depends on how
many primitives one of its pieces has). The same seed writes the same files.
Standard library only.

Kinds (each piece is one child of the top union, which also holds the
ground block):
  blocks    a box minus two crossing cylinders, turned about z (issue 24's
            "3,000 drilled blocks")
  plates    a plate minus a grid of 4 to 16 cylindrical holes
  dice      a rotated cube intersected with a sphere, minus a sphere dimple
  nested    a difference nested in a difference: (box - ellipsoid) - cylinder,
            then a second box cut from the corner
  lenses    the intersection of two spheres, scaled unevenly and rotated
  cones     a cone minus a rotated box notch, on a cylinder foot
  cheese    a block minus 6 to 12 random spheres (one difference, many cutters)
  rings     a standing torus minus a cube (an arc), rotated
  cutballs  a sphere minus a rotated box and a cylinder, some mirror-like
  mixed     every kind above, mixed, three lights
"""
import argparse
import math
import os
import random

SIZES = {"s": 150, "m": 2500, "l": 25000}
KINDS = ["blocks", "plates", "dice", "nested", "lenses", "cones", "cheese", "rings", "cutballs", "mixed"]


def fmt(v):
    s = "%.6g" % v
    return "0" if s == "-0" else s


# --- a tiny CSG description, written out in both languages -------------------
# A node is a dict: {"op": "union"|"difference"|"intersection", "kids": [...]}
# or a primitive {"prim": "cube"|"sphere"|"cylinder"|"torus", ...}; either may
# carry "xf": a list of ("scale"|"rotate"|"translate", [x, y, z]) applied first
# to last, and a top-level piece carries "mat" (an index into the materials).


def cube(sx, sy, sz, xf=None):
    return {"prim": "cube", "size": (sx, sy, sz), "xf": xf or []}


def sphere(r, xf=None):
    return {"prim": "sphere", "r": r, "xf": xf or []}


def cylinder(h, r1, r2=None, xf=None):
    return {"prim": "cylinder", "h": h, "r1": r1, "r2": r1 if r2 is None else r2, "xf": xf or []}


def torus(big, small, xf=None):
    return {"prim": "torus", "R": big, "r": small, "xf": xf or []}


def op(name, kids, xf=None):
    return {"op": name, "kids": kids, "xf": xf or []}


def count(node):
    return 1 if "prim" in node else sum(count(k) for k in node["kids"])


def v3(p):
    return "[%s]" % ", ".join(fmt(x) for x in p)


def p3(p):
    return "<%s>" % ", ".join(fmt(x) for x in p)


def csg_node(node, ind, out):
    prefix = "".join("%s(%s) " % (kind, v3(v)) for kind, v in reversed(node["xf"]))
    pad = "  " * ind
    if "prim" in node:
        p = node["prim"]
        if p == "cube":
            body = "cube(%s, center = true);" % v3(node["size"])
        elif p == "sphere":
            body = "sphere(r = %s);" % fmt(node["r"])
        elif p == "cylinder":
            if node["r1"] == node["r2"]:
                body = "cylinder(h = %s, r = %s, center = true);" % (fmt(node["h"]), fmt(node["r1"]))
            else:
                body = "cylinder(h = %s, r1 = %s, r2 = %s, center = true);" % (
                    fmt(node["h"]), fmt(node["r1"]), fmt(node["r2"]))
        else:
            body = "torus(%s, %s);" % (fmt(node["R"]), fmt(node["r"]))
        out.append(pad + prefix + body)
        return
    out.append(pad + prefix + node["op"] + "() {")
    for k in node["kids"]:
        csg_node(k, ind + 1, out)
    out.append(pad + "}")


def pov_xf(node):
    return "".join(" %s %s" % (kind, p3(v)) for kind, v in node["xf"])


def pov_node(node, ind, out, tex=""):
    pad = "  " * ind
    if "prim" in node:
        p = node["prim"]
        if p == "cube":
            h = [x / 2 for x in node["size"]]
            body = "box { %s, %s" % (p3([-x for x in h]), p3(h))
        elif p == "sphere":
            body = "sphere { 0, %s" % fmt(node["r"])
        elif p == "cylinder":
            a, b = (0, 0, -node["h"] / 2), (0, 0, node["h"] / 2)
            if node["r1"] == node["r2"]:
                body = "cylinder { %s, %s, %s" % (p3(a), p3(b), fmt(node["r1"]))
            else:
                body = "cone { %s, %s, %s, %s" % (p3(a), fmt(node["r1"]), p3(b), fmt(node["r2"]))
        else:
            # POV-Ray's torus lies in its XZ plane about the y axis; raycast's
            # in the XY plane about z: turn it up first.
            body = "torus { %s, %s rotate <90, 0, 0>" % (fmt(node["R"]), fmt(node["r"]))
        out.append(pad + body + pov_xf(node) + tex + " }")
        return
    out.append(pad + node["op"] + " {")
    for k in node["kids"]:
        pov_node(k, ind + 1, out)
    out.append(pad + " " + pov_xf(node).strip() + tex)
    out.append(pad + "}")


# --- the pieces of each kind -------------------------------------------------


def piece_blocks(rng, s):
    w, d, h = s * rng.uniform(0.6, 0.9), s * rng.uniform(0.6, 0.9), s * rng.uniform(0.4, 0.8)
    r = min(w, d, h) * rng.uniform(0.2, 0.32)
    return op("difference", [
        cube(w, d, h),
        cylinder(w * 1.5, r, xf=[("rotate", (0, 90, 0))]),
        cylinder(d * 1.5, r, xf=[("rotate", (90, 0, 0))]),
    ], xf=[("translate", (0, 0, h / 2)), ("rotate", (0, 0, rng.uniform(0, 90)))]), h


def piece_plates(rng, s):
    w, d, t = s * rng.uniform(0.7, 0.9), s * rng.uniform(0.7, 0.9), s * rng.uniform(0.08, 0.15)
    n = rng.randint(2, 4)
    m = rng.randint(2, 4)
    r = min(w / n, d / m) * 0.28
    holes = []
    for i in range(n):
        for j in range(m):
            x = -w / 2 + w * (i + 0.5) / n
            y = -d / 2 + d * (j + 0.5) / m
            holes.append(cylinder(t * 3, r, xf=[("translate", (x, y, 0))]))
    z = t / 2 + s * rng.uniform(0.0, 0.3)
    return op("difference", [cube(w, d, t)] + holes,
              xf=[("rotate", (rng.uniform(-8, 8), rng.uniform(-8, 8), rng.uniform(0, 90))),
                  ("translate", (0, 0, z + 0.1 * s))]), z + t


def piece_dice(rng, s):
    a = s * rng.uniform(0.45, 0.65)
    return op("difference", [
        op("intersection", [cube(a, a, a), sphere(a * 0.68)]),
        sphere(a * 0.22, xf=[("translate", (0, 0, a * 0.55))]),
    ], xf=[("rotate", (rng.uniform(0, 360), rng.uniform(0, 360), rng.uniform(0, 360))),
           ("translate", (0, 0, a * 0.62))]), a * 1.2


def piece_nested(rng, s):
    a = s * rng.uniform(0.55, 0.8)
    inner = op("difference", [
        cube(a, a, a),
        sphere(a * 0.45, xf=[("scale", (1.0, 0.7, 1.25))]),
    ])
    return op("difference", [
        inner,
        cylinder(a * 1.6, a * 0.18, xf=[("rotate", (90, 0, 0))]),
        cube(a * 0.5, a * 0.5, a * 0.5, xf=[("translate", (a / 2, a / 2, a / 2))]),
    ], xf=[("rotate", (0, 0, rng.uniform(0, 90))), ("translate", (0, 0, a / 2))]), a


def piece_lenses(rng, s):
    r = s * rng.uniform(0.3, 0.42)
    off = r * 0.6
    return op("intersection", [
        sphere(r, xf=[("translate", (off, 0, 0))]),
        sphere(r, xf=[("translate", (-off, 0, 0))]),
    ], xf=[("scale", (rng.uniform(0.8, 1.3), rng.uniform(0.8, 1.6), rng.uniform(0.8, 1.2))),
           ("rotate", (rng.uniform(0, 360), rng.uniform(0, 360), rng.uniform(0, 360))),
           ("translate", (0, 0, r * 1.0))]), r * 2


def piece_cones(rng, s):
    h = s * rng.uniform(0.6, 1.0)
    r = s * rng.uniform(0.25, 0.4)
    notch = cube(r, r, h * 0.4, xf=[("rotate", (rng.uniform(0, 40), 0, 45)), ("translate", (r * 0.7, 0, h * 0.15))])
    return op("union", [
        op("difference", [cylinder(h, r, r * 0.2), notch], xf=[("translate", (0, 0, h / 2 + h * 0.1))]),
        cylinder(h * 0.1, r * 1.1, xf=[("translate", (0, 0, h * 0.05))]),
    ], xf=[("rotate", (0, 0, rng.uniform(0, 360)))]), h * 1.1


def piece_cheese(rng, s):
    w, d, h = s * rng.uniform(0.6, 0.85), s * rng.uniform(0.6, 0.85), s * rng.uniform(0.35, 0.6)
    holes = []
    for _ in range(rng.randint(6, 12)):
        rr = min(w, d, h) * rng.uniform(0.12, 0.3)
        holes.append(sphere(rr, xf=[("translate", (rng.uniform(-w / 2, w / 2), rng.uniform(-d / 2, d / 2),
                                                   rng.uniform(-h / 2, h / 2)))]))
    return op("difference", [cube(w, d, h)] + holes,
              xf=[("rotate", (0, 0, rng.uniform(0, 90))), ("translate", (0, 0, h / 2))]), h


def piece_rings(rng, s):
    big = s * rng.uniform(0.25, 0.32)
    small = big * rng.uniform(0.2, 0.35)
    return op("difference", [
        torus(big, small),
        cube(big * 1.2, big * 3, small * 3, xf=[("translate", (big * 0.6 + big * rng.uniform(-0.3, 0.3), 0, 0))]),
    ], xf=[("rotate", (90, 0, rng.uniform(0, 360))), ("translate", (0, 0, big + small))]), 2 * (big + small)


def piece_cutballs(rng, s):
    r = s * rng.uniform(0.3, 0.42)
    return op("difference", [
        sphere(r),
        cube(r, r, r, xf=[("rotate", (rng.uniform(0, 90), rng.uniform(0, 90), 0)), ("translate", (r * 0.6, r * 0.6, r * 0.5))]),
        cylinder(r * 3, r * 0.3, xf=[("rotate", (rng.uniform(0, 180), rng.uniform(0, 180), 0))]),
    ], xf=[("translate", (0, 0, r))]), 2 * r


PIECES = {
    "blocks": piece_blocks, "plates": piece_plates, "dice": piece_dice, "nested": piece_nested,
    "lenses": piece_lenses, "cones": piece_cones, "cheese": piece_cheese, "rings": piece_rings,
    "cutballs": piece_cutballs,
}
PER_PIECE = {"blocks": 3, "plates": 10, "dice": 3, "nested": 5, "lenses": 2, "cones": 3, "cheese": 10,
             "rings": 2, "cutballs": 3, "mixed": 4.5}

# Materials: (colour, reflect). Some pieces reflect ("some reflection").
MATERIALS = [((0.75, 0.74, 0.7), 0.0), ((0.8, 0.35, 0.25), 0.0), ((0.3, 0.5, 0.8), 0.0),
             ((0.85, 0.85, 0.9), 0.35), ((0.55, 0.75, 0.4), 0.0), ((0.9, 0.8, 0.4), 0.15)]
GROUND = ((0.45, 0.45, 0.48), 0.0)
BACKGROUND = (0.25, 0.38, 0.62)


def make_scene(kind, target, seed, aspect, with_ground=True):
    rng = random.Random("%s/%d/%d" % (kind, target, seed))
    npieces = max(1, round(target / PER_PIECE[kind]))
    cols = max(1, math.ceil(math.sqrt(npieces)))
    rows = math.ceil(npieces / cols)
    pitch = 10.0
    pieces = []
    top = 0.0
    for i in range(npieces):
        k = kind if kind != "mixed" else rng.choice(list(PIECES))
        node, height = PIECES[k](rng, pitch)
        top = max(top, height)
        gx, gy = i % cols, i // cols
        x = (gx + 0.5 + rng.uniform(-0.12, 0.12)) * pitch
        y = (gy + 0.5 + rng.uniform(-0.12, 0.12)) * pitch
        node["xf"].append(("translate", (x, y, 0)))
        node["mat"] = 3 if rng.random() < 0.15 else rng.choice([0, 1, 2, 4, 5])
        pieces.append(node)
    span_x, span_y = cols * pitch, rows * pitch
    margin = pitch * 0.5
    ground = cube(span_x + 2 * margin, span_y + 2 * margin, 1.0,
                  xf=[("translate", (span_x / 2, span_y / 2, -0.5))])
    ground["mat"] = -1
    nlights = 3 if kind == "mixed" else 1 + rng.randrange(2)
    ext = max(span_x, span_y)
    lights = [(span_x * 0.2, span_y * -0.3, ext * 1.2), (span_x * 1.1, span_y * 0.1, ext * 0.9),
              (span_x * -0.2, span_y * 1.0, ext * 1.4)][:nlights]
    center = (span_x / 2, span_y / 2, 0.0)
    eye = (span_x * 0.5 - ext * 0.5, span_y * 0.5 - ext * 1.25, ext * 1.0)
    fov = 42.0  # raycast: vertical, degrees
    angle = math.degrees(2 * math.atan(math.tan(math.radians(fov) / 2) * aspect))
    objects = sum(count(p) for p in pieces) + 1
    name = kind
    title = "%s: %d pieces, %d primitives (ground included), seed %d; written by bench/csg_family/make_family.py" % (
        kind, npieces, objects, seed)

    csg = ["// " + title,
           "camera(eye = %s, center = %s, up = [0, 0, 1], fov = %s);" % (v3(eye), v3(center), fmt(fov))]
    csg += ["light(position = %s, intensity = %s);" % (v3(p), fmt(1.0 / nlights ** 0.5)) for p in lights]
    csg.append("background(color = %s);" % v3(BACKGROUND))
    csg.append("union() {")

    def csg_mat(m):
        col, refl = GROUND if m < 0 else MATERIALS[m]
        return "material(color = %s, ambient = 0.1, diffuse = 0.7, specular = 0.3, shininess = 40%s) " % (
            v3(col), ", reflect = %s" % fmt(refl) if refl else "")

    for p in ([ground] if with_ground else []) + pieces:
        lines = []
        csg_node(p, 1, lines)
        lines[0] = "  " + csg_mat(p["mat"]) + lines[0].lstrip()
        csg += lines
    csg.append("}")

    pov = ["// " + title, "#version 3.7;", "global_settings { assumed_gamma 1.0 max_trace_level 5 }",
           "background { color rgb %s }" % p3(BACKGROUND),
           # The scene is right-handed with z up: a negative right vector makes
           # POV-Ray (left-handed) show it unmirrored.
           "camera { perspective location %s up y right -x*%s sky z angle %s look_at %s }" %
           (p3(eye), fmt(aspect), fmt(angle), p3(center))]
    pov += ["light_source { %s color rgb %s }" % (p3(p), fmt(1.0 / nlights ** 0.5)) for p in lights]
    for i, (col, refl) in enumerate(MATERIALS + [GROUND]):
        pov.append("#declare M%d = texture { pigment { color rgb %s } finish { ambient 0.1 diffuse 0.7 "
                   "specular 0.3 roughness 0.025%s } }" % (i, p3(col), " reflection %s" % fmt(refl) if refl else ""))
    pov.append("union {")
    for p in ([ground] if with_ground else []) + pieces:
        m = len(MATERIALS) if p["mat"] < 0 else p["mat"]
        pov_node(p, 1, pov, tex=" texture { M%d }" % m)
    pov.append("}")
    return name, objects, "\n".join(csg) + "\n", "\n".join(pov) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out_dir")
    ap.add_argument("--kinds", default=",".join(KINDS))
    ap.add_argument("--sizes", default="s,m,l")
    ap.add_argument("--seed", type=int, default=24)
    ap.add_argument("--aspect", default="1", help="image width/height, e.g. 1 or 1024/768")
    a = ap.parse_args()
    kinds = [k for k in a.kinds.split(",") if k]
    sizes = [s for s in a.sizes.split(",") if s]
    for k in kinds:
        if k not in KINDS:
            ap.error("unknown kind %r (known: %s)" % (k, ", ".join(KINDS)))
    for s in sizes:
        if s not in SIZES and not s.isdigit():
            ap.error("unknown size %r (s, m, l or a primitive count)" % s)
    num, _, den = a.aspect.partition("/")
    aspect = float(num) / float(den or 1)
    os.makedirs(a.out_dir, exist_ok=True)
    listing = []
    for k in kinds:
        for s in sizes:
            target = SIZES[s] if s in SIZES else int(s)
            _, objects, csg, pov = make_scene(k, target, a.seed, aspect)
            name = "%s-%s" % (k, s)
            with open(os.path.join(a.out_dir, name + ".csg"), "w") as f:
                f.write(csg)
            with open(os.path.join(a.out_dir, name + ".pov"), "w") as f:
                f.write(pov)
            # The same scene without its ground, for the masks: the background
            # then shows between the pieces, not only around the ground.
            _, _, csg, pov = make_scene(k, target, a.seed, aspect, with_ground=False)
            with open(os.path.join(a.out_dir, name + ".mask.csg"), "w") as f:
                f.write(csg)
            with open(os.path.join(a.out_dir, name + ".mask.pov"), "w") as f:
                f.write(pov)
            listing.append("%s %d" % (name, objects))
    with open(os.path.join(a.out_dir, "family.txt"), "w") as f:
        f.write("\n".join(listing) + "\n")


if __name__ == "__main__":
    main()
