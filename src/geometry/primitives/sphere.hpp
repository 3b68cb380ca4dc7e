// A sphere of radius `radius` about the local origin; one face, 0.
#pragma once

#include <cmath>

#include "geometry/primitive_kind.hpp"

namespace raycast {

struct SphereShape : KindDefaults<SphereShape> {
  struct Params {
    double radius;
  };
  static constexpr std::string_view kName = "sphere";
  static constexpr bool kHasNode = true;
  static constexpr std::array<std::string_view, 2> kArguments = {"r", "d"};
  static MadePrimitive make(const PrimitiveArgs& args);
  static std::string face_name(uint32_t) { return "surface"; }
  static void intersect(const Primitive& prim, uint32_t id, PrimitiveShapes shapes, const Vec3& o,
                        const Vec3& d, double t0, double t1, const SpanTolerance& tol, SpanList& out);
  static Vec3 normal(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& world_p);
  static bool contains(const Primitive& prim, PrimitiveShapes shapes, const Vec3& p);
  static Uv uv(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& p);
  /// Exact: an affinely mapped sphere's half-extent along axis i is r·|row i|.
  static Box world_bounds(const Primitive& prim);
};

/// The one span of the local ray o + t·d inside the sphere of radius r about
/// the origin, cut to [t0, t1], before the tolerance test; false when there
/// is none. `a` is dot(d, d) and `inv_a` 1 / a: a ray's root spheres share
/// them (one division per ray, not two per sphere: the divisions and the
/// square root are this test's latency). Inline: the root union's compact
/// spheres call it per ray too, and must get the same bits as first_span.
/// The distance from the centre to the line comes from the nearest point,
/// not from b² − 4ac, which loses the digits far from the sphere (Haines et
/// al., "Precision Improvements for Ray/Sphere Intersection", Ray Tracing
/// Gems 2019).
inline bool sphere_span(double r, uint32_t id, const Vec3& o, const Vec3& d, double a, double inv_a,
                        double t0, double t1, Span& out) {
  const double od = dot(o, d), oo = dot(o, o);
  // A line that passes well clear of the sphere is refused before the
  // square root: a² times the squared distance from the centre is
  // oo·a − od², and beyond a relative 1e-10 of the terms (rounding is some
  // 1e-16 of them) the test below fails too.
  if (oo * a - od * od - r * r * a > 1e-10 * (oo * a + r * r * a)) return false;
  const double tc = -od * inv_a;
  const Vec3 nearest = o + tc * d;
  const double h2 = r * r - dot(nearest, nearest);
  if (!(h2 > 0)) return false;
  const double half = std::sqrt(h2 * inv_a);
  out = {tc - half, tc + half, {id, 0}, {id, 0}};
  clip_span(out, t0, t1);
  return out.t_in < out.t_out;
}
inline bool sphere_span(double r, uint32_t id, const Vec3& o, const Vec3& d, double t0, double t1,
                        Span& out) {
  const double a = dot(d, d);
  return sphere_span(r, id, o, d, a, 1 / a, t0, t1, out);
}

}  // namespace raycast
