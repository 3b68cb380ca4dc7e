#include "geometry/polygon.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace raycast {

namespace {

struct P2 {
  double x, y;
};

double cross2(const P2& o, const P2& a, const P2& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

void fan(std::span<const uint32_t> face, std::vector<std::array<uint32_t, 3>>& out) {
  for (size_t k = 1; k + 1 < face.size(); ++k) out.push_back({face[0], face[k], face[k + 1]});
}

}  // namespace

void triangulate_polygon(std::span<const Vec3> points, std::span<const uint32_t> face,
                         std::vector<std::array<uint32_t, 3>>& out) {
  const size_t n = face.size();
  if (n <= 3) {
    fan(face, out);
    return;
  }
  // Newell's normal; project onto the plane of its two smaller axes.
  Vec3 normal{0, 0, 0};
  for (size_t i = 0; i < n; ++i) {
    const Vec3& a = points[face[i]];
    const Vec3& b = points[face[(i + 1) % n]];
    normal += Vec3{(a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y)};
  }
  const double ax = std::fabs(normal.x), ay = std::fabs(normal.y), az = std::fabs(normal.z);
  const int drop = ax >= ay && ax >= az ? 0 : (ay >= az ? 1 : 2);
  if (normal[drop] == 0) {
    fan(face, out);
    return;
  }
  const int u = (drop + 1) % 3, v = (drop + 2) % 3;
  const double orient = normal[drop] > 0 ? 1 : -1;  // counter-clockwise in (u, v) when positive
  std::vector<P2> p(n);
  for (size_t i = 0; i < n; ++i) p[i] = {points[face[i]][u] * orient, points[face[i]][v]};

  bool convex = true;
  for (size_t i = 0; i < n && convex; ++i) convex = cross2(p[i], p[(i + 1) % n], p[(i + 2) % n]) >= 0;
  if (convex) {
    fan(face, out);
    return;
  }

  // Ear clipping over a ring of the remaining corners.
  std::vector<size_t> ring(n);
  for (size_t i = 0; i < n; ++i) ring[i] = i;
  while (ring.size() > 3) {
    const size_t m = ring.size();
    bool clipped = false;
    for (size_t k = 0; k < m && !clipped; ++k) {
      const size_t a = ring[(k + m - 1) % m], b = ring[k], c = ring[(k + 1) % m];
      if (cross2(p[a], p[b], p[c]) <= 0) continue;  // a reflex (or flat) corner is no ear
      bool empty = true;
      for (size_t j = 0; j < m && empty; ++j) {
        const size_t q = ring[j];
        if (q == a || q == b || q == c) continue;
        empty = !(cross2(p[a], p[b], p[q]) >= 0 && cross2(p[b], p[c], p[q]) >= 0 &&
                  cross2(p[c], p[a], p[q]) >= 0);
      }
      if (!empty) continue;
      out.push_back({face[a], face[b], face[c]});
      ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(k));
      clipped = true;
    }
    if (!clipped) break;  // crosses itself: no ear left
  }
  std::vector<uint32_t> rest(ring.size());
  for (size_t i = 0; i < ring.size(); ++i) rest[i] = face[ring[i]];
  fan(rest, out);
}

namespace {

// libtess2's VertLeq: by s, then t.
bool vert_leq(const P2& a, const P2& b) { return a.x < b.x || (a.x == b.x && a.y <= b.y); }

// libtess2's tesedgeSign(u, v, w) for u <= v <= w: positive where v lies
// above the segment u–w (in t).
double edge_sign(const P2& u, const P2& v, const P2& w) {
  const double gap_l = v.x - u.x, gap_r = w.x - v.x;
  if (gap_l + gap_r > 0) return (v.y - w.y) * gap_l + (v.y - u.y) * gap_r;
  return 0;
}

// The angle at b between b→a and b→c (libtess2's calcAngle).
double angle_at(const P2& a, const P2& b, const P2& c) {
  const double ux = c.x - b.x, uy = c.y - b.y, vx = a.x - b.x, vy = a.y - b.y;
  double num = ux * vx + uy * vy;
  const double den = std::sqrt(ux * ux + uy * uy) * std::sqrt(vx * vx + vy * vy);
  if (den > 0) num /= den;
  return std::acos(std::clamp(num, -1.0, 1.0));
}

// libtess2's tessMeshTessellateMonoRegion on the ring of a polygon that is
// counter-clockwise in p and monotone in x: an edge is named by its origin
// (node o: o → next[o]); a connection cuts one triangle off the ring.
// Returns false (nothing added) when the ring is not such a region.
bool monotone_region(const std::vector<P2>& p, std::vector<std::array<size_t, 3>>& tris) {
  const size_t n = p.size();
  std::vector<size_t> next(n), prev(n);
  for (size_t i = 0; i < n; ++i) {
    next[i] = (i + 1) % n;
    prev[i] = (i + n - 1) % n;
  }
  size_t up = 0;
  size_t guard = 0;
  while (vert_leq(p[next[up]], p[up]) && guard++ < n) up = prev[up];
  guard = 0;
  while (vert_leq(p[up], p[next[up]]) && guard++ < n) up = next[up];
  size_t lo = prev[up];
  auto cut_lo = [&] {  // tessMeshConnect(lo->Lnext, lo): the triangle (lo, b, next b)
    const size_t b = next[lo], x = next[b];
    tris.push_back({lo, b, x});
    next[lo] = x;
    prev[x] = lo;
  };
  auto cut_up = [&] {  // tessMeshConnect(up, up->Lprev): the triangle (prev up, up, next up)
    const size_t y = prev[up], d = next[up];
    tris.push_back({y, up, d});
    next[y] = d;
    prev[d] = y;
    up = y;
  };
  size_t steps = 0;
  while (next[up] != lo) {
    if (++steps > 4 * n) return false;
    if (vert_leq(p[next[up]], p[lo])) {
      // up's destination is on the left: triangles from lo's origin.
      while (next[lo] != up && (vert_leq(p[next[next[lo]]], p[next[lo]]) ||
                                edge_sign(p[lo], p[next[lo]], p[next[next[lo]]]) <= 0))
        cut_lo();
      lo = prev[lo];
    } else {
      // lo's origin is on the left: triangles from up's destination.
      while (next[lo] != up && (vert_leq(p[prev[up]], p[up]) || edge_sign(p[next[up]], p[up], p[prev[up]]) >= 0))
        cut_up();
      up = next[up];
    }
  }
  if (next[lo] == up) return false;
  while (next[next[lo]] != up) cut_lo();  // the rest is a fan at the leftmost point
  tris.push_back({lo, next[lo], next[next[lo]]});  // and the last face left
  return tris.size() == n - 2;
}

// Lawson flips with libtess2's rule until every inner edge is "locally
// Delaunay" (opposite angles summing to less than π + 0.01), as
// tessMeshRefineDelaunay leaves them; triangles are counter-clockwise in p.
void refine_delaunay(const std::vector<P2>& p, std::vector<std::array<size_t, 3>>& tris) {
  const size_t n = p.size();
  auto boundary = [&](size_t a, size_t b) { return (a + 1) % n == b || (b + 1) % n == a; };
  const size_t limit = tris.size() * tris.size() + 1;
  for (size_t iteration = 0; iteration < limit; ++iteration) {
    bool flipped = false;
    for (size_t i = 0; i < tris.size() && !flipped; ++i)
      for (int k = 0; k < 3 && !flipped; ++k) {
        const size_t a = tris[i][static_cast<size_t>(k)], b = tris[i][static_cast<size_t>((k + 1) % 3)],
                     c = tris[i][static_cast<size_t>((k + 2) % 3)];
        if (boundary(a, b)) continue;
        for (size_t j = i + 1; j < tris.size() && !flipped; ++j)
          for (int m = 0; m < 3; ++m) {
            if (tris[j][static_cast<size_t>(m)] != b || tris[j][static_cast<size_t>((m + 1) % 3)] != a) continue;
            const size_t d = tris[j][static_cast<size_t>((m + 2) % 3)];
            if (angle_at(p[a], p[c], p[b]) + angle_at(p[b], p[d], p[a]) < std::numbers::pi + 0.01) break;
            tris[i] = {c, a, d};  // the edge a–b becomes c–d
            tris[j] = {d, b, c};
            flipped = true;
            break;
          }
      }
    if (!flipped) return;
  }
}

}  // namespace

void triangulate_face_as_openscad(std::span<const Vec3> points, std::span<const uint32_t> face,
                                  std::vector<std::array<uint32_t, 3>>& out) {
  // Consecutive repeats (by position) go, as tessellate_faces drops them.
  auto same = [&](uint32_t a, uint32_t b) {
    return points[a].x == points[b].x && points[a].y == points[b].y && points[a].z == points[b].z;
  };
  std::vector<uint32_t> f;
  for (const uint32_t i : face)
    if (f.empty() || !same(f.back(), i)) f.push_back(i);
  while (f.size() > 1 && same(f.front(), f.back())) f.pop_back();
  const size_t n = f.size();
  if (n < 3) return;
  if (n == 3) {
    out.push_back({f[0], f[1], f[2]});
    return;
  }
  // polyhedron() lists faces clockwise seen from outside and OpenSCAD
  // reverses them before tessellating; the direction decides libtess2's
  // projection (its t axis) and so the diagonals.
  std::reverse(f.begin(), f.end());
  // libtess2's ComputeNormal: the axis of the largest extent, its two
  // extreme points, and the point making the widest triangle with them.
  Vec3 lo_v = points[f[0]], hi_v = points[f[0]];
  std::array<uint32_t, 3> lo_i{f[0], f[0], f[0]}, hi_i{f[0], f[0], f[0]};
  for (const uint32_t i : f)
    for (int a = 0; a < 3; ++a) {
      if (points[i][a] < lo_v[a]) {
        lo_v[a] = points[i][a];
        lo_i[static_cast<size_t>(a)] = i;
      }
      if (points[i][a] > hi_v[a]) {
        hi_v[a] = points[i][a];
        hi_i[static_cast<size_t>(a)] = i;
      }
    }
  int axis = 0;
  if (hi_v[1] - lo_v[1] > hi_v[0] - lo_v[0]) axis = 1;
  if (hi_v[2] - lo_v[2] > hi_v[axis] - lo_v[axis]) axis = 2;
  Vec3 normal{0, 0, 1};
  if (lo_v[axis] < hi_v[axis]) {
    const Vec3 v2 = points[hi_i[static_cast<size_t>(axis)]];
    const Vec3 d1 = points[lo_i[static_cast<size_t>(axis)]] - v2;
    double best = 0;
    for (const uint32_t i : f) {
      const Vec3 t = cross(d1, points[i] - v2);
      if (dot(t, t) > best) {
        best = dot(t, t);
        normal = t;
      }
    }
    if (best <= 0) {  // all on a line: nothing to cover
      return;
    }
  }
  // LongAxis, then s and t on the other two axes; t's sign makes the ring
  // counter-clockwise, as libtess2's CheckOrientation does.
  int drop = 0;
  if (std::fabs(normal.y) > std::fabs(normal.x)) drop = 1;
  if (std::fabs(normal.z) > std::fabs(normal[drop])) drop = 2;
  const int u = (drop + 1) % 3, v = (drop + 2) % 3;
  std::vector<P2> p(n);
  double area = 0;
  for (size_t i = 0; i < n; ++i) p[i] = {points[f[i]][u], points[f[i]][v]};
  for (size_t i = 0; i < n; ++i) area += p[i].x * p[(i + 1) % n].y - p[(i + 1) % n].x * p[i].y;
  if (area == 0) return;  // no area in its plane: libtess2 makes nothing
  if (area < 0)
    for (P2& q : p) q.y = -q.y;

  std::vector<std::array<size_t, 3>> tris;
  // Monotone in s: one local maximum in VertLeq order round the ring.
  size_t maxima = 0;
  for (size_t i = 0; i < n; ++i)
    if (!vert_leq(p[i], p[(i + n - 1) % n]) && !vert_leq(p[i], p[(i + 1) % n])) ++maxima;
  if (maxima != 1 || !monotone_region(p, tris)) {
    tris.clear();
    std::vector<uint32_t> local(n);
    for (size_t i = 0; i < n; ++i) local[i] = static_cast<uint32_t>(i);
    std::vector<Vec3> flat(n);
    for (size_t i = 0; i < n; ++i) flat[i] = {p[i].x, p[i].y, 0};
    std::vector<std::array<uint32_t, 3>> clipped;
    triangulate_polygon(flat, local, clipped);
    for (const auto& t : clipped) tris.push_back({t[0], t[1], t[2]});
  }
  refine_delaunay(p, tris);
  for (const auto& t : tris) out.push_back({f[t[0]], f[t[2]], f[t[1]]});  // the face's own winding
}

}  // namespace raycast
