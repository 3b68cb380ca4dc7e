// POV-Ray's quadric A x² + B y² + C z² + D xy + E xz + F yz + G x + H y + I z
// + J < 0, clipped by the local box. Face 0 the quadric, 1..6 the box faces
// -x, +x, -y, +y, -z, +z.
#pragma once

#include "geometry/primitive_kind.hpp"

namespace raycast {

struct QuadricShape : KindDefaults<QuadricShape> {
  struct Params {
    double c[10];  // A..J, divided by the largest |coefficient|
    double value(const Vec3& p) const {
      return c[0] * p.x * p.x + c[1] * p.y * p.y + c[2] * p.z * p.z + c[3] * p.x * p.y + c[4] * p.x * p.z +
             c[5] * p.y * p.z + c[6] * p.x + c[7] * p.y + c[8] * p.z + c[9];
    }
  };
  static constexpr std::string_view kName = "quadric";
  static constexpr bool kHasNode = true;
  static constexpr std::array<std::string_view, 2> kArguments = {"coefficients", "bounds"};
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
