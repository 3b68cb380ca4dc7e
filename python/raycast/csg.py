"""Building scenes in Python: primitives, CSG operations and 4x4 transforms.

    from raycast import csg
    part = csg.difference(csg.cube([10, 10, 2]),
                          csg.translate([5, 5, -1], csg.cylinder(h=4, r=2)))
    scene = part.scene()          # a raycast.Scene
    print(part.text())            # the scene-language text it stands for

A node is a small tree that prints itself as the scene language
(docs/scene-language.md) with every number in full precision (repr), so the
scene Python builds is exactly the scene the same text would load.
"""
import numpy as _np

from ._raycast import Scene as _Scene

__all__ = ["Node", "cube", "sphere", "cylinder", "torus", "halfspace", "polyhedron", "mesh", "union",
           "difference", "intersection", "translate", "rotate", "scale", "multmatrix", "transform", "color",
           "material", "scene"]


def _num(x):
    x = float(x)
    if not _np.isfinite(x):
        raise ValueError(f"expected a finite number, got {x!r}")
    return repr(x)


def _value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (int, _np.integer)):
        return str(int(v))
    if isinstance(v, (float, _np.floating)):
        return _num(v)
    if isinstance(v, _np.ndarray):
        v = v.tolist()
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} in a scene")


class Node:
    """One node of the scene language: a name, arguments, children."""

    def __init__(self, name, args=None, children=()):
        self.name = name
        self.args = dict(args or {})
        self.children = [c for c in children]
        for c in self.children:
            if not isinstance(c, Node):
                raise TypeError(f"{name}(): children must be raycast.csg nodes, got {type(c).__name__}")

    def text(self, indent=0):
        pad = "  " * indent
        args = ", ".join(f"{k} = {_value(v)}" if k else _value(v) for k, v in self.args.items())
        head = f"{pad}{self.name}({args})"
        if not self.children:
            return head + ";\n"
        return head + " {\n" + "".join(c.text(indent + 1) for c in self.children) + pad + "}\n"

    def scene(self, name="<python>", facets="auto"):
        """The raycast.Scene of this tree (and nothing else)."""
        return _Scene.from_string(self.text(), name, facets)

    # Operators in OpenSCAD's spirit: a | b union, a - b difference, a & b intersection.
    def __or__(self, other):
        return union(self, other)

    def __sub__(self, other):
        return difference(self, other)

    def __and__(self, other):
        return intersection(self, other)

    def __repr__(self):
        return f"<raycast.csg.{self.name}: {len(self.text())} characters of scene text>"


def _pos(x, name):
    x = float(x)
    if not (x > 0 and _np.isfinite(x)):
        raise ValueError(f"{name} must be a positive finite number, got {x!r}")
    return x


def _vec3(v, name):
    a = _np.asarray(v, dtype=float)
    if a.shape == ():
        a = _np.full(3, float(a))
    if a.shape != (3,) or not _np.all(_np.isfinite(a)):
        raise ValueError(f"{name} must be 3 finite numbers, got {v!r}")
    return a.tolist()


def cube(size=1, center=False):
    return Node("cube", {"size": _vec3(size, "cube size"), "center": bool(center)})


def sphere(r=1):
    return Node("sphere", {"r": _pos(r, "sphere r")})


def cylinder(h=1, r=None, r1=None, r2=None, center=False):
    r1 = r if r1 is None else r1
    r2 = r if r2 is None else r2
    if r1 is None or r2 is None:
        raise ValueError("cylinder: give r, or r1 and r2")
    return Node("cylinder", {"h": _pos(h, "cylinder h"), "r1": float(r1), "r2": float(r2), "center": bool(center)})


def torus(R=2, r=0.5):
    return Node("torus", {"R": _pos(R, "torus R"), "r": _pos(r, "torus r")})


def halfspace(normal=(0, 0, 1), offset=0):
    return Node("halfspace", {"normal": _vec3(normal, "halfspace normal"), "offset": float(offset)})


def polyhedron(points, faces):
    """A closed mesh from a (V, 3) float array and faces: an (F, k) integer array or a list of index lists."""
    pts = _np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise ValueError(f"polyhedron points: expected shape (V, 3), got {pts.shape}")
    if not _np.all(_np.isfinite(pts)):
        raise ValueError("polyhedron points: every coordinate must be finite")
    if isinstance(faces, _np.ndarray):
        if faces.ndim != 2 or faces.dtype.kind not in "iu":
            raise ValueError(f"polyhedron faces: expected an integer array (F, k), got {faces.dtype} {faces.shape}")
        faces = faces.tolist()
    faces = [[int(i) for i in f] for f in faces]
    for n, f in enumerate(faces):
        if len(f) < 3 or min(f) < 0 or max(f) >= len(pts):
            raise ValueError(f"polyhedron faces[{n}]: expected 3 or more indices in 0..{len(pts) - 1}, got {f}")
    return Node("polyhedron", {"points": pts.tolist(), "faces": faces})


mesh = polyhedron


def union(*children):
    return Node("union", {}, _flat(children))


def difference(*children):
    return Node("difference", {}, _flat(children))


def intersection(*children):
    return Node("intersection", {}, _flat(children))


def _flat(children):
    out = []
    for c in children:
        if isinstance(c, (list, tuple)):
            out.extend(c)
        else:
            out.append(c)
    return out


def translate(v, *children):
    return Node("translate", {"": _vec3(v, "translate")}, _flat(children))


def rotate(a, *children):
    """Rotation by Euler angles in degrees about x, then y, then z (OpenSCAD's rotate([ax, ay, az]))."""
    return Node("rotate", {"": _vec3(a, "rotate")}, _flat(children))


def scale(v, *children):
    return Node("scale", {"": _vec3(v, "scale")}, _flat(children))


def multmatrix(m, *children):
    """A 4x4 numpy transform (column vectors: p' = M p); the last row must be 0, 0, 0, 1."""
    a = _np.asarray(m, dtype=float)
    if a.shape != (4, 4):
        raise ValueError(f"multmatrix: expected a 4x4 matrix, got shape {a.shape}")
    if not _np.all(_np.isfinite(a)):
        raise ValueError("multmatrix: every entry must be finite")
    if not _np.array_equal(a[3], [0, 0, 0, 1]):
        raise ValueError(f"multmatrix: the last row must be [0, 0, 0, 1], got {a[3].tolist()}")
    return Node("multmatrix", {"": a.tolist()}, _flat(children))


transform = multmatrix


def color(c, *children):
    return Node("color", {"": c if isinstance(c, str) else list(map(float, c))}, _flat(children))


def material(*children, **properties):
    return Node("material", properties, _flat(children))


def scene(*children, camera=None, lights=()):
    """Several top-level objects (each its own region), with an optional camera
    dict(eye=..., center=..., fov=...) and lights (dicts of light() arguments)."""
    class _Top(Node):
        def text(self, indent=0):
            head = ""
            if camera:
                head += Node("camera", camera).text()
            for light in lights:
                head += Node("light", light).text()
            return head + "".join(c.text() for c in self.children)

    return _Top("scene", {}, _flat(children))
