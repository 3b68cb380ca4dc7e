#!/usr/bin/env python3
"""The POV-Ray isosurface benchmark's scenes (issue 22), written twice: as
raycast scenes (implicit(f, bounds)) and as POV-Ray 3.7 isosurface {} scenes
with the same function, container, camera, light and finish.

    bench/implicit/make_isosurfaces.py OUT_DIR [--aspect W/H]

For each field NAME it writes NAME.csg, NAME.pov (max_gradient at the field's
true bound), NAME.pov11 .pov (POV-Ray's default max_gradient 1.1) and
NAME.mask.csg / NAME.mask.pov / NAME.mask11.pov: the same scenes lit flat
(white object, black background, no shadows) for the hit masks.

The fields (inside where f < 0), all in the same text for both programs:
  torus   sqrt((sqrt(x²+y²) - 2)² + z²) - 0.6        a distance: bound 1
  gyroid  |sin(kx)cos(ky) + sin(ky)cos(kz) + sin(kz)cos(kx)| - 0.08, k = 2π/1.5,
          in a 3-unit box (a sheet); its gradient is at most k·√6 (each of the
          three partials is a·b - c·d with |a|,|b|,|c|,|d| <= 1, so at most √2)
  blend   three spheres blended by the polynomial smooth minimum
          (min(a, b) - max(k - |a - b|, 0)² / 4k, k = 0.8): bound 1 (its partial
          derivatives are weights that sum to 1)
"""
import argparse
import math
import os

K = 2 * math.pi / 1.5


def sphere(cx, cy, cz, r):
    return "(sqrt((x-%g)*(x-%g) + (y-%g)*(y-%g) + (z-%g)*(z-%g)) - %g)" % (cx, cx, cy, cy, cz, cz, r)


def smin(a, b, k):
    h = "max(%g - abs(%s - %s), 0)" % (k, a, b)
    return "(min(%s, %s) - %s*%s/%g)" % (a, b, h, h, 4 * k)


FIELDS = {
    "torus": {
        "f": "sqrt((sqrt(x*x + y*y) - 2)*(sqrt(x*x + y*y) - 2) + z*z) - 0.6",
        "bounds": ((-2.7, -2.7, -0.7), (2.7, 2.7, 0.7)),
        "bound": 1.0,
        "eye": (5.5, -6.5, 4.5), "center": (0, 0, 0), "fov": 40,
    },
    "gyroid": {
        "f": "abs(sin(%.17g*x)*cos(%.17g*y) + sin(%.17g*y)*cos(%.17g*z) + sin(%.17g*z)*cos(%.17g*x)) - 0.08"
             % ((K,) * 6),
        "bounds": ((-1.5, -1.5, -1.5), (1.5, 1.5, 1.5)),
        "bound": K * math.sqrt(6),
        "eye": (5, -6, 4), "center": (0, 0, 0), "fov": 40,
    },
    "blend": {
        "f": smin(smin(sphere(0, 0, 0, 1), sphere(1.6, 0, 0.2, 0.7), 0.8), sphere(0.3, 0.2, 1.3, 0.6), 0.8),
        "bounds": ((-1.3, -1.3, -1.3), (2.6, 1.3, 2.2)),
        "bound": 1.0,
        "eye": (4.5, -6, 3.5), "center": (0.6, 0, 0.4), "fov": 40,
    },
}

LIGHT = (6, -8, 10)
COLOR = (0.85, 0.7, 0.35)
AMBIENT, DIFFUSE = 0.15, 0.75


def v3(p):
    return "[%s]" % ", ".join("%.17g" % c for c in p)


def p3(p):
    return "<%s>" % ", ".join("%.17g" % c for c in p)


def write(out, name, spec, aspect):
    (x0, y0, z0), (x1, y1, z1) = spec["bounds"]
    fov = spec["fov"]
    angle = math.degrees(2 * math.atan(math.tan(math.radians(fov) / 2) * aspect))
    for mask in (False, True):
        bg = (0, 0, 0)
        csg = [
            "// %s, written by bench/implicit/make_isosurfaces.py" % name,
            "camera(eye = %s, center = %s, up = [0, 0, 1], fov = %g);" % (v3(spec["eye"]), v3(spec["center"]), fov),
            "background(color = %s);" % v3(bg),
        ]
        if mask:
            csg.append("material(color = [1, 1, 1], ambient = 1, diffuse = 0, specular = 0)")
        else:
            csg.append("light(position = %s);" % v3(LIGHT))
            csg.append("material(color = %s, ambient = %g, diffuse = %g, specular = 0)" % (v3(COLOR), AMBIENT, DIFFUSE))
        csg.append('implicit(f = "%s", bounds = [%s, %s]);' % (spec["f"], v3((x0, y0, z0)), v3((x1, y1, z1))))
        with open(os.path.join(out, name + (".mask" if mask else "") + ".csg"), "w") as f:
            f.write("\n".join(csg) + "\n")
        for suffix, grad in (("", spec["bound"]), ("11", 1.1)):
            pov = [
                "// %s, written by bench/implicit/make_isosurfaces.py" % name,
                "#version 3.7;",
                "global_settings { assumed_gamma 1.0 }",
                "background { color rgb %s }" % p3(bg),
                # Right-handed with z up: a negative right vector keeps it unmirrored.
                "camera { perspective location %s up y right -x*%.17g sky z angle %.17g look_at %s }"
                % (p3(spec["eye"]), aspect, angle, p3(spec["center"])),
            ]
            if mask:
                finish = "pigment { color rgb 1 } finish { ambient 1 diffuse 0 }"
            else:
                pov.append("light_source { %s color rgb 1 }" % p3(LIGHT))
                finish = "pigment { color rgb %s } finish { ambient %g diffuse %g }" % (p3(COLOR), AMBIENT, DIFFUSE)
            pov += [
                "isosurface {",
                "  function { %s }" % spec["f"],
                "  contained_by { box { %s, %s } }" % (p3((x0, y0, z0)), p3((x1, y1, z1))),
                "  max_gradient %.17g" % grad,
                "  accuracy 0.001",
                "  texture { %s }" % finish,
                "}",
            ]
            tag = (".mask" if mask else "") + (suffix and "." + suffix)
            with open(os.path.join(out, name + tag + ".pov"), "w") as f:
                f.write("\n".join(pov) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out_dir")
    ap.add_argument("--aspect", default="1/1")
    a = ap.parse_args()
    num, _, den = a.aspect.partition("/")
    aspect = float(num) / float(den or 1)
    os.makedirs(a.out_dir, exist_ok=True)
    for name, spec in FIELDS.items():
        write(a.out_dir, name, spec, aspect)


if __name__ == "__main__":
    main()
