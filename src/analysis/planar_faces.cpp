// See planar_faces.hpp.
#include "analysis/planar_faces.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "analysis/quadrature.hpp"
#include "csg/evaluator.hpp"

namespace raycast::planar {

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr uint32_t kNoVertex = 0xffffffffu;

// One triangle of a planar face, in world coordinates. `vid`: the mesh's
// vertices welded by position (kNoVertex for a block's), to tell a
// neighbour sharing an edge or a corner from a triangle that cuts through.
struct Tri {
  uint32_t prim, face;
  uint32_t polygon;  // a mesh's polygon (Mesh::face_of); a block's face
  std::array<Vec3, 3> w;
  std::array<uint32_t, 3> vid;
  Box box;
};

// The moments of a tetrahedron (Tonon 2004, "Explicit exact formulas for the
// 3-D tetrahedron inertia tensor in terms of its vertex coordinates"):
// V = det/6, ∫x_i = V·S_i/4, ∫x_i x_j = V/20·(Σ_a p_a,i p_a,j + S_i S_j),
// S = Σ_a p_a. Signed by the vertices' order.
void add_tetrahedron(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3, Moments& m) {
  const double v = dot(p1 - p0, cross(p2 - p0, p3 - p0)) / 6;
  const Vec3 s = p0 + p1 + p2 + p3;
  auto second = [&](int i, int j) {
    return v / 20 * (p0[i] * p0[j] + p1[i] * p1[j] + p2[i] * p2[j] + p3[i] * p3[j] + s[i] * s[j]);
  };
  m[0] += v;
  m[1] += v;
  m[2] += v * s.x / 4;
  m[3] += v * s.y / 4;
  m[4] += v * s.z / 4;
  m[5] += second(0, 0);
  m[6] += second(1, 1);
  m[7] += second(2, 2);
  m[8] += second(0, 1);
  m[9] += second(0, 2);
  m[10] += second(1, 2);
}

// Whether the cone of directions u, w (from a common corner, in the plane
// with normal n) contains direction d, up to `tol` of the lengths.
bool cone_contains(const Vec3& u, const Vec3& w, const Vec3& d, const Vec3& n) {
  const double den = dot(cross(u, w), n);
  if (den == 0) return true;  // a degenerate corner: assume the worst
  const double alpha = dot(cross(d, w), n) / den, beta = dot(cross(u, d), n) / den;
  const double tol = 1e-9;
  return alpha >= -tol && beta >= -tol;
}

// Two triangles of one closed mesh that share corners (by welded vertex):
// whether they meet anywhere else (a fold or a cut through the mesh).
bool neighbours_meet(const Tri& f, const Tri& g, int shared, double margin) {
  if (shared >= 3) return true;  // the same triangle twice
  const Vec3 nf = cross(f.w[1] - f.w[0], f.w[2] - f.w[0]), ng = cross(g.w[1] - g.w[0], g.w[2] - g.w[0]);
  const double lf = length(nf), lg = length(ng);
  if (lf == 0 || lg == 0) return true;
  const Vec3 uf = nf / lf, ug = ng / lg;
  const Vec3 l = cross(uf, ug);
  const bool coplanar = length(l) < 1e-6;
  // The corners of each, the shared ones first (in matching order).
  std::array<int, 3> fi{}, gi{};
  int k = 0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      if (f.vid[a] == g.vid[b] && k < 3) {
        fi[k] = a;
        gi[k] = b;
        ++k;
      }
  if (k != shared) return true;
  for (int a = 0, kf = k; a < 3; ++a)
    if (std::find(fi.begin(), fi.begin() + k, a) == fi.begin() + k) fi[kf++] = a;
  for (int b = 0, kg = k; b < 3; ++b)
    if (std::find(gi.begin(), gi.begin() + k, b) == gi.begin() + k) gi[kg++] = b;
  if (shared == 2) {
    // Across a shared edge two triangles meet elsewhere only when they lie
    // in one plane on the same side of it.
    if (!coplanar) return false;
    const Vec3 p = f.w[fi[0]], q = f.w[fi[1]];
    const double sf = dot(cross(q - p, f.w[fi[2]] - p), uf), sg = dot(cross(q - p, g.w[gi[2]] - p), uf);
    return !(sf * sg < 0);
  }
  // One shared corner v.
  const Vec3 v = f.w[fi[0]];
  const Vec3 a = f.w[fi[1]] - v, b = f.w[fi[2]] - v, c = g.w[gi[1]] - v, d = g.w[gi[2]] - v;
  if (!coplanar) {
    // Their planes meet in the line v + t·l: each triangle holds a piece of
    // it from v one way or the other (or only v); they overlap beyond v
    // when both go the same way.
    const bool f_plus = cone_contains(a, b, l, uf), f_minus = cone_contains(a, b, -l, uf);
    const bool g_plus = cone_contains(c, d, l, ug), g_minus = cone_contains(c, d, -l, ug);
    return (f_plus && g_plus) || (f_minus && g_minus);
  }
  // In one plane: the two corners' sectors overlap unless a line through v
  // along one of their sides separates them.
  const double scale = std::max({length(a), length(b), length(c), length(d)});
  const double tol = margin * scale + 1e-12 * scale * scale;
  for (const Vec3& e : {a, b, c, d}) {
    auto side = [&](const Vec3& w) { return dot(cross(e, w), uf); };
    const double sa = side(a), sb = side(b), sc = side(c), sd = side(d);
    if ((sa >= -tol && sb >= -tol && sc <= tol && sd <= tol && (sa > tol || sb > tol) &&
         (sc < -tol || sd < -tol)) ||
        (sa <= tol && sb <= tol && sc >= -tol && sd >= -tol && (sa < -tol || sb < -tol) &&
         (sc > tol || sd > tol)))
      return false;
  }
  return true;
}

// Whether a triangle meets the surface of a block (local box, under xf).
bool meets_block(const Tri& f, const Primitive& q, double margin) {
  std::array<Vec3, 3> l;
  for (int i = 0; i < 3; ++i) l[i] = q.xf.local_from_world.point(f.w[i]);
  const Box& b = q.local_box;
  // The margin in the local frame: scaled by the transform's largest stretch.
  double stretch = 0;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) stretch = std::max(stretch, std::fabs(q.xf.local_from_world.m[r][c]));
  const double m = margin * 3 * stretch;
  bool inside = true;
  for (const Vec3& p : l)
    for (int a = 0; a < 3; ++a) inside &= p[a] > b.lo[a] + m && p[a] < b.hi[a] - m;
  if (inside) return false;  // in the open box: away from its faces
  // Separating axes of a box and a triangle (Akenine-Möller 2001): the box's
  // axes, the triangle's normal, the nine cross products.
  const Vec3 c = b.center(), h = b.size() * 0.5;
  std::array<Vec3, 3> t{l[0] - c, l[1] - c, l[2] - c};
  const std::array<Vec3, 3> e{t[1] - t[0], t[2] - t[1], t[0] - t[2]};
  auto separated = [&](const Vec3& axis) {
    const double r = h.x * std::fabs(axis.x) + h.y * std::fabs(axis.y) + h.z * std::fabs(axis.z);
    const double p0 = dot(t[0], axis), p1 = dot(t[1], axis), p2 = dot(t[2], axis);
    const double lo = std::min({p0, p1, p2}), hi = std::max({p0, p1, p2});
    const double pad = m * (std::fabs(axis.x) + std::fabs(axis.y) + std::fabs(axis.z));
    return lo > r + pad || hi < -r - pad;
  };
  for (int a = 0; a < 3; ++a) {
    Vec3 axis{0, 0, 0};
    axis[a] = 1;
    if (separated(axis)) return false;
    for (const Vec3& ed : e)
      if (separated(cross(axis, ed))) return false;
  }
  return !separated(cross(e[0], e[1]));
}

uint64_t cell_key(int64_t x, int64_t y, int64_t z) {
  return (static_cast<uint64_t>(x) & 0x1fffff) | (static_cast<uint64_t>(y) & 0x1fffff) << 21 |
         (static_cast<uint64_t>(z) & 0x1fffff) << 42;
}

}  // namespace

bool triangles_meet(const std::array<Vec3, 3>& f, const std::array<Vec3, 3>& g, double margin) {
  const std::array<Vec3, 3> ef{f[1] - f[0], f[2] - f[1], f[0] - f[2]}, eg{g[1] - g[0], g[2] - g[1], g[0] - g[2]};
  const Vec3 nf = cross(ef[0], ef[1]), ng = cross(eg[0], eg[1]);
  auto separated = [&](const Vec3& axis) {
    const double len = length(axis);
    if (!(len > 0)) return false;
    const double f0 = dot(f[0], axis), f1 = dot(f[1], axis), f2 = dot(f[2], axis);
    const double g0 = dot(g[0], axis), g1 = dot(g[1], axis), g2 = dot(g[2], axis);
    const double pad = margin * len;
    return std::min({g0, g1, g2}) > std::max({f0, f1, f2}) + pad ||
           std::min({f0, f1, f2}) > std::max({g0, g1, g2}) + pad;
  };
  if (separated(nf) || separated(ng)) return false;
  for (const Vec3& a : ef)
    for (const Vec3& b : eg)
      if (separated(cross(a, b))) return false;
  // In one plane (or nearly): the edges' normals within it.
  for (const Vec3& a : ef)
    if (separated(cross(nf, a))) return false;
  for (const Vec3& b : eg)
    if (separated(cross(ng, b))) return false;
  return true;
}

Moments prism_moments(const Vec3& a, const Vec3& b, const Vec3& c, double z0) {
  // Bottom corners under the top ones; three tetrahedra fill the prism.
  const Vec3 ba{a.x, a.y, z0}, bb{b.x, b.y, z0}, bc{c.x, c.y, z0};
  Moments m{};
  add_tetrahedron(ba, bb, bc, a, m);
  add_tetrahedron(bb, bc, a, b, m);
  add_tetrahedron(bc, a, b, c, m);
  if (m[0] < 0)
    for (double& x : m) x = -x;
  return m;
}

ExactFaces exact_faces(const Scene::Impl& scene, const std::vector<uint8_t>& enabled, double density,
                       double z0, const Vec3& about) {
  const CsgTree& tree = scene.tree;
  auto on = [&](size_t p) { return enabled.empty() || enabled[p] != 0; };
  ExactFaces out;
  std::vector<Tri> tris;
  std::vector<uint32_t> others;  // enabled primitives that are neither blocks nor meshes
  Box all;
  for (size_t p = 0; p < tree.primitives.size(); ++p) {
    if (!on(p)) continue;
    const Primitive& prim = tree.primitives[p];
    const auto id = static_cast<uint32_t>(p);
    if (prim.type == PrimitiveType::kBlock) {
      const Box& b = prim.local_box;
      for (uint32_t face = 0; face < 6; ++face) {
        const int a = static_cast<int>(face / 2), u = (a + 1) % 3, v = (a + 2) % 3;
        std::array<Vec3, 4> q;
        for (int i = 0; i < 4; ++i) {
          Vec3 l;
          l[a] = face % 2 == 0 ? b.lo[a] : b.hi[a];
          l[u] = i == 1 || i == 2 ? b.hi[u] : b.lo[u];
          l[v] = i >= 2 ? b.hi[v] : b.lo[v];
          q[i] = prim.xf.world_from_local.point(l);
        }
        for (const auto& [i, j, k] : {std::array<int, 3>{0, 1, 2}, std::array<int, 3>{0, 2, 3}}) {
          Tri t{id, face, face, {q[i], q[j], q[k]}, {kNoVertex, kNoVertex, kNoVertex}, {}};
          for (const Vec3& w : t.w) t.box.extend(w);
          tris.push_back(t);
        }
      }
    } else if (prim.type == PrimitiveType::kMesh && !prim.surface) {
      const Mesh& mesh = tree.meshes[prim.mesh];
      // Vertices welded by position: a neighbour is a neighbour even where
      // the file repeats a corner.
      std::unordered_map<uint64_t, uint32_t> weld;
      std::vector<uint32_t> canonical(mesh.vertices().size());
      for (size_t i = 0; i < mesh.vertices().size(); ++i) {
        const Vec3& w = mesh.vertices()[i];
        uint64_t h = 1469598103934665603ull;
        for (int a = 0; a < 3; ++a) h = (h ^ std::bit_cast<uint64_t>(w[a] + 0.0)) * 1099511628211ull;
        auto [it, fresh] = weld.try_emplace(h, static_cast<uint32_t>(i));
        canonical[i] = fresh || mesh.vertices()[it->second] == w ? it->second : static_cast<uint32_t>(i);
      }
      for (uint32_t t = 0; t < mesh.triangles().size(); ++t) {
        const auto& tri = mesh.triangles()[t];
        Tri x{id, t, mesh.face_of(t), {}, {canonical[tri[0]], canonical[tri[1]], canonical[tri[2]]}, {}};
        for (int i = 0; i < 3; ++i) {
          x.w[i] = prim.xf.world_from_local.point(mesh.vertices()[tri[i]]);
          x.box.extend(x.w[i]);
        }
        tris.push_back(x);
      }
    } else {
      others.push_back(id);
      continue;
    }
    all.extend(prim.world_box);
  }
  if (tris.empty()) return out;
  const double size = std::max({all.size().x, all.size().y, all.size().z});
  double magnitude = size;
  for (int a = 0; a < 3; ++a) magnitude = std::max({magnitude, std::fabs(all.lo[a]), std::fabs(all.hi[a])});
  // Closer than this counts as touching: a few units in the last place of
  // the coordinates, and the spans' own merging distance.
  const double margin = 1e-9 * size + 64 * kEps * magnitude;

  // A uniform grid over the triangles' boxes, cells about the size of a
  // typical triangle, for the pairs that may meet.
  std::vector<double> extents(tris.size());
  for (size_t i = 0; i < tris.size(); ++i)
    extents[i] = std::max({tris[i].box.size().x, tris[i].box.size().y, tris[i].box.size().z});
  std::nth_element(extents.begin(), extents.begin() + static_cast<std::ptrdiff_t>(extents.size() / 2),
                   extents.end());
  const double cell = std::max({extents[extents.size() / 2], size / 256, 1e-300});
  auto index = [&](double x, double lo) { return static_cast<int64_t>(std::floor((x - lo) / cell)); };
  std::unordered_map<uint64_t, std::vector<uint32_t>> grid;
  auto for_cells = [&](const Box& b, auto&& fn) {
    const int64_t x0 = index(b.lo.x - margin, all.lo.x), x1 = index(b.hi.x + margin, all.lo.x);
    const int64_t y0 = index(b.lo.y - margin, all.lo.y), y1 = index(b.hi.y + margin, all.lo.y);
    const int64_t z0c = index(b.lo.z - margin, all.lo.z), z1c = index(b.hi.z + margin, all.lo.z);
    for (int64_t x = x0; x <= x1; ++x)
      for (int64_t y = y0; y <= y1; ++y)
        for (int64_t z = z0c; z <= z1c; ++z) fn(cell_key(x, y, z));
  };
  for (size_t i = 0; i < tris.size(); ++i)
    for_cells(tris[i].box, [&](uint64_t key) { grid[key].push_back(static_cast<uint32_t>(i)); });

  auto boxes_meet = [&](const Box& a, const Box& b) {
    for (int k = 0; k < 3; ++k)
      if (a.lo[k] > b.hi[k] + margin || b.lo[k] > a.hi[k] + margin) return false;
    return true;
  };
  // A triangle is cut when another primitive's surface or another triangle
  // of its own mesh comes within the margin.
  std::vector<uint8_t> cut(tris.size(), 0);
  tbb::enumerable_thread_specific<std::vector<uint32_t>> seen_lists;
  tbb::parallel_for(size_t{0}, tris.size(), [&](size_t i) {
    const Tri& f = tris[i];
    for (const uint32_t q : others)
      if (boxes_meet(f.box, tree.primitives[q].world_box)) {
        cut[i] = 1;
        return;
      }
    std::vector<uint32_t>& seen = seen_lists.local();
    seen.clear();
    bool meets = false;
    for_cells(f.box, [&](uint64_t key) {
      if (meets) return;
      const auto it = grid.find(key);
      if (it == grid.end()) return;
      for (const uint32_t j : it->second) {
        if (j == i) continue;
        const Tri& g = tris[j];
        if (g.prim == f.prim && f.vid[0] == kNoVertex) continue;  // a block's own faces
        if (!boxes_meet(f.box, g.box)) continue;
        if (std::find(seen.begin(), seen.end(), j) != seen.end()) continue;
        seen.push_back(j);
        if (g.prim != f.prim) {
          const Primitive& q = tree.primitives[g.prim];
          if (q.type == PrimitiveType::kBlock ? meets_block(f, q, margin) : triangles_meet(f.w, g.w, margin)) {
            meets = true;
            return;
          }
          continue;
        }
        int shared = 0;
        for (const uint32_t a : f.vid)
          for (const uint32_t b : g.vid) shared += a == b ? 1 : 0;
        if (shared > 0 ? neighbours_meet(f, g, shared, margin) : triangles_meet(f.w, g.w, margin)) {
          meets = true;
          return;
        }
      }
    });
    if (meets) cut[i] = 1;
  });

  // A planar polygon of a mesh (a cylinder's cap, fanned into triangles
  // that all meet at one corner) is cut as a whole when one of its
  // triangles is, and its triangles are named by the polygon in the rays'
  // signatures: the integrand is smooth across the fan's inner edges, so
  // the rays need not find them.
  out.signature.resize(tree.primitives.size());
  {
    std::unordered_map<uint64_t, std::vector<uint32_t>> polygons;  // (prim, polygon) -> triangles
    for (size_t i = 0; i < tris.size(); ++i)
      if (tris[i].vid[0] != kNoVertex) polygons[uint64_t{tris[i].prim} << 32 | tris[i].polygon].push_back(
          static_cast<uint32_t>(i));
    for (const auto& [key, members] : polygons) {
      if (members.size() < 2) continue;
      const Tri& t0 = tris[members[0]];
      const Vec3 n0 = normalize(cross(t0.w[1] - t0.w[0], t0.w[2] - t0.w[0]));
      bool flat = std::isfinite(n0.x) && std::isfinite(n0.y) && std::isfinite(n0.z), any_cut = false;
      for (const uint32_t i : members) {
        const Tri& t = tris[i];
        for (const Vec3& w : t.w) flat &= std::fabs(dot(w - t0.w[0], n0)) <= 64 * kEps * magnitude;
        any_cut |= cut[i] != 0;
      }
      if (!flat) continue;
      for (const uint32_t i : members) {
        if (any_cut) cut[i] = 1;
        auto& names = out.signature[tris[i].prim];
        if (names.empty()) names.resize(tree.meshes[tree.primitives[tris[i].prim].mesh].triangles().size(), 0);
        names[tris[i].face] = tris[i].polygon + 1;
      }
    }
  }

  // Per face (a block's face is two triangles): cut, or exact with the sign
  // the ray through its centre gives.
  struct Face {
    uint32_t prim, face;
    size_t first, count;  // its triangles in tris
    int sign = 0;         // +1 the solid's exit, −1 its entry, 0 not on its boundary
    bool exact = false;
  };
  std::vector<Face> faces;
  for (size_t i = 0; i < tris.size();) {
    size_t j = i + 1;
    while (j < tris.size() && tris[j].prim == tris[i].prim && tris[j].face == tris[i].face) ++j;
    faces.push_back({tris[i].prim, tris[i].face, i, j - i});
    i = j;
  }
  struct Caster {
    CsgEvaluator eval;
    SpanList spans;
  };
  tbb::enumerable_thread_specific<Caster> casters;
  tbb::parallel_for(size_t{0}, faces.size(), [&](size_t k) {
    Face& face = faces[k];
    double area = 0;
    Vec3 centre{0, 0, 0};
    bool any_cut = false;
    for (size_t i = face.first; i < face.first + face.count; ++i) {
      const Tri& t = tris[i];
      const double a = 0.5 * ((t.w[1].x - t.w[0].x) * (t.w[2].y - t.w[0].y) -
                              (t.w[2].x - t.w[0].x) * (t.w[1].y - t.w[0].y));
      area += std::fabs(a);
      centre = centre + (t.w[0] + t.w[1] + t.w[2]) * (std::fabs(a) / 3);
      any_cut |= cut[i] != 0;
    }
    if (area == 0) {  // seen edge-on: no ray along z crosses it
      face.exact = true;
      return;
    }
    if (any_cut) return;
    centre = centre / area;
    Caster& c = casters.local();
    const RayD ray{{centre.x, centre.y, z0}, {0, 0, 1}, 0, kInf};
    if (enabled.empty())
      c.eval.all_spans(tree, ray, c.spans);
    else
      c.eval.all_spans(tree, ray, enabled, c.spans);
    const SurfaceRef me{face.prim, face.face};
    int found = 0, sign = 0;
    for (size_t s = 0; s < c.spans.size(); ++s) {
      if (c.spans[s].in == me) {
        ++found;
        sign = -1;
      }
      if (c.spans[s].out == me) {
        ++found;
        sign = 1;
      }
    }
    if (found > 1) return;  // crossed twice: not a plain face
    face.sign = sign;
    face.exact = true;
  });

  out.exact.resize(tree.primitives.size());
  for (size_t p = 0; p < tree.primitives.size(); ++p) {
    const Primitive& prim = tree.primitives[p];
    if (!on(p)) continue;
    if (prim.type == PrimitiveType::kBlock) out.exact[p].assign(6, 0);
    if (prim.type == PrimitiveType::kMesh) out.exact[p].assign(tree.meshes[prim.mesh].triangles().size(), 0);
  }
  std::array<quadrature::Sum, 11> sum, err;
  const Vec3 z_about{0, 0, z0 - about.z};
  for (const Face& face : faces) {
    ++out.faces;
    if (!face.exact) continue;
    ++out.exact_faces;
    out.exact[face.prim][face.face] = 1;
    if (face.sign == 0) continue;
    for (size_t i = face.first; i < face.first + face.count; ++i) {
      const Tri& t = tris[i];
      const Moments m = prism_moments(t.w[0] - about, t.w[1] - about, t.w[2] - about, z_about.z);
      for (int c = 0; c < 11; ++c) {
        const double x = face.sign * (c == 0 ? 1.0 : density) * m[c];
        sum[c].add(x);
        // Rounding: the corners' coordinates (relative to `about`, a few
        // units in the last place of their magnitude) and the products.
        err[c].add(std::fabs(x) * 64 * kEps * (1 + magnitude / std::max(size, 1e-300)));
      }
    }
  }
  for (int c = 0; c < 11; ++c) {
    out.value[c] = sum[c].value();
    out.error[c] = err[c].value();
  }
  return out;
}

}  // namespace raycast::planar
