// Solids of revolution (OpenSCAD's rotate_extrude, full turn): a 2-D profile
// of closed polygon loops in the (r, z) half-plane, r >= 0, combined by the
// even-odd rule, swept around the local Z axis. A point (x, y, z) is inside
// when (sqrt(x² + y²), z) is inside the profile.
//
// Every profile edge sweeps one exact surface: a cone frustum (r and z both
// change; a cone when one end is on the axis), a cylinder (r constant), an
// annulus or disc in a plane z = const (z constant), or nothing (an edge on
// the axis). Face index = edge index (edges numbered loop after loop, edge i
// of a loop runs from its point i to point i + 1, the last back to point 0).
//
// Spans are never derived from the parity of crossings (a vertex circle, a
// tangent or a ray in an annulus plane would break it): every candidate
// crossing is a breakpoint, and each piece of the ray between breakpoints is
// classified by the profile's even-odd test at a point inside the piece.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "math/box.hpp"
#include "spans/span_list.hpp"

namespace raycast {

/// The most edges a profile may have. Every edge adds at most two
/// breakpoints to a ray (plus one where it meets the axis), and each piece
/// is classified against every edge, so the per-ray cost grows with it.
inline constexpr size_t kMaxRevolveEdges = 4096;

/// One profile point: r (distance from the axis, >= 0) and z.
struct ProfilePoint {
  double r = 0;
  double z = 0;
};

/// One edge of the profile with its precomputed coefficients.
struct RevolveEdge {
  enum class Kind : uint8_t {
    kFrustum,  // z changes (a cylinder when r is constant, a cone when an end is on the axis)
    kAnnulus,  // z constant: the plane z = z0 between radii min(r0, r1) and max(r0, r1)
    kAxis,     // on the axis (r0 = r1 = 0): sweeps no surface
  };
  Kind kind = Kind::kFrustum;
  double r0 = 0, z0 = 0, r1 = 0, z1 = 0;  // from (r0, z0) to (r1, z1), as given
  double er = 0, ez = 0;                  // unit direction (r1 - r0, z1 - z0) / length
  double length = 0;
  double zlo = 0, zhi = 0;  // z range
  double rlo = 0, rhi = 0;  // r at zlo and at zhi (the endpoints' values, exactly)
  double rmin = 0, rmax = 0;
  double slope = 0;       // dr/dz (kFrustum)
  double nr = 0, nz = 0;  // outward unit normal in the (r, z) plane (away from the inside)
  bool apex = false;      // kFrustum with an end on the axis (a cone's tip)
  uint32_t loop = 0;
};

/// A validated profile. Build with from_loops() (throws) or check() first.
struct RevolveProfile {
  std::vector<RevolveEdge> edges;  // face index = edge index
  std::vector<uint32_t> loop_first_edge;
  double rmax = 0, zmin = 0, zmax = 0;
  Box local_box;                 // [-rmax, rmax]² × [zmin, zmax]
  double scale = 0;              // max(rmax, |zmin|, |zmax|): the size of its coordinates
  double area = 0;               // even-odd area of the profile
  double volume = 0;             // of the solid, 2π ∫∫ r dA (Pappus); see from_loops
  uint32_t max_breakpoints = 0;  // bound on the candidate crossings of one ray
  // The slabs between consecutive distinct vertex heights slab_z[k] <
  // slab_z[k + 1], with the frusta spanning each in slab_edges[slab_first[k]
  // .. slab_first[k + 1]): the point test looks at one slab's edges. Empty
  // for a pathological profile (more than 4M entries): every edge is scanned.
  std::vector<double> slab_z;
  std::vector<uint32_t> slab_first, slab_edges;

  /// "" when the loops make a valid profile, else why not: a loop with fewer
  /// than 3 points, a negative r, a NaN or infinite coordinate, more than
  /// kMaxRevolveEdges edges, or no area (by the even-odd rule).
  static std::string check(const std::vector<std::vector<ProfilePoint>>& loops);

  /// The profile of the loops; throws std::invalid_argument with check()'s
  /// message when they are not valid. Repeated consecutive points are
  /// dropped (no zero-length edges), as are loops left with fewer than 3
  /// distinct points (they bound no area). `area` and `volume` are
  /// integrated exactly slab by slab between vertex heights (3-point Gauss,
  /// exact for the linear widths and quadratic moments there) when no two
  /// edges cross; a self-crossing profile gets a close approximation.
  static RevolveProfile from_loops(const std::vector<std::vector<ProfilePoint>>& loops);

  /// The even-odd test at (r, z), decided for a point moved by an
  /// infinitesimal (σ_r·δ_r, σ_z·δ_z), δ_z ≪ δ_r, so that a point on an edge
  /// or at a vertex height still gets a definite answer: a half-open test in
  /// z (a horizontal edge is never crossed), and an edge exactly at r counts
  /// as to its right only when σ_r < 0. sigma_r, sigma_z: +1 or -1.
  bool contains(double r, double z, int sigma_r, int sigma_z) const;
};

/// Every span of the local ray o + t·d inside the solid with t in [t0, t1]
/// (SurfaceRef::kNone at an end cut by t0 or t1), as intersect_primitive
/// gives them. The rules:
///  - Breakpoints: every root of an edge's swept surface within a relative
///    slack of the edge, every annulus plane crossing within the slack of its
///    radii, and a cone tip's plane where the line passes near the tip. A
///    spare breakpoint only splits a piece that classifies the same.
///  - Pieces between distinct breakpoints over the line's whole range in the
///    local box are classified by contains() at their golden-section point;
///    runs of inside pieces are the spans, then cut to [t0, t1]. So neither
///    the crossings nor the classification depend on [t0, t1].
///  - Ties in the point test: a z that rounds onto a vertex height takes the
///    side of its rounding error; a ray lying in an annulus plane (d.z = 0)
///    or on a cylinder wall takes the side `nudge` (Primitive::nudge) points
///    to, as blocks and cylinder caps do.
///  - Several crossings at one t: the end names the lowest edge index.
///  - A span never ends at the box without a surface (only a ray grazing a
///    wall nearly parallel to it gets there, by rounding): that end names the
///    crossing nearest to it inside the span; a span with none is dropped.
void intersect_revolve(const RevolveProfile& profile, uint32_t id, const Vec3& o, const Vec3& d,
                       const Vec3& nudge, double t0, double t1, const SpanTolerance& tol, SpanList& out);

/// Outward normal (not normalised) in the local frame at local point p on
/// face (edge) `face`: the swept surface's gradient, oriented away from the
/// inside.
Vec3 revolve_normal(const RevolveProfile& profile, uint32_t face, const Vec3& p);

/// Local inside test: the profile's even-odd test at (sqrt(x² + y²), z) (a point on
/// the surface may go either way).
bool revolve_contains(const RevolveProfile& profile, const Vec3& p);

}  // namespace raycast
