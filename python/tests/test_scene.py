"""Scenes from Python against the CLI and the C++ API."""
import json
import math
import threading

import numpy as np
import pytest

import raycast
from raycast import csg
from conftest import SOURCE, read_png, run

EXAMPLES = ["examples/primitives.csg", "examples/flange.csg", "examples/ujoint.csg"]


def rays_at(scene, n, seed):
    """Random rays from a sphere around the scene's bounds toward random points inside them."""
    rng = np.random.default_rng(seed)
    b = scene.bounds
    lo, hi = np.array(b["lo"]), np.array(b["hi"])
    lo, hi = np.where(np.isfinite(lo), lo, -10), np.where(np.isfinite(hi), hi, 10)
    centre, radius = (lo + hi) / 2, np.linalg.norm(hi - lo) + 1
    u = rng.normal(size=(n, 3))
    origins = centre + radius * u / np.linalg.norm(u, axis=1, keepdims=True)
    targets = lo + (hi - lo) * rng.random((n, 3))
    return np.hstack([origins, targets - origins])


def none_inf(x):
    return math.inf if x is None else x


@pytest.mark.parametrize("path", EXAMPLES)
def test_segments_and_first_hit_equal_raycast_query_json(cli, path):
    scene = raycast.Scene.load(str(SOURCE / path))
    rays = rays_at(scene, 12, seed=len(path))
    segs = scene.segments(rays)
    hits = scene.first_hit(rays)
    off = segs["offsets"]
    assert off.shape == (len(rays) + 1,) and off[0] == 0 and off[-1] == len(segs["t_in"])
    nonempty = 0
    for i, r in enumerate(rays):
        out = json.loads(run([cli, "query", str(SOURCE / path), "--json", "--origin", ",".join(map(repr, r[:3])),
                              "--dir", ",".join(map(repr, r[3:]))]))
        want = out["segments"]
        got = range(off[i], off[i + 1])
        assert len(want) == len(got), f"ray {i}"
        nonempty += bool(want)
        for w, k in zip(want, got):
            assert segs["t_in"][k] == w["t_in"]
            assert segs["t_out"][k] == none_inf(w["t_out"])
            for end, prim, face in (("in", "in_primitive", "in_face"), ("out", "out_primitive", "out_face")):
                p = segs[prim][k]
                assert p == (-1 if w[end]["primitive"] is None else w[end]["primitive"])
                if p >= 0:
                    assert scene.face_name(p, int(segs[face][k])) == w[end]["face"]
                    assert scene.primitive(p)["path"] == w[end]["path"]
            assert scene.material_names[segs["material"][k]] == w["material"]
        # The first hit is the first entry the segment list shows.
        entries = [w for w in want if w["in"]["primitive"] is not None]
        if want and want[0]["in"]["primitive"] is not None:
            e = want[0]["in"]
            assert hits["t"][i] == want[0]["t_in"]
            assert hits["primitive"][i] == e["primitive"]
            assert np.array_equal(hits["point"][i], e["point"])
            assert np.array_equal(hits["normal"][i], e["normal"])
            assert hits["region"][i] == scene.primitive(e["primitive"])["region"]
            assert np.all(np.isfinite(hits["uv"][i]))
        elif not entries:
            assert hits["t"][i] == math.inf and hits["primitive"][i] == -1
    assert nonempty >= 3


def random_csg(rng, depth):
    if depth == 0 or rng.random() < 0.25:
        kind = rng.integers(3)
        if kind == 0:
            node = csg.sphere(r=rng.uniform(0.5, 2))
        elif kind == 1:
            node = csg.cube(rng.uniform(0.5, 3, size=3), center=True)
        else:
            node = csg.cylinder(h=rng.uniform(1, 3), r=rng.uniform(0.3, 1.5), center=True)
        m = np.eye(4)
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        m[:3, :3] = q * np.sign(np.linalg.det(q))
        m[:3, 3] = rng.uniform(-2, 2, size=3)
        return csg.multmatrix(m, node)
    op = [csg.union, csg.difference, csg.intersection][rng.integers(3)]
    return op(*[random_csg(rng, depth - 1) for _ in range(rng.integers(2, 4))])


@pytest.mark.parametrize("seed", range(6))
def test_segments_of_random_csg_scenes_equal_the_cpp_api(dump, tmp_path, seed):
    rng = np.random.default_rng(100 + seed)
    tree = random_csg(rng, 3)
    path = tmp_path / "random.csg"
    path.write_text(tree.text())
    scene = raycast.Scene.load(str(path))
    rays = np.hstack([rng.uniform(-6, 6, size=(300, 3)), rng.normal(size=(300, 3))])
    segs = scene.segments(rays)
    lines = run([dump, str(path)], input="\n".join(" ".join(repr(float(x)) for x in r) for r in rays)).splitlines()
    assert len(lines) == len(rays)
    off = segs["offsets"]
    total = 0
    for i, line in enumerate(lines):
        f = line.split()
        count = int(f[0])
        assert off[i + 1] - off[i] == count, f"ray {i}"
        for j in range(count):
            v = f[1 + 7 * j:8 + 7 * j]
            k = off[i] + j
            assert segs["t_in"][k] == float(v[0]) and segs["t_out"][k] == float(v[1])
            assert segs["in_primitive"][k] == int(v[2]) and segs["out_primitive"][k] == int(v[4])
            if int(v[2]) >= 0:
                assert segs["in_face"][k] == int(v[3])
            if int(v[4]) >= 0:
                assert segs["out_face"][k] == int(v[5])
            assert segs["material"][k] == int(v[6])
        total += count
    # count_crossings agrees with the segment ends that are surfaces.
    crossings = scene.count_crossings(rays)
    for i in range(len(rays)):
        ks = range(off[i], off[i + 1])
        assert crossings[i] == sum(int(segs["in_primitive"][k] >= 0) + int(segs["out_primitive"][k] >= 0) for k in ks)
    assert total > 0 or scene.bounds["empty"]


def test_scene_built_in_python_equals_the_same_text():
    m = np.eye(4)
    m[:3, 3] = [1, 2, 3]
    part = csg.difference(csg.cube([4, 4, 2], center=True), csg.multmatrix(m, csg.sphere(r=1.5)),
                          csg.translate([1, 2, 3], csg.sphere(r=1.5)))
    a = part.scene()
    b = raycast.Scene.from_string(part.text())
    rays = rays_at(a, 500, seed=1)
    for key, va in a.segments(rays).items():
        assert np.array_equal(va, b.segments(rays)[key]), key
    # The two spheres are the same solid: multmatrix as a 4x4 is translate.
    c = csg.difference(csg.cube([4, 4, 2], center=True), csg.translate([1, 2, 3], csg.sphere(r=1.5))).scene()
    assert np.array_equal(a.segments(rays)["t_in"], c.segments(rays)["t_in"])
    with pytest.raises(ValueError, match="4x4"):
        csg.multmatrix(np.eye(3), csg.sphere())


def test_mesh_from_arrays_has_the_cube_volume():
    v = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1)], dtype=float) * 2
    f = np.array([[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]])
    scene = csg.polyhedron(v, f).scene()
    m = scene.mass()
    assert m["volume"]["value"] == pytest.approx(8, rel=1e-6)
    assert scene.contains([[1, 1, 1], [3, 1, 1]]).tolist() == [1, 0]


def test_contains_sphere_inside_outside_on():
    scene = csg.sphere(r=2).scene(facets="exact")
    rng = np.random.default_rng(5)
    p = rng.uniform(-3, 3, size=(3000, 3))
    r = np.linalg.norm(p, axis=1)
    keep = np.abs(r - 2) > 1e-6
    got = scene.contains(p[keep])
    assert np.array_equal(got, (r[keep] < 2).astype(np.int8))
    on = np.array([[2, 0, 0], [0, -2, 0], [0, 0, 2.0 + 1e-12]])
    assert scene.contains(on, tolerance=1e-9).tolist() == [2, 2, 2]
    assert scene.contains(on + [0.1, 0, 0], tolerance=1e-9).tolist()[0] == 0


def test_render_is_the_png_bytes(cli, tmp_path):
    path = SOURCE / "examples/primitives.csg"
    png = tmp_path / "p.png"
    run([cli, "render", str(path), "-o", str(png), "--size", "64x48", "--quiet"])
    want = read_png(png)
    scene = raycast.Scene.load(str(path))
    got = scene.render(width=64, height=48)
    assert got.dtype == np.uint8 and got.shape == (48, 64, 3)
    assert np.array_equal(got, want)
    assert np.array_equal(scene.render(width=64, height=48, threads=1), got)


def test_mass_is_the_json_dict(cli):
    path = SOURCE / "examples/flange.csg"
    want = json.loads(run([cli, "mass", str(path), "--json", "--resolution", "16"]))
    got = raycast.Scene.load(str(path)).mass(resolution=16)
    for d in (want, got):
        d.pop("seconds")
    assert got == want


def test_load_errors_are_exceptions_with_the_place(tmp_path):
    bad = tmp_path / "bad.csg"
    bad.write_text("cube(1);\nsphere(r = );\n")
    with pytest.raises(raycast.Error, match=r"bad.csg:2:"):
        raycast.Scene.load(str(bad))
    with pytest.raises(raycast.Error):
        raycast.Scene.load(str(tmp_path / "missing.csg"))
    with pytest.raises(raycast.Error, match="<text>:1:"):
        raycast.Scene.from_string("cube(;", "<text>")


def test_threads_share_a_scene_and_batches_release_the_gil():
    scene = raycast.Scene.load(str(SOURCE / "examples/ujoint.csg"))
    rays = rays_at(scene, 20000, seed=9)
    want = scene.first_hit(rays)["t"]
    results = [None] * 4

    def work(i):
        results[i] = scene.first_hit(rays)["t"]

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in results:
        assert np.array_equal(r, want)


def test_a_python_thread_runs_while_a_batch_casts():
    # With the GIL held through the call, the counting thread could not run
    # at all until it returned.
    scene = raycast.Scene.load(str(SOURCE / "examples/ujoint.csg"))
    rays = rays_at(scene, 400000, seed=10)
    count, stop = [0], threading.Event()

    def counter():
        while not stop.is_set():
            count[0] += 1

    t = threading.Thread(target=counter)
    t.start()
    try:
        before = count[0]
        scene.segments(rays)
        during = count[0] - before
    finally:
        stop.set()
        t.join()
    assert during > 1000
