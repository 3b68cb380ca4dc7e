#include "geometry/primitives/quadric.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "geometry/primitive.hpp"
#include "geometry/primitive_support.hpp"

namespace raycast {

using namespace primitive_support;

MadePrimitive QuadricShape::make(const PrimitiveArgs& args) {
  const auto c = args.numbers("coefficients", 10);
  if (!c) args.fail("coefficients", "'coefficients' [A, B, C, D, E, F, G, H, I, J] is required");
  const auto b = args.corners("bounds");
  if (!b) args.fail("bounds", "'bounds' [[xmin, ymin, zmin], [xmax, ymax, zmax]] is required");
  const auto [lo, hi] = *b;
  if (!(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z))
    args.fail("bounds", "'bounds' must have min < max on every axis");
  // Divided by the largest coefficient (the same surface: q < 0 is q / k < 0
  // for k > 0), so that values and gradients stay finite (a coefficient of
  // 1e308 made the normal inf / inf).
  double largest = 0;
  for (int i = 0; i < 10; ++i) largest = std::max(largest, std::fabs((*c)[i]));
  if (!(largest > 0)) args.fail("coefficients", "the coefficients must not all be 0");
  Primitive prim;
  prim.type = PrimitiveType::kQuadric;
  for (int i = 0; i < 10; ++i) prim.params.quadric.c[i] = (*c)[i] / largest;
  prim.local_box = {lo, hi};
  return MadePrimitive::primitive(prim);
}

std::string QuadricShape::face_name(uint32_t face) {
  return face == 0 ? std::string("surface")
                   : (face <= 6 ? fmt::format("bounds {}", kBoxFaceNames[face - 1]) : "?");
}

void QuadricShape::intersect(const Primitive& prim, uint32_t id, PrimitiveShapes, const Vec3& o,
                             const Vec3& d, double t0, double t1, const SpanTolerance& tol, SpanList& out) {
  const Params& q = prim.params.quadric;
  const double* c = q.c;
  double shift;
  if (!classification_range(prim.local_box, o, d, t0, t1, shift)) return;
  const Vec3 s = o + shift * d;
  // Q(s + u d) = qa u² + qb u + qc.
  const double qa = c[0] * d.x * d.x + c[1] * d.y * d.y + c[2] * d.z * d.z + c[3] * d.x * d.y +
                    c[4] * d.x * d.z + c[5] * d.y * d.z;
  const double qb = 2 * (c[0] * s.x * d.x + c[1] * s.y * d.y + c[2] * s.z * d.z) +
                    c[3] * (s.x * d.y + s.y * d.x) + c[4] * (s.x * d.z + s.z * d.x) +
                    c[5] * (s.y * d.z + s.z * d.y) + c[6] * d.x + c[7] * d.y + c[8] * d.z;
  const double qc = q.value(s);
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
    return q.value(p) < 0 && inside_closed(prim.local_box, p);
  };
  spans_from_breakpoints(bp, n, t0, t1, id, inside, tol, out);
}

Vec3 QuadricShape::normal(const Primitive& prim, PrimitiveShapes, uint32_t face, const Vec3& world_p) {
  if (face != 0) return normal_to_world(prim, box_face_normal(face - 1));
  const Vec3 p = to_local_point(prim, world_p);
  const double* c = prim.params.quadric.c;
  Vec3 n{2 * c[0] * p.x + c[3] * p.y + c[4] * p.z + c[6], 2 * c[1] * p.y + c[3] * p.x + c[5] * p.z + c[7],
         2 * c[2] * p.z + c[4] * p.x + c[5] * p.y + c[8]};
  // At a cone's apex the gradient vanishes: any unit vector will do (the
  // caller orients it against the ray), never a zero one.
  if (!(dot(n, n) > 0)) n = {0, 0, 1};
  return normal_to_world(prim, n);
}

bool QuadricShape::contains(const Primitive& prim, PrimitiveShapes, const Vec3& p) {
  return prim.params.quadric.value(p) < 0 && strictly_inside(prim.local_box, p);
}

Uv QuadricShape::uv(const Primitive& prim, PrimitiveShapes, uint32_t face, const Vec3& p) {
  if (face == 0)
    return {unit(p.x, prim.local_box.lo.x, prim.local_box.hi.x),
            unit(p.y, prim.local_box.lo.y, prim.local_box.hi.y)};
  return face <= 6 ? box_face_uv(prim.local_box, face - 1, p) : Uv{};
}

}  // namespace raycast
