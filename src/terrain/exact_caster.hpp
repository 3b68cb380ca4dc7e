// Rays against the bilinear height field, exactly: a maximum mipmap (a
// min/max quadtree holding each block's highest sample) is walked from
// coarse to fine, skipping every block the ray passes above, and each cell
// the ray reaches is intersected with its bilinear patch in closed form
// (Tevs, Ihrke and Seidel, "Maximum mipmaps for fast, accurate, and scalable
// dynamic height field rendering", I3D 2008; the patch as a quadratic in t
// as in Dick, Krüger and Westermann, "GPU ray-casting for scalable terrain
// rendering", Eurographics 2009).
#pragma once

#include <cstdint>
#include <vector>

#include "terrain/height_field.hpp"

namespace raycast::terrain {

/// Lattice coordinates: x / cell_x, y / cell_y. Cell (i, k) is the patch
/// between samples i, i + 1 and k, k + 1. Level L > 0 block (I, K) covers the
/// cells [I·2^L, (I+1)·2^L) × [K·2^L, (K+1)·2^L) and holds their highest sample.
class MaxMipmap {
 public:
  /// Cells: nx − 1 by ny − 1 (void, clamp), or nx by ny with the wrapping
  /// cells (wrap).
  MaxMipmap(const HeightField& field, bool wrap);

  int top() const { return static_cast<int>(levels_.size()); }  // the level of one block
  int cells_x() const { return mx_; }
  int cells_y() const { return my_; }
  /// Highest sample of block (I, K) at level L (1 <= L <= top()), any I, K
  /// in the lattice, under the outside rule: −inf for void blocks.
  template <TerrainOutside M>
  float bound(int level, int64_t bi, int64_t bk) const;

 private:
  struct Level {
    int w = 0, h = 0;
    std::vector<float> max;
    float at(int64_t i, int64_t k) const { return max[static_cast<size_t>(k * w + i)]; }
  };
  template <TerrainOutside M>
  int axis_blocks(int level, int64_t b, int cells, int blocks, int64_t out[4]) const;

  int mx_ = 0, my_ = 0;
  std::vector<Level> levels_;  // levels_[L − 1]
};

/// A ray's hit in lattice terms, for shading.
struct CastHit {
  bool hit = false;
  double t = 0;
  double nx = 0, ny = 0, nz = 1;  // unit normal (world)
};

/// The exact caster over one field and outside rule.
class ExactCaster {
 public:
  ExactCaster(const HeightField& field, const MaxMipmap& mipmap, TerrainOutside outside);

  /// First hit of o + t·d with t in [0, t_max]; adds the blocks and cells
  /// visited to `*visits` when it is given.
  CastHit cast(const Vec3& o, const Vec3& d, double t_max, uint64_t* visits = nullptr) const;

  const HeightField& field() const { return field_; }
  TerrainOutside outside() const { return outside_; }

 private:
  template <TerrainOutside M>
  CastHit cast_impl(const Vec3& o, const Vec3& d, double t_max, uint64_t& visits) const;
  template <TerrainOutside M>
  bool cell_hit(int64_t ci, int64_t ck, double ox, double oy, double oz, double dx, double dy, double dz,
                double ta, double tb, CastHit& out) const;

  const HeightField& field_;
  const MaxMipmap& mipmap_;
  TerrainOutside outside_;
};

/// The reference: the ray marched in steps of `step` (units of t) and the
/// first sign change of z − h refined by bisection. For tests.
CastHit march_reference(const HeightField& field, TerrainOutside outside, const Vec3& o, const Vec3& d,
                        double t_max, double step);

/// The bilinear surface's height at lattice point (u, v); NaN outside a void map.
double surface_height(const HeightField& field, TerrainOutside outside, double u, double v);

}  // namespace raycast::terrain
