// raycast — volume and mass properties from parallel rays (Roth's third
// application; what BRL-CAD's gqa and rtweight do).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "raycast/scene.hpp"

namespace raycast {

/// A figure with an estimate of its absolute error.
struct Estimate {
  double value = 0;
  double error = 0;
};

struct MassOptions {
  /// Refine until every figure's estimated error is below tolerance × its
  /// scale (volume and mass: themselves; centroid: the model's size; inertia:
  /// mass × size²). Ignored when resolution > 0.
  double tolerance = 1e-6;
  /// > 0: a fixed N × N grid of cells, each integrated with a 15 × 15
  /// Gauss–Kronrod rule, instead of adaptive refinement.
  int resolution = 0;
  int threads = 0;  // 0: all cores
  /// Called with the finished fraction now and then, from one thread at a time.
  std::function<void(double)> progress;
  /// Budgets (0: none): past this many seconds or rays the refinement
  /// stops and the best estimate so far is returned, with its error.
  double max_seconds = 0;
  uint64_t max_rays = 0;
  /// When set and it becomes true, the integration stops soon and throws
  /// raycast::Error("interrupted").
  const std::atomic<bool>* cancel = nullptr;
  /// Planar faces (blocks, meshes) that no other surface cuts are
  /// integrated in closed form, the rays counting only the rest
  /// (src/analysis/planar_faces.hpp). false: every face by the rays (the
  /// tests compare the two).
  bool exact_planar_faces = true;
};

using Matrix3 = std::array<std::array<double, 3>, 3>;

struct RegionMass {
  std::string name;
  Estimate volume, mass;
};

/// Where solids of two regions overlap: that volume counts twice in their
/// regions' masses (as gqa reports it).
struct Overlap {
  std::string a, b;
  double volume = 0;
};

struct MassProperties {
  Estimate volume, mass;
  std::array<Estimate, 3> centroid;
  Matrix3 inertia_centroid{};  // Ixx = ∫ρ(y² + z²) dV, Ixy = −∫ρ xy dV, about the centre of mass
  Matrix3 inertia_origin{};    // the same about the origin
  std::array<double, 3> principal_moments{};
  std::array<Vec3, 3> principal_axes{};  // unit, one per moment
  std::vector<RegionMass> regions;
  std::vector<Overlap> overlaps;
  uint64_t rays = 0;
  double seconds = 0;
  /// Adaptive runs (resolution 0) only: whether every figure's error came
  /// within the tolerance asked; the largest error relative to its figure's
  /// scale (volume and mass: themselves; centroid: the model's size;
  /// inertia: mass × size²); and when not converged why: "ray_budget",
  /// "time_budget" or "precision_floor" (the rounding of coordinates this
  /// far from the origin, or an integrand no finer sampling resolves).
  bool adaptive = false;
  bool converged = false;
  double tolerance = 0;
  double tolerance_reached = 0;
  std::string reason;
};

/// Integrates density-weighted moments over the solid with rays parallel
/// to z. Throws raycast::Error for a solid with no finite volume (a bare
/// half-space) or an open polyhedron.
MassProperties mass_properties(const Scene& scene, const MassOptions& options = {});

/// One piece of a ray parallel to +z that lies inside the solid: z from
/// z_in to z_out (world coordinates, z_in <= z_out).
struct MassSegment {
  double z_in = 0, z_out = 0;
  double density = 1;
  /// -1: a piece of the whole solid (volume, mass, centroid and inertia
  /// count it; pieces must not overlap). r >= 0: a piece of region r's own
  /// solid (that region's volume and mass, and overlaps between regions).
  int region = -1;
  /// What bounds the piece (a surface id, e.g. primitive << 32 | face).
  /// Where the ids of the whole solid's pieces change between two rays, an
  /// edge of its footprint lies between them: the integrand jumps or kinks
  /// there, and the quadrature places a breakpoint.
  uint64_t in_id = 0, out_id = 0;
  /// -1: the piece counts negatively. With MassSource::exact, a source
  /// gives the pieces [z_ref, z] under the crossings it leaves to the rays,
  /// +1 under an exit and −1 under an entry (the divergence theorem along
  /// the ray), and they may overlap.
  int sign = 1;
};

/// A solid given by the rays parallel to +z through it, for the same
/// adaptive quadrature as mass_properties(Scene) (which is built on it).
struct MassSource {
  /// The integration box: the solid lies inside it.
  Vec3 lo, hi;
  /// Appends to `out` (empty on entry) the pieces of the ray parallel to +z
  /// through (x, y), each region's in order along z, and returns how many
  /// rays that cost (for the count).
  /// With `solid_only` set only the whole solid's pieces (region -1) are
  /// needed: the call only looks for edges. Called from several threads at
  /// once; it must not throw except raycast::Error.
  std::function<int(double x, double y, bool solid_only, std::vector<MassSegment>& out)> segments;
  /// Names of the regions 0 .. n-1 that MassSegment::region refers to
  /// (empty: no figures per region).
  std::vector<std::string> regions;
  /// The region pairs whose solids may overlap: their overlap volumes are
  /// reported.
  std::vector<std::pair<int, int>> overlap_pairs;
  /// The narrowest part's extent along x and y (0: unknown): the first
  /// samples are no farther apart than half of it, so nothing falls between.
  double feature_x = 0, feature_y = 0;
  /// Points where the footprint seen along z may have corners (the vertices
  /// of blocks and meshes): sampled exactly, since the rays along z do not
  /// see a corner as a change. Optional.
  std::vector<Vec3> corners;
  /// Part of the integral known in closed form (a scene's planar faces:
  /// src/analysis/planar_faces.hpp), added to what the rays give:
  /// ∫ {1, ρ, ρx, ρy, ρz, ρx², ρy², ρz², ρxy, ρxz, ρyz} dV with x, y, z
  /// relative to `exact_about`, then each region's volume and mass, and
  /// the error of each. Not with overlap_pairs.
  bool has_exact = false;
  Vec3 exact_about{};
  std::vector<double> exact, exact_error;
};

/// The adaptive quadrature of mass_properties(Scene) over a caller's
/// solid. Throws raycast::Error for an empty or non-finite box.
MassProperties mass_properties(const MassSource& source, const MassOptions& options = {});

}  // namespace raycast
