// The CSG tree as a flat pre-order array, evaluated along a ray without
// recursion (Roth: "recursion can be simulated using static arrays as
// stacks").
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <new>
#include <optional>
#include <vector>

#include "accel/bvh.hpp"
#include "accel/light_buffer.hpp"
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

/// Builds a binned-SAH BVH over the children of every union with at least
/// `min_children` bounded children (a sphereflake is one union of
/// thousands), and the root union's wide closest-hit hierarchy.
void build_union_bvhs(CsgTree& tree, uint32_t min_children = 8);

/// Builds the wide hierarchy over the surfaces' world boxes when there are
/// several, one surface per leaf (a surface costs a whole mesh traversal;
/// a box, one lane).
void build_surface_bvh(CsgTree& tree);

/// The light buffer of a point light at `light` over the root union's
/// bounded children (CsgTree::root_items), for CsgEvaluator::any_hit;
/// nullopt when the root union has too few for it to pay. `slack` is how
/// far from the light a shadow ray's line may pass (LightBuffer). With
/// Rays::kFrom, the same about a pinhole camera's eye, for its rays.
std::optional<LightBuffer> light_buffer_for(const CsgTree& tree, const Vec3& light, double slack,
                                            LightBuffer::Rays rays = LightBuffer::Rays::kToward);

/// The tolerance for one ray (see SpanTolerance): relative to the ray
/// origin's magnitude, in units of t.
inline SpanTolerance tolerance_for_ray(const Vec3& origin, const Vec3& dir) {
  const double scale = std::max({std::fabs(origin.x), std::fabs(origin.y), std::fabs(origin.z)});
  SpanTolerance tol;
  tol.base = tol.rel * scale / length(dir);
  return tol;
}

/// Per-thread working memory for evaluating rays: the explicit stacks of
/// frames and span lists. Reused across rays so that, once warm, evaluation
/// allocates nothing.
/// A WideRay made on first use, like std::optional<WideRay> but without
/// the zero fill of its 200 bytes that GCC gives an optional on every ray.
class LazyWideRay {
 public:
  LazyWideRay() : none_(0) {}
  explicit operator bool() const { return made_; }
  const WideRay& operator*() const { return ray_; }
  const WideRay* operator->() const { return &ray_; }
  void emplace(const Vec3& origin, const Vec3& dir, const Vec3& reciprocal) {
    new (&ray_) WideRay(origin, dir, reciprocal);
    made_ = true;
  }

 private:
  union {
    char none_;
    WideRay ray_;  // trivially destructible
  };
  bool made_ = false;
};

class CsgEvaluator {
 public:
  /// Whether children whose box the range misses are passed over without a
  /// frame of their own (the default; off only for tests that check that it
  /// changes nothing).
  void set_pass_over_missed_children(bool on) { pass_over_missed_ = on; }

  /// Every span of the ray inside the solid, t within [ray.t_min, ray.t_max].
  void all_spans(const CsgTree& tree, const RayD& ray, SpanList& out);
  /// The same with only the primitives p where enabled[p] != 0 (the others
  /// count as empty): the solid of one region of an assembly.
  void all_spans(const CsgTree& tree, const RayD& ray, const std::vector<uint8_t>& enabled, SpanList& out);
  /// The first span's entry only, or the nearest surface crossing if that
  /// comes first. Returns false on a miss. hit.t_in may equal ray.t_min with
  /// hit.in = kNone when the ray starts inside the solid; hit.t_out is not
  /// meaningful.
  /// `eye` (may be null): a light buffer of rays leaving the ray's origin
  /// (LightBuffer::Rays::kFrom), whose cell's items are tested instead of
  /// the hierarchy when it can answer for the ray.
  bool first_hit(const CsgTree& tree, const RayD& ray, Span& hit, const LightBuffer* eye = nullptr);
  /// Whether the ray meets the solid at all within [t_min, t_max] (a shadow
  /// ray's question): stops at the first child of a root union that does.
  /// `occluder` (may be null) is a shadow cache (Haines & Greenberg 1986,
  /// "The Light Buffer"): the root union's child that blocked the last ray
  /// towards the same light is tried first, and the one that blocks this
  /// ray is written back, or kNoOccluder when no solid blocks it (an opaque
  /// value: start from kNoOccluder).
  /// `light` (may be null) is the light buffer of the light the ray heads
  /// for, over the root union's items (light_buffer_for): its cell's items
  /// are tested instead of the hierarchy, when it can answer for the ray.
  static constexpr uint32_t kNoOccluder = 0xffffffffu;
  bool any_hit(const CsgTree& tree, const RayD& ray, uint32_t* occluder = nullptr,
               const LightBuffer* light = nullptr);

 private:
  struct Frame {
    uint32_t node;
    uint32_t next_child;  // without a BVH: the child to visit next
    uint32_t slot;        // index of this node's result list in lists_
    uint32_t children_done;
    uint32_t bvh_base, bvh_top;  // this frame's part of bvh_stack_ (unions with a BVH)
    double t0, t1;
    bool first_only;
    bool started;
  };
  // The subtree at `root` over [t0, t1] into lists_[0].
  void evaluate(const CsgTree& tree, uint32_t root, const RayD& ray, double t0, double t1, bool first_only,
                const std::vector<uint8_t>* enabled);
  // The same with the ray's slabs and tolerance already at hand.
  void evaluate(const CsgTree& tree, uint32_t root, const RayD& ray, const RaySlabs& slabs,
                const SpanTolerance& tol, double t0, double t1, bool first_only,
                const std::vector<uint8_t>* enabled);
  // The first span of the CSG node (a child of the root union) within
  // [t0, t1]; false when there is none.
  bool child_first_span(const CsgTree& tree, uint32_t node, const RayD& ray, const RaySlabs& slabs, double t0,
                        double t1, const SpanTolerance& tol, Span& out);
  // The nearest crossing of any surface (CsgTree::surfaces).
  // any_only: whether there is one at all (then hit is not filled in).
  // `wray` is made when a traversal needs it.
  static bool surface_hit(const CsgTree& tree, const RayD& ray, const RaySlabs& slabs, LazyWideRay& wray,
                          bool any_only, Span& hit);
  // The solid's first hit (any_only: whether there is one); `wray` is made
  // when a traversal needs it.
  // `tol`, when not null, is tolerance_for_ray of this ray, already known;
  // `in_root_box`, when not null, the ray's range clipped to the root's box
  // (clip_to_box of [t_min, t_max]), known to meet it.
  struct Range {
    double t0, t1;
  };
  bool solid_first_hit(const CsgTree& tree, const RayD& ray, const RaySlabs& slabs, LazyWideRay& wray,
                       Span& hit, bool any_only = false, uint32_t* occluder = nullptr,
                       const SpanTolerance* tol = nullptr, const LightBuffer* light = nullptr,
                       const Range* in_root_box = nullptr);
  // Closest-hit (any_only: any-hit) traversal of the root union's wide BVH
  // (with a light buffer that answers for the ray: its cell's items instead).
  bool root_union_hit(const CsgTree& tree, const RayD& ray, const RaySlabs& slabs, LazyWideRay& wray,
                      bool any_only, Span& hit, uint32_t* occluder, const SpanTolerance* tol,
                      const LightBuffer* light, const Range* in_root_box);
  // The next child of a BVH union whose box the ray meets within [t0, t1],
  // nearest boxes first; kNoChild when there is none left.
  static constexpr uint32_t kNoChild = 0xffffffffu;
  uint32_t next_bvh_child(const CsgTree& tree, const RaySlabs& slabs, Frame& f);

  bool pass_over_missed_ = true;
  std::vector<Frame> frames_;
  std::vector<SpanList> lists_;
  SpanList scratch_;                 // one primitive's spans in root_union_hit
  std::vector<uint32_t> bvh_stack_;  // BVH node indices, or child node indices | kItemBit
};

}  // namespace raycast
