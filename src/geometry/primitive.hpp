// Primitive solids: one flat record per primitive, dispatched by a switch
// (no virtual call per primitive on the per-ray path).
//
// Everything about one kind of primitive lives in its own file pair under
// geometry/primitives/ (its parameters, construction from scene-language
// arguments, crossings with a ray, normal, inside test, texture coordinates,
// face names, what edges need to know); this header lists the kinds once
// (RAYCAST_PRIMITIVE_KINDS) and the functions below dispatch on the record's
// tag to them, the tagged dispatch of pbrt-v4. Adding a kind: a new file pair,
// one include and one line in the list below, and its tests
// (docs/architecture.md, "Adding a primitive kind").
//
// Each primitive lives in its own local frame with a cached affine transform;
// a ray is mapped into that frame without renormalising, so local t equals
// world t (Roth's combined transforms).
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "geometry/mesh.hpp"
#include "geometry/primitive_kind.hpp"
#include "geometry/primitives/block.hpp"
#include "geometry/primitives/cylinder.hpp"
#include "geometry/primitives/halfspace.hpp"
#include "geometry/primitives/implicit.hpp"
#include "geometry/primitives/mesh_solid.hpp"
#include "geometry/primitives/quadric.hpp"
#include "geometry/primitives/revolve.hpp"
#include "geometry/primitives/sphere.hpp"
#include "geometry/primitives/torus.hpp"
#include "math/box.hpp"
#include "spans/span_list.hpp"

namespace raycast {

// Every kind: X(enumerator, kind type, member of PrimitiveParams).
#define RAYCAST_PRIMITIVE_KINDS(X)         \
  X(kBlock, BlockShape, block)             \
  X(kSphere, SphereShape, sphere)          \
  X(kCylinder, CylinderShape, cylinder)    \
  X(kTorus, TorusShape, torus)             \
  X(kHalfspace, HalfspaceShape, halfspace) \
  X(kQuadric, QuadricShape, quadric)       \
  X(kMesh, MeshShape, mesh)                \
  X(kRevolve, RevolveShape, revolve)      \
  X(kImplicit, ImplicitShape, implicit)

enum class PrimitiveType : uint8_t {
#define RAYCAST_KIND_ENUMERATOR(e, K, m) e,
  RAYCAST_PRIMITIVE_KINDS(RAYCAST_KIND_ENUMERATOR)
#undef RAYCAST_KIND_ENUMERATOR
};

/// The parameters of a primitive, as its kind's named struct; only the
/// member of the primitive's own kind is ever written or read.
union PrimitiveParams {
#define RAYCAST_KIND_MEMBER(e, K, m) K::Params m;
  RAYCAST_PRIMITIVE_KINDS(RAYCAST_KIND_MEMBER)
#undef RAYCAST_KIND_MEMBER
  PrimitiveParams() : quadric{} {}  // the largest member, zeroed: the whole record starts zero
};

struct Primitive {
  PrimitiveType type = PrimitiveType::kSphere;
  Transform xf;   // world_from_local and local_from_world
  Box local_box;  // local bounds (infinite for a half-space)
  Box world_box;  // world bounds, from local_box under xf
  PrimitiveParams params = PrimitiveParams();
  uint32_t mesh = 0;      // kMesh: index into the scene's meshes; kRevolve: into its profiles
  uint32_t material = 0;  // index into the scene's materials
  uint32_t node = 0;      // the scene node it came from (names, paths, source location)
  bool surface = false;   // kMesh drawn as a surface (CsgTree::surfaces): no inside to pass through
  bool world_frame =
      false;  // xf is the identity (an NFF scene's polygons): rays and normals need no transform
  /// kWorldNudge in the local frame. A ray lying exactly in a face plane is
  /// classified as if moved by an infinitesimal multiple of it, the same
  /// world direction for every primitive, so coincident faces of different
  /// solids agree (inside one of two touching blocks, not both).
  Vec3 nudge;
};

/// A world point in the primitive's local frame.
inline Vec3 to_local_point(const Primitive& prim, const Vec3& world_p) {
  return prim.xf.local_from_world.point(world_p);
}
/// A local-frame normal in the world frame (the inverse transpose), unit.
inline Vec3 normal_to_world(const Primitive& prim, const Vec3& local_n) {
  return prim.xf.normal_to_world(local_n);
}

template <class Kind>
Box KindDefaults<Kind>::world_bounds(const Primitive& prim) {
  return transform_box(prim.xf.world_from_local, prim.local_box);
}

/// What a node's arguments make: nothing (an empty solid: a zero size), a
/// primitive, or the polygons OpenSCAD would mesh it into ($fn and --facets).
struct MadePrimitive {
  enum class What : uint8_t { kNothing, kPrimitive, kFacets };
  What what = What::kNothing;
  Primitive prim;                        // kPrimitive: its type, params and local_box
  Mat4 local_offset = Mat4::identity();  // kPrimitive: before the node's transform (a centred cylinder)
  MeshData facets;                       // kFacets
  std::optional<field::Tape> field;      // kPrimitive of kImplicit: its tape, for the tree's fields

  static MadePrimitive nothing() { return {}; }
  static MadePrimitive primitive(const Primitive& p, const Mat4& offset = Mat4::identity()) {
    MadePrimitive m;
    m.what = What::kPrimitive;
    m.prim = p;
    m.local_offset = offset;
    return m;
  }
  static MadePrimitive faceted(MeshData mesh) {
    MadePrimitive m;
    m.what = What::kFacets;
    m.facets = std::move(mesh);
    return m;
  }
};

/// Calls f(Kind{}) with the kind type of `type`: the one switch over kinds.
template <class F>
decltype(auto) dispatch_kind(PrimitiveType type, F&& f) {
  switch (type) {
// NOLINTBEGIN(bugprone-macro-parentheses): K names a type, which takes no parentheses
#define RAYCAST_KIND_CASE(e, K, m) \
  case PrimitiveType::e:           \
    return f(K{});
    RAYCAST_PRIMITIVE_KINDS(RAYCAST_KIND_CASE)
#undef RAYCAST_KIND_CASE
    // NOLINTEND(bugprone-macro-parentheses)
  }
  return f(SphereShape{});  // not reached: every enumerator has a case
}

/// Calls f(Kind{}) for every kind, in the list's order.
template <class F>
void for_each_kind(F&& f) {
// NOLINTNEXTLINE(bugprone-macro-parentheses): K names a type
#define RAYCAST_KIND_VISIT(e, K, m) f(K{});
  RAYCAST_PRIMITIVE_KINDS(RAYCAST_KIND_VISIT)
#undef RAYCAST_KIND_VISIT
}

/// The scene-language name of a kind ("cube", "sphere", ..., "polyhedron").
std::string_view primitive_type_name(PrimitiveType type);
/// The name of a face of a primitive type ("side", "+x", "triangle 3", ...).
std::string face_name(PrimitiveType type, uint32_t face);
/// The name of a face of this primitive as a user sees it: a mesh's face is
/// the polygon its triangle came from ("polygon 2").
std::string face_name(const Primitive& prim, PrimitiveShapes shapes, uint32_t face);
/// The face a user (and edges) sees: the polygon of a mesh's triangle, else `face`.
uint32_t visible_face(const Primitive& prim, PrimitiveShapes shapes, uint32_t face);
/// Whether the kind's faces are facets of a tessellated surface (a mesh).
bool tessellated(PrimitiveType type);
/// Whether the face is flat (a plane): edges compares planes across pixels.
bool planar_face(const Primitive& prim, PrimitiveShapes shapes, uint32_t face);

/// The primitive's world bounds (prim.world_box is set from them); needs
/// xf and local_box.
Box primitive_world_bounds(const Primitive& prim);

/// Fills `out` with every span of the world ray inside the primitive with t in
/// [t0, t1]; a span cut off by t0 or t1 has SurfaceRef::kNone at that end.
/// `id` is the primitive's own index, recorded in the surface references.
void intersect_primitive(const Primitive& prim, uint32_t id, PrimitiveShapes shapes, const Vec3& o,
                         const Vec3& d, double t0, double t1, const SpanTolerance& tol, SpanList& out);

/// The first span of intersect_primitive's answer, the same to the bit;
/// false when there is none. `scratch` is working memory.
bool first_span(const Primitive& prim, uint32_t id, PrimitiveShapes shapes, const Vec3& o, const Vec3& d,
                double t0, double t1, const SpanTolerance& tol, SpanList& scratch, Span& out);

/// Outward unit normal in world space at world point `p` on face `face`.
Vec3 primitive_normal(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& p);

/// Inside test in the local frame (used by tests and by classification of
/// sub-intervals): true when the local point is strictly inside.
bool primitive_contains_local(const Primitive& prim, PrimitiveShapes shapes, const Vec3& p);

/// Analytic texture coordinates of a point on face `face` of `prim`, given in
/// the primitive's LOCAL frame (each kind's mapping: render/texture.hpp).
Uv primitive_uv(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& local_point);

}  // namespace raycast
