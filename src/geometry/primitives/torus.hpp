// A torus around the local z axis: `major` radius of the tube's centre
// circle, `minor` radius of the tube; one face, 0. The quartic's robust
// solution is in torus_intersect.hpp.
#pragma once

#include "geometry/primitive_kind.hpp"

namespace raycast {

struct TorusShape : KindDefaults<TorusShape> {
  struct Params {
    double major, minor;
  };
  static constexpr std::string_view kName = "torus";
  static constexpr bool kHasNode = true;
  static constexpr std::array<std::string_view, 2> kArguments = {"R", "r"};
  static MadePrimitive make(const PrimitiveArgs& args);
  static std::string face_name(uint32_t) { return "surface"; }
  static void intersect(const Primitive& prim, uint32_t id, PrimitiveShapes shapes, const Vec3& o,
                        const Vec3& d, double t0, double t1, const SpanTolerance& tol, SpanList& out);
  static Vec3 normal(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& world_p);
  static bool contains(const Primitive& prim, PrimitiveShapes shapes, const Vec3& p);
  static Uv uv(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& p);
};

}  // namespace raycast
