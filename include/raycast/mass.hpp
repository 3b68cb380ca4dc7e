// raycast — volume and mass properties from parallel rays (Roth's third
// application; what BRL-CAD's gqa and rtweight do).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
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
  /// When set and it becomes true, the integration stops soon and throws
  /// raycast::Error("interrupted").
  const std::atomic<bool>* cancel = nullptr;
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
};

/// Integrates density-weighted moments over the solid with rays parallel
/// to z. Throws raycast::Error for a solid with no finite volume (a bare
/// half-space) or an open polyhedron.
MassProperties mass_properties(const Scene& scene, const MassOptions& options = {});

}  // namespace raycast
