// A block: the primitive's local box [lo, hi] (scene language: cube).
// Faces 0..5 = -x, +x, -y, +y, -z, +z.
#pragma once

#include "geometry/primitive_kind.hpp"

namespace raycast {

struct BlockShape : KindDefaults<BlockShape> {
  struct Params {};  // the box is the primitive's local_box
  static constexpr std::string_view kName = "cube";
  static constexpr bool kHasNode = true;
  static constexpr std::array<std::string_view, 2> kArguments = {"size", "center"};
  static MadePrimitive make(const PrimitiveArgs& args);
  static std::string face_name(uint32_t face);
  static void intersect(const Primitive& prim, uint32_t id, PrimitiveShapes shapes, const Vec3& o,
                        const Vec3& d, double t0, double t1, const SpanTolerance& tol, SpanList& out);
  static Vec3 normal(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& world_p);
  static bool contains(const Primitive& prim, PrimitiveShapes shapes, const Vec3& p);
  static Uv uv(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& p);
  static bool planar_face(const Primitive&, PrimitiveShapes, uint32_t) { return true; }
};

}  // namespace raycast
