"""The 2-D queries against brute force written here in numpy."""
import numpy as np
import pytest

from raycast import geom2d


def star(n, k, r=1.0, c=(0.0, 0.0), phase=0.0):
    i = (np.arange(n) * k) % n
    a = phase + 2 * np.pi * i / n
    return np.stack([c[0] + r * np.cos(a), c[1] + r * np.sin(a)], axis=1)


def brute_winding(contours, p):
    """Signed crossings of the ray toward +x, each edge intersected exactly (no half-open rule)."""
    w = np.zeros(len(p), dtype=int)
    crossings = np.zeros(len(p), dtype=int)
    for c in contours:
        a, b = c, np.roll(c, -1, axis=0)
        for (ax, ay), (bx, by) in zip(a, b):
            if ay == by:
                continue
            s = (p[:, 1] - ay) / (by - ay)
            x = ax + s * (bx - ax)
            hit = (s >= 0) & (s < 1) & (x > p[:, 0])
            crossings += hit
            w += np.where(hit, 1 if by > ay else -1, 0)
    return w, crossings


@pytest.mark.parametrize("n,k", [(5, 2), (7, 2), (7, 3), (9, 4), (11, 3), (8, 3)])
def test_self_intersecting_stars_under_both_rules(n, k):
    rng = np.random.default_rng(n * 10 + k)
    contours = [star(n, k, 1, phase=0.3), star(5, 2, 0.3, c=(0.2, 0.1), phase=1.0)[::-1]]
    p = rng.uniform(-1.2, 1.2, size=(20000, 2))
    w, crossings = brute_winding(contours, p)
    assert np.array_equal(geom2d.winding_number(contours, p), w)
    assert np.array_equal(geom2d.crossing_count(contours, p) % 2, crossings % 2)
    even_odd = geom2d.contains(contours, p, rule="evenodd")
    non_zero = geom2d.contains(contours, p, rule="nonzero")
    assert np.array_equal(even_odd, crossings % 2 == 1)
    assert np.array_equal(non_zero, w != 0)
    assert np.count_nonzero(even_odd != non_zero) > 100  # the rules differ on stars
    # One contour given as a single array is the same as a list of one.
    assert np.array_equal(geom2d.winding_number(contours[0], p), geom2d.winding_number([contours[0]], p))


def brute_first_hit(segs, o, d):
    a, b = segs[:, :2], segs[:, 2:]
    e = b - a
    den = d[0] * e[:, 1] - d[1] * e[:, 0]
    ao = a - o
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (ao[:, 0] * e[:, 1] - ao[:, 1] * e[:, 0]) / den
        u = (ao[:, 0] * d[1] - ao[:, 1] * d[0]) / den
    ok = (den != 0) & (u >= 0) & (u <= 1) & (t >= 0)
    t = np.where(ok, t, np.inf)
    i = int(np.argmin(t))
    return (t[i], i) if np.isfinite(t[i]) else (np.inf, -1)


def random_segments(rng, n, extent=10, length=2):
    a = rng.uniform(-extent, extent, size=(n, 2))
    th = rng.uniform(0, 2 * np.pi, size=n)
    l = rng.uniform(0.1 * length, length, size=n)
    return np.hstack([a, a + l[:, None] * np.stack([np.cos(th), np.sin(th)], axis=1)])


def test_segment_bvh_against_brute_force():
    rng = np.random.default_rng(3)
    segs = random_segments(rng, 2000)
    bvh = geom2d.SegmentBvh(segs)
    o = rng.uniform(-12, 12, size=(3000, 2))
    th = rng.uniform(0, 2 * np.pi, size=3000)
    d = np.stack([np.cos(th), np.sin(th)], axis=1)
    got = bvh.first_hit(o, d)
    hits = 0
    for i in range(len(o)):
        t, s = brute_first_hit(segs, o[i], d[i])
        assert got["t"][i] == pytest.approx(t, rel=1e-12, abs=1e-12)
        if s >= 0:
            hits += 1
            assert np.allclose(got["point"][i], o[i] + t * d[i], rtol=1e-12, atol=1e-12)
        else:
            assert got["segment"][i] == -1
    assert hits > 1000


def test_visibility_polygon_against_ray_fans():
    rng = np.random.default_rng(42)
    for _ in range(10):
        walls = []
        for s in random_segments(rng, 50, 8, 3):
            d = s[2:] - s[:2]
            if all(not (0 <= brute_first_hit(np.array([w]), s[:2], d)[0] <= 1) for w in walls):
                walls.append(s)
        walls = np.array(walls)
        eye = rng.uniform(-7, 7, size=2)
        poly = geom2d.visibility_polygon(walls, eye, margin=1)
        assert poly.ndim == 2 and poly.shape[1] == 2 and len(poly) >= 4
        x, y = poly[:, 0], poly[:, 1]
        assert 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) > 0  # counter-clockwise
        lo = np.minimum(np.min(walls[:, [0, 2]]), eye[0]) - 1, np.minimum(np.min(walls[:, [1, 3]]), eye[1]) - 1
        hi = np.maximum(np.max(walls[:, [0, 2]]), eye[0]) + 1, np.maximum(np.max(walls[:, [1, 3]]), eye[1]) + 1
        box = np.array([[lo[0], lo[1], hi[0], lo[1]], [hi[0], lo[1], hi[0], hi[1]],
                        [hi[0], hi[1], lo[0], hi[1]], [lo[0], hi[1], lo[0], lo[1]]])
        everything = np.vstack([walls, box])
        edges = np.hstack([poly, np.roll(poly, -1, axis=0)])
        for th in rng.uniform(0, 2 * np.pi, size=360):
            d = np.array([np.cos(th), np.sin(th)])
            want, _ = brute_first_hit(everything, eye, d)
            got, _ = brute_first_hit(edges, eye, d)
            assert got == pytest.approx(want, rel=1e-7, abs=1e-9)
