// The built-in terrain: diamond-square midpoint displacement (Fournier,
// Fussell and Carpenter, "Computer rendering of stochastic models", CACM
// 1982; the square/diamond order of Miller, SIGGRAPH 1986) on a periodic
// grid, so every example runs without data and a generated map tiles.
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "terrain/height_field.hpp"

namespace raycast::terrain {

namespace {

// SplitMix64 (Steele, Lea and Flood, OOPSLA 2014): a good 64-bit mix.
uint64_t mix64(uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// Displacements are keyed by the point's position on a fixed 2^24 grid over
// the map's extent, not by its index, so maps of the same seed at different
// sizes share every point they have in common.
constexpr int kKeyBits = 24;

double displacement(uint64_t seed, uint64_t kx, uint64_t ky) {
  const uint64_t r = mix64(mix64(seed) ^ (kx << kKeyBits) ^ ky);
  return static_cast<double>(r >> 11) * 0x1.0p-53 * 2 - 1;  // uniform in [-1, 1)
}

constexpr double kRoughness = 0.52;   // amplitude ratio between levels (fractal dimension ≈ 2.06)
constexpr double kReliefShare = 0.2;  // highest minus lowest, as a share of the extent
constexpr double kWater = 0.14;       // lakes: below this share of the relief the ground is flat
constexpr int kRangeGrid = 64;        // min/max taken on this coarse grid (the same at any size)

}  // namespace

HeightField generate_diamond_square(int size, uint64_t seed, double cell) {
  if (size < 2 || size > 16384) throw std::invalid_argument("generate: size must be 2 to 16384");
  int64_t n = 2;
  int log_n = 1;
  while (n < size) n *= 2, ++log_n;
  std::vector<double> v(static_cast<size_t>(n * n), 0.0);
  auto at = [&](int64_t x, int64_t y) -> double& { return v[static_cast<size_t>((y & (n - 1)) * n + (x & (n - 1)))]; };
  const int shift = kKeyBits - log_n;
  double amp = 1;
  for (int64_t s = n; s >= 2; s /= 2, amp *= kRoughness) {
    const int64_t half = s / 2;
    // Diamond step: the centre of every square.
    tbb::parallel_for(int64_t{0}, n / s, [&](int64_t row) {
      const int64_t y = row * s;
      for (int64_t x = 0; x < n; x += s) {
        const double mean = (at(x, y) + at(x + s, y) + at(x, y + s) + at(x + s, y + s)) * 0.25;
        at(x + half, y + half) =
            mean + amp * displacement(seed, static_cast<uint64_t>(x + half) << shift,
                                      static_cast<uint64_t>(y + half) << shift);
      }
    });
    // Square step: the middle of every edge, from its four diamond neighbours.
    tbb::parallel_for(int64_t{0}, n / half, [&](int64_t row) {
      const int64_t y = row * half;
      for (int64_t x = (row % 2 == 0) ? half : 0; x < n; x += s) {
        const double mean = (at(x - half, y) + at(x + half, y) + at(x, y - half) + at(x, y + half)) * 0.25;
        at(x, y) = mean + amp * displacement(seed, static_cast<uint64_t>(x) << shift,
                                             static_cast<uint64_t>(y) << shift);
      }
    });
  }
  // The range from a coarse grid every size has, so heights do not depend on the size.
  const int64_t stride = std::max<int64_t>(1, n / kRangeGrid);
  double lo = INFINITY, hi = -INFINITY;
  for (int64_t y = 0; y < n; y += stride)
    for (int64_t x = 0; x < n; x += stride) lo = std::min(lo, at(x, y)), hi = std::max(hi, at(x, y));
  if (!(hi > lo)) hi = lo + 1;
  const double relief = kReliefShare * static_cast<double>(n) * cell;

  HeightField f;
  f.nx = f.ny = size;
  f.cell_x = f.cell_y = cell;
  f.h.resize(static_cast<size_t>(size) * size);
  tbb::parallel_for(0, size, [&](int k) {
    for (int i = 0; i < size; ++i) {
      const double t = (at(i, k) - lo) / (hi - lo);
      // Valleys wider than ridges; the lowest ground flattened into lakes.
      const double shaped = t > 0 ? std::pow(t, 1.6) : 0.0;
      f.h[static_cast<size_t>(k) * size + i] = static_cast<float>(relief * std::max(shaped, kWater));
    }
  });
  f.update_range();
  return f;
}

}  // namespace raycast::terrain
