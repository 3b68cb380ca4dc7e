#include "geometry/primitive.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "geometry/torus_intersect.hpp"
#include "math/polynomial.hpp"

namespace raycast {

std::string_view primitive_type_name(PrimitiveType type) {
  switch (type) {
    case PrimitiveType::kBlock:
      return "cube";
    case PrimitiveType::kSphere:
      return "sphere";
    case PrimitiveType::kCylinder:
      return "cylinder";
    case PrimitiveType::kTorus:
      return "torus";
    case PrimitiveType::kHalfspace:
      return "halfspace";
    case PrimitiveType::kQuadric:
      return "quadric";
    case PrimitiveType::kMesh:
      return "polyhedron";
    case PrimitiveType::kRevolve:
      return "revolve";
  }
  return "?";
}

std::string face_name(PrimitiveType type, uint32_t face) {
  static constexpr const char* kBoxFaces[6] = {"-x", "+x", "-y", "+y", "-z", "+z"};
  switch (type) {
    case PrimitiveType::kBlock:
      return face < 6 ? kBoxFaces[face] : "?";
    case PrimitiveType::kCylinder:
      return face == 0 ? "side" : (face == 1 ? "bottom" : "top");
    case PrimitiveType::kQuadric:
      return face == 0 ? std::string("surface")
                       : (face <= 6 ? fmt::format("bounds {}", kBoxFaces[face - 1]) : "?");
    case PrimitiveType::kMesh:
      return fmt::format("triangle {}", face);
    case PrimitiveType::kRevolve:
      return fmt::format("edge {}", face);
    case PrimitiveType::kHalfspace:
      return "plane";
    case PrimitiveType::kSphere:
    case PrimitiveType::kTorus:
      return "surface";
  }
  return "?";
}

namespace {

struct Breakpoint {
  double t;
  uint32_t face;
};

// Turns candidate surface crossings into spans: the ray is split at every
// breakpoint in [t0, t1] (inclusive, so that a range clipped exactly to a
// surface still names it) and each piece is classified by the exact inside test at its
// midpoint. A tangent (double) root then makes no phantom span, and a
// crossing of two surfaces at one t (a rim) needs no special case.
template <class Inside>
void spans_from_breakpoints(Breakpoint* bp, int n, double t0, double t1, uint32_t id, Inside&& inside,
                            const SpanTolerance& tol, SpanList& out) {
  // Insertion sort: there are at most eight breakpoints.
  for (int i = 1; i < n; ++i)
    for (int j = i; j > 0 && bp[j].t < bp[j - 1].t; --j) std::swap(bp[j], bp[j - 1]);
  double prev_t = t0;
  SurfaceRef prev_ref{};
  auto piece = [&](double t, SurfaceRef ref) {
    // Not the midpoint: a symmetric setting can put a tangent (double) root,
    // which makes no breakpoint, exactly there, where the value is 0. The
    // golden-section point is as good anywhere else in the piece.
    if (t > prev_t && inside(prev_t + 0.381966011250105 * (t - prev_t)))
      out.append({prev_t, t, prev_ref, ref}, tol);
    prev_t = t;
    prev_ref = ref;
  };
  for (int i = 0; i < n; ++i) {
    if (!(bp[i].t >= t0 && bp[i].t <= t1)) continue;
    piece(bp[i].t, SurfaceRef{id, bp[i].face});
  }
  piece(t1, SurfaceRef{});
}

// Appends the part of a span within [t0, t1]; a cut end names no surface.
void append_clipped(Span s, double t0, double t1, const SpanTolerance& tol, SpanList& out) {
  if (s.t_out <= t0 || s.t_in >= t1) return;
  clip_span(s, t0, t1);
  out.append(s, tol);
}

// The part of [t0, t1] worth classifying: the local box's range, widened a
// little so that a surface lying on the box (a cap, a clipping plane) gives
// a breakpoint strictly inside and keeps its name; the ray's own ends are
// kept where they cut tighter. False when the ray misses the box.
bool classification_range(const Box& box, const Vec3& o, const Vec3& d, double& t0, double& t1, double& mid) {
  // The whole line's range in the box, not [t0, t1]'s: the midpoint that
  // roots are computed about then does not depend on the query's range, so
  // a first-hit query with a shrinking t1 gets the very same crossings.
  double a = -kInf, b = kInf;
  if (!clip_to_box(box, o, d, a, b)) return false;
  mid = 0.5 * (a + b);
  const double margin = 1e-9 * (std::fabs(a) + std::fabs(b) + (b - a)) + 1e-300;
  t0 = std::max(t0, a - margin);
  t1 = std::min(t1, b + margin);
  return t0 <= t1;
}

// Roots of a t² + b t + c in the local frame, as breakpoints on `face`.
int add_quadratic_roots(double a, double b, double c, uint32_t face, double shift, Breakpoint* bp) {
  double roots[2];
  const int n = solve_quadratic(a, b, c, roots);
  for (int i = 0; i < n; ++i) bp[i] = {roots[i] + shift, face};
  return n;
}

void intersect_block(const Primitive& prim, uint32_t id, const Vec3& o, const Vec3& d, double t0, double t1,
                     const SpanTolerance& tol, SpanList& out) {
  SurfaceRef in{}, outr{};
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) {
      if (o[a] < prim.local_box.lo[a] || o[a] > prim.local_box.hi[a]) return;
      // In a face plane: inside only if the nudge points into the box.
      if (o[a] == prim.local_box.lo[a] && !nudged_inside(prim.nudge[a], true)) return;
      if (o[a] == prim.local_box.hi[a] && !nudged_inside(prim.nudge[a], false)) return;
      continue;
    }
    const double inv = 1.0 / d[a];
    double tn = (prim.local_box.lo[a] - o[a]) * inv;
    double tf = (prim.local_box.hi[a] - o[a]) * inv;
    uint32_t fn = 2 * a, ff = 2 * a + 1;
    if (tn > tf) {
      std::swap(tn, tf);
      std::swap(fn, ff);
    }
    // >= and <=: a range already clipped to this very face (by an enclosing
    // box) must still report the face as the surface crossed.
    if (tn >= t0) {
      t0 = tn;
      in = {id, fn};
    }
    if (tf <= t1) {
      t1 = tf;
      outr = {id, ff};
    }
    if (t0 > t1) return;
  }
  out.append({t0, t1, in, outr}, tol);
}

// The sphere's one span within [t0, t1], before the tolerance test.
bool sphere_span(const Primitive& prim, uint32_t id, const Vec3& o, const Vec3& d, double t0, double t1,
                 Span& out) {
  return sphere_span(prim.p[0], id, o, d, t0, t1, out);
}

void intersect_sphere(const Primitive& prim, uint32_t id, const Vec3& o, const Vec3& d, double t0, double t1,
                      const SpanTolerance& tol, SpanList& out) {
  Span s;
  if (sphere_span(prim, id, o, d, t0, t1, s)) out.append(s, tol);
}

void intersect_cylinder(const Primitive& prim, uint32_t id, const Vec3& o, const Vec3& d, double t0,
                        double t1, const SpanTolerance& tol, SpanList& out) {
  const double h = prim.p[0], r1 = prim.p[1], r2 = prim.p[2];
  // Shift the parameter to the middle of the box's range so the
  // coefficients stay small however far away the eye is.
  double shift;
  if (!classification_range(prim.local_box, o, d, t0, t1, shift)) return;
  const Vec3 q = o + shift * d;
  const double k = (r2 - r1) / h;  // radius slope dρ/dz
  const double rq = r1 + k * q.z;  // radius at the shifted origin's height
  Breakpoint bp[4];
  int n = add_quadratic_roots(d.x * d.x + d.y * d.y - k * k * d.z * d.z,
                              2 * (q.x * d.x + q.y * d.y - k * d.z * rq), q.x * q.x + q.y * q.y - rq * rq, 0,
                              shift, bp);
  if (d.z != 0) {
    bp[n++] = {-o.z / d.z, 1};
    bp[n++] = {(h - o.z) / d.z, 2};
  }
  auto inside = [&](double t) {
    const Vec3 p = o + t * d;
    const double rho = r1 + k * p.z;
    // A ray lying in a cap plane is inside where the nudge points in.
    if (d.z == 0 && (p.z == 0 || p.z == h) && !nudged_inside(prim.nudge.z, p.z == 0)) return false;
    return p.z >= 0 && p.z <= h && p.x * p.x + p.y * p.y < rho * rho;
  };
  spans_from_breakpoints(bp, n, t0, t1, id, inside, tol, out);
}

void intersect_torus_prim(const Primitive& prim, uint32_t id, const Vec3& o, const Vec3& d, double t0,
                          double t1, const SpanTolerance& tol, SpanList& out) {
  // No clip to the local box first: the box touches the torus at its outer
  // equator, and intersect_torus bounds the ray itself.
  // The whole line is solved and then cut to [t0, t1]: roots located within
  // a narrower range would round differently, and a first-hit query, whose
  // t1 shrinks, must see the very same crossings as a full one.
  TorusSpan spans[2];
  const int n = intersect_torus(prim.p[0], prim.p[1], o, d, -kInf, kInf, spans);
  for (int i = 0; i < n; ++i) {
    Span s{spans[i].t_in, spans[i].t_out, spans[i].enters ? SurfaceRef{id, 0} : SurfaceRef{},
           spans[i].leaves ? SurfaceRef{id, 0} : SurfaceRef{}};
    append_clipped(s, t0, t1, tol, out);
  }
}

void intersect_halfspace(const Primitive& prim, uint32_t id, const Vec3& o, const Vec3& d, double t0,
                         double t1, const SpanTolerance& tol, SpanList& out) {
  const Vec3 n{prim.p[0], prim.p[1], prim.p[2]};
  const double offset = prim.p[3];
  const double denom = dot(n, d);
  const double level = dot(n, o) - offset;  // < 0 inside
  if (denom == 0) {
    // In the plane itself: inside where the nudge points into the half-space.
    if (level < 0 || (level == 0 && dot(n, prim.nudge) < 0)) out.append({t0, t1, {}, {}}, tol);
    return;
  }
  const double t = -level / denom;
  if (denom < 0) {  // going inwards: inside after t
    if (t >= t1) return;
    if (t >= t0)
      out.append({t, t1, {id, 0}, {}}, tol);
    else
      out.append({t0, t1, {}, {}}, tol);
  } else {
    if (t <= t0) return;
    if (t <= t1)
      out.append({t0, t, {}, {id, 0}}, tol);
    else
      out.append({t0, t1, {}, {}}, tol);
  }
}

double quadric_value(const double* c, const Vec3& p) {
  return c[0] * p.x * p.x + c[1] * p.y * p.y + c[2] * p.z * p.z + c[3] * p.x * p.y + c[4] * p.x * p.z +
         c[5] * p.y * p.z + c[6] * p.x + c[7] * p.y + c[8] * p.z + c[9];
}

void intersect_quadric(const Primitive& prim, uint32_t id, const Vec3& o, const Vec3& d, double t0, double t1,
                       const SpanTolerance& tol, SpanList& out) {
  const double* c = prim.p;
  double shift;
  if (!classification_range(prim.local_box, o, d, t0, t1, shift)) return;
  const Vec3 q = o + shift * d;
  // Q(q + s d) = qa s² + qb s + qc.
  const double qa = c[0] * d.x * d.x + c[1] * d.y * d.y + c[2] * d.z * d.z + c[3] * d.x * d.y +
                    c[4] * d.x * d.z + c[5] * d.y * d.z;
  const double qb = 2 * (c[0] * q.x * d.x + c[1] * q.y * d.y + c[2] * q.z * d.z) +
                    c[3] * (q.x * d.y + q.y * d.x) + c[4] * (q.x * d.z + q.z * d.x) +
                    c[5] * (q.y * d.z + q.z * d.y) + c[6] * d.x + c[7] * d.y + c[8] * d.z;
  const double qc = quadric_value(c, q);
  Breakpoint bp[8];
  int n = add_quadratic_roots(qa, qb, qc, 0, shift, bp);
  // The clipping box's six planes.
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) continue;
    bp[n++] = {(prim.local_box.lo[a] - o[a]) / d[a], static_cast<uint32_t>(1 + 2 * a)};
    bp[n++] = {(prim.local_box.hi[a] - o[a]) / d[a], static_cast<uint32_t>(2 + 2 * a)};
  }
  auto inside = [&](double t) {
    const Vec3 p = o + t * d;
    for (int a = 0; a < 3; ++a)
      if (d[a] == 0 && (p[a] == prim.local_box.lo[a] || p[a] == prim.local_box.hi[a]) &&
          !nudged_inside(prim.nudge[a], p[a] == prim.local_box.lo[a]))
        return false;
    return quadric_value(c, p) < 0 && inside_closed(prim.local_box, p);
  };
  spans_from_breakpoints(bp, n, t0, t1, id, inside, tol, out);
}

void intersect_mesh(const Mesh& mesh, uint32_t id, const Vec3& o, const Vec3& d, double t0, double t1,
                    const SpanTolerance& tol, SpanList& out) {
  // Parity needs every crossing from where the ray enters the mesh's box, not
  // only those after t0: a ray that starts inside has crossed once already.
  double b0 = -kInf, b1 = kInf;
  if (!clip_to_box(mesh.bounds(), o, d, b0, b1) || b0 > t1 || b1 < t0) return;
  thread_local std::vector<Breakpoint> crossings;
  crossings.clear();
  // From the start of the line (a crossing exactly on the box may round to
  // either side of the box's own entry parameter) to just past t1: later
  // crossings cannot change a span before t1.
  const double until = std::nextafter(t1 + 1e-9 * (std::fabs(t1) + (b1 - b0)), kInf);
  mesh.for_each_crossing(o, d, -kInf, until, [&](double t, uint32_t tri) { crossings.push_back({t, tri}); });
  std::sort(crossings.begin(), crossings.end(),
            [](const Breakpoint& a, const Breakpoint& b) { return a.t < b.t; });
  // An odd count with a finite `until` means the ray is still inside there;
  // over the whole line it means the mesh is open, and the last crossing
  // pairs with nothing.
  if ((crossings.size() & 1) != 0 && std::isfinite(until)) crossings.push_back({until, SurfaceRef::kNone});
  for (size_t i = 0; i + 1 < crossings.size(); i += 2) {
    Span s{crossings[i].t, crossings[i + 1].t, {id, crossings[i].face}, {id, crossings[i + 1].face}};
    append_clipped(s, t0, t1, tol, out);
  }
}

}  // namespace

void intersect_primitive(const Primitive& prim, uint32_t id, PrimitiveShapes shapes, const Vec3& wo,
                         const Vec3& wd, double t0, double t1, const SpanTolerance& tol, SpanList& out) {
  out.clear();
  const Vec3 o = prim.xf.local_from_world.point(wo);
  const Vec3 d = prim.xf.local_from_world.direction(wd);
  switch (prim.type) {
    case PrimitiveType::kBlock:
      intersect_block(prim, id, o, d, t0, t1, tol, out);
      break;
    case PrimitiveType::kSphere:
      intersect_sphere(prim, id, o, d, t0, t1, tol, out);
      break;
    case PrimitiveType::kCylinder:
      intersect_cylinder(prim, id, o, d, t0, t1, tol, out);
      break;
    case PrimitiveType::kTorus:
      intersect_torus_prim(prim, id, o, d, t0, t1, tol, out);
      break;
    case PrimitiveType::kHalfspace:
      intersect_halfspace(prim, id, o, d, t0, t1, tol, out);
      break;
    case PrimitiveType::kQuadric:
      intersect_quadric(prim, id, o, d, t0, t1, tol, out);
      break;
    case PrimitiveType::kMesh:
      intersect_mesh(shapes.meshes[prim.mesh], id, o, d, t0, t1, tol, out);
      break;
    case PrimitiveType::kRevolve:  // (no profile: the caller passed the wrong shapes; nothing)
      if (prim.mesh < shapes.profiles.size())
        intersect_revolve(shapes.profiles[prim.mesh], id, o, d, prim.nudge, t0, t1, tol, out);
      break;
  }
}

bool first_span(const Primitive& prim, uint32_t id, PrimitiveShapes shapes, const Vec3& wo, const Vec3& wd,
                double t0, double t1, const SpanTolerance& tol, SpanList& scratch, Span& out) {
  if (prim.type == PrimitiveType::kSphere) {
    // The common case of big unions (sphereflakes, SPD scenes), without a list.
    const Vec3 o = prim.xf.local_from_world.point(wo);
    const Vec3 d = prim.xf.local_from_world.direction(wd);
    return sphere_span(prim, id, o, d, t0, t1, out) && SpanList::long_enough(out, tol);
  }
  intersect_primitive(prim, id, shapes, wo, wd, t0, t1, tol, scratch);
  if (scratch.empty()) return false;
  out = scratch.front();
  return true;
}

Vec3 primitive_normal(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& wp) {
  if (prim.type == PrimitiveType::kMesh) {
    // Stored unit normals; in the world frame (every hit of a polygon
    // scene) not even transformed and normalised again.
    const Vec3 n = shapes.meshes[prim.mesh].triangle_normal(face);
    return prim.world_frame ? n : prim.xf.normal_to_world(n);
  }
  const Vec3 p = prim.xf.local_from_world.point(wp);
  Vec3 n{0, 0, 1};
  switch (prim.type) {
    case PrimitiveType::kBlock: {
      const int axis = static_cast<int>(face / 2);
      n = {0, 0, 0};
      n[axis] = (face & 1) ? 1 : -1;
      break;
    }
    case PrimitiveType::kSphere:
      n = p;
      break;
    case PrimitiveType::kCylinder: {
      if (face == 1) {
        n = {0, 0, -1};
      } else if (face == 2) {
        n = {0, 0, 1};
      } else {
        const double k = (prim.p[2] - prim.p[1]) / prim.p[0];
        const double rho = prim.p[1] + k * p.z;
        n = {p.x, p.y, -k * rho};
        if (dot(n, n) == 0) n = {0, 0, k > 0 ? -1.0 : 1.0};
      }
      break;
    }
    case PrimitiveType::kTorus:
      n = torus_normal(prim.p[0], prim.p[1], p);
      break;
    case PrimitiveType::kHalfspace:
      n = {prim.p[0], prim.p[1], prim.p[2]};
      break;
    case PrimitiveType::kQuadric: {
      if (face == 0) {
        const double* c = prim.p;
        n = {2 * c[0] * p.x + c[3] * p.y + c[4] * p.z + c[6], 2 * c[1] * p.y + c[3] * p.x + c[5] * p.z + c[7],
             2 * c[2] * p.z + c[4] * p.x + c[5] * p.y + c[8]};
        // At a cone's apex the gradient vanishes: any unit vector will do
        // (the caller orients it against the ray), never a zero one.
        if (!(dot(n, n) > 0)) n = {0, 0, 1};
      } else {
        const int axis = static_cast<int>((face - 1) / 2);
        n = {0, 0, 0};
        n[axis] = ((face - 1) & 1) ? 1 : -1;
      }
      break;
    }
    case PrimitiveType::kMesh:  // above
      break;
    case PrimitiveType::kRevolve:
      if (prim.mesh < shapes.profiles.size()) n = revolve_normal(shapes.profiles[prim.mesh], face, p);
      break;
  }
  return prim.xf.normal_to_world(n);
}

bool primitive_contains_local(const Primitive& prim, PrimitiveShapes shapes, const Vec3& p) {
  const Box& b = prim.local_box;
  switch (prim.type) {
    case PrimitiveType::kBlock:
      return strictly_inside(b, p);
    case PrimitiveType::kSphere:
      return dot(p, p) < prim.p[0] * prim.p[0];
    case PrimitiveType::kCylinder: {
      const double rho = prim.p[1] + (prim.p[2] - prim.p[1]) * p.z / prim.p[0];
      return p.z > 0 && p.z < prim.p[0] && p.x * p.x + p.y * p.y < rho * rho;
    }
    case PrimitiveType::kTorus: {
      const double q = std::sqrt(p.x * p.x + p.y * p.y) - prim.p[0];
      return q * q + p.z * p.z < prim.p[1] * prim.p[1];
    }
    case PrimitiveType::kHalfspace:
      return prim.p[0] * p.x + prim.p[1] * p.y + prim.p[2] * p.z < prim.p[3];
    case PrimitiveType::kQuadric:
      return quadric_value(prim.p, p) < 0 && strictly_inside(b, p);
    case PrimitiveType::kMesh: {
      // Parity of crossings along +x (a ray from the point).
      int count = 0;
      shapes.meshes[prim.mesh].for_each_crossing(p, {1, 0.3137, 0.1713}, 0, kInf,
                                                 [&](double, uint32_t) { ++count; });
      return (count & 1) != 0;
    }
    case PrimitiveType::kRevolve:
      return prim.mesh < shapes.profiles.size() && revolve_contains(shapes.profiles[prim.mesh], p);
  }
  return false;
}

}  // namespace raycast
