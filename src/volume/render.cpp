// The volume ray caster: front-to-back compositing (Levoy 1988; the
// emission–absorption model, Max 1995), shading on the gradient, maximum /
// minimum / average intensity projection and a shaded isosurface.
//
// Rays are marched in voxel index space: the voxel-to-world map is affine,
// so a world ray is a straight line there too, and t stays in world mm.
// Samples sit at t = (m + jitter) · step from the eye for whole m, so where a
// sample falls does not depend on the box, the skipping or the thread that
// cast it: the picture is the same for any thread count, with or without
// empty-space skipping, and for a volume and its resampled (flipped,
// permuted) twin.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <numbers>

#include "volume/volume_io.hpp"

namespace raycast::volume {

namespace {

constexpr int kCellShift = 2;     // macro-cell edge 2^kCellShift voxels (RAYCAST_VOLUME_CELL=8 for 8³ cells)
constexpr int kBrick = 8;         // brick edge of the voxel layout, voxels
constexpr int kTable = 4096;      // transfer-function table entries
constexpr int kTile = 16;         // pixels per tile edge
constexpr double kInf = std::numeric_limits<double>::infinity();

// ceil for |x| < 2^62 without a libm call (x86-64 without SSE4.1 has no rounding instruction).
inline double fast_ceil(double x) {
  const double f = static_cast<double>(static_cast<int64_t>(x));
  return f < x ? f + 1 : f;
}

struct Entry {
  float r, g, b, a;  // colour × alpha (premultiplied), alpha for one step
};

}  // namespace

struct Renderer::Impl {
  const Volume& vol;
  int cx = 0, cy = 0, cz = 0;     // macro cells per axis
  std::vector<float> cmin, cmax;  // per cell, over the voxels its samples can read
  double inv[3][4] = {};          // world → index
  float vmin = 0, vmax = 0;
  // The last picture's transfer-function table and empty cells, and what they were made for.
  std::mutex cache_mutex;
  std::shared_ptr<const void> cache;
  std::vector<double> cache_key;

  int shift = kCellShift, cell = 1 << kCellShift;  // the macro cells' edge: 2^shift voxels

  explicit Impl(const Volume& v) : vol(v) {
    // For benchmarks: another cell size (2, 4, 8, 16 voxels).
    if (const char* e = std::getenv("RAYCAST_VOLUME_CELL"); e != nullptr) {
      const std::string c = e;
      if (c == "2" || c == "4" || c == "8" || c == "16") {
        cell = std::stoi(c);
        shift = std::countr_zero(static_cast<unsigned>(cell));
      }
    }
    const int edge = cell;
    cx = std::max(1, (v.nx - 1 + edge - 1) / edge);
    cy = std::max(1, (v.ny - 1 + edge - 1) / edge);
    cz = std::max(1, (v.nz - 1 + edge - 1) / edge);
    const size_t cells = static_cast<size_t>(cx) * static_cast<size_t>(cy) * static_cast<size_t>(cz);
    cmin.assign(cells, std::numeric_limits<float>::infinity());
    cmax.assign(cells, -std::numeric_limits<float>::infinity());
    // Cell c covers samples with floor(index) in [8c, 8c + 7]: voxels 8c to 8c + 8 (for 8-voxel cells).
    tbb::parallel_for(0, cz, [&](int c3) {
      for (int c2 = 0; c2 < cy; ++c2)
        for (int c1 = 0; c1 < cx; ++c1) {
          float lo = std::numeric_limits<float>::infinity(), hi = -lo;
          for (int k = c3 * edge; k <= std::min(v.nz - 1, c3 * edge + edge); ++k)
            for (int j = c2 * edge; j <= std::min(v.ny - 1, c2 * edge + edge); ++j)
              for (int i = c1 * edge; i <= std::min(v.nx - 1, c1 * edge + edge); ++i) {
                const float x = v.at(i, j, k);
                lo = std::min(lo, x);
                hi = std::max(hi, x);
              }
          const size_t at = (static_cast<size_t>(c3) * cy + static_cast<size_t>(c2)) * cx + static_cast<size_t>(c1);
          cmin[at] = lo;
          cmax[at] = hi;
        }
    });
    const auto [lo, hi] = v.range();
    vmin = lo;
    vmax = hi;
    imax = std::max(v.nx - 2, 0), jmax = std::max(v.ny - 2, 0), kmax = std::max(v.nz - 2, 0);
    sy = static_cast<size_t>(v.nx), sz = sy * static_cast<size_t>(v.ny);
    ox = v.nx > 1 ? 1 : 0, oy = v.ny > 1 ? sy : 0, oz = v.nz > 1 ? sz : 0;
    bool whole = static_cast<double>(hi) - lo <= 65535 && std::abs(lo) < 1e7f;
    for (size_t i = 0; whole && i < v.data.size(); ++i) whole = v.data[i] == std::floor(v.data[i]);
    // Bricks of kBrick³ voxels (padded to whole bricks), where the padding costs at most half again.
    const uint64_t bx = (static_cast<uint64_t>(v.nx) + kBrick - 1) / kBrick,
                   by = (static_cast<uint64_t>(v.ny) + kBrick - 1) / kBrick,
                   bz = (static_cast<uint64_t>(v.nz) + kBrick - 1) / kBrick;
    const uint64_t padded = bx * by * bz * kBrick * kBrick * kBrick;
    if (whole && padded < (uint64_t{1} << 32) && padded <= v.voxel_count() * 3 / 2 + 4096) {
      q_base = lo;
      // Voxel (i, j, k) at bx_[i] + by_[j] + bz_[k]: the brick's start plus the place inside it.
      auto table = [](int n, uint64_t brick_stride, uint64_t inner) {
        std::vector<uint32_t> t(static_cast<size_t>(n) + 1);
        for (int i = 0; i < n; ++i)
          t[static_cast<size_t>(i)] = static_cast<uint32_t>(static_cast<uint64_t>(i / kBrick) * brick_stride +
                                                            static_cast<uint64_t>(i % kBrick) * inner);
        t[static_cast<size_t>(n)] = t[static_cast<size_t>(n) - 1];  // the "next" voxel of a one-voxel axis
        return t;
      };
      constexpr uint64_t kB3 = uint64_t{kBrick} * kBrick * kBrick;
      tx = table(v.nx, kB3, 1);
      ty = table(v.ny, kB3 * bx, kBrick);
      tz = table(v.nz, kB3 * bx * by, uint64_t{kBrick} * kBrick);
      if (std::getenv("RAYCAST_VOLUME_LINEAR") != nullptr) {
        // For benchmarks: the same 16-bit voxels in the file's order (i fastest).
        const uint64_t nx = static_cast<uint64_t>(v.nx), nxy = nx * static_cast<uint64_t>(v.ny);
        tx = table(v.nx, kBrick, 1);
        ty = table(v.ny, nx * kBrick, nx);
        tz = table(v.nz, nxy * kBrick, nxy);
      }
      q.assign(padded, 0);
      const float base = lo;  // (a structured binding: not to be captured before C++20 in clang 14)
      tbb::parallel_for(0, v.nz, [&](int k) {
        for (int j = 0; j < v.ny; ++j)
          for (int i = 0; i < v.nx; ++i)
            q[tx[static_cast<size_t>(i)] + ty[static_cast<size_t>(j)] + tz[static_cast<size_t>(k)]] =
                static_cast<uint16_t>(v.at(i, j, k) - base);
      });
    }
    const Affine m = inverse_affine(v);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) inv[r][c] = m[r][c];
  }

  Vec3 to_index(const Vec3& p) const {
    return {inv[0][0] * p.x + inv[0][1] * p.y + inv[0][2] * p.z + inv[0][3],
            inv[1][0] * p.x + inv[1][1] * p.y + inv[1][2] * p.z + inv[1][3],
            inv[2][0] * p.x + inv[2][1] * p.y + inv[2][2] * p.z + inv[2][3]};
  }
  Vec3 dir_to_index(const Vec3& d) const {
    return {inv[0][0] * d.x + inv[0][1] * d.y + inv[0][2] * d.z, inv[1][0] * d.x + inv[1][1] * d.y + inv[1][2] * d.z,
            inv[2][0] * d.x + inv[2][1] * d.y + inv[2][2] * d.z};
  }
  // An index-space gradient to a world-space one: g_world = A^-T g_index.
  Vec3 gradient_to_world(const Vec3& g) const {
    return {inv[0][0] * g.x + inv[1][0] * g.y + inv[2][0] * g.z, inv[0][1] * g.x + inv[1][1] * g.y + inv[2][1] * g.z,
            inv[0][2] * g.x + inv[1][2] * g.y + inv[2][2] * g.z};
  }

  // The voxels as 16-bit offsets from the minimum where every value is a
  // whole number within 65535 of it (CT and most MR data): half the memory
  // of floats, so twice the voxels in the caches. The values are the same.
  // They are stored in bricks of 8³ voxels (1 KiB, 16 cache lines), so that
  // a ray's trilinear neighbourhoods, and those of the rays next to it in a
  // tile, share cache lines along every axis, not only along i: the
  // brick's start and the place inside it are separable, tx[i] + ty[j] + tz[k].
  std::vector<uint16_t> q;
  std::vector<uint32_t> tx, ty, tz;
  float q_base = 0;

  // The per-sample path: sizes and strides worked out once. Samples lie in
  // the box of voxel centres (to rounding), so integer clamps of the cell
  // suffice; they also keep any point's reads inside the array.
  int imax = 0, jmax = 0, kmax = 0;  // the last cell's first voxel per axis
  size_t sy = 0, sz = 0, ox = 0, oy = 0, oz = 0;

  template <typename T>
  float sample_in(const T* data, const Vec3& p) const {
    const int i = std::clamp(static_cast<int>(p.x), 0, imax);
    const int j = std::clamp(static_cast<int>(p.y), 0, jmax);
    const int k = std::clamp(static_cast<int>(p.z), 0, kmax);
    const float fx = static_cast<float>(p.x - i), fy = static_cast<float>(p.y - j), fz = static_cast<float>(p.z - k);
    const T* d = data + static_cast<size_t>(i) + static_cast<size_t>(j) * sy + static_cast<size_t>(k) * sz;
    const float d000 = static_cast<float>(d[0]), d100 = static_cast<float>(d[ox]);
    const float d010 = static_cast<float>(d[oy]), d110 = static_cast<float>(d[oy + ox]);
    const float d001 = static_cast<float>(d[oz]), d101 = static_cast<float>(d[oz + ox]);
    const float d011 = static_cast<float>(d[oz + oy]), d111 = static_cast<float>(d[oz + oy + ox]);
    const float c00 = d000 + fx * (d100 - d000);
    const float c10 = d010 + fx * (d110 - d010);
    const float c01 = d001 + fx * (d101 - d001);
    const float c11 = d011 + fx * (d111 - d011);
    const float c0 = c00 + fy * (c10 - c00);
    const float c1 = c01 + fy * (c11 - c01);
    return c0 + fz * (c1 - c0);
  }

  // The same from the bricks: the eight neighbours through the axis tables.
  [[gnu::always_inline]] float sample_bricked(const Vec3& p) const {
    const size_t i = static_cast<size_t>(std::clamp(static_cast<int>(p.x), 0, imax));
    const size_t j = static_cast<size_t>(std::clamp(static_cast<int>(p.y), 0, jmax));
    const size_t k = static_cast<size_t>(std::clamp(static_cast<int>(p.z), 0, kmax));
    const float fx = static_cast<float>(p.x - static_cast<double>(i));
    const float fy = static_cast<float>(p.y - static_cast<double>(j));
    const float fz = static_cast<float>(p.z - static_cast<double>(k));
    const uint32_t x0 = tx[i], x1 = tx[i + 1], y0 = ty[j], y1 = ty[j + 1], z0 = tz[k], z1 = tz[k + 1];
    const uint16_t* d = q.data();
    const float d000 = d[x0 + y0 + z0], d100 = d[x1 + y0 + z0];
    const float d010 = d[x0 + y1 + z0], d110 = d[x1 + y1 + z0];
    const float d001 = d[x0 + y0 + z1], d101 = d[x1 + y0 + z1];
    const float d011 = d[x0 + y1 + z1], d111 = d[x1 + y1 + z1];
    const float c00 = d000 + fx * (d100 - d000);
    const float c10 = d010 + fx * (d110 - d010);
    const float c01 = d001 + fx * (d101 - d001);
    const float c11 = d011 + fx * (d111 - d011);
    const float c0 = c00 + fy * (c10 - c00);
    const float c1 = c01 + fy * (c11 - c01);
    return q_base + (c0 + fz * (c1 - c0));
  }

  [[gnu::always_inline]] float sample(const Vec3& p) const {
    if (!q.empty()) return sample_bricked(p);
    return sample_in(vol.data.data(), p);
  }

  // The gradient of the interpolated field by central differences (half a voxel each way), in world units.
  Vec3 gradient(const Vec3& p) const {
    // The points stay in the box of voxel centres (one-sided at its faces).
    const double h = 0.5;
    const double hi[3] = {vol.nx - 1.0, vol.ny - 1.0, vol.nz - 1.0};
    Vec3 g;
    for (int a = 0; a < 3; ++a) {
      Vec3 lo_p = p, hi_p = p;
      lo_p[a] = std::clamp(p[a] - h, 0.0, hi[a]);
      hi_p[a] = std::clamp(p[a] + h, 0.0, hi[a]);
      const double span = hi_p[a] - lo_p[a];
      g[a] = span > 0 ? (sample(hi_p) - sample(lo_p)) / span : 0.0;
    }
    return gradient_to_world(g);
  }

  size_t cell_of(const Vec3& p, int& c1, int& c2, int& c3) const {
    // p is inside the box of voxel centres (to rounding): truncation is floor there.
    c1 = std::clamp(static_cast<int>(p.x) >> shift, 0, cx - 1);
    c2 = std::clamp(static_cast<int>(p.y) >> shift, 0, cy - 1);
    c3 = std::clamp(static_cast<int>(p.z) >> shift, 0, cz - 1);
    return (static_cast<size_t>(c3) * cy + static_cast<size_t>(c2)) * cx + static_cast<size_t>(c1);
  }
};

Renderer::Renderer(const Volume& volume) : impl_(std::make_unique<Impl>(volume)) {}
Renderer::~Renderer() = default;

namespace {

// A reproducible number in [0, 1) for a pixel (a 32-bit integer hash: Wang's).
double pixel_jitter(int x, int y) {
  uint32_t h = static_cast<uint32_t>(x) * 73856093u ^ static_cast<uint32_t>(y) * 19349663u;
  h = (h ^ 61u) ^ (h >> 16);
  h *= 9u;
  h ^= h >> 4;
  h *= 0x27d4eb2du;
  h ^= h >> 15;
  return (h >> 8) * (1.0 / 16777216.0);
}

struct Table {
  std::vector<Entry> entries;
  std::vector<int> opaque_prefix;  // opaque_prefix[e] = entries before e with alpha > 0
  double lo = 0, scale = 0;         // entry = round((value − lo) · scale)
  int index(float v) const {
    const double e = (v - lo) * scale + 0.5;
    return !(e > 0) ? 0 : e >= kTable - 1 ? kTable - 1 : static_cast<int>(e);  // NaN → 0
  }
  bool any_opaque(float vlo, float vhi) const {
    const int a = index(vlo), b = index(vhi);
    return opaque_prefix[static_cast<size_t>(b) + 1] - opaque_prefix[static_cast<size_t>(a)] > 0;
  }
};

Table build_table(const TransferFunction& tf, double step, float vmin, float vmax) {
  Table t;
  std::vector<TransferFunction::Point> pts = tf.points;
  if (tf.relative)
    for (auto& p : pts) p.value = vmin + p.value * (static_cast<double>(vmax) - vmin);
  double lo = pts.front().value, hi = pts.back().value;
  if (!(hi > lo)) hi = lo + 1;
  t.lo = lo;
  t.scale = (kTable - 1) / (hi - lo);
  t.entries.resize(kTable);
  t.opaque_prefix.assign(kTable + 1, 0);
  size_t seg = 0;
  for (int e = 0; e < kTable; ++e) {
    const double v = lo + e / t.scale;
    while (seg + 1 < pts.size() && pts[seg + 1].value < v) ++seg;
    double r, g, b, op;
    if (pts.size() == 1 || v <= pts.front().value) {
      r = pts.front().r, g = pts.front().g, b = pts.front().b, op = pts.front().opacity;
    } else if (seg + 1 >= pts.size()) {
      r = pts.back().r, g = pts.back().g, b = pts.back().b, op = pts.back().opacity;
    } else {
      const auto& p = pts[seg];
      const auto& q = pts[seg + 1];
      const double f = std::clamp((v - p.value) / (q.value - p.value), 0.0, 1.0);
      r = p.r + f * (q.r - p.r), g = p.g + f * (q.g - p.g), b = p.b + f * (q.b - p.b);
      op = p.opacity + f * (q.opacity - p.opacity);
    }
    // Opacity per mm → extinction σ = −ln(1 − α₁); one step of Δ mm lets
    // exp(−σΔ) = (1 − α₁)^Δ through (Beer–Lambert), whatever Δ is.
    const double a = op <= 0 ? 0.0 : 1 - std::pow(1 - std::min(op, 0.999999), step);
    t.entries[static_cast<size_t>(e)] = {static_cast<float>(r * a), static_cast<float>(g * a),
                                         static_cast<float>(b * a), static_cast<float>(a)};
    t.opaque_prefix[static_cast<size_t>(e) + 1] = t.opaque_prefix[static_cast<size_t>(e)] + (a > 0 ? 1 : 0);
  }
  return t;
}

// 1/d per axis (+inf where d is 0), so that boxes are clipped by products.
Vec3 reciprocal(const Vec3& d) {
  return {d.x != 0 ? 1 / d.x : kInf, d.y != 0 ? 1 / d.y : kInf, d.z != 0 ? 1 / d.z : kInf};
}

// Where the ray o + t d (index space; inv_d = reciprocal(d)) is inside [lo, hi] per axis: [t0, t1].
bool clip_box(const Vec3& o, const Vec3& inv_d, const Vec3& lo, const Vec3& hi, double& t0, double& t1) {
  t0 = -kInf;
  t1 = kInf;
  for (int a = 0; a < 3; ++a) {
    if (inv_d[a] == kInf) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    double ta = (lo[a] - o[a]) * inv_d[a], tb = (hi[a] - o[a]) * inv_d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1;
}

struct Shade {
  double ambient = 0.25, diffuse = 0.65, specular = 0.3, shininess = 30;
};

// Phong with a headlight: the light comes from the eye, two-sided.
double phong(const Vec3& n, const Vec3& view_dir, const Shade& s, double& spec) {
  const double c = std::abs(dot(n, view_dir));
  spec = s.specular * std::pow(c, s.shininess);
  return s.ambient + s.diffuse * c;
}

struct Span {
  double t0, t1;
  Vec3 normal;  // the clip surface's normal at t0 (zero when t0 is not on a clip surface)
};

struct PixelOut {
  float r = 0, g = 0, b = 0, value = std::numeric_limits<float>::quiet_NaN();
  float depth = std::numeric_limits<float>::infinity();
  float alpha = 0;
};

struct CachedSkip {
  Table table;
  std::vector<uint8_t> cell_dist;
  Vec3 tight_lo, tight_hi;
  bool nothing;
};

struct Caster {
  const Renderer::Impl& im;
  const RenderOptions& opt;
  Table table;
  // Composite, shaded, iso: 0 for a cell that may show something (opacity
  // somewhere in its value range; iso: its maximum reaches the iso-value),
  // else the chessboard distance in cells to the nearest such cell (capped):
  // every cell closer than that is empty too, so a ray leaps over them all.
  std::vector<uint8_t> cell_dist;
  Vec3 tight_lo, tight_hi;  // index box of the cells that may show something
  bool nothing = false;     // no such cell at all
  double step = 1;
  Shade shade;

  // March one ray (world origin and unit direction) over the spans [t0, t1]
  // (already inside the volume box); `jitter` in [0, 1).
  // `column` (axis views): the first voxel of the ray's voxel column and the
  // stride between its voxels; sample m is then exactly voxel m.
  PixelOut cast(const Vec3& dir, const Vec3& o, const Vec3& d, const Vec3& inv_d, const Span* spans, int nspans,
                double jitter, uint64_t& samples, const float* column = nullptr, size_t stride = 0) const {
    switch (opt.mode) {
      case Mode::kComposite:
        return cast_mode<Mode::kComposite>(dir, o, d, inv_d, spans, nspans, jitter, samples, column, stride);
      case Mode::kShaded:
        return cast_mode<Mode::kShaded>(dir, o, d, inv_d, spans, nspans, jitter, samples, column, stride);
      case Mode::kMip:
        return cast_mode<Mode::kMip>(dir, o, d, inv_d, spans, nspans, jitter, samples, column, stride);
      case Mode::kMinip:
        return cast_mode<Mode::kMinip>(dir, o, d, inv_d, spans, nspans, jitter, samples, column, stride);
      case Mode::kAverage:
        return cast_mode<Mode::kAverage>(dir, o, d, inv_d, spans, nspans, jitter, samples, column, stride);
      case Mode::kIso:
        break;
    }
    return cast_mode<Mode::kIso>(dir, o, d, inv_d, spans, nspans, jitter, samples, column, stride);
  }

  // One mode's march, the mode fixed at compile time (no switch per sample).
  template <Mode M>
  PixelOut cast_mode(const Vec3& dir, const Vec3& o, const Vec3& d, const Vec3& inv_d, const Span* spans, int nspans,
                     double jitter, uint64_t& samples, const float* column, size_t stride) const {
    PixelOut out;
    double C[3] = {0, 0, 0}, A = 0;
    double best = M == Mode::kMip ? -kInf : kInf;
    double sum = 0;
    int count = 0;
    bool hit = false;
    const bool skip = opt.skip_empty;
    const double term = opt.early_termination ? opt.termination_opacity : 2.0;
    const bool leap = skip && !cell_dist.empty();
    const double inv_step = 1 / step;
    // For the leaps: the exit from a box is min over axes of (far face − o) / d.
    const int pos[3] = {d.x >= 0 ? 1 : 0, d.y >= 0 ? 1 : 0, d.z >= 0 ? 1 : 0};
    double b0 = -kInf, b1 = kInf;
    if (leap && (nothing || !clip_box(o, inv_d, tight_lo, tight_hi, b0, b1))) nspans = 0;
    for (int s = 0; s < nspans && !hit; ++s) {
      // Samples outside the box of cells that may show something can be left out.
      const double t0 = std::max(spans[s].t0, b0), t1 = std::min(spans[s].t1, b1);
      if (t0 > t1) continue;
      double m = fast_ceil(t0 * inv_step - jitter);
      bool first = t0 == spans[s].t0;  // the span's own start (not moved in)
      double prev_t = t0;
      double full_until = -kInf;  // the ray is in a cell known to be full until here
      while (true) {
        const double t = (m + jitter) * step;
        if (t > t1) break;
        const Vec3 p = o + d * t;
        if (skip && !(leap && t < full_until)) {
          int c1, c2, c3;
          const size_t cell = im.cell_of(p, c1, c2, c3);
          bool empty = false;
          int reach = 1;  // cells of the leap: the cell, or the cube of 2·reach − 1 cells around it
          switch (M) {
            case Mode::kComposite:
            case Mode::kShaded:
            case Mode::kIso:
              reach = cell_dist[cell];
              empty = reach != 0;
              break;
            case Mode::kMip:
              empty = im.cmax[cell] <= best;
              break;
            case Mode::kMinip:
              empty = im.cmin[cell] >= best;
              break;
            case Mode::kAverage:
              break;
          }
          if (leap && !empty) {
            // Where the ray leaves this full cell: no look-ups before that.
            const int cc[3] = {c1, c2, c3};
            full_until = kInf;
            for (int a = 0; a < 3; ++a) {
              if (inv_d[a] == kInf) continue;
              const double face = (cc[a] + pos[a]) * double(im.cell);
              full_until = std::min(full_until, (face - o[a]) * inv_d[a]);
            }
          }
          if (empty && !(first && M == Mode::kIso)) {
            // To the first sample past the cell: the exit through the cell's box.
            const int cc[3] = {c1, c2, c3};
            double e1 = kInf;
            for (int a = 0; a < 3; ++a) {
              if (inv_d[a] == kInf) continue;
              const double face = (pos[a] != 0 ? cc[a] + reach : cc[a] - reach + 1) * double(im.cell);
              e1 = std::min(e1, (face - o[a]) * inv_d[a]);
            }
            if (!(e1 < t1)) break;  // past the span's end (and no huge value to round)
            // (A hair early: a sample on the boundary belongs to the next cell,
            // and an extra sample in an empty cell changes nothing.)
            const double next = fast_ceil(e1 * inv_step - jitter - 1e-6);
            prev_t = std::max(t0, (std::max(next, m + 1) - 1 + jitter) * step);
            m = std::max(next, m + 1);
            first = false;
            continue;
          }
        }
        ++samples;
        const float v = column != nullptr ? column[static_cast<size_t>(m) * stride] : im.sample(p);
        switch (M) {
          case Mode::kComposite:
          case Mode::kShaded: {
            const Entry& e = table.entries[static_cast<size_t>(table.index(v))];
            if (e.a > 0) {
              double w = 1 - A;
              double r = e.r, g = e.g, b = e.b;
              if constexpr (M == Mode::kShaded) {
                Vec3 n = im.gradient(p);
                const double len = length(n);
                if (len > 0) {
                  double spec = 0;
                  const double k = phong(n / len, dir, shade, spec);
                  r = r * k + spec * e.a;
                  g = g * k + spec * e.a;
                  b = b * k + spec * e.a;
                }
              }
              C[0] += w * r;
              C[1] += w * g;
              C[2] += w * b;
              const double before = A;
              A += w * e.a;
              if (before < 0.5 && A >= 0.5) out.depth = static_cast<float>(t);
              if (A >= term) hit = true;
            }
            break;
          }
          case Mode::kMip:
            best = std::max(best, static_cast<double>(v));
            break;
          case Mode::kMinip:
            best = std::min(best, static_cast<double>(v));
            break;
          case Mode::kAverage:
            sum += v;
            ++count;
            break;
          case Mode::kIso:
            if (v >= opt.iso) {
              hit = true;
              Vec3 n;
              double th = t;
              if (first) {
                // Inside already where the span starts: the cut (or box) face.
                th = t0;
                n = spans[s].normal;
                if (dot(n, n) == 0) n = -dir;
              } else {
                // The crossing between prev_t (below) and t (above): regula
                // falsi on the trilinear field along the ray, bisection as a guard.
                double a = prev_t, b = t;
                double fa = im.sample(o + d * a) - opt.iso, fb = v - opt.iso;
                for (int it = 0; it < 12 && b - a > 1e-7 * step; ++it) {
                  double c = fb != fa ? a - fa * (b - a) / (fb - fa) : 0.5 * (a + b);
                  if (!(c > a && c < b) || it % 3 == 2) c = 0.5 * (a + b);
                  const double fc = im.sample(o + d * c) - opt.iso;
                  ++samples;
                  if (fc >= 0) {
                    b = c;
                    fb = fc;
                  } else {
                    a = c;
                    fa = fc;
                  }
                }
                th = fa != fb ? a - fa * (b - a) / (fb - fa) : b;
                n = im.gradient(o + d * th);
              }
              const double len = length(n);
              n = len > 0 ? n / len : -dir;
              double spec = 0;
              const double k = phong(n, dir, shade, spec);
              C[0] = opt.iso_color.r * k + spec;
              C[1] = opt.iso_color.g * k + spec;
              C[2] = opt.iso_color.b * k + spec;
              A = 1;
              out.depth = static_cast<float>(th);
              out.value = static_cast<float>(th);
            }
            break;
        }
        if (hit) break;
        prev_t = t;
        first = false;
        m += 1;
      }
    }
    switch (M) {
      case Mode::kComposite:
      case Mode::kShaded:
        out.value = static_cast<float>(A);
        break;
      case Mode::kMip:
      case Mode::kMinip:
        if (std::isfinite(best)) out.value = static_cast<float>(best);
        break;
      case Mode::kAverage:
        if (count > 0) out.value = static_cast<float>(sum / count);
        break;
      case Mode::kIso:
        break;
    }
    finish(out, C, A);
    return out;
  }

  // Colour: composite over the background; grey modes through the window.
  void finish(PixelOut& out, const double C[3], double A) const {
    const Color& bg = opt.background;
    if (opt.mode == Mode::kComposite || opt.mode == Mode::kShaded || opt.mode == Mode::kIso) {
      out.r = static_cast<float>(C[0] + (1 - A) * bg.r);
      out.g = static_cast<float>(C[1] + (1 - A) * bg.g);
      out.b = static_cast<float>(C[2] + (1 - A) * bg.b);
      out.alpha = static_cast<float>(A);
      return;
    }
    if (std::isnan(out.value)) {
      out.r = static_cast<float>(bg.r), out.g = static_cast<float>(bg.g), out.b = static_cast<float>(bg.b);
      return;
    }
    const float g = grey(out.value);
    out.r = out.g = out.b = g;
    out.alpha = 1;
  }

  float grey(float v) const {
    double w = opt.window, l = opt.level;
    if (!(w > 0)) {
      w = std::max(1e-30, static_cast<double>(im.vmax) - im.vmin);
      l = 0.5 * (static_cast<double>(im.vmax) + im.vmin);
    }
    return static_cast<float>(std::clamp((v - (l - 0.5 * w)) / w, 0.0, 1.0));
  }
};

// Sets up the caster for the options: step, table, empty cells.
Caster build_caster(const Renderer::Impl& im, const RenderOptions& opt, double step) {
  Caster c{im, opt, {}, {}, {}, {}, false, step, {}};
  std::vector<uint8_t> full;  // 1: the cell may show something
  if (opt.mode == Mode::kComposite || opt.mode == Mode::kShaded) {
    c.table = build_table(opt.tf, step, im.vmin, im.vmax);
    full.resize(im.cmin.size());
    for (size_t i = 0; i < im.cmin.size(); ++i) full[i] = c.table.any_opaque(im.cmin[i], im.cmax[i]) ? 1 : 0;
  } else if (opt.mode == Mode::kIso) {
    full.resize(im.cmin.size());
    for (size_t i = 0; i < im.cmin.size(); ++i) full[i] = im.cmax[i] >= opt.iso ? 1 : 0;
  }
  if (full.empty()) return c;
  // The chessboard (L∞) distance to the nearest full cell: a chamfer
  // transform with unit weights over the 26 neighbours, one pass forward and
  // one back (Rosenfeld & Pfaltz 1966), exact for this metric; capped.
  constexpr int kMaxLeap = 64;
  const int nx = im.cx, ny = im.cy, nz = im.cz;
  auto at = [&](int i, int j, int k) {
    return (static_cast<size_t>(k) * static_cast<size_t>(ny) + static_cast<size_t>(j)) * static_cast<size_t>(nx) +
           static_cast<size_t>(i);
  };
  c.cell_dist.assign(full.size(), static_cast<uint8_t>(kMaxLeap));
  int lo[3] = {nx, ny, nz}, hi[3] = {-1, -1, -1};
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        if (full[at(i, j, k)] != 0) {
          c.cell_dist[at(i, j, k)] = 0;
          lo[0] = std::min(lo[0], i), hi[0] = std::max(hi[0], i);
          lo[1] = std::min(lo[1], j), hi[1] = std::max(hi[1], j);
          lo[2] = std::min(lo[2], k), hi[2] = std::max(hi[2], k);
        }
  if (hi[0] < 0) {
    c.nothing = true;
    return c;
  }
  const double edge = im.cell;
  c.tight_lo = {lo[0] * edge, lo[1] * edge, lo[2] * edge};
  c.tight_hi = {std::min((hi[0] + 1) * edge, im.vol.nx - 1.0), std::min((hi[1] + 1) * edge, im.vol.ny - 1.0),
                std::min((hi[2] + 1) * edge, im.vol.nz - 1.0)};
  for (int pass = 0; pass < 2; ++pass) {
    const int sgn = pass == 0 ? 1 : -1;
    for (int kk = 0; kk < nz; ++kk)
      for (int jj = 0; jj < ny; ++jj)
        for (int ii = 0; ii < nx; ++ii) {
          const int i = pass == 0 ? ii : nx - 1 - ii, j = pass == 0 ? jj : ny - 1 - jj,
                    k = pass == 0 ? kk : nz - 1 - kk;
          uint8_t& here = c.cell_dist[at(i, j, k)];
          if (here == 0) continue;
          int best = here;
          // The 13 neighbours already visited in this pass's order.
          for (int dk = -1; dk <= 0; ++dk)
            for (int dj = -1; dj <= 1; ++dj)
              for (int di = -1; di <= 1; ++di) {
                if (dk == 0 && (dj > 0 || (dj == 0 && di >= 0))) continue;
                const int a = i + sgn * di, b = j + sgn * dj, e = k + sgn * dk;
                if (a < 0 || b < 0 || e < 0 || a >= nx || b >= ny || e >= nz) continue;
                best = std::min(best, c.cell_dist[at(a, b, e)] + 1);
              }
          here = static_cast<uint8_t>(std::min(best, kMaxLeap));
        }
  }
  return c;
}

// The same, from the renderer's cache when the mode, the transfer function,
// the iso-value and the step are those of the last picture.
Caster make_caster(Renderer::Impl& im, const RenderOptions& opt, double step) {
  auto key_of = [&] {
    std::vector<double> key{static_cast<double>(opt.mode), opt.iso, step, opt.tf.relative ? 1.0 : 0.0};
    for (const auto& p : opt.tf.points) key.insert(key.end(), {p.value, p.r, p.g, p.b, p.opacity});
    return key;
  };
  std::vector<double> key = key_of();
  const std::lock_guard<std::mutex> lock(im.cache_mutex);
  if (im.cache != nullptr && im.cache_key == key) {
    const CachedSkip& c = *static_cast<const CachedSkip*>(im.cache.get());
    return Caster{im, opt, c.table, c.cell_dist, c.tight_lo, c.tight_hi, c.nothing, step, {}};
  }
  Caster c = build_caster(im, opt, step);
  auto entry = std::make_shared<CachedSkip>(CachedSkip{c.table, c.cell_dist, c.tight_lo, c.tight_hi, c.nothing});
  im.cache = entry;
  im.cache_key = std::move(key);
  return c;
}

void check_options(const Volume& vol, const RenderOptions& opt) {
  if (vol.data.size() != vol.voxel_count() || vol.data.empty()) throw Error("volume: no voxels");
  if ((opt.mode == Mode::kComposite || opt.mode == Mode::kShaded) && opt.tf.points.empty())
    throw Error("volume: the transfer function has no points");
  if (!(opt.step >= 0) || !std::isfinite(opt.step)) throw Error("volume: the step must be positive");
}

}  // namespace

RenderResult Renderer::render(const RenderOptions& opt) const {
  Impl& im = *impl_;
  const Volume& vol = im.vol;
  check_options(vol, opt);
  const auto start = std::chrono::steady_clock::now();
  RenderResult res;
  const int axis = opt.view_axis;
  const int nb[3] = {vol.nx, vol.ny, vol.nz};
  if (axis >= 0) {
    res.width = nb[(axis + 1) % 3];
    res.height = nb[(axis + 2) % 3];
  } else {
    res.width = opt.width;
    res.height = opt.height;
  }
  const size_t npix = static_cast<size_t>(res.width) * static_cast<size_t>(res.height);
  res.rgb.assign(npix * 3, 0.0f);
  res.values.assign(npix, std::numeric_limits<float>::quiet_NaN());
  res.depth.assign(npix, std::numeric_limits<float>::infinity());
  double step = opt.step;
  if (axis >= 0) {
    step = vol.spacing(axis);  // one voxel: samples at the voxel centres
  } else if (step == 0) {
    step = std::min({vol.spacing(0), vol.spacing(1), vol.spacing(2)});
  }
  const Caster caster = make_caster(im, opt, step);
  // The camera's frame.
  const Camera& cam = opt.camera;
  const Vec3 fwd = normalize(cam.center - cam.eye);
  const Vec3 right = normalize(cross(fwd, cam.up));
  const Vec3 up = cross(right, fwd);
  const double focal = 0.5 * res.height / std::tan(cam.fov * std::numbers::pi / 360);
  const double ortho_px = cam.height / res.height;
  const Vec3 box_hi{double(vol.nx - 1), double(vol.ny - 1), double(vol.nz - 1)};
  const int tiles_x = (res.width + kTile - 1) / kTile, tiles_y = (res.height + kTile - 1) / kTile;
  // Axis views read the voxels of a column directly.
  const size_t strides[3] = {1, static_cast<size_t>(vol.nx), static_cast<size_t>(vol.nx) * static_cast<size_t>(vol.ny)};
  const size_t stride = axis >= 0 ? strides[axis] : 0;
  auto column_start = [&](int x, int y) {
    return vol.data.data() + static_cast<size_t>(x) * strides[(axis + 1) % 3] +
           static_cast<size_t>(y) * strides[(axis + 2) % 3];
  };
  // What a pixel whose ray meets nothing shows (as the spans.empty() path below makes it).
  const PixelOut blank = [&] {
    PixelOut q;
    if (opt.mode == Mode::kComposite || opt.mode == Mode::kShaded) q.value = 0;  // no opacity
    const double C[3] = {0, 0, 0};
    caster.finish(q, C, 0);
    return q;
  }();
  // The pixels whose rays can meet anything: the box of the cells that may
  // show something (composite, shaded, iso with skipping), else the
  // volume's box, projected. A ray meeting that box passes through the
  // convex hull of its projected corners, so the rectangle around them (and
  // two pixels more) holds every such pixel centre; tiles outside it are
  // blank without a ray cast (the same pixels as casting would make).
  int cull_x0 = 0, cull_y0 = 0, cull_x1 = res.width, cull_y1 = res.height;
  if (axis < 0) {
    const bool leap_box = opt.skip_empty && !caster.cell_dist.empty();
    const Vec3 lo = leap_box ? caster.tight_lo : Vec3{0, 0, 0};
    const Vec3 hi = leap_box ? caster.tight_hi : box_hi;
    if (leap_box && caster.nothing) {
      cull_x1 = cull_y1 = 0;
    } else {
      double px0 = kInf, px1 = -kInf, py0 = kInf, py1 = -kInf;
      bool behind = false;
      for (int c = 0; c < 8; ++c) {
        const Vec3 ijk{(c & 1) != 0 ? hi.x : lo.x, (c & 2) != 0 ? hi.y : lo.y, (c & 4) != 0 ? hi.z : lo.z};
        const Vec3 rel = vol.to_world(ijk) - cam.eye;
        const double z = dot(rel, fwd);
        double sx = 0, sy = 0;
        if (cam.orthographic) {
          sx = dot(rel, right) / ortho_px, sy = dot(rel, up) / ortho_px;
        } else {
          if (!(z > 1e-6 * length(rel))) behind = true;
          sx = dot(rel, right) * focal / z, sy = dot(rel, up) * focal / z;
        }
        // Pixel (x, y) has its centre at sx = x + 0.5 − W/2, sy = H/2 − (y + 0.5).
        px0 = std::min(px0, sx + 0.5 * res.width - 0.5), px1 = std::max(px1, sx + 0.5 * res.width - 0.5);
        py0 = std::min(py0, 0.5 * res.height - 0.5 - sy), py1 = std::max(py1, 0.5 * res.height - 0.5 - sy);
      }
      if (!behind && std::isfinite(px0 + px1 + py0 + py1)) {
        auto clampi = [](double v, int n) { return static_cast<int>(std::clamp(v, -1.0, n + 1.0)); };
        cull_x0 = std::max(0, clampi(std::floor(px0) - 2, res.width));
        cull_x1 = std::min(res.width, clampi(std::ceil(px1) + 3, res.width));
        cull_y0 = std::max(0, clampi(std::floor(py0) - 2, res.height));
        cull_y1 = std::min(res.height, clampi(std::ceil(py1) + 3, res.height));
      }
    }
  }
  std::atomic<uint64_t> total_samples{0};
  std::atomic<bool> cancelled{false};
  auto run_tile = [&](int tile) {
    if (opt.cancel != nullptr && opt.cancel->load(std::memory_order_relaxed)) {
      cancelled = true;
      return;
    }
    const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
    const int x1 = std::min(res.width, x0 + kTile), y1 = std::min(res.height, y0 + kTile);
    if (x1 <= cull_x0 || x0 >= cull_x1 || y1 <= cull_y0 || y0 >= cull_y1) {
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
          const size_t pix = static_cast<size_t>(y) * static_cast<size_t>(res.width) + static_cast<size_t>(x);
          res.rgb[3 * pix] = blank.r;
          res.rgb[3 * pix + 1] = blank.g;
          res.rgb[3 * pix + 2] = blank.b;
          res.values[pix] = blank.value;
          res.depth[pix] = blank.depth;
        }
      return;
    }
    const int n = (x1 - x0) * (y1 - y0);
    std::vector<Ray> rays(static_cast<size_t>(n));
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        Ray& ray = rays[static_cast<size_t>(y - y0) * static_cast<size_t>(x1 - x0) + static_cast<size_t>(x - x0)];
        if (axis >= 0) {
          // Through the centres of voxel column (x, y) along the axis, from its first voxel.
          Vec3 ijk;
          ijk[(axis + 1) % 3] = x;
          ijk[(axis + 2) % 3] = y;
          ijk[axis] = 0;
          Vec3 dir;
          dir[axis] = 1;
          ray.origin = vol.to_world(ijk);
          ray.dir = normalize(vol.to_world(ijk + dir) - ray.origin);
        } else {
          const double px = x + 0.5 - 0.5 * res.width, py = 0.5 * res.height - (y + 0.5);
          if (cam.orthographic) {
            ray.origin = cam.eye + (right * px + up * py) * ortho_px;
            ray.dir = fwd;
          } else {
            ray.origin = cam.eye;
            ray.dir = normalize(fwd * focal + right * px + up * py);
          }
        }
      }
    std::vector<Segment> segs;
    std::vector<size_t> offsets;
    if (opt.clip != nullptr) opt.clip->segments(rays, segs, offsets);
    std::vector<Span> spans;
    uint64_t samples = 0;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        const size_t r = static_cast<size_t>(y - y0) * static_cast<size_t>(x1 - x0) + static_cast<size_t>(x - x0);
        const Ray& ray = rays[r];
        double t0, t1;
        const Vec3 o = im.to_index(ray.origin), d = im.dir_to_index(ray.dir), inv_d = reciprocal(d);
        if (axis >= 0) {
          t0 = 0;
          t1 = (nb[axis] - 1) * step + 1e-9 * step;
        } else if (!clip_box(o, inv_d, Vec3{0, 0, 0}, box_hi, t0, t1) || t1 < 0) {
          t0 = 1, t1 = 0;
        }
        t0 = std::max(t0, 0.0);
        spans.clear();
        if (t0 <= t1) {
          if (opt.clip == nullptr) {
            spans.push_back({t0, t1, Vec3{}});
          } else {
            for (size_t s = offsets[r]; s < offsets[r + 1]; ++s) {
              const Segment& sg = segs[s];
              const double a = std::max(t0, sg.in.t), b = std::min(t1, sg.out.t);
              if (a <= b) spans.push_back({a, b, a == sg.in.t ? sg.in.normal : Vec3{}});
            }
          }
        }
        const double jitter = axis >= 0 || !opt.jitter ? 0.0 : pixel_jitter(x, y);
        const PixelOut p = spans.empty() ? blank
                                         : caster.cast(ray.dir, o, d, inv_d, spans.data(),
                                                       static_cast<int>(spans.size()), jitter, samples,
                                                       axis >= 0 ? column_start(x, y) : nullptr, stride);
        const size_t pix = static_cast<size_t>(y) * static_cast<size_t>(res.width) + static_cast<size_t>(x);
        res.rgb[3 * pix] = p.r;
        res.rgb[3 * pix + 1] = p.g;
        res.rgb[3 * pix + 2] = p.b;
        res.values[pix] = p.value;
        res.depth[pix] = p.depth;
      }
    total_samples += samples;
  };
  const int ntiles = tiles_x * tiles_y;
  std::atomic<int> tiles_done{0};
  auto body = [&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, ntiles, 1), [&](const tbb::blocked_range<int>& r) {
      for (int t = r.begin(); t != r.end(); ++t) {
        run_tile(t);
        if (opt.progress) opt.progress(static_cast<double>(tiles_done.fetch_add(1) + 1) / ntiles);
      }
    });
  };
  if (opt.threads > 0) {
    tbb::task_arena arena(opt.threads);
    arena.execute(body);
  } else {
    body();
  }
  if (cancelled) throw Error("interrupted");
  res.samples = total_samples;
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return res;
}

RenderResult render(const Volume& volume, const RenderOptions& options) {
  const Renderer r(volume);
  return r.render(options);
}

Camera frame_volume(const Volume& vol, double aspect, double heading, double pitch, double fov, bool ortho) {
  // The box's corners in world: its centre and the radius of its bounding sphere.
  Vec3 lo{kInf, kInf, kInf}, hi = -lo;
  for (int c = 0; c < 8; ++c) {
    const Vec3 ijk{(c & 1) ? vol.nx - 1.0 : 0.0, (c & 2) ? vol.ny - 1.0 : 0.0, (c & 4) ? vol.nz - 1.0 : 0.0};
    const Vec3 w = vol.to_world(ijk);
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], w[a]);
      hi[a] = std::max(hi[a], w[a]);
    }
  }
  const Vec3 center = (lo + hi) * 0.5;
  const double radius = 0.5 * length(hi - lo);
  const double h = heading * std::numbers::pi / 180, p = pitch * std::numbers::pi / 180;
  const Vec3 forward{std::cos(p) * std::cos(h), std::cos(p) * std::sin(h), std::sin(p)};
  Camera cam;
  cam.present = true;
  cam.fov = fov;
  cam.orthographic = ortho;
  const double half_v = fov * std::numbers::pi / 360;
  const double half = std::min(half_v, std::atan(std::tan(half_v) * aspect));
  const double dist = radius / std::sin(half) * 1.02;
  cam.eye = center - forward * dist;
  cam.center = center;
  cam.up = std::abs(forward.z) > 0.999 ? Vec3{0, 1, 0} : Vec3{0, 0, 1};
  cam.height = 2.04 * radius / std::min(1.0, aspect);
  return cam;
}

}  // namespace raycast::volume
