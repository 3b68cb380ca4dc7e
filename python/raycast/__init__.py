"""raycast: CSG ray casting (Roth 1982) from Python.

    import raycast
    scene = raycast.Scene.load("model.csg")
    hits = scene.first_hit(rays)        # rays: (N, 6) origin, direction
    segs = scene.segments(rays)         # CSR: offsets, t_in, t_out, ...

Every batch runs with the GIL released on the library's own thread pool.
See docs/python.md.
"""
from ._raycast import Error, Scene
from . import _raycast as _native
from . import csg, geom2d

__all__ = ["Error", "Scene", "csg", "geom2d"]
