#include "geometry/primitives/revolve.hpp"

#include <fmt/format.h>

#include <cmath>

#include "geometry/primitive.hpp"
#include "geometry/primitive_support.hpp"

namespace raycast {

using namespace primitive_support;

std::string RevolveShape::face_name(uint32_t face) { return fmt::format("edge {}", face); }

void RevolveShape::intersect(const Primitive& prim, uint32_t id, PrimitiveShapes shapes, const Vec3& o,
                             const Vec3& d, double t0, double t1, const SpanTolerance& tol, SpanList& out) {
  // No profile: the caller passed the wrong shapes; nothing.
  if (prim.mesh < shapes.profiles.size())
    intersect_revolve(shapes.profiles[prim.mesh], id, o, d, prim.nudge, t0, t1, tol, out);
}

Vec3 RevolveShape::normal(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& world_p) {
  Vec3 n{0, 0, 1};
  if (prim.mesh < shapes.profiles.size())
    n = revolve_normal(shapes.profiles[prim.mesh], face, to_local_point(prim, world_p));
  return normal_to_world(prim, n);
}

bool RevolveShape::contains(const Primitive& prim, PrimitiveShapes shapes, const Vec3& p) {
  return prim.mesh < shapes.profiles.size() && revolve_contains(shapes.profiles[prim.mesh], p);
}

Uv RevolveShape::uv(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& p) {
  if (prim.mesh >= shapes.profiles.size()) return {};
  const RevolveProfile& prof = shapes.profiles[prim.mesh];
  if (face >= prof.edges.size()) return {};
  // A plane z = const (annulus) has no z to map: its radius instead.
  if (prof.edges[face].kind == RevolveEdge::Kind::kAnnulus)
    return {turn(p.y, p.x), unit(std::hypot(p.x, p.y), 0, prof.rmax)};
  return {turn(p.y, p.x), unit(p.z, prof.zmin, prof.zmax)};
}

bool RevolveShape::planar_face(const Primitive& prim, PrimitiveShapes shapes, uint32_t face) {
  const auto& edges = shapes.profiles[prim.mesh].edges;
  return face < edges.size() && edges[face].kind == RevolveEdge::Kind::kAnnulus;
}

}  // namespace raycast
