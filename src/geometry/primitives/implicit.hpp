// An implicit solid: the points of its bounds box where a field f(x, y, z)
// is negative (scene language: implicit(f = "...", bounds = [[..], [..]])
// and the field nodes). The field is a tape (geometry/field/tape.hpp), the
// scene's fields[prim.mesh]. Face 0 is the surface f = 0; faces 1..6 the
// bounds box's -x, +x, -y, +y, -z, +z where the solid is cut by it.
//
// Crossings are never missed: the ray's range in the box is cut into
// pieces (halved, always the same way, so a query's range changes no
// answer), each piece's field range is bounded by interval arithmetic, and
// a piece is settled when its range excludes 0 (no surface) or its
// derivative's range excludes 0 (at most one crossing, found by bracketed
// Newton steps to the last bits of t). Normals are gradients by dual numbers.
#pragma once

#include "geometry/primitive_kind.hpp"

namespace raycast {

struct ImplicitShape : KindDefaults<ImplicitShape> {
  struct Params {};  // the tape is shapes.fields[prim.mesh]
  static constexpr std::string_view kName = "implicit";
  static constexpr bool kHasNode = true;
  static constexpr std::array<std::string_view, 2> kArguments = {"f", "bounds"};
  static MadePrimitive make(const PrimitiveArgs& args);
  static std::string face_name(uint32_t face);
  static void intersect(const Primitive& prim, uint32_t id, PrimitiveShapes shapes, const Vec3& o,
                        const Vec3& d, double t0, double t1, const SpanTolerance& tol, SpanList& out);
  static Vec3 normal(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& world_p);
  static bool contains(const Primitive& prim, PrimitiveShapes shapes, const Vec3& p);
  static Uv uv(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& p);
  static bool planar_face(const Primitive&, PrimitiveShapes, uint32_t face) { return face != 0; }  // the box
};

}  // namespace raycast
