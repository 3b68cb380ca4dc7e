// OpenSCAD 2021.01's faceting, rewritten from its rules (the functions named
// in each comment are OpenSCAD's, in src/calc.cc, src/degree_trig.cc,
// src/primitives.cc and src/GeometryEvaluator.cc of that release).
#include "geometry/openscad_facets.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "geometry/polygon.hpp"

namespace raycast {

namespace {

using Triangles = std::vector<std::array<uint32_t, 3>>;

// Reduces an angle in degrees to [0, 360) as degree_trig.cc does (NaN past
// the range where the reduction keeps no accuracy).
double reduce_degrees(double x) {
  if (x < 360.0 && x >= 0.0) return x;
  constexpr double kHuge = double(int64_t{1} << 26) * 360.0 * double(int64_t{1} << 26);
  if (!(x < kHuge && x > -kHuge)) return std::numeric_limits<double>::quiet_NaN();
  return x - 360.0 * std::floor(x / 360.0);
}

constexpr double kSqrt3Over2 = 0.86602540378443859659;

uint32_t add_vertex(MeshData& m, const Vec3& p) {
  m.vertices.push_back(p);
  return static_cast<uint32_t>(m.vertices.size() - 1);
}

void add_triangle(MeshData& m, uint32_t a, uint32_t b, uint32_t c, uint32_t face) {
  if (a == b || b == c || c == a) return;  // collapsed at an apex or on the axis
  m.triangles.push_back({a, b, c});
  m.face_of.push_back(face);
}

// A convex polygon (a circle's points) as a fan.
void add_fan(MeshData& m, std::span<const uint32_t> poly, uint32_t face) {
  for (size_t k = 1; k + 1 < poly.size(); ++k) add_triangle(m, poly[0], poly[k], poly[k + 1], face);
}

// Any planar polygon, concave included.
void add_polygon(MeshData& m, std::span<const uint32_t> poly, uint32_t face) {
  Triangles tris;
  triangulate_polygon(m.vertices, poly, tris);
  for (const auto& t : tris) add_triangle(m, t[0], t[1], t[2], face);
}

double cross2(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

double signed_area(const std::vector<Vec2>& loop) {
  double a = 0;
  for (size_t i = 0, n = loop.size(); i < n; ++i) {
    const Vec2& p = loop[i];
    const Vec2& q = loop[(i + 1) % n];
    a += p.x * q.y - q.x * p.y;
  }
  return a / 2;
}

// Even-odd point in polygon; `on_edge` is set when p lies on the outline.
bool inside(const std::vector<Vec2>& loop, const Vec2& p, bool& on_edge) {
  bool in = false;
  on_edge = false;
  for (size_t i = 0, n = loop.size(), j = n - 1; i < n; j = i++) {
    const Vec2& a = loop[i];
    const Vec2& b = loop[j];
    const double c = cross2(a, b, p);
    const double len2 = (b.x - a.x) * (b.x - a.x) + (b.y - a.y) * (b.y - a.y);
    if (std::fabs(c) <= 1e-12 * len2 && p.x >= std::min(a.x, b.x) && p.x <= std::max(a.x, b.x) &&
        p.y >= std::min(a.y, b.y) && p.y <= std::max(a.y, b.y)) {
      on_edge = true;
      return false;
    }
    if ((a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y)) in = !in;
  }
  return in;
}

// Drops repeated and collinear points until none is left to drop.
std::vector<Vec2> simplify(std::vector<Vec2> p) {
  bool changed = true;
  while (changed && p.size() >= 3) {
    changed = false;
    for (size_t i = 0; i < p.size() && p.size() >= 3; ++i) {
      const size_t n = p.size();
      const Vec2& a = p[(i + n - 1) % n];
      const Vec2& b = p[i];
      const Vec2& c = p[(i + 1) % n];
      const double ab = std::hypot(b.x - a.x, b.y - a.y), bc = std::hypot(c.x - b.x, c.y - b.y);
      // Collinear to within rounding (Clipper tests on its integer grid).
      if (b == a || std::fabs(cross2(a, b, c)) <= 1e-12 * ab * bc) {
        p.erase(p.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
        --i;
      }
    }
  }
  if (p.size() < 3) p.clear();
  return p;
}

// Gives the shell made of triangles [first, end) the orientation `sign`
// (+1 outward, −1 inward) by its signed volume.
void orient_shell(MeshData& m, size_t first, int sign) {
  double v = 0;
  for (size_t t = first; t < m.triangles.size(); ++t) {
    const auto& tri = m.triangles[t];
    v += dot(m.vertices[tri[0]], cross(m.vertices[tri[1]], m.vertices[tri[2]]));
  }
  if ((v < 0 && sign > 0) || (v > 0 && sign < 0))
    for (size_t t = first; t < m.triangles.size(); ++t) std::swap(m.triangles[t][1], m.triangles[t][2]);
}

}  // namespace

// degree_trig.cc, sin_degrees.
double openscad_sin_degrees(double x) {
  x = reduce_degrees(x);
  const bool oppose = x >= 180.0;
  if (oppose) x -= 180.0;
  if (x > 90.0) x = 180.0 - x;
  if (x < 45.0) {
    x = x == 30.0 ? 0.5 : std::sin(x * std::numbers::pi / 180.0);
  } else if (x == 45.0) {
    x = std::numbers::sqrt2 / 2;
  } else if (x == 60.0) {
    x = kSqrt3Over2;
  } else {  // NaN lands here
    x = std::cos((90.0 - x) * std::numbers::pi / 180.0);
  }
  return oppose ? -x : x;
}

// degree_trig.cc, cos_degrees.
double openscad_cos_degrees(double x) {
  x = reduce_degrees(x);
  bool oppose = x >= 180.0;
  if (oppose) x -= 180.0;
  if (x > 90.0) {
    x = 180.0 - x;
    oppose = !oppose;
  }
  if (x > 45.0) {
    x = x == 60.0 ? 0.5 : std::sin((90.0 - x) * std::numbers::pi / 180.0);
  } else if (x == 45.0) {
    x = std::numbers::sqrt2 / 2;
  } else if (x == 30.0) {
    x = kSqrt3Over2;
  } else {
    x = std::cos(x * std::numbers::pi / 180.0);
  }
  return oppose ? -x : x;
}

// calc.cc, Calc::get_fragments_from_r.
int openscad_fragments(double r, double fn, double fs, double fa) {
  if (r < kOpenscadGridFine || std::isinf(fn) || std::isnan(fn)) return 3;
  if (fn > 0.0) return static_cast<int>(fn >= 3 ? fn : 3);
  return static_cast<int>(std::ceil(std::fmax(std::fmin(360.0 / fa, r * 2 * std::numbers::pi / fs), 5)));
}

// primitives.cc, CIRCLE and generate_circle.
std::vector<Vec2> openscad_circle(double r, int fragments) {
  std::vector<Vec2> out;
  if (!(r > 0) || std::isinf(r)) return out;
  fragments = std::max(fragments, 3);
  out.reserve(static_cast<size_t>(fragments));
  for (int i = 0; i < fragments; ++i) {
    const double phi = (360.0 * i) / fragments;
    out.push_back({r * openscad_cos_degrees(phi), r * openscad_sin_degrees(phi)});
  }
  return out;
}

// primitives.cc, CYLINDER.
MeshData openscad_cylinder_mesh(double r1, double r2, double h, bool center, int fragments) {
  MeshData m;
  if (!(h > 0) || std::isinf(h) || !(r1 >= 0) || !(r2 >= 0) || !(r1 > 0 || r2 > 0) || std::isinf(r1) ||
      std::isinf(r2))
    return m;
  const int n = std::max(fragments, 3);
  const double z1 = center ? -h / 2 : 0, z2 = center ? h / 2 : h;
  // One ring per end; a zero radius is a single apex vertex.
  auto ring = [&](double r, double z) {
    std::vector<uint32_t> idx(static_cast<size_t>(n));
    if (r == 0) {
      std::fill(idx.begin(), idx.end(), add_vertex(m, {0, 0, z}));
      return idx;
    }
    for (int i = 0; i < n; ++i) {
      const double phi = (360.0 * i) / n;
      idx[static_cast<size_t>(i)] =
          add_vertex(m, {r * openscad_cos_degrees(phi), r * openscad_sin_degrees(phi), z});
    }
    return idx;
  };
  const std::vector<uint32_t> bottom = ring(r1, z1), top = ring(r2, z2);
  uint32_t face = 0;
  for (size_t i = 0; i < bottom.size(); ++i, ++face) {
    const size_t j = (i + 1) % bottom.size();
    // OpenSCAD splits a frustum's quad along bottom[j]–top[i]; it is planar.
    add_triangle(m, bottom[i], bottom[j], top[i], face);
    add_triangle(m, bottom[j], top[j], top[i], face);
  }
  if (r1 > 0) {
    std::vector<uint32_t> rev(bottom.rbegin(), bottom.rend());
    add_fan(m, rev, face++);
  }
  if (r2 > 0) add_fan(m, top, face++);
  return m;
}

// primitives.cc, SPHERE.
MeshData openscad_sphere_mesh(double r, int fragments) {
  MeshData m;
  if (!(r > 0) || std::isinf(r)) return m;
  const int n = std::max(fragments, 3);
  const int rings = (n + 1) / 2;
  std::vector<std::vector<uint32_t>> ring(static_cast<size_t>(rings));
  for (int i = 0; i < rings; ++i) {
    const double phi = (180.0 * (i + 0.5)) / rings;
    const double rr = r * openscad_sin_degrees(phi), z = r * openscad_cos_degrees(phi);
    for (int k = 0; k < n; ++k) {
      const double a = (360.0 * k) / n;
      ring[static_cast<size_t>(i)].push_back(
          add_vertex(m, {rr * openscad_cos_degrees(a), rr * openscad_sin_degrees(a), z}));
    }
  }
  uint32_t face = 0;
  add_fan(m, ring.front(), face++);  // top cap, counter-clockwise from +z
  for (size_t i = 0; i + 1 < ring.size(); ++i) {
    const auto& up = ring[i];
    const auto& lo = ring[i + 1];
    for (size_t k = 0; k < up.size(); ++k, ++face) {
      const size_t l = (k + 1) % up.size();
      add_triangle(m, lo[k], lo[l], up[l], face);  // a planar quad
      add_triangle(m, lo[k], up[l], up[k], face);
    }
  }
  std::vector<uint32_t> bottom(ring.back().rbegin(), ring.back().rend());
  add_fan(m, bottom, face++);
  return m;
}

namespace {
// rotateextrude.cc: an angle <= −360 or > 360 (or not a number) is 360.
double rotate_extrude_angle(double a) { return a <= -360 || a > 360 || std::isnan(a) ? 360 : a; }
}  // namespace

// GeometryEvaluator.cc, rotatePolygon.
int openscad_rotate_extrude_fragments(double max_r, double angle, double fn, double fs, double fa) {
  angle = rotate_extrude_angle(angle);
  const double f = std::fmax(openscad_fragments(max_r, fn, fs, fa) * std::fabs(angle) / 360, 1);
  return static_cast<int>(f);
}

// ClipperUtils.cc, fromPolygon2d and toPolygon2d: IntPoint(v·2^16) truncates.
std::vector<std::vector<Vec2>> openscad_clipper_snap(const std::vector<std::vector<Vec2>>& loops) {
  constexpr double kScale = 65536.0;
  std::vector<std::vector<Vec2>> out = loops;
  for (auto& l : out)
    for (Vec2& p : l) p = {std::trunc(p.x * kScale) / kScale, std::trunc(p.y * kScale) / kScale};
  return out;
}

std::vector<std::vector<Vec2>> openscad_clean_loops(const std::vector<std::vector<Vec2>>& loops) {
  std::vector<std::vector<Vec2>> out;
  for (const auto& l : loops) {
    std::vector<Vec2> s = simplify(l);
    if (s.size() >= 3 && signed_area(s) != 0) out.push_back(std::move(s));
  }
  for (size_t k = 0; k < out.size(); ++k) {
    int depth = 0;
    for (size_t o = 0; o < out.size(); ++o) {
      if (o == k) continue;
      for (const Vec2& p : out[k]) {  // the first point not on the other outline decides
        bool on_edge;
        const bool in = inside(out[o], p, on_edge);
        if (on_edge) continue;
        depth += in;
        break;
      }
    }
    const bool ccw = signed_area(out[k]) > 0;
    if (ccw != (depth % 2 == 0)) std::reverse(out[k].begin(), out[k].end());
  }
  return out;
}

MeshData openscad_rotate_extrude_mesh(const std::vector<std::vector<Vec2>>& loops, double angle_degrees,
                                      int fragments) {
  MeshData m;
  const double angle = rotate_extrude_angle(angle_degrees);
  if (angle == 0) return m;
  const bool full = angle == 360;
  const int n = std::max(fragments, 1);
  const int rings = full ? n : n + 1;  // a full turn closes on its first ring
  uint32_t face = 0;
  for (const auto& loop : openscad_clean_loops(loops)) {
    const size_t first_triangle = m.triangles.size();
    const size_t np = loop.size();
    // idx[j][i]: ring j's copy of point i (one vertex for a point on the axis).
    std::vector<std::vector<uint32_t>> idx(static_cast<size_t>(rings), std::vector<uint32_t>(np));
    for (size_t i = 0; i < np; ++i) {
      const Vec2& p = loop[i];
      uint32_t axis = 0;
      if (p.x == 0) axis = add_vertex(m, {0, 0, p.y});
      for (int j = 0; j < rings; ++j) {
        const double a = full ? -90 + (j % n) * 360.0 / n : 90 - j * angle / n;
        idx[static_cast<size_t>(j)][i] =
            p.x == 0 ? axis
                     : add_vertex(m, {p.x * openscad_sin_degrees(a), p.x * openscad_cos_degrees(a), p.y});
      }
    }
    const int sweeps = n;
    for (int j = 0; j < sweeps; ++j) {
      const auto& ra = idx[static_cast<size_t>(j)];
      const auto& rb = idx[static_cast<size_t>((j + 1) % rings)];
      for (size_t i = 0; i < np; ++i, ++face) {
        const size_t k = (i + 1) % np;
        // The quad of an edge and its next copy is a planar trapezoid.
        add_triangle(m, ra[i], rb[k], ra[k], face);
        add_triangle(m, ra[i], rb[i], rb[k], face);
      }
    }
    if (!full) {
      // Caps wound against the sweep's edges on ring 0 and with them on ring n.
      add_polygon(m, idx.front(), face++);
      std::vector<uint32_t> end(idx.back().rbegin(), idx.back().rend());
      add_polygon(m, end, face++);
    }
    // Outward for an outline, inward for a hole (clean_loops made outlines
    // counter-clockwise).
    orient_shell(m, first_triangle, signed_area(loop) > 0 ? 1 : -1);
  }
  return m;
}

// GeometryEvaluator.cc, extrudePolygon; calc.cc, Calc::get_diagonal_slices.
int openscad_linear_extrude_slices(const std::vector<std::vector<Vec2>>& loops, double height, Vec2 scale,
                                   double fn, double fs) {
  if (scale.x == scale.y) return 1;
  double max_delta_sqr = 0;
  for (const auto& l : loops)
    for (const Vec2& v : l) {
      const double dx = v.x - v.x * scale.x, dy = v.y - v.y * scale.y;
      max_delta_sqr = std::fmax(max_delta_sqr, dx * dx + dy * dy);
    }
  if (std::sqrt(max_delta_sqr) < kOpenscadGridFine || std::isinf(fn) || std::isnan(fn)) return 1;
  if (fn > 0.0) return std::max(static_cast<int>(fn), 1);
  return std::max(static_cast<int>(std::ceil(std::sqrt(max_delta_sqr + height * height) / fs)), 1);
}

namespace {

// GeometryEvaluator.cc, sgn_vdiff: −1, 0 or 1 as |v1| is shorter than,
// within 10 ppm of, or longer than |v2|.
int sgn_vdiff(double x1, double y1, double x2, double y2) {
  const double l1 = std::hypot(x1, y1), l2 = std::hypot(x2, y2);
  const double diff = 2 * std::fabs(l1 - l2) * 1e5;
  return diff > l1 + l2 ? (l1 < l2 ? -1 : 1) : 0;
}

}  // namespace

// GeometryEvaluator.cc, extrudePolygon and add_slice (twist = 0).
MeshData openscad_linear_extrude_mesh(const std::vector<std::vector<Vec2>>& loops, double height, bool center,
                                      Vec2 scale, int slices) {
  MeshData m;
  if (!(height > 0) || std::isinf(height)) return m;
  slices = std::max(slices, 1);
  const double h1 = center ? -height / 2.0 : 0, h2 = center ? height / 2.0 : height;
  const bool apex = scale.x == 0 && scale.y == 0;
  const bool planar_quads = scale.x == scale.y;  // else each triangle is its own face
  uint32_t face = 0;
  for (const auto& loop : openscad_clean_loops(loops)) {
    const size_t np = loop.size();
    const bool positive = signed_area(loop) > 0;
    // level[k][i]: point i at level k; the top of a (0, 0) scale is one apex.
    std::vector<std::vector<uint32_t>> level(static_cast<size_t>(slices) + 1, std::vector<uint32_t>(np));
    std::vector<std::vector<Vec2>> pos(level.size(), std::vector<Vec2>(np));
    for (int k = 0; k <= slices; ++k) {
      const double sx = 1 - (1 - scale.x) * k / slices, sy = 1 - (1 - scale.y) * k / slices;
      const double z = h1 + (h2 - h1) * k / slices;
      const bool is_apex = apex && k == slices;
      const uint32_t apex_index = is_apex ? add_vertex(m, {0, 0, z}) : 0;
      for (size_t i = 0; i < np; ++i) {
        pos[static_cast<size_t>(k)][i] = {sx * loop[i].x, sy * loop[i].y};
        level[static_cast<size_t>(k)][i] =
            is_apex ? apex_index : add_vertex(m, {sx * loop[i].x, sy * loop[i].y, z});
      }
    }
    for (int k = 0; k < slices; ++k) {
      const double sx2 = 1 - (1 - scale.x) * (k + 1) / slices, sy2 = 1 - (1 - scale.y) * (k + 1) / slices;
      const bool any_zero = sx2 == 0 || sy2 == 0;
      // With no twist OpenSCAD's back_twist is true: ties split the quad
      // across prev2–curr1 on an outline and prev1–curr2 on a hole.
      const bool flip = positive;
      const auto& lo = level[static_cast<size_t>(k)];
      const auto& hi = level[static_cast<size_t>(k) + 1];
      const auto& plo = pos[static_cast<size_t>(k)];
      const auto& phi = pos[static_cast<size_t>(k) + 1];
      for (size_t i = 0; i < np; ++i) {
        const size_t c = (i + 1) % np;  // prev = i, curr = c
        const int diff =
            sgn_vdiff(plo[i].x - phi[c].x, plo[i].y - phi[c].y, plo[c].x - phi[i].x, plo[c].y - phi[i].y);
        const bool split_first = diff == -1 || (diff == 0 && !flip);
        if (split_first != any_zero) {  // diagonal prev1–curr2
          add_triangle(m, lo[i], lo[c], hi[c], face);
          if (!planar_quads) ++face;
          add_triangle(m, lo[i], hi[c], hi[i], face);
        } else {  // diagonal prev2–curr1
          add_triangle(m, lo[i], lo[c], hi[i], face);
          if (!planar_quads) ++face;
          add_triangle(m, lo[c], hi[c], hi[i], face);
        }
        ++face;
      }
    }
    std::vector<uint32_t> bottom(level.front().rbegin(), level.front().rend());
    add_polygon(m, bottom, face++);
    // A top squashed to a segment by one zero scale keeps its (zero-area)
    // cap so that the shell stays closed.
    if (!apex) add_polygon(m, level.back(), face++);
  }
  return m;
}

double mesh_volume(std::span<const Vec3> vertices, std::span<const std::array<uint32_t, 3>> triangles) {
  double v = 0;
  for (const auto& t : triangles) v += dot(vertices[t[0]], cross(vertices[t[1]], vertices[t[2]]));
  return v / 6;
}

}  // namespace raycast
