// The CSG tree as a flat pre-order array (the data the evaluator walks),
// with what the accelerators built over it keep beside it: the unions'
// hierarchies and the root union's (csg/union_bvh.hpp), the surfaces'
// (csg/surface_bvh.hpp).
#pragma once

#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "accel/bvh.hpp"
#include "spans/span_list.hpp"
#include "geometry/primitive.hpp"

namespace raycast {

enum class CsgKind : uint8_t { kPrimitive, kUnion, kIntersection, kDifference, kEmpty };

/// One node of the flattened tree. Node i's subtree is the index range
/// [i, end); its first child (if any) is i + 1 and each child's `end` is the
/// next child's index. Difference is the first child minus all the others.
struct CsgNode {
  static constexpr uint32_t kNoBvh = 0xffffffffu;
  CsgKind kind = CsgKind::kEmpty;
  uint32_t end = 0;
  uint32_t primitive = 0;  // kPrimitive: index into CsgTree::primitives
  uint32_t bvh = kNoBvh;   // kUnion with many children: root of its BVH in CsgTree::bvh
  Box box;                 // world bounds of everything the subtree can contain
};

struct CsgTree {
  std::vector<CsgNode> nodes;  // nodes[0] is the root; empty vector = empty scene
  std::vector<Primitive> primitives;
  std::vector<Mesh> meshes;
  std::vector<RevolveProfile> profiles;  // kRevolve primitives' profiles (Primitive::mesh indexes them)
  std::vector<field::Tape> fields;       // kImplicit primitives' tapes (Primitive::mesh indexes them)
  // Every union's binary hierarchy, one after another; leaves list CSG node
  // indices in bvh_items (a leaf's `first` indexes bvh_items).
  std::vector<BvhNode> bvh;
  std::vector<uint32_t> bvh_items;
  // First hits through a root union (a sphereflake, an assembly, an NFF
  // scene) take a closest-hit traversal of 4-wide nodes over its bounded
  // children (root_items, CSG node indices in leaf order); unbounded
  // children (half-spaces) are tested on every ray.
  std::vector<WideNode> root_wide;
  std::vector<uint32_t> root_items;
  // Beside root_items: the children that are bare spheres (an SPD
  // sphereflake has thousands) in 40 bytes each, in leaf order, for the
  // first-hit traversal and the light buffers (7,381 of them fit in a core's
  // L2 cache); primitive == kNotSphere for the others. A sphere that is not
  // only moved is tested through its primitive's local_from_world.
  struct RootSphere {
    static constexpr uint32_t kNotSphere = 0xffffffffu;
    Vec3 translation;  // local_from_world's translation: the local origin is world + translation
    double radius = 0;
    uint32_t primitive = kNotSphere;
    // local_from_world's linear part is the identity (an NFF or OpenSCAD
    // sphere is only moved): the local ray is the world ray plus the
    // translation, the same numbers as the full product gives, without it.
    bool translation_only = false;
  };
  std::vector<RootSphere> root_spheres;
  std::vector<uint32_t> root_unbounded;
  // Open meshes (an NFF scene's polygons, a terrain): surfaces with no
  // inside, outside the CSG tree. first_hit and any_hit see them; spans do not.
  std::vector<uint32_t> surfaces;       // primitive indices
  Box surface_box;                      // their world boxes' union
  int surface_flat_axis = -1;           // the axis of its thinnest side if under 1e-3 of its widest (else -1)
  std::vector<WideNode> surface_wide;   // over the surfaces' world boxes, one surface a leaf
  std::vector<uint32_t> surface_items;  // primitive indices in leaf order
  // Several surfaces, every one in the world frame (an NFF scene's polygons,
  // a surface per material): all their triangles in one mesh, so that one
  // traversal finds the nearest. Its face_of indexes world_surface_triangles,
  // numbered by primitive and then by triangle, the order that decides ties.
  struct SurfaceTriangle {
    uint32_t primitive, triangle;  // the triangle in the primitive's mesh (its leaf order)
  };
  std::optional<Mesh> world_surfaces;
  std::vector<SurfaceTriangle> world_surface_triangles;
  // The only surface, when it is in the world frame (a terrain, a ground
  // polygon): searched the same way, without the box test and the set-up
  // of one surface at a time.
  static constexpr uint32_t kNoSurface = 0xffffffffu;
  uint32_t world_surface = kNoSurface;
  uint32_t depth = 0;  // longest root-to-leaf path, in nodes

  /// The meshes, profiles and field tapes that the primitives refer to.
  PrimitiveShapes shapes() const { return {meshes, profiles, fields}; }
};

/// A kRevolve primitive of the profile, which is moved into tree.profiles:
/// type, local_box (the profile's [-rmax, rmax]² × [zmin, zmax]) and the
/// profile index (Primitive::mesh) are set; the caller sets the transform
/// (xf), nudge, world_box, material and node as for any other primitive.
inline Primitive make_revolve_primitive(CsgTree& tree, RevolveProfile profile) {
  Primitive prim;
  prim.type = PrimitiveType::kRevolve;
  prim.local_box = profile.local_box;
  prim.mesh = static_cast<uint32_t>(tree.profiles.size());
  tree.profiles.push_back(std::move(profile));
  return prim;
}

}  // namespace raycast
