#include "geometry/primitives/mesh_solid.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "geometry/primitive.hpp"
#include "geometry/primitive_support.hpp"

namespace raycast {

using namespace primitive_support;

std::string MeshShape::face_name(uint32_t face) { return fmt::format("triangle {}", face); }

void MeshShape::intersect(const Primitive& prim, uint32_t id, PrimitiveShapes shapes, const Vec3& o,
                          const Vec3& d, double t0, double t1, const SpanTolerance& tol, SpanList& out) {
  const Mesh& mesh = shapes.meshes[prim.mesh];
  // Parity needs every crossing from where the ray enters the mesh's box, not
  // only those after t0: a ray that starts inside has crossed once already.
  double b0 = -kInf, b1 = kInf;
  if (!clip_to_box(mesh.bounds(), o, d, b0, b1) || b0 > t1 || b1 < t0) return;
  thread_local std::vector<Breakpoint> crossings;
  crossings.clear();
  // From the start of the line (a crossing exactly on the box may round to
  // either side of the box's own entry parameter) to just past t1, by
  // kCrossingReach of the range: later crossings cannot change a span before t1.
  const double until = std::nextafter(t1 + kCrossingReach * (std::fabs(t1) + (b1 - b0)), kInf);
  mesh.for_each_crossing(o, d, -kInf, until, [&](double t, uint32_t tri) { crossings.push_back({t, tri}); });
  std::sort(crossings.begin(), crossings.end(),
            [](const Breakpoint& a, const Breakpoint& b) { return a.t < b.t; });
  // An odd count with a finite `until` means the ray is still inside there;
  // over the whole line it means the mesh is open, and the last crossing
  // pairs with nothing.
  if ((crossings.size() & 1) != 0 && std::isfinite(until)) crossings.push_back({until, SurfaceRef::kNone});
  for (size_t i = 0; i + 1 < crossings.size(); i += 2) {
    Span s{crossings[i].t, crossings[i + 1].t, {id, crossings[i].face}, {id, crossings[i + 1].face}};
    append_clipped(s, t0, t1, tol, out);
  }
}

Vec3 MeshShape::normal(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3&) {
  // Stored unit normals; in the world frame (every hit of a polygon scene)
  // not even transformed and normalised again.
  const Vec3 n = shapes.meshes[prim.mesh].triangle_normal(face);
  return prim.world_frame ? n : normal_to_world(prim, n);
}

bool MeshShape::contains(const Primitive& prim, PrimitiveShapes shapes, const Vec3& p) {
  // Parity of crossings along a fixed direction (a ray from the point).
  int count = 0;
  shapes.meshes[prim.mesh].for_each_crossing(p, {1, 0.3137, 0.1713}, 0, kInf,
                                             [&](double, uint32_t) { ++count; });
  return (count & 1) != 0;
}

Uv MeshShape::uv(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& p) {
  if (prim.mesh >= shapes.meshes.size()) return {};
  const Mesh& mesh = shapes.meshes[prim.mesh];
  if (face >= mesh.triangles().size()) return {};
  const Vec3 n = mesh.triangle_normal(face);
  int axis = 2;
  if (std::abs(n.x) > std::abs(n[axis])) axis = 0;
  if (std::abs(n.y) > std::abs(n[axis])) axis = 1;
  // The block face of the dominant axis and its sign keeps the projection
  // unmirrored seen from outside, like the block's own faces.
  const uint32_t box_face = static_cast<uint32_t>(2 * axis + (n[axis] > 0 ? 1 : 0));
  return box_face_uv(mesh.bounds(), box_face, p);
}

uint32_t MeshShape::visible_face(const Primitive& prim, PrimitiveShapes shapes, uint32_t face) {
  return shapes.meshes[prim.mesh].face_of(face);
}

std::string MeshShape::visible_face_name(const Primitive& prim, PrimitiveShapes shapes, uint32_t face) {
  return "polygon " + std::to_string(visible_face(prim, shapes, face));
}

}  // namespace raycast
