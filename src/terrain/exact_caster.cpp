#include "terrain/exact_caster.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace raycast::terrain {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The block of size s holding p, entered by a ray of direction d: a point on
// a boundary belongs to the block the ray goes into.
int64_t block_of(double p, double d, double s) {
  const double b = std::floor(p / s);
  int64_t i = static_cast<int64_t>(b);
  if (d < 0 && b * s == p) --i;
  return i;
}

// Which half of a block, split at `mid`, holds p (the same rule at the split).
int64_t child_of(double p, double d, double mid) { return (p > mid || (p == mid && d >= 0)) ? 1 : 0; }

template <TerrainOutside M>
int64_t sample_index(int64_t i, int64_t n) {
  if constexpr (M == TerrainOutside::kWrap)
    return wrap_index(i, n);
  else
    return clamp_index(i, n);
}

// Rays of a map with terrain everywhere (clamp, wrap) stop this many map
// diagonals away when nothing else bounds them (a level ray below the peaks).
constexpr double kFarDiagonals = 64;

}  // namespace

MaxMipmap::MaxMipmap(const HeightField& f, bool wrap) {
  mx_ = wrap ? f.nx : f.nx - 1;
  my_ = wrap ? f.ny : f.ny - 1;
  auto sample = [&](int64_t i, int64_t k) {
    return wrap ? f.at(static_cast<int>(wrap_index(i, f.nx)), static_cast<int>(wrap_index(k, f.ny)))
                : f.at(static_cast<int>(std::min<int64_t>(i, f.nx - 1)),
                       static_cast<int>(std::min<int64_t>(k, f.ny - 1)));
  };
  int w = mx_, h = my_;
  do {
    Level next;
    next.w = (w + 1) / 2;
    next.h = (h + 1) / 2;
    next.max.resize(static_cast<size_t>(next.w) * next.h);
    for (int bk = 0; bk < next.h; ++bk)
      for (int bi = 0; bi < next.w; ++bi) {
        float m = -std::numeric_limits<float>::infinity();
        if (levels_.empty()) {
          // Level 1 from the samples: cells 2bi, 2bi + 1 (those that exist) span samples 2bi .. 2bi + 2.
          const int i_end = std::min(2 * bi + 2, mx_), k_end = std::min(2 * bk + 2, my_);
          for (int k = 2 * bk; k <= k_end; ++k)
            for (int i = 2 * bi; i <= i_end; ++i) m = std::max(m, sample(i, k));
        } else {
          const Level& prev = levels_.back();
          for (int k = 2 * bk; k < std::min(2 * bk + 2, prev.h); ++k)
            for (int i = 2 * bi; i < std::min(2 * bi + 2, prev.w); ++i) m = std::max(m, prev.at(i, k));
        }
        next.max[static_cast<size_t>(bk) * next.w + bi] = m;
      }
    w = next.w;
    h = next.h;
    levels_.push_back(std::move(next));
  } while (w > 1 || h > 1);
}

template <TerrainOutside M>
int MaxMipmap::axis_blocks(int level, int64_t b, int cells, int blocks, int64_t out[4]) const {
  const int64_t s = int64_t{1} << level;
  const int64_t a = b * s, e = a + s - 1;
  if constexpr (M == TerrainOutside::kClamp) {
    // Outside, a cell repeats the edge cell's samples: bounded by the edge cell.
    out[0] = std::clamp<int64_t>(a, 0, cells - 1) >> level;
    out[1] = std::clamp<int64_t>(e, 0, cells - 1) >> level;
    return out[0] == out[1] ? 1 : 2;
  } else {
    if (s >= cells || blocks == 1) {
      out[0] = 0;
      return 1;
    }
    const int64_t a0 = wrap_index(a, cells), e0 = a0 + s - 1;
    out[0] = a0 >> level;
    if (e0 < cells) {
      out[1] = e0 >> level;
      return 2;
    }
    out[1] = (cells - 1) >> level;
    out[2] = 0;
    out[3] = (e0 - cells) >> level;
    return 4;
  }
}

template <TerrainOutside M>
float MaxMipmap::bound(int level, int64_t bi, int64_t bk) const {
  const Level& lv = levels_[static_cast<size_t>(level - 1)];
  if constexpr (M == TerrainOutside::kVoid) {
    if (bi < 0 || bk < 0 || bi >= lv.w || bk >= lv.h) return -std::numeric_limits<float>::infinity();
    return lv.at(bi, bk);
  } else {
    int64_t xs[4], ys[4];
    const int nxs = axis_blocks<M>(level, bi, mx_, lv.w, xs), nys = axis_blocks<M>(level, bk, my_, lv.h, ys);
    float m = -std::numeric_limits<float>::infinity();
    for (int a = 0; a < nys; ++a)
      for (int b = 0; b < nxs; ++b) m = std::max(m, lv.at(xs[b], ys[a]));
    return m;
  }
}

template float MaxMipmap::bound<TerrainOutside::kVoid>(int, int64_t, int64_t) const;
template float MaxMipmap::bound<TerrainOutside::kClamp>(int, int64_t, int64_t) const;
template float MaxMipmap::bound<TerrainOutside::kWrap>(int, int64_t, int64_t) const;

ExactCaster::ExactCaster(const HeightField& field, const MaxMipmap& mipmap, TerrainOutside outside)
    : field_(field), mipmap_(mipmap), outside_(outside) {}

CastHit ExactCaster::cast(const Vec3& o, const Vec3& d, double t_max, uint64_t* visits) const {
  uint64_t n = 0;
  CastHit h;
  switch (outside_) {
    case TerrainOutside::kVoid:
      h = cast_impl<TerrainOutside::kVoid>(o, d, t_max, n);
      break;
    case TerrainOutside::kClamp:
      h = cast_impl<TerrainOutside::kClamp>(o, d, t_max, n);
      break;
    case TerrainOutside::kWrap:
      h = cast_impl<TerrainOutside::kWrap>(o, d, t_max, n);
      break;
  }
  if (visits) *visits += n;
  return h;
}

// The patch of cell (ci, ck) against the ray over t in [ta, tb]. With the
// cell's corners h00, h10, h01, h11, the surface is
//   h(u, v) = h00 + b·u + c·v + e·u·v,  b = h10 − h00, c = h01 − h00, e = h00 − h10 − h01 + h11,
// and along the ray u = u0 + dx·s, v = v0 + dy·s, z = z0 + dz·s (s = t − ta),
// so z − h is the quadratic A·s² + B·s + C with
//   A = −e·dx·dy,  B = dz − (b·dx + c·dy + e·(u0·dy + v0·dx)),  C = z0 − h(u0, v0).
// The first s in [0, tb − ta] where it reaches zero is the hit.
template <TerrainOutside M>
bool ExactCaster::cell_hit(int64_t ci, int64_t ck, double ox, double oy, double oz, double dx, double dy,
                           double dz, double ta, double tb, CastHit& out) const {
  const HeightField& f = field_;
  int i0, i1, k0, k1;
  if constexpr (M == TerrainOutside::kVoid) {
    if (ci < 0 || ck < 0 || ci >= f.nx - 1 || ck >= f.ny - 1) return false;
    i0 = static_cast<int>(ci), i1 = i0 + 1, k0 = static_cast<int>(ck), k1 = k0 + 1;
  } else {
    i0 = static_cast<int>(sample_index<M>(ci, f.nx)), i1 = static_cast<int>(sample_index<M>(ci + 1, f.nx));
    k0 = static_cast<int>(sample_index<M>(ck, f.ny)), k1 = static_cast<int>(sample_index<M>(ck + 1, f.ny));
  }
  const double h00 = f.at(i0, k0), h10 = f.at(i1, k0), h01 = f.at(i0, k1), h11 = f.at(i1, k1);
  const double b = h10 - h00, c = h01 - h00, e = h00 - h10 - h01 + h11;
  const double u0 = ox + ta * dx - static_cast<double>(ci), v0 = oy + ta * dy - static_cast<double>(ck);
  const double z0 = oz + ta * dz;
  const double C = z0 - (h00 + b * u0 + c * v0 + e * u0 * v0);
  const double len = std::max(0.0, tb - ta);
  double s = kInf;
  if (C <= 0) {
    s = 0;  // already at or below the surface where the ray enters the cell
  } else {
    const double A = -e * dx * dy;
    const double B = dz - (b * dx + c * dy + e * (u0 * dy + v0 * dx));
    if (A == 0) {
      if (B < 0) s = -C / B;
    } else {
      const double disc = B * B - 4 * A * C;
      if (disc >= 0) {
        // The two roots without cancellation (Numerical Recipes §5.6).
        const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));
        const double r1 = q / A, r2 = q != 0 ? C / q : kInf;
        const double lo = std::min(r1, r2), hi = std::max(r1, r2);
        s = lo >= 0 ? lo : (hi >= 0 ? hi : kInf);
      }
    }
    if (!(s <= len)) return false;
  }
  out.hit = true;
  out.t = ta + s;
  const double u = std::clamp(u0 + dx * s, 0.0, 1.0), v = std::clamp(v0 + dy * s, 0.0, 1.0);
  const double gx = (b + e * v) / f.cell_x, gy = (c + e * u) / f.cell_y;
  const double inv = 1 / std::sqrt(gx * gx + gy * gy + 1);
  out.nx = -gx * inv;
  out.ny = -gy * inv;
  out.nz = inv;
  return true;
}

template <TerrainOutside M>
CastHit ExactCaster::cast_impl(const Vec3& o, const Vec3& d, double t_max, uint64_t& visits) const {
  const HeightField& f = field_;
  CastHit hit;
  const double ox = o.x / f.cell_x, oy = o.y / f.cell_y, oz = o.z;
  const double dx = d.x / f.cell_x, dy = d.y / f.cell_y, dz = d.z;
  double t0 = 0, t1 = t_max;
  // Above the highest sample nothing is hit.
  const double top_z = f.max_h;
  if (dz > 0)
    t1 = std::min(t1, (top_z - oz) / dz);
  else if (dz < 0)
    t0 = std::max(t0, (top_z - oz) / dz);
  else if (oz > top_z)
    return hit;
  if constexpr (M == TerrainOutside::kVoid) {
    // Only the map's rectangle holds terrain.
    auto slab = [&](double p, double dp, double hi) {
      if (dp == 0) {
        if (p < 0 || p > hi) t1 = -1;
        return;
      }
      double ta = (0 - p) / dp, tb = (hi - p) / dp;
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    };
    slab(ox, dx, mipmap_.cells_x());
    slab(oy, dy, mipmap_.cells_y());
  } else {
    const double diagonal = std::hypot(f.nx * f.cell_x, f.ny * f.cell_y);
    t1 = std::min(t1, kFarDiagonals * diagonal / std::max(length(d), 1e-300));
  }
  if (!(t0 <= t1)) return hit;

  const int top = mipmap_.top();
  int level = top;
  double s = std::ldexp(1.0, level);
  double t = t0;
  int64_t bi = block_of(ox + t * dx, dx, s), bk = block_of(oy + t * dy, dy, s);
  const double inv_dx = 1 / dx, inv_dy = 1 / dy;
  const int64_t step_i = dx > 0 ? 1 : -1, step_k = dy > 0 ? 1 : -1;
  for (;; ++visits) {
    const double tx = dx != 0 ? (static_cast<double>(dx > 0 ? bi + 1 : bi) * s - ox) * inv_dx : kInf;
    const double ty = dy != 0 ? (static_cast<double>(dy > 0 ? bk + 1 : bk) * s - oy) * inv_dy : kInf;
    const double t_exit = std::min(tx, ty);
    const double te = std::max(t, std::min(t_exit, t1));
    if (level == 0) {
      if (cell_hit<M>(bi, bk, ox, oy, oz, dx, dy, dz, t, te, hit)) return hit;
    } else {
      // The ray's lowest point over the block's stretch against the block's highest sample.
      const double z_low = oz + (dz < 0 ? te : t) * dz;
      if (z_low <= mipmap_.bound<M>(level, bi, bk)) {
        --level;
        s *= 0.5;
        bi = 2 * bi + child_of(ox + t * dx, dx, static_cast<double>(2 * bi + 1) * s);
        bk = 2 * bk + child_of(oy + t * dy, dy, static_cast<double>(2 * bk + 1) * s);
        continue;
      }
    }
    if (t_exit >= t1) return hit;
    t = std::max(t, t_exit);
    // Into the next block; up a level when that crossed the parent's edge too.
    bool crossed_parent;
    if (tx <= ty) {
      bi += step_i;
      crossed_parent = (bi & 1) == (step_i > 0 ? 0 : 1);
    } else {
      bk += step_k;
      crossed_parent = (bk & 1) == (step_k > 0 ? 0 : 1);
    }
    if (crossed_parent && level < top) {
      ++level;
      s *= 2;
      bi >>= 1;  // arithmetic shift: floor division by 2, negatives too
      bk >>= 1;
    }
  }
}

double surface_height(const HeightField& f, TerrainOutside outside, double u, double v) {
  if (!std::isfinite(u) || !std::isfinite(v)) return NAN;
  const int mx = f.nx - 1, my = f.ny - 1;
  double fi = std::floor(u), fk = std::floor(v);
  int64_t i = static_cast<int64_t>(fi), k = static_cast<int64_t>(fk);
  int64_t i0, i1, k0, k1;
  if (outside == TerrainOutside::kVoid) {
    if (u < 0 || v < 0 || u > mx || v > my) return NAN;
    if (i == mx) --i, fi -= 1;
    if (k == my) --k, fk -= 1;
    i0 = i, i1 = i + 1, k0 = k, k1 = k + 1;
  } else if (outside == TerrainOutside::kClamp) {
    i0 = clamp_index(i, f.nx), i1 = clamp_index(i + 1, f.nx), k0 = clamp_index(k, f.ny), k1 = clamp_index(k + 1, f.ny);
  } else {
    i0 = wrap_index(i, f.nx), i1 = wrap_index(i + 1, f.nx), k0 = wrap_index(k, f.ny), k1 = wrap_index(k + 1, f.ny);
  }
  const double a = u - fi, b = v - fk;
  const auto at = [&](int64_t x, int64_t y) { return static_cast<double>(f.at(static_cast<int>(x), static_cast<int>(y))); };
  return (at(i0, k0) * (1 - a) + at(i1, k0) * a) * (1 - b) + (at(i0, k1) * (1 - a) + at(i1, k1) * a) * b;
}

CastHit march_reference(const HeightField& f, TerrainOutside outside, const Vec3& o, const Vec3& d,
                        double t_max, double step) {
  auto gap = [&](double t) {
    const Vec3 p = o + t * d;
    const double h = surface_height(f, outside, p.x / f.cell_x, p.y / f.cell_y);
    return std::isnan(h) ? kInf : p.z - h;
  };
  CastHit hit;
  double prev_t = 0;
  if (gap(0) <= 0) {
    hit.hit = true;
    return hit;
  }
  for (int64_t n = 1;; ++n) {
    const double t = std::min(t_max, static_cast<double>(n) * step);
    const double g = gap(t);
    if (g <= 0) {
      double lo = prev_t, hi = t;
      // Where the previous point was outside the map, the edge is found the same way.
      for (int it = 0; it < 200 && hi - lo > 1e-15 * (1 + hi); ++it) {
        const double mid = 0.5 * (lo + hi);
        (gap(mid) <= 0 ? hi : lo) = mid;
      }
      hit.hit = true;
      hit.t = hi;
      return hit;
    }
    prev_t = t;
    if (t >= t_max) return hit;
  }
}

}  // namespace raycast::terrain
