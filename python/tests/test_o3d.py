"""The Open3D-style front end against analytic boxes (Open3D itself is not
installed here; see docs/python.md)."""
import numpy as np
import pytest

from raycast.o3d import RaycastingScene

QUADS = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]]
TRIS = np.array([t for q in QUADS for t in ([q[0], q[1], q[2]], [q[0], q[2], q[3]])], dtype=np.uint32)


def box(lo, hi):
    return np.array([[(lo, hi)[x][0], (lo, hi)[y][1], (lo, hi)[z][2]] for z in (0, 1) for y in (0, 1)
                     for x in (0, 1)], dtype=np.float32)


BOXES = [((0, 0, 0), (1, 1, 1)), ((2, -1, 0.5), (3, 2, 1.5))]


def slab(o, d, lo, hi):
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (np.array(lo) - o) / d, (np.array(hi) - o) / d
    tn, tf = np.max(np.minimum(t1, t2), axis=1), np.min(np.maximum(t1, t2), axis=1)
    return tn, tf


def test_cast_rays_count_and_occupancy_on_two_boxes():
    scene = RaycastingScene()
    ids = [scene.add_triangles(box(lo, hi), TRIS) for lo, hi in BOXES]
    assert ids == [0, 1]
    rng = np.random.default_rng(4)
    o = rng.uniform(-2, 5, size=(3000, 3))
    d = rng.uniform((0, -1, 0), (3, 2, 1.5), size=(3000, 3)) - o  # toward the boxes' region
    rays = np.hstack([o, d]).astype(np.float32)
    ans = scene.cast_rays(rays)
    assert ans["t_hit"].dtype == np.float32 and ans["geometry_ids"].dtype == np.uint32
    assert ans["primitive_uvs"].shape == (3000, 2) and ans["primitive_normals"].shape == (3000, 3)
    o64, d64 = rays[:, :3].astype(float), rays[:, 3:].astype(float)
    want_t = np.full(3000, np.inf)
    want_g = np.full(3000, RaycastingScene.INVALID_ID, dtype=np.uint32)
    crossings = np.zeros(3000, dtype=int)
    for g, (lo, hi) in enumerate(BOXES):
        tn, tf = slab(o64, d64, lo, hi)
        meets = (tn <= tf) & (tf >= 0)
        first = np.where(tn >= 0, tn, tf)
        closer = meets & (first < want_t)
        want_t = np.where(closer, first, want_t)
        want_g = np.where(closer, g, want_g)
        crossings += np.where(meets, np.where(tn >= 0, 2, 1), 0)
    hit = np.isfinite(want_t)
    assert hit.sum() > 500
    assert np.array_equal(np.isfinite(ans["t_hit"]), hit)
    assert np.allclose(ans["t_hit"][hit], want_t[hit], rtol=1e-5, atol=1e-5)
    assert np.array_equal(ans["geometry_ids"], want_g)
    assert np.all(ans["primitive_ids"][~hit] == RaycastingScene.INVALID_ID)
    assert np.all(ans["primitive_ids"][hit] < len(TRIS))
    u, v = ans["primitive_uvs"][hit, 0], ans["primitive_uvs"][hit, 1]
    assert np.all((u >= -1e-4) & (v >= -1e-4) & (u + v <= 1 + 1e-4))  # the hit lies in its triangle
    n = ans["primitive_normals"][hit]
    assert np.allclose(np.abs(n).max(axis=1), 1, atol=1e-6)  # axis-aligned unit normals
    assert np.array_equal(scene.count_intersections(rays), crossings)
    q = rng.uniform(-1, 4, size=(5000, 3)).astype(np.float32)
    inside = np.zeros(5000, dtype=bool)
    for lo, hi in BOXES:
        inside |= np.all((q > np.array(lo)) & (q < np.array(hi)), axis=1)
    occ = scene.compute_occupancy(q)
    assert occ.dtype == np.float32 and np.array_equal(occ, inside.astype(np.float32))
    # Shapes (..., 6) keep their leading dimensions, as Open3D's do.
    assert scene.cast_rays(rays.reshape(30, 100, 6))["t_hit"].shape == (30, 100)


def test_o3d_errors():
    scene = RaycastingScene()
    with pytest.raises(ValueError, match="add_triangles first"):
        scene.cast_rays(np.zeros((1, 6), dtype=np.float32))
    with pytest.raises(ValueError, match="vertex_positions"):
        scene.add_triangles(np.zeros((4, 2), dtype=np.float32), TRIS)
    with pytest.raises(ValueError, match="triangle_indices"):
        scene.add_triangles(box((0, 0, 0), (1, 1, 1)), TRIS + 10)
    scene.add_triangles(box((0, 0, 0), (1, 1, 1)), TRIS)
    with pytest.raises(ValueError, match=r"rays: expected shape \(\.\.\., 6\)"):
        scene.cast_rays(np.zeros((3, 5), dtype=np.float32))
    with pytest.raises(NotImplementedError, match="compute_distance"):
        scene.compute_distance(np.zeros((1, 3), dtype=np.float32))
