#include "terrain/voxel_space.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "io/image.hpp"
#include "terrain/shading.hpp"

namespace raycast::terrain {

namespace {

constexpr int kSkySteps = 512;  // sky table entries per unit of elevation slope
constexpr int kSkyMax = 4;      // slopes beyond are the zenith's colour
constexpr int kMaxLevels = 32;  // mip levels of a map up to 2^31 samples a side

constexpr int kLanes = 8;  // columns marched together, all at the same distance z

// A level's bilinear cell at level coordinates (ul, vl): the index of its
// lower-left corner (the others follow from the padding) and the weights.
template <TerrainOutside M>
inline void bilinear_cell(const VoxelSpace::Level& lv, double ul, double vl, int& index, float& fu, float& fv) {
  int i0 = 0, k0 = 0;
  if constexpr (M == TerrainOutside::kWrap) {
    const double fi = std::floor(ul), fk = std::floor(vl);
    fu = static_cast<float>(ul - fi);
    fv = static_cast<float>(vl - fk);
    i0 = static_cast<int>(fi), k0 = static_cast<int>(fk);
    // ul, vl come from a coordinate already wrapped into the map: one period at most off.
    i0 = i0 < 0 ? i0 + lv.w : (i0 >= lv.w ? i0 - lv.w : i0);
    k0 = k0 < 0 ? k0 + lv.h : (k0 >= lv.h ? k0 - lv.h : k0);
  } else {
    // Single precision is plenty within a level (2^24 texels a side).
    // (min/max rather than std::clamp: the same values, without branches.)
    const float u = std::min(std::max(static_cast<float>(ul), 0.0f), static_cast<float>(lv.w - 1));
    const float v = std::min(std::max(static_cast<float>(vl), 0.0f), static_cast<float>(lv.h - 1));
    i0 = static_cast<int>(u);  // u, v >= 0: truncation is the floor
    k0 = static_cast<int>(v);
    fu = u - static_cast<float>(i0);
    fv = v - static_cast<float>(k0);
  }
  index = k0 * lv.stride + i0;
}

// lrint for the non-negative colour weights, inline: the rounding of the
// current mode (to nearest, ties to even), as std::lrint, without its call.
inline uint32_t round_weight(float w) {
#if defined(__SSE2__)
  return static_cast<uint32_t>(_mm_cvtss_si32(_mm_set_ss(w)));
#else
  return static_cast<uint32_t>(std::lrint(w));
#endif
}

// Weighted sum of packed RGBA8 colours, weights summing to 256 (two
// channels at a time in the 0x00FF00FF lanes).
struct ColorSum {
  uint32_t rb = 0, ga = 0;
  void add(uint32_t c, uint32_t w) {
    rb += (c & 0x00FF00FFu) * w;
    ga += ((c >> 8) & 0x00FF00FFu) * w;
  }
  // The bilinear weights of texels p[0], p[1], p[stride], p[stride + 1] at
  // (fu, fv), scaled by w and rounded, the last making them sum to `total`.
  void add_bilinear(const uint32_t* p, int stride, float w, uint32_t total, float fu, float fv) {
    const uint32_t w00 = round_weight(w * (1 - fu) * (1 - fv)), w10 = round_weight(w * fu * (1 - fv)),
                   w01 = round_weight(w * (1 - fu) * fv);
    add(p[0], w00);
    add(p[1], w10);
    add(p[stride], w01);
    add(p[stride + 1], total - std::min(total, w00 + w10 + w01));
  }
  uint32_t get() const { return ((rb >> 8) & 0x00FF00FFu) | (ga & 0xFF00FF00u); }
};

uint32_t lerp_rgba(uint32_t a, uint32_t b, uint32_t w) {  // w in [0, 256]
  ColorSum s;
  s.add(a, 256 - w);
  s.add(b, w);
  return s.get();
}

#if defined(__SSE2__)
// ColorSum::add_bilinear and get in SSE2, a texel's channels in 16-bit lanes
// (each channel's sum stays below 2^16, as in ColorSum's fields): the same result.
inline __m128i add_bilinear_sse2(__m128i acc, const uint32_t* p, int stride, float w, uint32_t total, float fu,
                                 float fv) {
  const __m128i wi =
      _mm_cvtps_epi32(_mm_mul_ps(_mm_setr_ps(w * (1 - fu), w * fu, w * (1 - fu), 0), _mm_setr_ps(1 - fv, 1 - fv, fv, 0)));
  const auto w00 = static_cast<uint32_t>(_mm_cvtsi128_si32(wi)),
             w10 = static_cast<uint32_t>(_mm_cvtsi128_si32(_mm_srli_si128(wi, 4))),
             w01 = static_cast<uint32_t>(_mm_cvtsi128_si32(_mm_srli_si128(wi, 8)));
  const uint32_t w11 = total - std::min(total, w00 + w10 + w01);
  const __m128i zero = _mm_setzero_si128();
  const __m128i top = _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)), zero);
  const __m128i bottom = _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p + stride)), zero);
  const auto pair = [](uint32_t a, uint32_t b) {  // a in the low four lanes, b in the high four
    return _mm_unpacklo_epi64(_mm_set1_epi16(static_cast<int16_t>(a)), _mm_set1_epi16(static_cast<int16_t>(b)));
  };
  return _mm_add_epi16(acc, _mm_add_epi16(_mm_mullo_epi16(top, pair(w00, w10)), _mm_mullo_epi16(bottom, pair(w01, w11))));
}

inline uint32_t color_sse2(__m128i acc) {
  const __m128i sum = _mm_srli_epi16(_mm_add_epi16(acc, _mm_srli_si128(acc, 8)), 8);
  return static_cast<uint32_t>(_mm_cvtsi128_si32(_mm_packus_epi16(sum, sum)));
}
#endif

inline float bilinear_height(const float* h, int index, int stride, float fu, float fv) {
  const float* p = h + index;
  return (p[0] * (1 - fu) + p[1] * fu) * (1 - fv) + (p[stride] * (1 - fu) + p[stride + 1] * fu) * fv;
}

#if defined(__SSE2__)
// SSE2 (every x86-64 processor) for the lanes' arithmetic: the same
// operations in the same order as the scalar code beside it, so the same
// values (std::max(x, lo) is _mm_max(lo, x), std::min(x, hi) _mm_min(hi, x)).

// Lattice coordinates (eye + z · d) · inv_cell of all lanes.
inline void lattice_sse2(double eye, double z, double inv_cell, const double* d, double* out) {
  const __m128d e = _mm_set1_pd(eye), zz = _mm_set1_pd(z), ic = _mm_set1_pd(inv_cell);
  for (int l = 0; l < kLanes; l += 2)
    _mm_store_pd(out + l, _mm_mul_pd(_mm_add_pd(e, _mm_mul_pd(zz, _mm_load_pd(d + l))), ic));
}

// bilinear_cell (void and clamp) of all lanes, at scale s of the level-0 lattice.
inline void cells_sse2(const VoxelSpace::Level& lv, const double* u, const double* v, double s, int* index,
                       float* fu, float* fv) {
  const __m128d sv = _mm_set1_pd(s), half = _mm_set1_pd(0.5), hs = _mm_set1_pd(0.5 * s);
  const __m128 zero = _mm_setzero_ps(), umax = _mm_set1_ps(static_cast<float>(lv.w - 1)),
               vmax = _mm_set1_ps(static_cast<float>(lv.h - 1));
  const auto coord = [&](const double* p, __m128 hi) {
    const __m128d a = _mm_add_pd(_mm_sub_pd(_mm_mul_pd(_mm_load_pd(p), sv), half), hs);
    const __m128d b = _mm_add_pd(_mm_sub_pd(_mm_mul_pd(_mm_load_pd(p + 2), sv), half), hs);
    return _mm_min_ps(hi, _mm_max_ps(zero, _mm_movelh_ps(_mm_cvtpd_ps(a), _mm_cvtpd_ps(b))));
  };
  for (int l = 0; l < kLanes; l += 4) {
    const __m128 cu = coord(u + l, umax), cv = coord(v + l, vmax);
    const __m128i iu = _mm_cvttps_epi32(cu), iv = _mm_cvttps_epi32(cv);
    _mm_store_ps(fu + l, _mm_sub_ps(cu, _mm_cvtepi32_ps(iu)));
    _mm_store_ps(fv + l, _mm_sub_ps(cv, _mm_cvtepi32_ps(iv)));
    alignas(16) int i0[4], k0[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(i0), iu);
    _mm_store_si128(reinterpret_cast<__m128i*>(k0), iv);
    for (int j = 0; j < 4; ++j) index[l + j] = k0[j] * lv.stride + i0[j];
  }
}

// The rows the lanes' heights reach (as the scalar loop in render_columns);
// returns the mask of the lanes whose row is above their y-buffer.
inline int rows_sse2(const float* h, const double* horizon, double eye_z, double fz, double height, double z,
                     const double* z_in, const double* z_end, const double* ybuf, double* row) {
  const __m128d ez = _mm_set1_pd(eye_z), f = _mm_set1_pd(fz), lo = _mm_set1_pd(0.5),
                hi = _mm_set1_pd(height + 0.5), one = _mm_set1_pd(1), below = _mm_set1_pd(height),
                zz = _mm_set1_pd(z);
  int visible = 0;
  for (int l = 0; l < kLanes; l += 2) {
    const __m128d hd = _mm_cvtps_pd(_mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(h + l))));
    const __m128d y = _mm_add_pd(_mm_load_pd(horizon + l), _mm_mul_pd(_mm_sub_pd(ez, hd), f));
    const __m128d t = _mm_sub_pd(_mm_min_pd(hi, _mm_max_pd(lo, y)), lo);
    const __m128d ti = _mm_cvtepi32_pd(_mm_cvttpd_epi32(t));
    const __m128d r = _mm_add_pd(ti, _mm_and_pd(_mm_cmplt_pd(ti, t), one));
    const __m128d active = _mm_and_pd(_mm_cmpge_pd(zz, _mm_load_pd(z_in + l)), _mm_cmple_pd(zz, _mm_load_pd(z_end + l)));
    const __m128d out = _mm_or_pd(_mm_and_pd(active, r), _mm_andnot_pd(active, below));
    _mm_store_pd(row + l, out);
    visible |= _mm_movemask_pd(_mm_cmplt_pd(out, _mm_load_pd(ybuf + l))) << l;
  }
  return visible;
}
#endif

// A level's padded copy: heights and colours of w x h texels given by `at`.
template <class At>
VoxelSpace::Level padded_level(int w, int h, TerrainOutside outside, At&& at) {
  VoxelSpace::Level lv;
  lv.w = w;
  lv.h = h;
  lv.stride = w + 1;
  const size_t n = static_cast<size_t>(lv.stride) * (h + 1);
  lv.height.resize(n);
  lv.color.resize(n);
  const bool wrap = outside == TerrainOutside::kWrap;
  tbb::parallel_for(0, h + 1, [&](int k) {
    const int ks = k < h ? k : (wrap ? 0 : h - 1);
    for (int i = 0; i <= w; ++i) {
      const int is = i < w ? i : (wrap ? 0 : w - 1);
      const auto [height, color] = at(is, ks);
      lv.height[lv.index(i, k)] = height;
      lv.color[lv.index(i, k)] = color;
    }
  });
  return lv;
}

}  // namespace

VoxelSpace::VoxelSpace(const HeightField& field, const std::vector<uint32_t>& colors, TerrainOutside outside)
    : field_(field) {
  levels_.push_back(padded_level(field.nx, field.ny, outside, [&](int i, int k) {
    const size_t n = static_cast<size_t>(k) * field.nx + i;
    return std::pair{field.h[n], colors[n]};
  }));
  // Each level the mean of 2x2 of the one below (colours in linear light);
  // texel (i, k) of level l stands at level-0 lattice point 2^l·(i, k) + (2^l − 1)/2.
  while (levels_.back().w > 1 || levels_.back().h > 1) {
    const Level& prev = levels_.back();
    Level next = padded_level((prev.w + 1) / 2, (prev.h + 1) / 2, outside, [&](int i, int k) {
      float h = 0, r = 0, g = 0, b = 0;
      for (int dk = 0; dk < 2; ++dk)
        for (int di = 0; di < 2; ++di) {
          const size_t at = prev.index(std::min(2 * i + di, prev.w - 1), std::min(2 * k + dk, prev.h - 1));
          const uint32_t c = prev.color[at];
          h += prev.height[at];
          r += srgb_to_linear(static_cast<float>(c & 0xFF) / 255.0f);
          g += srgb_to_linear(static_cast<float>((c >> 8) & 0xFF) / 255.0f);
          b += srgb_to_linear(static_cast<float>((c >> 16) & 0xFF) / 255.0f);
        }
      return std::pair{h / 4, pack_rgba(linear_to_srgb8(r / 4), linear_to_srgb8(g / 4), linear_to_srgb8(b / 4))};
    });
    levels_.push_back(std::move(next));
  }
  sky_.resize(static_cast<size_t>(kSkySteps) * kSkyMax + 1);
  for (size_t n = 0; n < sky_.size(); ++n) sky_[n] = to_rgba8(sky(static_cast<double>(n) / kSkySteps));
}

void VoxelSpace::render(const TerrainCamera& camera, const TerrainRenderOptions& options, double far,
                        uint32_t* rgba, float* depth) const {
  auto run = [&](auto mode, auto with_depth, auto mip) {
    constexpr TerrainOutside kM = decltype(mode)::value;
    constexpr bool kD = decltype(with_depth)::value, kMip = decltype(mip)::value;
    // Blocks of 32 adjacent columns (two cache lines of a row), one task each,
    // so a thread's writes down the columns share cache lines.
    const int blocks = (options.width + 31) / 32;
    tbb::parallel_for(0, blocks, [&](int b) {
      render_columns<kM, kD, kMip>(camera, options, far, rgba, depth, 32 * b, std::min(options.width, 32 * b + 32));
    });
  };
  auto with_mode = [&](auto with_depth, auto mip) {
    switch (options.outside) {
      case TerrainOutside::kVoid:
        run(std::integral_constant<TerrainOutside, TerrainOutside::kVoid>{}, with_depth, mip);
        break;
      case TerrainOutside::kClamp:
        run(std::integral_constant<TerrainOutside, TerrainOutside::kClamp>{}, with_depth, mip);
        break;
      case TerrainOutside::kWrap:
        run(std::integral_constant<TerrainOutside, TerrainOutside::kWrap>{}, with_depth, mip);
        break;
    }
  };
  auto with_mip = [&](auto with_depth) {
    if (options.mipmaps)
      with_mode(with_depth, std::true_type{});
    else
      with_mode(with_depth, std::false_type{});
  };
  if (depth != nullptr)
    with_mip(std::true_type{});
  else
    with_mip(std::false_type{});
}

// kLanes adjacent columns are marched together: the distance z, its step,
// the mip levels and their blend depend on z alone, so they are computed once
// for the lanes, and the lanes' independent height fetches overlap (the
// march is bound by their latency, not by arithmetic). The lanes' loops have
// a fixed length and no branches, for the compiler to vectorise; a lane
// whose column is off the map at this z (void), past its far distance, or
// past the block's last column projects below the frame and draws nothing.
template <TerrainOutside M, bool kDepth, bool kMip>
void VoxelSpace::render_columns(const TerrainCamera& camera, const TerrainRenderOptions& options, double far,
                                uint32_t* rgba, float* depth, int c0, int c1) const {
  const int width = options.width, height = options.height;
  const double f = 0.5 * height / std::tan(camera.fov_deg * M_PI / 360), inv_f = 1 / f;
  const double theta = camera.heading_deg * M_PI / 180;
  const double fx = std::cos(theta), fy = std::sin(theta), rx = std::sin(theta), ry = -std::cos(theta);
  const double base_horizon = 0.5 * height + f * std::tan(camera.pitch_deg * M_PI / 180);
  const double tan_roll = std::tan(camera.roll_deg * M_PI / 180);
  const double eye_x = camera.position.x, eye_y = camera.position.y, eye_z = camera.position.z;
  const HeightField& fd = field_;
  const double cell = std::min(fd.cell_x, fd.cell_y), inv_cell = 1 / cell;
  const double inv_cx = 1 / fd.cell_x, inv_cy = 1 / fd.cell_y;
  const double step0 = options.step * cell, lod = options.lod;
  const double umax = fd.nx - 1, vmax = fd.ny - 1;
  const int top_level = kMip ? levels() - 1 : 0;
  const uint32_t haze = to_rgba8(kHaze);
  const bool above_all = eye_z >= fd.max_h;
  const double peak = fd.max_h + 1e-6 * (std::abs(fd.max_h) + 1);  // above every height the march samples
  // Per level: 2^-l, and the footprint (in cells) at which the next level starts.
  double scale[kMaxLevels], next_at[kMaxLevels];
  for (int l = 0; l < kMaxLevels; ++l) {
    scale[l] = std::ldexp(1.0, -l);
    next_at[l] = l < top_level ? std::ldexp(2.0, l) : std::numeric_limits<double>::infinity();
  }
  const double fog_from = options.fog ? 0.5 * far : std::numeric_limits<double>::infinity();
  const double map_x = umax * fd.cell_x, map_y = vmax * fd.cell_y;
  const double row_limit = height;  // a projected row at or past it is below the frame
  constexpr int kBlock = 64;
  int ybufs[kBlock] = {};
  double horizons[kBlock], sky_scale[kBlock];

  for (int g = c0; g < c1; g += kLanes) {
    const int lanes = std::min(kLanes, c1 - g);
    // Per lane: the column's horizontal direction (metres per metre of z), horizon, the
    // z range it samples, its y-buffer (rows [ybuf, height) are drawn).
    alignas(64) double du[kLanes], dv[kLanes], horizon[kLanes], z_in[kLanes], z_end[kLanes];
    double hlen[kLanes], hlen2[kLanes];
    int ybuf[kLanes], stop_row[kLanes];
    [[maybe_unused]] alignas(64) double ybuf_d[kLanes];  // the same, for the SSE2 comparison
    double z_first = std::numeric_limits<double>::infinity(), z_last = -1;
    for (int l = 0; l < kLanes; ++l) {
      const int c = g + std::min(l, lanes - 1);  // lanes past the block repeat its last column
      const double xc = c + 0.5 - 0.5 * width;
      const double dir_x = fx + rx * xc / f, dir_y = fy + ry * xc / f;
      du[l] = dir_x;
      dv[l] = dir_y;
      horizon[l] = base_horizon - xc * tan_roll;
      hlen2[l] = 1 + (xc / f) * (xc / f);
      hlen[l] = std::sqrt(hlen2[l]);
      // From above every peak, nothing is drawn above the horizon.
      stop_row[l] = above_all ? std::clamp(static_cast<int>(std::ceil(horizon[l] - 0.5)), 0, height) : 0;
      ybuf[l] = height;
      z_in[l] = 0;
      z_end[l] = far / hlen[l];  // planar distance of the farthest sample
      if constexpr (M == TerrainOutside::kVoid) {
        // The column's ray over the map's rectangle: it cannot come back once it has left.
        auto slab = [&](double p, double d, double hi) {
          if (d == 0) {
            if (p < 0 || p > hi) z_end[l] = -1;
            return;
          }
          double a = (0 - p) / d, b = (hi - p) / d;
          if (a > b) std::swap(a, b);
          z_in[l] = std::max(z_in[l], a);
          z_end[l] = std::min(z_end[l], b);
        };
        slab(eye_x, dir_x, map_x);
        slab(eye_y, dir_y, map_y);
      }
      if (l >= lanes) {
        z_end[l] = -1, ybuf[l] = 0;  // nothing to draw
        ybuf_d[l] = 0;
        continue;
      }
      ybuf_d[l] = height;
      if (z_end[l] >= z_in[l]) z_first = std::min(z_first, z_in[l]), z_last = std::max(z_last, z_end[l]);
    }
    int open = 0;  // lanes whose column can still draw
    for (int l = 0; l < kLanes; ++l) open += ybuf[l] > stop_row[l] ? 1 : 0;
    // The highest y-buffer of the lanes and the lowest horizon: a z at which
    // even the map's highest point would project below every lane's y-buffer
    // is skipped without a fetch (the same samples drawn, fewer looked at).
    int top_ybuf = *std::max_element(ybuf, ybuf + kLanes);
    const double low_horizon = *std::min_element(horizon, horizon + kLanes);
    int level = 0;
    double z = step0, dz = step0 + lod * z;
    while (z < z_first && z <= z_last) z += dz, dz = step0 + lod * z;  // the same samples as from inside
    while (z <= z_last && open > 0) {
      const double fz = f / z;
      // A lane draws at z only if y = horizon + (eye_z − h) · fz <= ybuf − 0.5 for some
      // h <= max_h (mip levels average, bilinear interpolates: no higher, save rounding,
      // covered by the margin).
      if (low_horizon + (eye_z - peak) * fz > top_ybuf - 0.5 + 1e-6) {
        z += dz;  // (the level catches up below: it depends on z alone)
        dz = step0 + lod * z;
        continue;
      }
      // The level whose texels match the larger of the step and a pixel's width,
      // blended with the next over the upper half of the level's range only:
      // continuous (no pop), and half the samples need one level.
      const Level* la = &levels_[0];
      const Level* lb = la;
      float frac = 0;
      double sa = 1;
      if constexpr (kMip) {
        const double footprint = std::max(dz, z * inv_f) * inv_cell;
        while (footprint >= next_at[level]) ++level;
        sa = scale[level];
        la = &levels_[static_cast<size_t>(level)];
        if (level < top_level) {
          frac = static_cast<float>(std::clamp(2 * (footprint * sa - 1) - 1, 0.0, 1.0));
          lb = la + 1;
        }
      }
      const bool two = kMip && frac > 0;
      const double sb = 0.5 * sa;
      // The lanes' lattice coordinates and cells (the height first: most
      // samples are hidden, and only the visible need a colour).
      alignas(64) double u[kLanes], v[kLanes], row[kLanes];
      alignas(64) float fua[kLanes], fva[kLanes], fub[kLanes], fvb[kLanes], h[kLanes];
      alignas(64) int ia[kLanes], ib[kLanes];
      int visible = 0;
#if defined(__SSE2__)
      constexpr bool kSse2 = M != TerrainOutside::kWrap;
#else
      constexpr bool kSse2 = false;
#endif
      if constexpr (kSse2) {
#if defined(__SSE2__)
        lattice_sse2(eye_x, z, inv_cx, du, u);
        lattice_sse2(eye_y, z, inv_cy, dv, v);
        cells_sse2(*la, u, v, sa, ia, fua, fva);
        if (two) cells_sse2(*lb, u, v, sb, ib, fub, fvb);
#endif
      } else {
        for (int l = 0; l < kLanes; ++l) {
          u[l] = (eye_x + z * du[l]) * inv_cx;
          v[l] = (eye_y + z * dv[l]) * inv_cy;
        }
        // (Void: the march is already cut to the map's rectangle; rounding at its edges is clamped.)
        if constexpr (M == TerrainOutside::kWrap) {
          for (int l = 0; l < kLanes; ++l) {
            u[l] -= fd.nx * std::floor(u[l] / fd.nx);
            v[l] -= fd.ny * std::floor(v[l] / fd.ny);
          }
        }
        for (int l = 0; l < kLanes; ++l)
          bilinear_cell<M>(*la, u[l] * sa - 0.5 + 0.5 * sa, v[l] * sa - 0.5 + 0.5 * sa, ia[l], fua[l], fva[l]);
        if (two)
          for (int l = 0; l < kLanes; ++l)
            bilinear_cell<M>(*lb, u[l] * sb - 0.5 + 0.5 * sb, v[l] * sb - 0.5 + 0.5 * sb, ib[l], fub[l], fvb[l]);
      }
      const float* const ha = la->height.data();
      for (int l = 0; l < kLanes; ++l) h[l] = bilinear_height(ha, ia[l], la->stride, fua[l], fva[l]);
      if (two) {
        const float* const hb = lb->height.data();
        for (int l = 0; l < kLanes; ++l) {
          const float b = bilinear_height(hb, ib[l], lb->stride, fub[l], fvb[l]);
          h[l] += (b - h[l]) * frac;
        }
      }
      // Row whose centre the projected height reaches; pixels with centres at
      // or below it are terrain: ceil(y − 0.5) within [0, height].
      if constexpr (kSse2) {
#if defined(__SSE2__)
        visible = rows_sse2(h, horizon, eye_z, fz, row_limit, z, z_in, z_end, ybuf_d, row);
#endif
      } else {
        for (int l = 0; l < kLanes; ++l) {
          const double y = horizon[l] + (eye_z - h[l]) * fz;
          const double t = std::min(std::max(y, 0.5), row_limit + 0.5) - 0.5;
          const int ti = static_cast<int>(t);
          const bool active = z >= z_in[l] && z <= z_end[l];
          const int r = active ? ti + (static_cast<double>(ti) < t ? 1 : 0) : height;
          row[l] = r;
          visible |= (r < ybuf[l] ? 1 : 0) << l;
        }
      }
      for (; visible != 0; visible &= visible - 1) {
        const int l = __builtin_ctz(static_cast<unsigned>(visible));
        // cppcheck-suppress uninitvar ; both paths above fill every lane's row
        const int c = g + l, row_l = static_cast<int>(row[l]);
        uint32_t color;
        if constexpr (kMip) {
          // Bilinear in each level, blended between the two: weights summing to 256.
          const float wa = 256.0f * (1 - frac);
          const uint32_t ta = round_weight(wa), tb = 256 - ta;
          const uint32_t* const pa = la->color.data() + ia[l];
#if defined(__SSE2__)
          __m128i acc = add_bilinear_sse2(_mm_setzero_si128(), pa, la->stride, wa, ta, fua[l], fva[l]);
          if (two)
            acc = add_bilinear_sse2(acc, lb->color.data() + ib[l], lb->stride, static_cast<float>(tb), tb, fub[l],
                                    fvb[l]);
          color = color_sse2(acc);
#else
          ColorSum sum;
          sum.add_bilinear(pa, la->stride, wa, ta, fua[l], fva[l]);
          if (two) sum.add_bilinear(lb->color.data() + ib[l], lb->stride, static_cast<float>(tb), tb, fub[l], fvb[l]);
          color = sum.get();
#endif
        } else {
          // Nearest colour, as the original did.
          const int nearest = ia[l] + (fua[l] < 0.5f ? 0 : 1) + (fva[l] < 0.5f ? 0 : la->stride);
          color = la->color[static_cast<size_t>(nearest)];
        }
        const double dist = z * hlen[l];
        if (dist > fog_from) {
          const float share = fog_share(dist, far);
          if (share > 0) color = lerp_rgba(color, haze, round_weight(share * 256.0f));
        }
        uint32_t* const column = rgba + c;
        for (int r = row_l; r < ybuf[l]; ++r) column[static_cast<size_t>(r) * width] = color;
        if constexpr (kDepth) {
          for (int r = row_l; r < ybuf[l]; ++r) {
            const double yr = (r + 0.5 - horizon[l]) * inv_f;
            depth[static_cast<size_t>(r) * width + c] = static_cast<float>(z * std::sqrt(hlen2[l] + yr * yr));
          }
        }
        if (ybuf[l] > stop_row[l] && row_l <= stop_row[l]) --open;
        ybuf[l] = row_l;
        ybuf_d[l] = row[l];
        if (visible == (visible & -visible)) top_ybuf = *std::max_element(ybuf, ybuf + kLanes);  // the last lane drawn
      }
      z += dz;
      dz = step0 + lod * z;
    }
    for (int l = 0; l < lanes; ++l) {
      const int k = g + l - c0;
      ybufs[k] = ybuf[l];
      horizons[k] = horizon[l] - 0.5;
      sky_scale[k] = kSkySteps / (f * hlen[l]);
    }
  }
  // The sky above what was drawn, a row at a time over the block (contiguous
  // writes): first the rows above every column's terrain, then those above some.
  const int n = c1 - c0;
  const int all_rows = *std::min_element(ybufs, ybufs + n), rows = *std::max_element(ybufs, ybufs + n);
  const uint32_t* const sky_table = sky_.data();  // hoisted: the stores below could alias the vector
  constexpr double kSkyTop = kSkyMax * kSkySteps;
  // The table index of the elevation slope of pixel (r, k)'s ray: 0 at and below the horizon.
  const auto sky_index = [&](int r, int k) {
    return static_cast<int>(std::min(std::max((horizons[k] - r) * sky_scale[k], 0.0), kSkyTop));
  };
  for (int r = 0; r < all_rows; ++r) {
    uint32_t* const line = rgba + static_cast<size_t>(r) * width + c0;
    int k = 0;
#if defined(__SSE2__)
    // Two pixels at a time, the same operations as sky_index.
    const __m128d rr = _mm_set1_pd(r), zero = _mm_setzero_pd(), top = _mm_set1_pd(kSkyTop);
    for (; k + 2 <= n; k += 2) {
      const __m128d e = _mm_mul_pd(_mm_sub_pd(_mm_loadu_pd(horizons + k), rr), _mm_loadu_pd(sky_scale + k));
      const __m128i index = _mm_cvttpd_epi32(_mm_min_pd(top, _mm_max_pd(zero, e)));
      line[k] = sky_table[_mm_cvtsi128_si32(index)];
      line[k + 1] = sky_table[_mm_cvtsi128_si32(_mm_srli_si128(index, 4))];
    }
#endif
    for (; k < n; ++k) line[k] = sky_table[sky_index(r, k)];
    if constexpr (kDepth)
      std::fill_n(depth + static_cast<size_t>(r) * width + c0, n, std::numeric_limits<float>::infinity());
  }
  for (int r = all_rows; r < rows; ++r) {
    uint32_t* const line = rgba + static_cast<size_t>(r) * width + c0;
    for (int k = 0; k < n; ++k) {
      if (r >= ybufs[k]) continue;
      line[k] = sky_table[sky_index(r, k)];
      if constexpr (kDepth) depth[static_cast<size_t>(r) * width + c0 + k] = std::numeric_limits<float>::infinity();
    }
  }
}

}  // namespace raycast::terrain
