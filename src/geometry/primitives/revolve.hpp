// A solid of revolution of a profile around the local z axis (scene
// language: rotate_extrude of a polygon); the profile is the scene's
// profiles[prim.mesh] (revolve_profile.hpp). Face = profile edge.
#pragma once

#include "geometry/primitive_kind.hpp"
#include "geometry/primitives/revolve_profile.hpp"

namespace raycast {

struct RevolveShape : KindDefaults<RevolveShape> {
  struct Params {};  // the profile is shapes.profiles[prim.mesh]
  static constexpr std::string_view kName = "revolve";
  static constexpr bool kHasNode = false;  // made by scene/'s rotate_extrude
  static std::string face_name(uint32_t face);
  static void intersect(const Primitive& prim, uint32_t id, PrimitiveShapes shapes, const Vec3& o,
                        const Vec3& d, double t0, double t1, const SpanTolerance& tol, SpanList& out);
  static Vec3 normal(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& world_p);
  static bool contains(const Primitive& prim, PrimitiveShapes shapes, const Vec3& p);
  static Uv uv(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& p);
  /// An edge of constant z sweeps a plane (an annulus).
  static bool planar_face(const Primitive& prim, PrimitiveShapes shapes, uint32_t face);
};

}  // namespace raycast
