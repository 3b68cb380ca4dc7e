#include "geometry/primitives/halfspace.hpp"

#include <cmath>

#include "geometry/primitive.hpp"

namespace raycast {

MadePrimitive HalfspaceShape::make(const PrimitiveArgs& args) {
  const Vec3 normal = args.vec3("normal", false).value_or(Vec3{0, 0, 1});
  if (!(length(normal) > 0)) args.fail("normal", "'normal' must not be zero");
  const double len = length(normal);
  Primitive prim;
  prim.type = PrimitiveType::kHalfspace;
  prim.params.halfspace = {{normal.x / len, normal.y / len, normal.z / len}, args.number("offset", 0) / len};
  prim.local_box = Box::everything();
  return MadePrimitive::primitive(prim);
}

void HalfspaceShape::intersect(const Primitive& prim, uint32_t id, PrimitiveShapes, const Vec3& o,
                               const Vec3& d, double t0, double t1, const SpanTolerance& tol, SpanList& out) {
  const Vec3 n = prim.params.halfspace.n();
  const double offset = prim.params.halfspace.offset;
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

Vec3 HalfspaceShape::normal(const Primitive& prim, PrimitiveShapes, uint32_t, const Vec3&) {
  return normal_to_world(prim, prim.params.halfspace.n());
}

bool HalfspaceShape::contains(const Primitive& prim, PrimitiveShapes, const Vec3& p) {
  const Params& h = prim.params.halfspace;
  return h.normal[0] * p.x + h.normal[1] * p.y + h.normal[2] * p.z < h.offset;
}

Uv HalfspaceShape::uv(const Primitive& prim, PrimitiveShapes, uint32_t, const Vec3& p) {
  Vec3 n = normalize(prim.params.halfspace.n());
  if (!(dot(n, n) > 0) || !is_finite(n)) n = {0, 0, 1};
  // Duff, Burgess, Christensen, Hery, Kensler, Liani, Villemin 2017,
  // "Building an Orthonormal Basis, Revisited", JCGT 6(1), listing 3:
  // branch-free apart from the sign, no singularity on the sphere.
  const double sign = std::copysign(1.0, n.z);
  const double a = -1 / (sign + n.z);
  const double b = n.x * n.y * a;
  const Vec3 t1{1 + sign * n.x * n.x * a, sign * b, -sign * n.x};
  const Vec3 b2{b, sign + n.y * n.y * a, -n.y};
  // Duff's b1 × b2 = n; v runs along -b2 so that t1 × t2 = -n, the block
  // faces' unmirrored handedness (n = +z gives the block's +z face axes).
  return {dot(p, t1), -dot(p, b2)};
}

}  // namespace raycast
