"""An Open3D-style front end: the names, dtypes and outputs of
open3d.t.geometry.RaycastingScene, answered by raycast, so that code written
for Open3D switches by changing one import:

    # scene = o3d.t.geometry.RaycastingScene()
    from raycast.o3d import RaycastingScene
    scene = RaycastingScene()
    mesh_id = scene.add_triangles(vertices, triangles)   # (V, 3) float32, (F, 3) uint32
    ans = scene.cast_rays(rays)                          # (..., 6) float32
    ans["t_hit"], ans["geometry_ids"], ans["primitive_ids"], ans["primitive_uvs"], ans["primitive_normals"]

Differences, stated: results are numpy arrays (Open3D gives its tensors;
anything with a .numpy() method is accepted as input). Every added mesh is one
solid of a CSG union, so where closed meshes overlap, the surfaces inside the
union are not there to hit or count (Open3D sees every triangle); for meshes
that do not overlap the answers are the same. compute_distance is not
implemented yet (raycast has no distance query for meshes so far).
"""
import numpy as np

from . import csg

INVALID_ID = 4294967295  # RaycastingScene.INVALID_ID


def _array(x, name):
    if hasattr(x, "numpy"):
        x = x.numpy()
    return np.asarray(x)


class RaycastingScene:
    INVALID_ID = INVALID_ID

    def __init__(self, nthreads=0):
        self._meshes = []  # (vertices float64 (V, 3), triangles int64 (F, 3))
        self._scene = None

    def add_triangles(self, vertex_positions, triangle_indices=None):
        """Adds a triangle mesh; returns its geometry id (0, 1, ...). Also
        accepts one argument with .vertex.positions and .triangle.indices (a
        tensor TriangleMesh)."""
        if triangle_indices is None:
            mesh = vertex_positions
            vertex_positions, triangle_indices = mesh.vertex.positions, mesh.triangle.indices
        v = _array(vertex_positions, "vertex_positions")
        f = _array(triangle_indices, "triangle_indices")
        if v.ndim != 2 or v.shape[1] != 3 or v.dtype.kind != "f":
            raise ValueError(f"vertex_positions: expected a float (V, 3) array, got {v.dtype} {v.shape}")
        if f.ndim != 2 or f.shape[1] != 3 or f.dtype.kind not in "iu":
            raise ValueError(f"triangle_indices: expected an integer (F, 3) array, got {f.dtype} {f.shape}")
        v = v.astype(np.float64)
        f = f.astype(np.int64)
        if len(f) and (f.min() < 0 or f.max() >= len(v)):
            raise ValueError(f"triangle_indices: every index must be in 0..{len(v) - 1}")
        self._meshes.append((v, f))
        self._scene = None
        return len(self._meshes) - 1

    def _commit(self):
        if self._scene is None:
            if not self._meshes:
                raise ValueError("RaycastingScene: add_triangles first")
            self._scene = csg.scene(*[csg.polyhedron(v, f) for v, f in self._meshes]).scene("<RaycastingScene>")
        return self._scene

    @staticmethod
    def _rays(rays):
        r = _array(rays, "rays")
        if r.shape[-1:] != (6,):
            raise ValueError(f"rays: expected shape (..., 6), got {r.shape}")
        return r.reshape(-1, 6), r.shape[:-1]

    def cast_rays(self, rays, nthreads=0):
        """The first surface each ray meets (t >= 0): t_hit (inf for a miss),
        geometry_ids and primitive_ids (INVALID_ID for a miss), primitive_uvs
        (barycentric u, v of the hit in its triangle) and primitive_normals
        (the triangle's unit normal, (v1 - v0) x (v2 - v0) normalized)."""
        scene = self._commit()
        flat, shape = self._rays(rays)
        s = scene.segments(flat)
        off = s["offsets"]
        n = len(flat)
        first = off[:-1]
        has = off[1:] > first
        k = np.where(has, first, 0)
        if len(s["t_in"]) == 0:
            k_in_prim = np.full(n, -1)
            t_in = t_out = np.full(n, np.inf)
            k_out_prim = k_in_face = k_out_face = k_in_prim
        else:
            k_in_prim, k_out_prim = s["in_primitive"][k], s["out_primitive"][k]
            k_in_face, k_out_face = s["in_face"][k], s["out_face"][k]
            t_in, t_out = s["t_in"][k], s["t_out"][k]
        # The first crossing: the first segment's entry, or its exit where the ray starts inside.
        use_in = has & (k_in_prim >= 0)
        use_out = has & ~use_in & (k_out_prim >= 0)
        hit = use_in | use_out
        t = np.where(use_in, t_in, np.where(use_out, t_out, np.inf))
        geom = np.where(use_in, k_in_prim, np.where(use_out, k_out_prim, -1))
        tri = np.where(use_in, k_in_face, np.where(use_out, k_out_face, -1))
        uvs = np.zeros((n, 2), dtype=np.float32)
        normals = np.zeros((n, 3), dtype=np.float32)
        for g, (v, f) in enumerate(self._meshes):
            sel = hit & (geom == g)
            if not np.any(sel):
                continue
            # The queries' face numbers are the mesh's own triangles; back to the input's.
            tri[sel] = scene.mesh_polygons(g)[tri[sel]]
            corners = v[f[tri[sel]]]  # (m, 3, 3)
            p = flat[sel, :3] + t[sel, None] * flat[sel, 3:]
            e1, e2 = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
            nrm = np.cross(e1, e2)
            normals[sel] = nrm / np.linalg.norm(nrm, axis=1, keepdims=True)
            # Barycentric coordinates of p: p = v0 + u e1 + v e2 (least squares in the triangle's plane).
            d = p - corners[:, 0]
            d11, d12, d22 = (e1 * e1).sum(1), (e1 * e2).sum(1), (e2 * e2).sum(1)
            b1, b2 = (d * e1).sum(1), (d * e2).sum(1)
            den = d11 * d22 - d12 * d12
            uvs[sel, 0] = (d22 * b1 - d12 * b2) / den
            uvs[sel, 1] = (d11 * b2 - d12 * b1) / den
        ids = lambda a: np.where(hit, a, INVALID_ID).astype(np.uint32).reshape(shape)
        return {"t_hit": t.astype(np.float32).reshape(shape), "geometry_ids": ids(geom),
                "primitive_ids": ids(tri), "primitive_uvs": uvs.reshape(shape + (2,)),
                "primitive_normals": normals.reshape(shape + (3,))}

    def count_intersections(self, rays, nthreads=0):
        """Surface crossings along each ray (t >= 0), int32."""
        flat, shape = self._rays(rays)
        return self._commit().count_crossings(flat).astype(np.int32).reshape(shape)

    def compute_occupancy(self, query_points, nthreads=0, nsamples=1):
        """1.0 inside a mesh, 0.0 outside (float32), by raycast's contains:
        the generalized winding number where a mesh is open, the ray rule else."""
        q = _array(query_points, "query_points")
        if q.shape[-1:] != (3,):
            raise ValueError(f"query_points: expected shape (..., 3), got {q.shape}")
        c = self._commit().contains(q.reshape(-1, 3), tolerance=0.0)
        return (c == 1).astype(np.float32).reshape(q.shape[:-1])

    def compute_distance(self, query_points, nthreads=0):
        raise NotImplementedError("raycast.o3d: compute_distance is not implemented yet "
                                  "(no distance-to-surface query for meshes in raycast so far)")
