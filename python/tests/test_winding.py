"""Points in meshes by the generalized winding number (Jacobson et al. 2013)."""
import numpy as np
import pytest

import raycast
from raycast import csg

V = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1)], dtype=float) * 2
QUADS = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]]


def tris(quads):
    return np.array([t for q in quads for t in ([q[0], q[1], q[2]], [q[0], q[2], q[3]])])


def test_closed_mesh_winding_is_one_inside_zero_outside_and_agrees_with_rays():
    scene = csg.polyhedron(V, tris(QUADS)).scene()
    rng = np.random.default_rng(1)
    p = rng.uniform(-1, 3, size=(4000, 3))
    p = p[np.min(np.abs(np.concatenate([p, p - 2], axis=1)), axis=1) > 1e-6]
    inside = np.all((p > 0) & (p < 2), axis=1)
    w = scene.winding_number(p)
    assert np.allclose(w, inside.astype(float), atol=1e-9)
    ray, rule = scene.contains(p, rule="ray", return_rule=True)
    assert rule == "ray"
    wind, rule = scene.contains(p, rule="winding", return_rule=True)
    assert rule == "winding"
    assert np.array_equal(ray, inside.astype(np.int8)) and np.array_equal(wind, ray)
    assert scene.contains(p, return_rule=True)[1] == "ray"  # closed: the exact ray rule answers


def test_mesh_with_a_hole_by_winding_number():
    # The cube without its top face: parity along a ray is wrong for every
    # ray that leaves through the hole; the winding number still says inside.
    scene = csg.polyhedron(V, tris(QUADS[:1] + QUADS[2:])).scene()
    rng = np.random.default_rng(2)
    inner = rng.uniform(0.2, 1.8, size=(2000, 3))
    outer = rng.uniform(3, 5, size=(500, 3)) * rng.choice([-1, 1], size=(500, 3))
    got, rule = scene.contains(np.vstack([inner, outer]), return_rule=True)
    assert rule == "winding"
    assert np.all(got[:2000] == 1) and np.all(got[2000:] == 0)
    w = scene.winding_number(inner)
    assert np.all((w > 0.5) & (w < 1.0))  # open: less than a full turn


def test_winding_rule_needs_meshes():
    scene = raycast.Scene.from_string("sphere(r = 1);")
    with pytest.raises(ValueError, match="meshes only"):
        scene.contains([[0, 0, 0]], rule="winding")
    with pytest.raises(ValueError, match="meshes only"):
        scene.winding_number([[0, 0, 0]])
    assert scene.contains([[0, 0, 0]], return_rule=True)[1] == "ray"
