// The light buffer (Haines & Greenberg 1986, "The Light Buffer: A Shadow-
// Testing Accelerator", IEEE CG&A 6(9)): a direction cube around a point
// light whose cells list the items that a shadow ray toward the light can
// meet when it arrives from that cell's directions, nearest the light first.
// A shadow ray then tests a handful of items instead of walking a hierarchy.
// The same cube around a pinhole camera's eye serves its camera rays, which
// leave the point (the item buffer of Weghorst, Hooper & Greenberg 1984,
// "Improved Computational Methods for Ray Tracing", ACM TOG 3(1), kept as
// lists of candidates instead of one item per pixel).
//
// The lists are conservative: an item is in a cell when its world box,
// widened by the buffer's slack, projects onto the cell. A ray is answered
// only when its line passes within the slack of the light and it stops
// short of the light (a renderer's shadow ray from a lifted surface point),
// so every point of it lies in the cone of its own cell; any other ray is
// refused and takes the hierarchy. Testing the candidates with the same
// tests as the hierarchy then gives the same answer, to the bit.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "math/box.hpp"

namespace raycast {

class LightBuffer {
 public:
  /// A candidate: an item (an index into the boxes it was built from) and
  /// no more than the distance from the light to its widened box.
  struct Entry {
    float near;
    uint32_t item;
  };
  /// What a ray has to test: the items around the point (whose box
  /// reaches within the slack of it), then its cell's entries while their
  /// `near` is within reach(t1) of the point for a search up to t1 (the
  /// entries are sorted by `near`; the rest lie beyond the ray).
  struct Cell {
    std::span<const uint32_t> around;
    std::span<const Entry> entries;
    double reach_fixed = 0;  // toward the point: how far the ray's points are from it, whatever t1
    double reach_per_t = 0;  // from the point: t1 times this plus reach_fixed
    double reach(double t1) const { return reach_per_t > 0 ? t1 * reach_per_t + reach_fixed : reach_fixed; }
  };

  /// Whether the rays the buffer answers arrive at its point (shadow rays
  /// toward a light) or leave it (a pinhole camera's rays from its eye).
  enum class Rays { kToward, kFrom };

  /// Fewer items than this are cheaper to search in the hierarchy.
  static constexpr size_t kMinItems = 64;

  /// An item that is a sphere (radius >= 0), whose cone of directions is
  /// tighter than its box's footprint; radius < 0 for the others.
  struct Sphere {
    Vec3 center;
    double radius = -1;
  };

  LightBuffer() = default;
  /// The buffer of the light at `light` over the items' world boxes (every
  /// one bounded); `slack` is how far from the light a ray's line may pass
  /// and still be answered (a renderer's offset of shadow-ray origins).
  /// The cells' size follows the items' typical size as seen from the
  /// light, within fixed limits on cells and entries. `spheres` is empty,
  /// or says for each item whether it is a sphere (inside its box).
  LightBuffer(std::span<const Box> boxes, std::span<const Sphere> spheres, const Vec3& light, double slack,
              Rays rays = Rays::kToward);

  /// The candidates for the ray origin + t·dir, t in [t0, t1]; false when
  /// the buffer cannot answer for it. kToward: the ray heads for the point,
  /// its line passing within the slack of it, and stops short of it.
  /// kFrom: the ray starts within the slack of the point, t0 >= 0. And
  /// its numbers are finite.
  bool lookup(const Vec3& origin, const Vec3& dir, double t0, double t1, Cell& out) const;

  int cells_per_side() const { return n_; }
  size_t entry_count() const { return entries_.size(); }

 private:
  // One face of the cube: directions w with s·w[axis] >= the other two
  // components' magnitudes, at u = w[b] / |w[axis]|, v = w[c] / |w[axis]|
  // (b < c, the other axes). Only the rectangle of cells that some item
  // covers is stored.
  struct Face {
    int i0 = 0, j0 = 0, w = 0, h = 0;  // the stored cells: [i0, i0 + w) × [j0, j0 + h)
    uint32_t first = 0;                // index of its first cell in cell_start_
  };
  Vec3 light_;
  double slack_ = 0;
  Rays rays_ = Rays::kToward;
  int n_ = 0;
  std::array<Face, 6> faces_{};
  std::vector<uint32_t> cell_start_;  // per stored cell, then one past the last: ranges of entries_
  std::vector<Entry> entries_;
  std::vector<uint32_t> around_;
};

}  // namespace raycast
