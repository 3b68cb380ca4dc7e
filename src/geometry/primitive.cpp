// The dispatch from a primitive's tag to its kind (geometry/primitives/*).
#include "geometry/primitive.hpp"

namespace raycast {

std::string_view primitive_type_name(PrimitiveType type) {
  return dispatch_kind(type, [](auto kind) { return decltype(kind)::kName; });
}

std::string face_name(PrimitiveType type, uint32_t face) {
  return dispatch_kind(type, [&](auto kind) { return decltype(kind)::face_name(face); });
}

std::string face_name(const Primitive& prim, PrimitiveShapes shapes, uint32_t face) {
  return dispatch_kind(prim.type,
                       [&](auto kind) { return decltype(kind)::visible_face_name(prim, shapes, face); });
}

uint32_t visible_face(const Primitive& prim, PrimitiveShapes shapes, uint32_t face) {
  return dispatch_kind(prim.type,
                       [&](auto kind) { return decltype(kind)::visible_face(prim, shapes, face); });
}

bool tessellated(PrimitiveType type) {
  return dispatch_kind(type, [](auto kind) { return decltype(kind)::kTessellated; });
}

bool planar_face(const Primitive& prim, PrimitiveShapes shapes, uint32_t face) {
  return dispatch_kind(prim.type, [&](auto kind) { return decltype(kind)::planar_face(prim, shapes, face); });
}

Box primitive_world_bounds(const Primitive& prim) {
  return dispatch_kind(prim.type, [&](auto kind) { return decltype(kind)::world_bounds(prim); });
}

void intersect_primitive(const Primitive& prim, uint32_t id, PrimitiveShapes shapes, const Vec3& wo,
                         const Vec3& wd, double t0, double t1, const SpanTolerance& tol, SpanList& out) {
  out.clear();
  const Vec3 o = prim.xf.local_from_world.point(wo);
  const Vec3 d = prim.xf.local_from_world.direction(wd);
  dispatch_kind(prim.type,
                [&](auto kind) { decltype(kind)::intersect(prim, id, shapes, o, d, t0, t1, tol, out); });
}

bool first_span(const Primitive& prim, uint32_t id, PrimitiveShapes shapes, const Vec3& wo, const Vec3& wd,
                double t0, double t1, const SpanTolerance& tol, SpanList& scratch, Span& out) {
  if (prim.type == PrimitiveType::kSphere) {
    // The common case of big unions (sphereflakes, SPD scenes), without a list.
    const Vec3 o = prim.xf.local_from_world.point(wo);
    const Vec3 d = prim.xf.local_from_world.direction(wd);
    return sphere_span(prim.params.sphere.radius, id, o, d, t0, t1, out) && SpanList::long_enough(out, tol);
  }
  intersect_primitive(prim, id, shapes, wo, wd, t0, t1, tol, scratch);
  if (scratch.empty()) return false;
  out = scratch.front();
  return true;
}

Vec3 primitive_normal(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& wp) {
  return dispatch_kind(prim.type, [&](auto kind) { return decltype(kind)::normal(prim, shapes, face, wp); });
}

bool primitive_contains_local(const Primitive& prim, PrimitiveShapes shapes, const Vec3& p) {
  return dispatch_kind(prim.type, [&](auto kind) { return decltype(kind)::contains(prim, shapes, p); });
}

Uv primitive_uv(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& local_point) {
  return dispatch_kind(prim.type,
                       [&](auto kind) { return decltype(kind)::uv(prim, shapes, face, local_point); });
}

}  // namespace raycast
