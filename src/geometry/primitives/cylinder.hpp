// A cylinder or cone frustum: z in [0, height], radius r_bottom at z = 0
// and r_top at z = height. Faces 0 side, 1 bottom, 2 top.
#pragma once

#include "geometry/primitive_kind.hpp"

namespace raycast {

struct CylinderShape : KindDefaults<CylinderShape> {
  struct Params {
    double height, r_bottom, r_top;
  };
  static constexpr std::string_view kName = "cylinder";
  static constexpr bool kHasNode = true;
  static constexpr std::array<std::string_view, 8> kArguments = {"h", "r1", "r2", "center",
                                                                 "r", "d",  "d1", "d2"};
  static MadePrimitive make(const PrimitiveArgs& args);
  static std::string face_name(uint32_t face) { return face == 0 ? "side" : (face == 1 ? "bottom" : "top"); }
  static void intersect(const Primitive& prim, uint32_t id, PrimitiveShapes shapes, const Vec3& o,
                        const Vec3& d, double t0, double t1, const SpanTolerance& tol, SpanList& out);
  static Vec3 normal(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& world_p);
  static bool contains(const Primitive& prim, PrimitiveShapes shapes, const Vec3& p);
  static Uv uv(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& p);
  static bool planar_face(const Primitive&, PrimitiveShapes, uint32_t face) { return face != 0; }  // the caps
};

}  // namespace raycast
