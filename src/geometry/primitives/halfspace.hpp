// A half-space { x : normal·x <= offset } with a unit normal; one face, 0
// (the plane). Unbounded: its local box is everything.
#pragma once

#include "geometry/primitive_kind.hpp"

namespace raycast {

struct HalfspaceShape : KindDefaults<HalfspaceShape> {
  struct Params {
    double normal[3];  // unit
    double offset;
    Vec3 n() const { return {normal[0], normal[1], normal[2]}; }
  };
  static constexpr std::string_view kName = "halfspace";
  static constexpr bool kHasNode = true;
  static constexpr std::array<std::string_view, 2> kArguments = {"normal", "offset"};
  static MadePrimitive make(const PrimitiveArgs& args);
  static std::string face_name(uint32_t) { return "plane"; }
  static void intersect(const Primitive& prim, uint32_t id, PrimitiveShapes shapes, const Vec3& o,
                        const Vec3& d, double t0, double t1, const SpanTolerance& tol, SpanList& out);
  static Vec3 normal(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& world_p);
  static bool contains(const Primitive& prim, PrimitiveShapes shapes, const Vec3& p);
  static Uv uv(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& p);
  static bool planar_face(const Primitive&, PrimitiveShapes, uint32_t) { return true; }
};

}  // namespace raycast
