#include "geometry/primitives/torus.hpp"

#include <cmath>
#include <numbers>

#include "geometry/primitive.hpp"
#include "geometry/primitive_support.hpp"
#include "geometry/primitives/torus_intersect.hpp"

namespace raycast {

using namespace primitive_support;

MadePrimitive TorusShape::make(const PrimitiveArgs& args) {
  const double R = args.number("R", 2), r = args.number("r", 1);
  if (!(R > 0)) args.fail("R", "'R' must be positive");
  if (!(r > 0)) args.fail("r", "'r' must be positive");
  Primitive prim;
  prim.type = PrimitiveType::kTorus;
  prim.params.torus = {R, r};
  const double e = R + r;
  prim.local_box = {{-e, -e, -r}, {e, e, r}};
  return MadePrimitive::primitive(prim);
}

void TorusShape::intersect(const Primitive& prim, uint32_t id, PrimitiveShapes, const Vec3& o, const Vec3& d,
                           double t0, double t1, const SpanTolerance& tol, SpanList& out) {
  // No clip to the local box first: the box touches the torus at its outer
  // equator, and intersect_torus bounds the ray itself.
  // The whole line is solved and then cut to [t0, t1]: roots located within
  // a narrower range would round differently, and a first-hit query, whose
  // t1 shrinks, must see the very same crossings as a full one.
  TorusSpan spans[2];
  const int n = intersect_torus(prim.params.torus.major, prim.params.torus.minor, o, d, -kInf, kInf, spans);
  for (int i = 0; i < n; ++i) {
    Span s{spans[i].t_in, spans[i].t_out, spans[i].enters ? SurfaceRef{id, 0} : SurfaceRef{},
           spans[i].leaves ? SurfaceRef{id, 0} : SurfaceRef{}};
    append_clipped(s, t0, t1, tol, out);
  }
}

Vec3 TorusShape::normal(const Primitive& prim, PrimitiveShapes, uint32_t, const Vec3& world_p) {
  return normal_to_world(
      prim, torus_normal(prim.params.torus.major, prim.params.torus.minor, to_local_point(prim, world_p)));
}

bool TorusShape::contains(const Primitive& prim, PrimitiveShapes, const Vec3& p) {
  const double q = std::sqrt(p.x * p.x + p.y * p.y) - prim.params.torus.major;
  return q * q + p.z * p.z < prim.params.torus.minor * prim.params.torus.minor;
}

Uv TorusShape::uv(const Primitive& prim, PrimitiveShapes, uint32_t, const Vec3& p) {
  // Tube angle φ = atan2(z, ρ - R) of the standard parametrisation
  // ((R + r cos φ) cos θ, (R + r cos φ) sin θ, r sin φ).
  const double rho = std::hypot(p.x, p.y);
  return {turn(p.y, p.x), wrap01(std::atan2(p.z, rho - prim.params.torus.major) / (2 * std::numbers::pi))};
}

}  // namespace raycast
