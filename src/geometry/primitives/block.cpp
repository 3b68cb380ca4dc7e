#include "geometry/primitives/block.hpp"

#include <utility>

#include "geometry/primitive.hpp"
#include "geometry/primitive_support.hpp"

namespace raycast {

using namespace primitive_support;

MadePrimitive BlockShape::make(const PrimitiveArgs& args) {
  const Vec3 size = args.size3("size").value_or(Vec3{1, 1, 1});
  bool nonzero = true;
  for (int i = 0; i < 3; ++i) nonzero &= args.check_size(size[i], "size");
  if (!nonzero) return MadePrimitive::nothing();
  Primitive prim;
  prim.type = PrimitiveType::kBlock;
  const bool center = args.boolean("center", false);
  prim.local_box = center ? Box{size * -0.5, size * 0.5} : Box{{0, 0, 0}, size};
  return MadePrimitive::primitive(prim);
}

std::string BlockShape::face_name(uint32_t face) { return face < 6 ? kBoxFaceNames[face] : "?"; }

void BlockShape::intersect(const Primitive& prim, uint32_t id, PrimitiveShapes, const Vec3& o, const Vec3& d,
                           double t0, double t1, const SpanTolerance& tol, SpanList& out) {
  SurfaceRef in{}, outr{};
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) {
      if (o[a] < prim.local_box.lo[a] || o[a] > prim.local_box.hi[a]) return;
      // In a face plane: inside only if the nudge points into the box.
      if (o[a] == prim.local_box.lo[a] && !nudged_inside(prim.nudge[a], true)) return;
      if (o[a] == prim.local_box.hi[a] && !nudged_inside(prim.nudge[a], false)) return;
      continue;
    }
    const double inv = 1.0 / d[a];
    double tn = (prim.local_box.lo[a] - o[a]) * inv;
    double tf = (prim.local_box.hi[a] - o[a]) * inv;
    uint32_t fn = 2 * a, ff = 2 * a + 1;
    if (tn > tf) {
      std::swap(tn, tf);
      std::swap(fn, ff);
    }
    // >= and <=: a range already clipped to this very face (by an enclosing
    // box) must still report the face as the surface crossed.
    if (tn >= t0) {
      t0 = tn;
      in = {id, fn};
    }
    if (tf <= t1) {
      t1 = tf;
      outr = {id, ff};
    }
    if (t0 > t1) return;
  }
  out.append({t0, t1, in, outr}, tol);
}

Vec3 BlockShape::normal(const Primitive& prim, PrimitiveShapes, uint32_t face, const Vec3&) {
  return normal_to_world(prim, box_face_normal(face));
}

bool BlockShape::contains(const Primitive& prim, PrimitiveShapes, const Vec3& p) {
  return strictly_inside(prim.local_box, p);
}

Uv BlockShape::uv(const Primitive& prim, PrimitiveShapes, uint32_t face, const Vec3& p) {
  return box_face_uv(prim.local_box, face, p);
}

}  // namespace raycast
