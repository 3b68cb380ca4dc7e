#include "terrain/voxel_space.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "io/image.hpp"
#include "terrain/shading.hpp"

namespace raycast::terrain {

namespace {

constexpr int kSkySteps = 512;  // sky table entries per unit of elevation slope
constexpr int kSkyMax = 4;      // slopes beyond are the zenith's colour
constexpr int kMaxLevels = 32;  // mip levels of a map up to 2^31 samples a side

// Weighted sum of packed RGBA8 colours, weights summing to 256 (two
// channels at a time in the 0x00FF00FF lanes).
struct ColorSum {
  uint32_t rb = 0, ga = 0;
  void add(uint32_t c, uint32_t w) {
    rb += (c & 0x00FF00FFu) * w;
    ga += ((c >> 8) & 0x00FF00FFu) * w;
  }
  uint32_t get() const { return ((rb >> 8) & 0x00FF00FFu) | (ga & 0xFF00FF00u); }
};

uint32_t lerp_rgba(uint32_t a, uint32_t b, uint32_t w) {  // w in [0, 256]
  ColorSum s;
  s.add(a, 256 - w);
  s.add(b, w);
  return s.get();
}

// A level's bilinear cell at level coordinates (ul, vl): corner indices and weights.
template <TerrainOutside M>
struct Bilinear {
  int i0 = 0, i1 = 0, k0 = 0, k1 = 0;
  float fu = 0, fv = 0;
  Bilinear() = default;
  Bilinear(const VoxelSpace::Level& lv, double ul, double vl) {
    if constexpr (M == TerrainOutside::kWrap) {
      const double fi = std::floor(ul), fk = std::floor(vl);
      fu = static_cast<float>(ul - fi);
      fv = static_cast<float>(vl - fk);
      i0 = static_cast<int>(fi), k0 = static_cast<int>(fk);
      // ul, vl come from a coordinate already wrapped into the map: one period at most off.
      i0 = i0 < 0 ? i0 + lv.w : (i0 >= lv.w ? i0 - lv.w : i0);
      k0 = k0 < 0 ? k0 + lv.h : (k0 >= lv.h ? k0 - lv.h : k0);
      i1 = i0 + 1 == lv.w ? 0 : i0 + 1;
      k1 = k0 + 1 == lv.h ? 0 : k0 + 1;
    } else {
      // Single precision is plenty within a level (2^24 texels a side).
      const float u = std::clamp(static_cast<float>(ul), 0.0f, static_cast<float>(lv.w - 1));
      const float v = std::clamp(static_cast<float>(vl), 0.0f, static_cast<float>(lv.h - 1));
      i0 = std::min(static_cast<int>(u), lv.w - 1);
      k0 = std::min(static_cast<int>(v), lv.h - 1);
      fu = u - static_cast<float>(i0);
      fv = v - static_cast<float>(k0);
      i1 = std::min(i0 + 1, lv.w - 1);
      k1 = std::min(k0 + 1, lv.h - 1);
    }
  }
};

}  // namespace

VoxelSpace::VoxelSpace(const HeightField& field, const std::vector<uint32_t>& colors) : field_(field) {
  Level base;
  base.w = field.nx;
  base.h = field.ny;
  base.t.resize(field.h.size());
  for (size_t n = 0; n < field.h.size(); ++n) base.t[n] = {field.h[n], colors[n]};
  levels_.push_back(std::move(base));
  // Each level the mean of 2x2 of the one below (colours in linear light);
  // texel (i, k) of level l stands at level-0 lattice point 2^l·(i, k) + (2^l − 1)/2.
  while (levels_.back().w > 1 || levels_.back().h > 1) {
    const Level& prev = levels_.back();
    Level next;
    next.w = (prev.w + 1) / 2;
    next.h = (prev.h + 1) / 2;
    next.t.resize(static_cast<size_t>(next.w) * next.h);
    tbb::parallel_for(0, next.h, [&](int k) {
      for (int i = 0; i < next.w; ++i) {
        float h = 0, r = 0, g = 0, b = 0;
        for (int dk = 0; dk < 2; ++dk)
          for (int di = 0; di < 2; ++di) {
            const Texel& t = prev.at(std::min(2 * i + di, prev.w - 1), std::min(2 * k + dk, prev.h - 1));
            h += t.h;
            r += srgb_to_linear(static_cast<float>(t.rgba & 0xFF) / 255.0f);
            g += srgb_to_linear(static_cast<float>((t.rgba >> 8) & 0xFF) / 255.0f);
            b += srgb_to_linear(static_cast<float>((t.rgba >> 16) & 0xFF) / 255.0f);
          }
        next.t[static_cast<size_t>(k) * next.w + i] = {
            h / 4, pack_rgba(linear_to_srgb8(r / 4), linear_to_srgb8(g / 4), linear_to_srgb8(b / 4))};
      }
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
    // Blocks of adjacent columns, so a thread's writes down the columns share cache lines.
    // Blocks of 32 adjacent columns (two cache lines of a row), one task each.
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
  // Per level: 2^-l, and the footprint (in cells) at which the next level starts.
  double scale[kMaxLevels], next_at[kMaxLevels];
  for (int l = 0; l < kMaxLevels; ++l) {
    scale[l] = std::ldexp(1.0, -l);
    next_at[l] = l < top_level ? std::ldexp(2.0, l) : std::numeric_limits<double>::infinity();
  }
  const double fog_from = options.fog ? 0.5 * far : std::numeric_limits<double>::infinity();
  const double map_x = umax * fd.cell_x, map_y = vmax * fd.cell_y;
  constexpr int kBlock = 64;
  int ybufs[kBlock];
  double horizons[kBlock], sky_scale[kBlock];

  for (int c = c0; c < c1; ++c) {
    const double xc = c + 0.5 - 0.5 * width;
    const double dir_x = fx + rx * xc / f, dir_y = fy + ry * xc / f;
    const double horizon = base_horizon - xc * tan_roll;
    const double hlen2 = 1 + (xc / f) * (xc / f), hlen = std::sqrt(hlen2);
    const double z_far = far / hlen;  // planar distance of the farthest sample
    // From above every peak, nothing is drawn above the horizon.
    const int stop_row = above_all ? std::clamp(static_cast<int>(std::ceil(horizon - 0.5)), 0, height) : 0;
    int ybuf = height;  // rows [ybuf, height) are drawn
    int level = 0;
    double z = step0, dz = step0 + lod * z;
    double z_end = z_far;
    if constexpr (M == TerrainOutside::kVoid) {
      // The column's ray over the map's rectangle: it cannot come back once it has left.
      double z_in = 0;
      auto slab = [&](double p, double d, double hi) {
        if (d == 0) {
          if (p < 0 || p > hi) z_end = -1;
          return;
        }
        double a = (0 - p) / d, b = (hi - p) / d;
        if (a > b) std::swap(a, b);
        z_in = std::max(z_in, a);
        z_end = std::min(z_end, b);
      };
      slab(eye_x, dir_x, map_x);
      slab(eye_y, dir_y, map_y);
      while (z < z_in && z <= z_end) z += dz, dz = step0 + lod * z;  // the same samples as from inside
    }
    uint32_t* const column = rgba + c;
    while (z <= z_end && ybuf > stop_row) {
      const double fz = f / z;  // independent of the height: its latency hides behind the fetches
      double u = (eye_x + z * dir_x) * inv_cx, v = (eye_y + z * dir_y) * inv_cy;
      // (Void: the march is already cut to the map's rectangle; rounding at its edges is clamped.)
      if constexpr (M == TerrainOutside::kWrap) {
        u -= fd.nx * std::floor(u / fd.nx);
        v -= fd.ny * std::floor(v / fd.ny);
      }
      // The height first: most samples are hidden, and only the visible need a colour.
      const Level* la = &levels_[0];
      const Level* lb = la;
      float frac = 0;
      double sa = 1;
      if constexpr (kMip) {
        // The level whose texels match the larger of the step and a pixel's width.
        const double footprint = std::max(dz, z * inv_f) * inv_cell;
        while (footprint >= next_at[level]) ++level;
        sa = scale[level];
        la = &levels_[static_cast<size_t>(level)];
        if (level < top_level) {
          // Blended with the next level over the upper half of the level's range only:
          // continuous (no pop), and half the samples need one level.
          frac = static_cast<float>(std::clamp(2 * (footprint * sa - 1) - 1, 0.0, 1.0));
          lb = la + 1;
        }
      }
      const Bilinear<M> ba(*la, u * sa - 0.5 + 0.5 * sa, v * sa - 0.5 + 0.5 * sa);
      const Texel &a00 = la->at(ba.i0, ba.k0), &a10 = la->at(ba.i1, ba.k0), &a01 = la->at(ba.i0, ba.k1),
                  &a11 = la->at(ba.i1, ba.k1);
      float h = (a00.h * (1 - ba.fu) + a10.h * ba.fu) * (1 - ba.fv) + (a01.h * (1 - ba.fu) + a11.h * ba.fu) * ba.fv;
      Bilinear<M> bb;
      if (kMip && frac > 0) {
        const double sb = 0.5 * sa;
        bb = Bilinear<M>(*lb, u * sb - 0.5 + 0.5 * sb, v * sb - 0.5 + 0.5 * sb);
        const float hb = (lb->at(bb.i0, bb.k0).h * (1 - bb.fu) + lb->at(bb.i1, bb.k0).h * bb.fu) * (1 - bb.fv) +
                         (lb->at(bb.i0, bb.k1).h * (1 - bb.fu) + lb->at(bb.i1, bb.k1).h * bb.fu) * bb.fv;
        h += (hb - h) * frac;
      }
      // Row whose centre the projected height reaches; pixels with centres at or below it are terrain.
      const double y = horizon + (eye_z - h) * fz;
      const int row = y <= 0.5 ? 0 : (y >= height + 0.5 ? height : static_cast<int>(std::ceil(y - 0.5)));
      if (row < ybuf) {
        uint32_t color;
        if constexpr (kMip) {
          // Bilinear in each level, blended between the two: weights summing to 256.
          ColorSum sum;
          const float wa = 256.0f * (1 - frac);
          const auto w_of = [](float w) { return static_cast<uint32_t>(std::lrint(w)); };  // w >= 0
          const uint32_t ta = w_of(wa);
          const uint32_t w00 = w_of(wa * (1 - ba.fu) * (1 - ba.fv)), w10 = w_of(wa * ba.fu * (1 - ba.fv)),
                         w01 = w_of(wa * (1 - ba.fu) * ba.fv);
          sum.add(a00.rgba, w00);
          sum.add(a10.rgba, w10);
          sum.add(a01.rgba, w01);
          sum.add(a11.rgba, ta - std::min(ta, w00 + w10 + w01));
          if (frac > 0) {
            const uint32_t tb = 256 - ta;
            const float wb = static_cast<float>(tb);
            const uint32_t v00 = w_of(wb * (1 - bb.fu) * (1 - bb.fv)), v10 = w_of(wb * bb.fu * (1 - bb.fv)),
                           v01 = w_of(wb * (1 - bb.fu) * bb.fv);
            sum.add(lb->at(bb.i0, bb.k0).rgba, v00);
            sum.add(lb->at(bb.i1, bb.k0).rgba, v10);
            sum.add(lb->at(bb.i0, bb.k1).rgba, v01);
            sum.add(lb->at(bb.i1, bb.k1).rgba, tb - std::min(tb, v00 + v10 + v01));
          }
          color = sum.get();
        } else {
          // Nearest colour, as the original did.
          color = la->at(ba.fu < 0.5f ? ba.i0 : ba.i1, ba.fv < 0.5f ? ba.k0 : ba.k1).rgba;
        }
        const double dist = z * hlen;
        if (dist > fog_from) {
          const float share = fog_share(dist, far);
          if (share > 0) color = lerp_rgba(color, haze, static_cast<uint32_t>(std::lrint(share * 256.0f)));
        }
        for (int r = row; r < ybuf; ++r) column[static_cast<size_t>(r) * width] = color;
        if constexpr (kDepth) {
          for (int r = row; r < ybuf; ++r) {
            const double yr = (r + 0.5 - horizon) * inv_f;
            depth[static_cast<size_t>(r) * width + c] = static_cast<float>(z * std::sqrt(hlen2 + yr * yr));
          }
        }
        ybuf = row;
      }
      z += dz;
      dz = step0 + lod * z;
    }
    ybufs[(c - c0) % kBlock] = ybuf;
    horizons[(c - c0) % kBlock] = horizon - 0.5;
    sky_scale[(c - c0) % kBlock] = kSkySteps / (f * hlen);
    // The sky above what was drawn, a row at a time over the block (contiguous writes).
    if ((c - c0) % kBlock == kBlock - 1 || c == c1 - 1) {
      const int first = c - (c - c0) % kBlock, n = c - first + 1;
      const int rows = *std::max_element(ybufs, ybufs + n);
      const uint32_t* const sky_table = sky_.data();  // hoisted: the stores below could alias the vector
      for (int r = 0; r < rows; ++r) {
        uint32_t* const line = rgba + static_cast<size_t>(r) * width + first;
        for (int k = 0; k < n; ++k) {
          if (r >= ybufs[k]) continue;
          // Elevation slope of the pixel's ray, in table steps.
          const double e = (horizons[k] - r) * sky_scale[k];
          const int index = e <= 0 ? 0 : static_cast<int>(std::min(e, static_cast<double>(kSkyMax * kSkySteps)));
          line[k] = sky_table[index];
          if constexpr (kDepth)
            depth[static_cast<size_t>(r) * width + first + k] = std::numeric_limits<float>::infinity();
        }
      }
    }
  }
}

}  // namespace raycast::terrain
