#include "geometry/primitives/sphere.hpp"

#include <algorithm>
#include <numbers>

#include "geometry/primitive.hpp"
#include "geometry/primitive_support.hpp"

namespace raycast {

using namespace primitive_support;

MadePrimitive SphereShape::make(const PrimitiveArgs& args) {
  double r = args.number("r", 1);
  args.check_size(r, "r");
  if (args.has("d")) r = args.number("d", 2) / 2;
  if (!args.check_size(r, args.has("d") ? "d" : "r")) return MadePrimitive::nothing();
  if (const auto fragments = args.facet_fragments(r))
    return MadePrimitive::faceted(openscad_sphere_mesh(r, *fragments));
  Primitive prim;
  prim.type = PrimitiveType::kSphere;
  prim.params.sphere.radius = r;
  prim.local_box = {{-r, -r, -r}, {r, r, r}};
  return MadePrimitive::primitive(prim);
}

void SphereShape::intersect(const Primitive& prim, uint32_t id, PrimitiveShapes, const Vec3& o, const Vec3& d,
                            double t0, double t1, const SpanTolerance& tol, SpanList& out) {
  Span s;
  if (sphere_span(prim.params.sphere.radius, id, o, d, t0, t1, s)) out.append(s, tol);
}

Vec3 SphereShape::normal(const Primitive& prim, PrimitiveShapes, uint32_t, const Vec3& world_p) {
  return normal_to_world(prim, to_local_point(prim, world_p));
}

Box SphereShape::world_bounds(const Primitive& prim) {
  const Mat4& m = prim.xf.world_from_local;
  Box b;
  for (int i = 0; i < 3; ++i) {
    const double h = prim.params.sphere.radius *
                     std::sqrt(m.m[i][0] * m.m[i][0] + m.m[i][1] * m.m[i][1] + m.m[i][2] * m.m[i][2]);
    b.lo[i] = m.m[i][3] - h;
    b.hi[i] = m.m[i][3] + h;
  }
  return padded(b);
}

bool SphereShape::contains(const Primitive& prim, PrimitiveShapes, const Vec3& p) {
  const double r = prim.params.sphere.radius;
  return dot(p, p) < r * r;
}

Uv SphereShape::uv(const Primitive&, PrimitiveShapes, uint32_t, const Vec3& p) {
  // The colatitude of the radial projection, so a point a rounding error off
  // the surface still gets a v in range; the centre (no direction) gets 0.5.
  const double len = length(p);
  const double c = len > 0 ? std::clamp(p.z / len, -1.0, 1.0) : 0.0;
  return {turn(p.y, p.x), std::acos(c) / std::numbers::pi};
}

}  // namespace raycast
