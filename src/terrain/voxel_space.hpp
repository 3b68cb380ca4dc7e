// NovaLogic's Voxel Space (Comanche, 1992), the column method: for every
// screen column one ray is marched over the map front to back; each sample
// projects its height to a screen row and the column is filled from a
// per-column y-buffer (the highest row drawn so far) up to that row, so
// every pixel is written once and nearer terrain hides farther terrain for
// free. The step grows with distance (level of detail), and heights and
// colours come from mip levels matched to the step, blended between
// neighbouring levels, so distant terrain neither shimmers nor pops.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "terrain/height_field.hpp"

namespace raycast::terrain {

class VoxelSpace {
 public:
  /// `colors`: the lit colour of every sample (RGBA8 sRGB, the field's order);
  /// `outside`: the rule the levels' padding follows (see Level).
  VoxelSpace(const HeightField& field, const std::vector<uint32_t>& colors, TerrainOutside outside);

  /// Draws one frame into `rgba` (width · height, row 0 at the top) and,
  /// when `depth` is not null, the distance along each pixel's ray.
  void render(const TerrainCamera& camera, const TerrainRenderOptions& options, double far, uint32_t* rgba,
              float* depth) const;

  int levels() const { return static_cast<int>(levels_.size()); }

  /// One mip level, heights and colours in separate arrays (the march reads
  /// the heights of every sample, the colours of the visible ones only).
  /// Each row carries one more texel and there is one more row, copies of
  /// the neighbour the outside rule names (the last column and row when
  /// clamped, the first when wrapped), so a bilinear cell's corners are
  /// always at index, index + 1, index + stride and index + stride + 1.
  struct Level {
    int w = 0, h = 0, stride = 0;
    std::vector<float> height;
    std::vector<uint32_t> color;
    size_t index(int i, int k) const { return static_cast<size_t>(k) * stride + i; }
  };

 private:
  template <TerrainOutside M, bool kDepth, bool kMip>
  void render_columns(const TerrainCamera& camera, const TerrainRenderOptions& options, double far,
                      uint32_t* rgba, float* depth, int c0, int c1) const;

  const HeightField& field_;
  std::vector<Level> levels_;
  std::vector<uint32_t> sky_;  // sRGB sky colours by elevation slope, kSkySteps per unit
};

}  // namespace raycast::terrain
