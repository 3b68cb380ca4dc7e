"""Every bad array is a clear Python exception; good ones of other dtypes and layouts are converted."""
import numpy as np
import pytest

import raycast
from raycast import geom2d


@pytest.fixture(scope="module")
def scene():
    return raycast.Scene.from_string("sphere(r = 1);")


GOOD = np.array([[0, 0, -5, 0, 0, 1], [3, 0, -5, 0, 0, 1]], dtype=float)


@pytest.mark.parametrize("method", ["first_hit", "segments", "count_crossings"])
@pytest.mark.parametrize("bad,error,text", [
    (np.zeros((2, 5)), ValueError, r"rays: expected shape \(N, 6\).*got \(2, 5\)"),
    (np.zeros(6), ValueError, r"got \(6,\)"),
    (np.zeros((2, 6, 1)), ValueError, r"got \(2, 6, 1\)"),
    (np.array([["a"] * 6]), TypeError, r"rays: expected an array of real numbers.*<U1"),
    (np.zeros((2, 6), dtype=complex), TypeError, r"complex"),
    (np.zeros((2, 6), dtype=bool), TypeError, r"bool"),
    (np.array([[object()] * 6]), TypeError, r"object"),
    ("not an array", TypeError, r"rays"),
    (np.array([[0, 0, 0, 0, 0, np.nan]]), ValueError, r"rays: row 0 holds NaN"),
    (np.array([[0, 0, 0, 0, 0, 1], [np.inf, 0, 0, 0, 0, 1]]), ValueError, r"row 1 holds an infinite value"),
    (np.array([[0, 0, 0, 0, 0, 1], [0, 0, 0, 0, 0, 0]]), ValueError, r"row 1 has a zero direction"),
])
def test_bad_rays_are_refused(scene, method, bad, error, text):
    with pytest.raises(error, match=text):
        getattr(scene, method)(bad)


@pytest.mark.parametrize("method", ["first_hit", "segments", "count_crossings"])
def test_other_dtypes_and_layouts_are_converted(scene, method):
    want = getattr(scene, method)(GOOD)
    wide = np.zeros((2, 12))
    wide[:, ::2] = GOOD  # a strided view, not contiguous
    variants = [GOOD.astype(np.float32), GOOD.astype(np.int64), GOOD.tolist(), np.asfortranarray(GOOD),
                wide[:, ::2], GOOD[::-1][::-1]]
    assert not wide[:, ::2].flags.c_contiguous
    for v in variants:
        got = getattr(scene, method)(v)
        if isinstance(want, dict):
            for k in want:
                assert np.array_equal(got[k], want[k], equal_nan=True), k
        else:
            assert np.array_equal(got, want)
    empty = getattr(scene, method)(np.zeros((0, 6)))
    assert (len(empty["t"]) if method == "first_hit" else len(empty["offsets"]) - 1 if method == "segments"
            else len(empty)) == 0


def test_bad_points_and_options(scene):
    with pytest.raises(ValueError, match=r"points: expected shape \(N, 3\)"):
        scene.contains(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="points: row 1 holds NaN"):
        scene.contains([[0, 0, 0], [np.nan, 0, 0]])
    with pytest.raises(ValueError, match="tolerance"):
        scene.contains([[0, 0, 0]], tolerance=-1)
    with pytest.raises(ValueError, match="aa must be"):
        scene.render(width=8, height=8, aa="fancy")
    with pytest.raises(ValueError, match="width and height"):
        scene.render(width=0, height=8)
    with pytest.raises(ValueError, match="resolution"):
        scene.mass(resolution=-3)
    with pytest.raises(ValueError, match="facets"):
        raycast.Scene.from_string("cube(1);", facets="round")


def test_bad_2d_arrays():
    with pytest.raises(ValueError, match=r"segments: expected shape \(N, 4\)"):
        geom2d.SegmentBvh(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="segments: row 0 holds NaN"):
        geom2d.SegmentBvh([[0, 0, np.nan, 1]])
    bvh = geom2d.SegmentBvh([[0, -1, 0, 1]])
    with pytest.raises(ValueError, match="same number of rows"):
        bvh.first_hit(np.zeros((2, 2)), np.ones((3, 2)))
    with pytest.raises(ValueError, match="dirs: row 0 is zero"):
        bvh.first_hit(np.zeros((1, 2)), np.zeros((1, 2)))
    with pytest.raises(ValueError, match="rule must be"):
        geom2d.contains([[0, 0], [1, 0], [0, 1]], [[0.1, 0.1]], rule="odd")
    with pytest.raises(TypeError, match="polygon"):
        geom2d.contains(5, [[0.1, 0.1]])
    with pytest.raises(ValueError, match="points: row 0 holds an infinite"):
        geom2d.winding_number([[0, 0], [1, 0], [0, 1]], [[np.inf, 0]])
