// Primitive solids: one flat record per primitive, dispatched by a switch
// (no virtual call per primitive on the per-ray path).
//
// Each primitive lives in its own local frame with a cached affine transform;
// a ray is mapped into that frame without renormalising, so local t equals
// world t (Roth's combined transforms).
#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "csg/span_list.hpp"
#include "geometry/mesh.hpp"
#include "geometry/revolve.hpp"
#include "math/box.hpp"

namespace raycast {

enum class PrimitiveType : uint8_t {
  kBlock,      // local box [lo, hi]; faces 0..5 = -x, +x, -y, +y, -z, +z
  kSphere,     // radius p[0] about the origin; face 0
  kCylinder,   // z in [0, h=p[0]], radius p[1] at z=0, p[2] at z=h; faces side, bottom, top
  kTorus,      // around Z, major radius p[0], minor p[1]; face 0
  kHalfspace,  // { x : n·x <= offset }, n = p[0..2], offset = p[3]; face 0
  kQuadric,    // POV-Ray's quadric A x² + B y² + C z² + D xy + E xz + F yz + G x + H y + I z + J < 0,
               // p[0..9] = A..J, clipped by the local box; face 0 the quadric, 1..6 the box faces
  kMesh,       // closed triangle mesh `mesh`; face = triangle index (Mesh::face_of gives the polygon)
  kRevolve,    // solid of revolution of profile `mesh` (CsgTree::profiles) around Z; face = profile edge
};

std::string_view primitive_type_name(PrimitiveType type);
/// The name of a face of a primitive type ("side", "+x", "face 3", ...).
std::string face_name(PrimitiveType type, uint32_t face);

struct Primitive {
  PrimitiveType type = PrimitiveType::kSphere;
  Transform xf;   // world_from_local and local_from_world
  Box local_box;  // local bounds (infinite for a half-space)
  Box world_box;  // world bounds, from local_box under xf
  double p[10] = {};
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

/// The world direction of that infinitesimal move (no component zero, no
/// two alike, so no axis-aligned face is left undecided).
inline constexpr Vec3 kWorldNudge{0.5773502691896258, 0.4472135954999579, 0.6830127018922193};

/// Whether a ray lying in the plane coordinate == bound of the local frame,
/// moved along `nudge`, lies on the inside of a lower (lo) or upper bound.
inline bool nudged_inside(double nudge, bool lower_bound) { return lower_bound ? nudge > 0 : nudge < 0; }

/// The shared shape data that primitives refer to by index (Primitive::mesh):
/// the meshes of kMesh and the profiles of kRevolve. Two spans, cheap to pass
/// by value; a CsgTree gives its own with CsgTree::shapes() (pass that, never
/// the tree's meshes alone: a revolve would find no profile and be empty).
struct PrimitiveShapes {
  std::span<const Mesh> meshes;
  std::span<const RevolveProfile> profiles;

  PrimitiveShapes() = default;
  explicit PrimitiveShapes(const std::vector<Mesh>& m) : meshes(m) {}
  PrimitiveShapes(const std::vector<Mesh>& m, const std::vector<RevolveProfile>& p)
      : meshes(m), profiles(p) {}
};

/// The one span of the local ray o + t·d inside the sphere of radius r about
/// the origin, cut to [t0, t1], before the tolerance test; false when there
/// is none. `a` is dot(d, d) and `inv_a` 1 / a: a ray's root spheres share
/// them (one division per ray, not two per sphere: the divisions and the
/// square root are this test's latency). Inline: the root union's compact
/// spheres call it per ray too, and must get the same bits as first_span.
/// The distance from the centre to the line comes from the nearest point,
/// not from b² − 4ac, which loses the digits far from the sphere (Haines et
/// al., "Precision Improvements for Ray/Sphere Intersection", Ray Tracing
/// Gems 2019).
inline bool sphere_span(double r, uint32_t id, const Vec3& o, const Vec3& d, double a, double inv_a,
                        double t0, double t1, Span& out) {
  const double od = dot(o, d), oo = dot(o, o);
  // A line that passes well clear of the sphere is refused before the
  // square root: a² times the squared distance from the centre is
  // oo·a − od², and beyond a relative 1e-10 of the terms (rounding is some
  // 1e-16 of them) the test below fails too.
  if (oo * a - od * od - r * r * a > 1e-10 * (oo * a + r * r * a)) return false;
  const double tc = -od * inv_a;
  const Vec3 nearest = o + tc * d;
  const double h2 = r * r - dot(nearest, nearest);
  if (!(h2 > 0)) return false;
  const double half = std::sqrt(h2 * inv_a);
  out = {tc - half, tc + half, {id, 0}, {id, 0}};
  clip_span(out, t0, t1);
  return out.t_in < out.t_out;
}
inline bool sphere_span(double r, uint32_t id, const Vec3& o, const Vec3& d, double t0, double t1,
                        Span& out) {
  const double a = dot(d, d);
  return sphere_span(r, id, o, d, a, 1 / a, t0, t1, out);
}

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

}  // namespace raycast
