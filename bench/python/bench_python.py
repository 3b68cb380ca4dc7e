#!/usr/bin/env python3
"""Throughput of the Python module and its overhead against the C++ batch API.

    PYTHONPATH=build/python /usr/bin/python3 bench/python/bench_python.py [--rays N] [--repeat R]

For each scene: N random rays (origins on a sphere around the bounds, aimed at
random points inside them), timed as the best of R runs: Scene.first_hit and
Scene.segments from Python (numpy in, dicts of arrays out) and the same rays
through Scene::first_hits / Scene::segments in C++ (build/raycast_batch_cast,
reading the same float64 file), then Scene.contains on N random points in the
bounds. The hit count and the sum of t must agree between the two.
"""
import argparse
import json
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

import raycast
from raycast import csg

ROOT = pathlib.Path(__file__).resolve().parents[2]


def uv_sphere_mesh(n_lat, n_lon, r=1.0):
    lat = np.linspace(0, np.pi, n_lat + 1)[1:-1]
    lon = np.linspace(0, 2 * np.pi, n_lon, endpoint=False)
    pts = [[0, 0, r]] + [[r * np.sin(a) * np.cos(b), r * np.sin(a) * np.sin(b), r * np.cos(a)]
                         for a in lat for b in lon] + [[0, 0, -r]]
    faces = []
    ring = lambda i, j: 1 + i * n_lon + (j % n_lon)
    for j in range(n_lon):
        faces.append([0, ring(0, j + 1), ring(0, j)])
    for i in range(n_lat - 2):
        for j in range(n_lon):
            faces.append([ring(i, j), ring(i, j + 1), ring(i + 1, j + 1)])
            faces.append([ring(i, j), ring(i + 1, j + 1), ring(i + 1, j)])
    last = len(pts) - 1
    for j in range(n_lon):
        faces.append([last, ring(n_lat - 2, j), ring(n_lat - 2, j + 1)])
    return np.array(pts), np.array(faces)


def rays_for(scene, n, rng):
    b = scene.bounds
    lo, hi = np.array(b["lo"]), np.array(b["hi"])
    centre, radius = (lo + hi) / 2, np.linalg.norm(hi - lo)
    u = rng.normal(size=(n, 3))
    o = centre + radius * u / np.linalg.norm(u, axis=1, keepdims=True)
    return np.hstack([o, lo + (hi - lo) * rng.random((n, 3)) - o]), lo, hi


def best(f, repeat):
    t = 1e300
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f()
        t = min(t, time.perf_counter() - t0)
    return t, out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rays", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--batch-cast", default=str(ROOT / "build/raycast_batch_cast"))
    args = ap.parse_args()
    rng = np.random.default_rng(16)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        v, f = uv_sphere_mesh(160, 320)
        (tmp / "mesh.csg").write_text(csg.polyhedron(v, f).text())
        scenes = [("ujoint.csg (CSG)", ROOT / "examples/ujoint.csg"),
                  (f"UV-sphere mesh ({len(f)} triangles)", tmp / "mesh.csg")]
        for name, path in scenes:
            scene = raycast.Scene.load(str(path))
            rays, lo, hi = rays_for(scene, args.rays, rng)
            raw = tmp / "rays.f64"
            np.ascontiguousarray(rays, dtype="<f8").tofile(raw)
            # Python and C++ alternate, run by run, so that the load of the
            # (shared) machine falls on both alike; the best of each counts.
            t_hit = t_seg = c_hit = c_seg = 1e300
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                hits = scene.first_hit(rays)
                t_hit = min(t_hit, time.perf_counter() - t0)
                t0 = time.perf_counter()
                scene.segments(rays)
                t_seg = min(t_seg, time.perf_counter() - t0)
                cpp = json.loads(subprocess.run([args.batch_cast, str(path), str(raw), "1"], check=True,
                                                capture_output=True, text=True).stdout)
                c_hit, c_seg = min(c_hit, cpp["first_hits_s"]), min(c_seg, cpp["segments_s"])
            cpp["first_hits_s"], cpp["segments_s"] = c_hit, c_seg
            pts = lo + (hi - lo) * rng.random((args.rays, 3))
            t_con, _ = best(lambda: scene.contains(pts), args.repeat)
            hit = hits["primitive"] >= 0
            assert cpp["hits"] == int(hit.sum()), (cpp["hits"], int(hit.sum()))
            assert abs(cpp["t_sum"] - float(hits["t"][hit].sum())) <= 1e-9 * abs(cpp["t_sum"])
            n = args.rays
            print(f"{name}: {n} rays, {int(hit.sum())} hits")
            print(f"  first_hit  Python {n / t_hit / 1e6:7.2f} Mrays/s   C++ {n / cpp['first_hits_s'] / 1e6:7.2f} "
                  f"Mrays/s   Python overhead {100 * (t_hit / cpp['first_hits_s'] - 1):+.1f} %")
            print(f"  segments   Python {n / t_seg / 1e6:7.2f} Mrays/s   C++ {n / cpp['segments_s'] / 1e6:7.2f} "
                  f"Mrays/s   Python overhead {100 * (t_seg / cpp['segments_s'] - 1):+.1f} %")
            print(f"  contains   {n / t_con / 1e6:7.2f} Mpoints/s (4 rays per point)")
            sys.stdout.flush()


if __name__ == "__main__":
    main()
