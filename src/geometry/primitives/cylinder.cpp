#include "geometry/primitives/cylinder.hpp"

#include <algorithm>

#include "geometry/primitive.hpp"
#include "geometry/primitive_support.hpp"

namespace raycast {

using namespace primitive_support;

MadePrimitive CylinderShape::make(const PrimitiveArgs& args) {
  const double h = args.number("h", 1);
  double r = args.number("r", 1);
  if (args.has("d")) r = args.number("d", 2) / 2;
  double r1 = args.number("r1", r), r2 = args.number("r2", r);
  if (args.has("d1")) r1 = args.number("d1", 2) / 2;
  if (args.has("d2")) r2 = args.number("d2", 2) / 2;
  const bool ok_h = args.check_size(h, "h");
  // Every size given must be valid, even one that another overrides.
  for (const char* key : {"r", "d", "r1", "r2", "d1", "d2"}) args.check_size(args.number(key, 0), key);
  if (!ok_h || (r1 == 0 && r2 == 0)) return MadePrimitive::nothing();
  const bool center = args.boolean("center", false);
  if (const auto fragments = args.facet_fragments(std::max(r1, r2)))
    return MadePrimitive::faceted(openscad_cylinder_mesh(r1, r2, h, center, *fragments));
  Primitive prim;
  prim.type = PrimitiveType::kCylinder;
  prim.params.cylinder = {h, r1, r2};
  const double rmax = std::max(r1, r2);
  prim.local_box = {{-rmax, -rmax, 0}, {rmax, rmax, h}};
  // The local frame has z in [0, h]; centring is a translation folded into
  // the primitive's transform.
  return MadePrimitive::primitive(prim, Mat4::translate({0, 0, center ? -h / 2 : 0}));
}

void CylinderShape::intersect(const Primitive& prim, uint32_t id, PrimitiveShapes, const Vec3& o,
                              const Vec3& d, double t0, double t1, const SpanTolerance& tol, SpanList& out) {
  const double h = prim.params.cylinder.height, r1 = prim.params.cylinder.r_bottom,
               r2 = prim.params.cylinder.r_top;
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

Vec3 CylinderShape::normal(const Primitive& prim, PrimitiveShapes, uint32_t face, const Vec3& world_p) {
  Vec3 n;
  if (face == 1) {
    n = {0, 0, -1};
  } else if (face == 2) {
    n = {0, 0, 1};
  } else {
    const Vec3 p = to_local_point(prim, world_p);
    const Params& c = prim.params.cylinder;
    const double k = (c.r_top - c.r_bottom) / c.height;
    const double rho = c.r_bottom + k * p.z;
    n = {p.x, p.y, -k * rho};
    if (dot(n, n) == 0) n = {0, 0, k > 0 ? -1.0 : 1.0};
  }
  return normal_to_world(prim, n);
}

bool CylinderShape::contains(const Primitive& prim, PrimitiveShapes, const Vec3& p) {
  const Params& c = prim.params.cylinder;
  const double rho = c.r_bottom + (c.r_top - c.r_bottom) * p.z / c.height;
  return p.z > 0 && p.z < c.height && p.x * p.x + p.y * p.y < rho * rho;
}

Uv CylinderShape::uv(const Primitive& prim, PrimitiveShapes, uint32_t face, const Vec3& p) {
  if (face > 2) return {};
  const Params& c = prim.params.cylinder;
  if (face == 0) return {turn(p.y, p.x), unit(p.z, 0, c.height)};
  const double rmax = std::max(c.r_bottom, c.r_top);
  if (!(rmax > 0)) return {0.5, 0.5};
  // Clamped: a point a rounding error outside the rim stays in [0, 1].
  const double s = 0.5 / rmax;
  return {std::clamp(0.5 + p.x * s, 0.0, 1.0), std::clamp(0.5 + p.y * s, 0.0, 1.0)};
}

}  // namespace raycast
