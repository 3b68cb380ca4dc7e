// The planar faces of a scene's solid (blocks' faces, meshes' triangles)
// whose share of the mass integral has a closed form, so that the rays need
// not find their edges (issue 23: mass in O(n log n) of the facets).
//
// Along a ray parallel to +z the moments of the solid are a sum over the
// ray's crossings of its boundary: with Φ(z) the moments of the segment
// [z0, z] (z0 below the solid), a span [z_in, z_out] contributes
// Φ(z_out) − Φ(z_in), an exit +Φ, an entry −Φ (the divergence theorem, one
// ray at a time). Integrated over the screen, a face's crossings add up to
// ± the moments of the prism between the face and the plane z = z0 — exactly,
// when the face is on the solid's boundary everywhere, with one orientation.
// That holds for a face that meets no other primitive's surface and no other
// triangle of its own mesh: every primitive's inside is then the same along
// the whole face, so the one ray through its centroid tells whether (and
// which way) it bounds the solid. Such a face is "exact"; the rays count the
// crossings of every other face (a curved surface, a face cut by another
// part), so only their edges are searched for.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "scene/scene_impl.hpp"

namespace raycast::planar {

/// ∫ {1, ρ, ρx, ρy, ρz, ρx², ρy², ρz², ρxy, ρxz, ρyz} dV, coordinates
/// relative to a reference point: the order of the mass integrator's
/// components.
using Moments = std::array<double, 11>;

struct ExactFaces {
  /// exact[primitive][face] != 0: that face's crossings are integrated in
  /// closed form (faces as the spans name them: a block's 0–5, a mesh's
  /// triangles in leaf order). Empty when nothing is.
  std::vector<std::vector<uint8_t>> exact;
  /// signature[primitive][triangle] = polygon + 1 where a mesh's triangle
  /// lies in one plane with the rest of its polygon, so that the rays may
  /// name its crossings by the polygon (0, or empty: by the triangle).
  std::vector<std::vector<uint32_t>> signature;
  Moments value{}, error{};  // the exact faces' share, and its rounding
  size_t faces = 0;          // planar faces looked at
  size_t exact_faces = 0;    // of which exact
};

/// The exact faces of the solid (the primitives with enabled[p] != 0, or
/// all when `enabled` is empty), each with density `density` (the caller
/// checks that every enabled primitive has it), their prisms down to
/// z = z0, moments about `about`. Uses the calling thread's task arena.
ExactFaces exact_faces(const Scene::Impl& scene, const std::vector<uint8_t>& enabled, double density,
                       double z0, const Vec3& about);

/// The moments of the prism between triangle (a, b, c) and the plane z = z0
/// (all relative to the same point), unsigned, density 1 (value[1] = volume).
Moments prism_moments(const Vec3& a, const Vec3& b, const Vec3& c, double z0);

/// Whether two triangles intersect or come within `margin` of each other
/// (conservative: true unless a separating axis shows a gap of more than
/// margin).
bool triangles_meet(const std::array<Vec3, 3>& f, const std::array<Vec3, 3>& g, double margin);

}  // namespace raycast::planar
