// A closed triangle mesh (scene language: polyhedron, import), classified by
// the parity of crossings; the mesh itself is the scene's meshes[prim.mesh]
// (geometry/mesh.hpp). Face = triangle index; the face a user sees is the
// polygon it came from (Mesh::face_of).
#pragma once

#include "geometry/primitive_kind.hpp"

namespace raycast {

struct MeshShape : KindDefaults<MeshShape> {
  struct Params {};  // the mesh is shapes.meshes[prim.mesh]
  static constexpr std::string_view kName = "polyhedron";
  static constexpr bool kHasNode = false;  // made from points and faces or files by scene/
  // cppcheck-suppress duplInheritedMember ; it hides KindDefaults' false on purpose
  static constexpr bool kTessellated = true;
  static std::string face_name(uint32_t face);
  static void intersect(const Primitive& prim, uint32_t id, PrimitiveShapes shapes, const Vec3& o,
                        const Vec3& d, double t0, double t1, const SpanTolerance& tol, SpanList& out);
  static Vec3 normal(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& world_p);
  static bool contains(const Primitive& prim, PrimitiveShapes shapes, const Vec3& p);
  static Uv uv(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& p);
  static bool planar_face(const Primitive&, PrimitiveShapes, uint32_t) { return true; }
  static uint32_t visible_face(const Primitive& prim, PrimitiveShapes shapes, uint32_t face);
  static std::string visible_face_name(const Primitive& prim, PrimitiveShapes shapes, uint32_t face);
};

}  // namespace raycast
