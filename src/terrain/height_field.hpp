// The height map as the renderers see it: samples on a lattice, south row
// first, so lattice coordinates (x / cell_x, y / cell_y) index it directly.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "raycast/terrain.hpp"

namespace raycast::terrain {

/// Samples (i, k) at x = i · cell_x, y = k · cell_y, k = 0 the southern row
/// (the image's last row). `color`, when not empty, is RGBA8 sRGB in the same order.
struct HeightField {
  int nx = 0, ny = 0;
  double cell_x = 1, cell_y = 1;
  std::vector<float> h;
  std::vector<uint32_t> color;
  float min_h = 0, max_h = 0;

  float at(int i, int k) const { return h[static_cast<std::size_t>(k) * nx + i]; }
  void update_range() {
    const auto [lo, hi] = std::minmax_element(h.begin(), h.end());
    min_h = h.empty() ? 0 : *lo;
    max_h = h.empty() ? 0 : *hi;
  }
};

/// The sample index an outside rule gives an index on an axis of n samples.
inline int64_t wrap_index(int64_t i, int64_t n) {
  const int64_t r = i % n;
  return r < 0 ? r + n : r;
}
inline int64_t clamp_index(int64_t i, int64_t n) { return std::clamp<int64_t>(i, 0, n - 1); }

/// RGBA8 packing, R in the lowest byte (the bytes R, G, B, A in memory on
/// little-endian machines: SDL's RGBA32).
constexpr uint32_t pack_rgba(uint32_t r, uint32_t g, uint32_t b, uint32_t a = 255) {
  return r | (g << 8) | (b << 16) | (a << 24);
}

/// Builds the heights of a generated map (Impl of Terrain::generate).
HeightField generate_diamond_square(int size, uint64_t seed, double cell);

/// Loads a height map through GDAL (PNG, GeoTIFF, SRTM .hgt, ...); fills `info`.
HeightField load_height_file(const std::string& path, const TerrainLoadOptions& options, TerrainInfo& info);
/// Reads a colour map of the field's size into field.color.
void load_color_map(const std::string& path, HeightField& field, uint64_t max_samples);

/// Metres per degree of longitude and of latitude at a geodetic latitude on
/// the WGS 84 ellipsoid (the prime-vertical and meridional radii of curvature).
void metres_per_degree(double latitude_deg, double& per_lon, double& per_lat);

/// Fills the samples marked `invalid` from their valid neighbours, front by
/// front (each pass takes the mean of the 8-neighbours filled before it).
/// Returns how many were filled; false in `ok` when no sample is valid.
uint64_t fill_nodata(std::vector<float>& h, std::vector<uint8_t>& invalid, int nx, int ny, bool& ok);

}  // namespace raycast::terrain
