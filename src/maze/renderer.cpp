// raycast maze — frames: one ray per screen column (walk.hpp) for the walls,
// then the floors and ceilings row by row, then nothing else: sprites are
// drawn per column against the column's depth buffer.
//
// Vertically a pixel row y has the slope s(y) = (horizon - (y + 0.5)) / f
// (square pixels, f = (W/2) / tan(hfov/2), looking up or down by moving the
// horizon: shearing). A surface visible over the slopes (lo, hi] covers the
// rows whose slope lies in it, so neighbouring surfaces share no row and
// leave none out.
//
// Floors and ceilings row by row (the method of the games' "floor casting",
// as described in Permadi's "Ray-Casting Tutorial" and Vandevenne's
// "Raycasting II: Floor and Ceiling"; the code is ours): every pixel of a
// row that shows a floor at one height z lies at the same distance
// t = (z - eye) f / (horizon - y - 0.5), and the floor point it shows,
// eye + t (dir + camera_x plane), is linear in the column, so the texture
// coordinates step by a constant across the row: an add per pixel, no
// division. The frame is cut into tiles of 64 columns. In a tile the
// columns are walked first: walls, sky and every floor or ceiling that is
// not at the reference heights (the eye cell's floor and ceiling) are
// painted per column, and the reference floors and ceilings are only
// marked, one bit a pixel in a 64-bit word a row (kept as toggles at each
// run's ends, so marking costs two XORs a run, not one a pixel). The rows of
// the tile then paint the marked runs, and last the sprites are drawn per
// column over the finished tile, against the column's depth (the marked
// rows' depth filled in from the rows' distances where a sprite tests it).
//
// The texture coordinates of a row are 32.32 fixed point (int64) in cells:
// cell = fx >> 32, texel = (fx >> (32 - log2 width)) & (width - 1); the
// row-major power-of-two copies of the floor textures are made per frame.
#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>

#include "maze/walk.hpp"
#include "raycast/error.hpp"
#include "raycast/maze.hpp"

namespace raycast::maze {

namespace {

constexpr int kShadeSteps = 16;  // shade table entries per unit of distance
constexpr int kShadeSize = 64 * kShadeSteps;
constexpr int kTile = 64;            // columns of a tile: one bit each in a row's mask word
constexpr int kMaxDeferred = 32;     // marked runs a column keeps; more are painted at once
constexpr double kOne = 4294967296.0;  // 2^32: the fixed point of the row coordinates

// Multiplies the colour channels by s / 256 (alpha kept).
inline uint32_t shaded(uint32_t c, uint32_t s) {
  const uint32_t rb = ((c & 0x00ff00ffu) * s >> 8) & 0x00ff00ffu;
  const uint32_t g = ((c & 0x0000ff00u) * s >> 8) & 0x0000ff00u;
  return rb | g | 0xff000000u;
}

struct ProjectedSprite {
  double ty;         // perpendicular distance
  double cx0, cx1;   // camera_x range it covers
  double z0, z1;     // bottom and top heights
  double tx_scaled;  // tx * |plane|: the centre's lateral offset scaled to world units at ty
  double size;
  int texture;
  int y0, y1;  // the rows it covers
  const std::pair<int16_t, int16_t>* opaque;  // by texture column: its opaque texels [first, last + 1)
};

// One row of the reference floor (below the horizon) or ceiling (above).
struct RowCast {
  int64_t fx0 = 0, fy0 = 0, dfx = 0, dfy = 0;  // 32.32 cells at column 0, and a column's step
  uint32_t shade = 0;
  float depth = 0;
  bool ok = false;  // the row can be cast (a reference surface, a finite distance)
  bool floor = false;
};

// The reference surface of a row cast: the row-major power-of-two textures by
// texture index (a texture of another size: any one, never drawn but at a
// rounding), and which of them are the reference size.
struct RowSurface {
  bool enabled = false;
  double z = 0;
  int lw = 0, lh = 0;  // log2 of the texture size
  std::vector<const uint32_t*> texels;
  std::vector<uint8_t> matches;
};

struct FrameSetup {
  const Map* map;
  int width, height;
  double px, py, eye, f, horizon;
  const double* inv_row;  // f / (horizon - y - 0.5)
  const uint32_t* shade;  // 256 / (1 + fog t), by t * kShadeSteps
  const std::vector<ProjectedSprite>* sprites;
  double plane_len;
  const RowCast* row;
  const RowSurface* floor;
  const RowSurface* ceiling;
  bool keep_depth;

  uint32_t shade_at(double t) const {
    const double k = t * kShadeSteps;
    return shade[k < kShadeSize - 1 ? static_cast<int>(k) : kShadeSize - 1];
  }
  // Rows whose slope lies in (lo, hi]: [y0, y1).
  void rows(double lo, double hi, int& y0, int& y1) const {
    const double a = std::ceil(horizon - 0.5 - hi * f), b = std::ceil(horizon - 0.5 - lo * f);
    y0 = a < 0 ? 0 : (a > height ? height : static_cast<int>(a));
    y1 = b < 0 ? 0 : (b > height ? height : static_cast<int>(b));
  }
};

// The texel a reference floor or ceiling shows at the 32.32 point (fx, fy).
// The cell is clamped into the map (a point on the map's edge, rounded out).
inline uint32_t surface_texel(const RowSurface& s, const Cell* cells, int mw, int mh, bool floor, int64_t fx,
                              int64_t fy) {
  const unsigned ix = std::min(static_cast<unsigned>(fx >> 32), static_cast<unsigned>(mw - 1));
  const unsigned iy = std::min(static_cast<unsigned>(fy >> 32), static_cast<unsigned>(mh - 1));
  const Cell& c = cells[static_cast<size_t>(iy) * static_cast<size_t>(mw) + ix];
  const uint32_t* tex = s.texels[static_cast<size_t>(floor ? c.floor_texture : c.ceiling_texture)];
  const unsigned u = static_cast<unsigned>(fx >> (32 - s.lw)) & ((1u << s.lw) - 1);
  const unsigned v = static_cast<unsigned>(fy >> (32 - s.lh)) & ((1u << s.lh) - 1);
  return tex[v << s.lw | u];
}

// Paints pixels [a, b) of a row (frame columns) from the row's cast.
void paint_row_run(const FrameSetup& s, const RowCast& r, uint32_t* out, int a, int b) {
  const RowSurface& surf = r.floor ? *s.floor : *s.ceiling;
  const Cell* cells = s.map->cells.data();
  const int mw = s.map->width, mh = s.map->height;
  int64_t fx = r.fx0 + a * r.dfx, fy = r.fy0 + a * r.dfy;
  const uint32_t shade = r.shade;
  for (int x = a; x < b; ++x, fx += r.dfx, fy += r.dfy)
    out[x] = shaded(surface_texel(surf, cells, mw, mh, r.floor, fx, fy), shade);
}

// The same with one texture for the whole run (the common case: one floor
// texture). The texture repeats every cell, so only the fraction, the low
// 32 bits of the 32.32 coordinates, matters: u = frac >> (32 - log2 width).
void paint_row_run_one(const RowSurface& surf, const uint32_t* tex, const RowCast& r, uint32_t* out, int a, int b) {
  auto fx = static_cast<uint32_t>(r.fx0 + a * r.dfx), fy = static_cast<uint32_t>(r.fy0 + a * r.dfy);
  const auto dfx = static_cast<uint32_t>(r.dfx), dfy = static_cast<uint32_t>(r.dfy);
  const int sx = 32 - surf.lw, sy = 32 - surf.lh, lw = surf.lw;
  const uint32_t shade = r.shade;
  for (int x = a; x < b; ++x, fx += dfx, fy += dfy) out[x] = shaded(tex[(fy >> sy) << lw | fx >> sx], shade);
}

#if defined(__x86_64__) && defined(__GNUC__)
// paint_row_run_one with AVX2, eight pixels at a time (the texels gathered,
// the channels multiplied as 16-bit lanes: the same bytes as shaded()).
// Chosen at run time where the CPU has AVX2.
__attribute__((target("avx2"))) void paint_row_run_one_avx2(const RowSurface& surf, const uint32_t* tex,
                                                            const RowCast& r, uint32_t* out, int a, int b) {
  auto fx = static_cast<uint32_t>(r.fx0 + a * r.dfx), fy = static_cast<uint32_t>(r.fy0 + a * r.dfy);
  const auto dfx = static_cast<uint32_t>(r.dfx), dfy = static_cast<uint32_t>(r.dfy);
  const int sx = 32 - surf.lw, sy = 32 - surf.lh, lw = surf.lw;
  int x = a;
  if (b - x >= 8) {
    const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    __m256i vx = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(fx)),
                                  _mm256_mullo_epi32(lane, _mm256_set1_epi32(static_cast<int>(dfx))));
    __m256i vy = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(fy)),
                                  _mm256_mullo_epi32(lane, _mm256_set1_epi32(static_cast<int>(dfy))));
    const __m256i step_x = _mm256_set1_epi32(static_cast<int>(dfx * 8)), step_y = _mm256_set1_epi32(static_cast<int>(dfy * 8));
    const __m128i shift_x = _mm_cvtsi32_si128(sx), shift_y = _mm_cvtsi32_si128(sy), shift_w = _mm_cvtsi32_si128(lw);
    const __m256i shade = _mm256_set1_epi16(static_cast<int16_t>(r.shade));
    const __m256i alpha = _mm256_set1_epi32(static_cast<int>(0xff000000u)), zero = _mm256_setzero_si256();
    const int* base = reinterpret_cast<const int*>(tex);
    for (; b - x >= 8; x += 8) {
      const __m256i index =
          _mm256_or_si256(_mm256_sll_epi32(_mm256_srl_epi32(vy, shift_y), shift_w), _mm256_srl_epi32(vx, shift_x));
      const __m256i texels = _mm256_i32gather_epi32(base, index, 4);
      const __m256i lo = _mm256_srli_epi16(_mm256_mullo_epi16(_mm256_unpacklo_epi8(texels, zero), shade), 8);
      const __m256i hi = _mm256_srli_epi16(_mm256_mullo_epi16(_mm256_unpackhi_epi8(texels, zero), shade), 8);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + x), _mm256_or_si256(_mm256_packus_epi16(lo, hi), alpha));
      vx = _mm256_add_epi32(vx, step_x);
      vy = _mm256_add_epi32(vy, step_y);
    }
    fx += dfx * static_cast<uint32_t>(x - a);
    fy += dfy * static_cast<uint32_t>(x - a);
  }
  const uint32_t s = r.shade;
  for (; x < b; ++x, fx += dfx, fy += dfy) out[x] = shaded(tex[(fy >> sy) << lw | fx >> sx], s);
}
const bool kHaveAvx2 = [] {
  __builtin_cpu_init();  // static initialisers may run before libgcc's
  return __builtin_cpu_supports("avx2") != 0;
}();
#endif

struct Run {
  int y0, y1;
};

// Paints one column as the walk reports its surfaces.
struct ColumnPainter {
  const FrameSetup& s;
  uint32_t* pixels;  // this column's first pixel; rows are `stride` apart
  float* depth;      // this column's depth, row by row
  double rx, ry;
  size_t stride;
  int screen_column;
  Run* deferred;  // kMaxDeferred of them
  int n_deferred = 0;
  bool need_depth = true;  // false: nothing reads this column's depth
  int16_t floor_tex = -1, ceiling_tex = -1;  // the one texture of the marked runs; -2: several

  // A floor or ceiling at height z: each row's distance from its slope.
  void flat(const Texture& tex, double z, double ta, double tb, double lo, double hi) {
    int y0, y1;
    s.rows(lo, hi, y0, y1);
    const double dz = z - s.eye;
    const int tw = tex.width, th = tex.height;
    const bool pow2 = (tw & (tw - 1)) == 0 && (th & (th - 1)) == 0;
    const uint32_t* texels = tex.texels.data();
    for (int y = y0; y < y1; ++y) {
      double t = dz * s.inv_row[y];
      t = t < ta ? ta : (t > tb ? tb : t);  // the rounding of a row's slope stays in the span
      const double wx = s.px + t * rx, wy = s.py + t * ry;
      int u = static_cast<int>(wx * tw), v = static_cast<int>(wy * th);
      if (pow2) {
        u &= tw - 1;
        v &= th - 1;
      } else {
        u = ((u % tw) + tw) % tw;
        v = ((v % th) + th) % th;
      }
      pixels[static_cast<size_t>(y) * stride] =
          shaded(texels[static_cast<size_t>(u) * static_cast<size_t>(th) + static_cast<size_t>(v)], s.shade_at(t));
      if (need_depth) depth[y] = static_cast<float>(t);
    }
  }
  // Rows [y0, y1) of a reference surface, painted here with the rows' formula
  // (the same bytes as the row pass; for a column with more runs than it keeps).
  void cast_rows_here(int y0, int y1) {
    const Cell* cells = s.map->cells.data();
    const int mw = s.map->width, mh = s.map->height;
    for (int y = y0; y < y1; ++y) {
      const RowCast& r = s.row[y];
      const int64_t fx = r.fx0 + screen_column * r.dfx, fy = r.fy0 + screen_column * r.dfy;
      pixels[static_cast<size_t>(y) * stride] =
          shaded(surface_texel(r.floor ? *s.floor : *s.ceiling, cells, mw, mh, r.floor, fx, fy), r.shade);
      if (need_depth) depth[y] = r.depth;
    }
  }
  // A reference surface's rows: marked for the row pass (merged with the last run when they touch).
  bool defer(const RowSurface& surf, int16_t tex, int16_t& one, double lo, double hi) {
    if (!surf.enabled || !surf.matches[static_cast<size_t>(tex)]) return false;
    int y0, y1;
    s.rows(lo, hi, y0, y1);
    if (y0 >= y1) return true;
    if (!s.row[y0].ok || !s.row[y1 - 1].ok) return false;
    one = one == -1 ? tex : (one == tex ? one : int16_t{-2});
    if (n_deferred > 0) {
      Run& last = deferred[n_deferred - 1];
      if (last.y0 == y1) {
        last.y0 = y0;
        return true;
      }
      if (last.y1 == y0) {
        last.y1 = y1;
        return true;
      }
    }
    if (n_deferred == kMaxDeferred) {
      cast_rows_here(y0, y1);
      return true;
    }
    deferred[n_deferred++] = {y0, y1};
    return true;
  }
  void floor(const Cell& c, double z, double ta, double tb, double lo, double hi) {
    if (z == s.floor->z && defer(*s.floor, c.floor_texture, floor_tex, lo, hi)) return;
    flat(s.map->textures[static_cast<size_t>(c.floor_texture)], z, ta, tb, lo, hi);
  }
  void ceiling(const Cell& c, double z, double ta, double tb, double lo, double hi) {
    if (z == s.ceiling->z && defer(*s.ceiling, c.ceiling_texture, ceiling_tex, lo, hi)) return;
    flat(s.map->textures[static_cast<size_t>(c.ceiling_texture)], z, ta, tb, lo, hi);
  }
  void face(const detail::Face& f) {
    if (!(f.hi > f.lo)) return;
    int y0, y1;
    s.rows(f.lo, f.hi, y0, y1);
    if (y0 >= y1) return;
    const int index = f.upper ? f.cell->ceiling_texture : (f.wall ? f.cell->wall_texture : f.cell->floor_texture);
    const Texture& tex = s.map->textures[static_cast<size_t>(index)];
    const int tw = tex.width, th = tex.height;
    // Not mirrored: u grows to the right on the screen.
    double u = f.hit.u;
    if ((f.hit.side == Side::kX && rx < 0) || (f.hit.side == Side::kY && ry > 0)) u = 1 - u;
    int tu = static_cast<int>(u * tw);
    tu = tu < 0 ? 0 : (tu >= tw ? tw - 1 : tu);
    if (f.hit.side == Side::kDoor) {  // the panel slides with the door
      tu = static_cast<int>((f.hit.u - f.cell->open) * tw);
      tu = tu < 0 ? 0 : (tu >= tw ? tw - 1 : tu);
    }
    const uint32_t* column = tex.texels.data() + static_cast<size_t>(tu) * static_cast<size_t>(th);
    const double t = f.hit.distance;
    uint32_t shade = s.shade_at(t);
    if (f.hit.side == Side::kY || (f.hit.side == Side::kDoor && !f.cell->door_along_y)) shade = shade * 3 / 4;
    // v = (top - z) th, linear in the row.
    const double dv = t / s.f * th;
    double v = (f.z1 - s.eye - (s.horizon - 0.5 - y0) * t / s.f) * th;
    if (need_depth) std::fill(depth + y0, depth + y1, static_cast<float>(t));
    uint32_t* out = pixels + static_cast<size_t>(y0) * stride;
    if ((th & (th - 1)) == 0 && th <= 256 && y1 - y0 > th) {
      // A near wall: its texture column shaded once, then a load and a store a pixel.
      std::array<uint32_t, 256> lit;
      for (int k = 0; k < th; ++k) lit[static_cast<size_t>(k)] = shaded(column[k], shade);
      const unsigned mask = static_cast<unsigned>(th - 1);
      for (int y = y0; y < y1; ++y, v += dv, out += stride) {
        const int tv = static_cast<int>(v);
        *out = lit[static_cast<unsigned>(tv < 0 ? 0 : tv) & mask];
      }
      return;
    }
    const bool pow2 = (th & (th - 1)) == 0;
    for (int y = y0; y < y1; ++y, v += dv, out += stride) {
      int tv = static_cast<int>(v);
      tv = tv < 0 ? 0 : tv;
      tv = pow2 ? tv & (th - 1) : tv % th;
      *out = shaded(column[tv], shade);
    }
  }
  void nothing(double lo, double hi) {
    int y0, y1;
    s.rows(lo, hi, y0, y1);
    for (int y = y0; y < y1; ++y) pixels[static_cast<size_t>(y) * stride] = s.map->sky;
    if (need_depth) std::fill(depth + y0, depth + y1, std::numeric_limits<float>::infinity());
  }

  // The marked rows' depth in rows [y0, y1) (the sprites test it).
  void deferred_depth(int y0 = 0, int y1 = std::numeric_limits<int>::max()) {
    for (int k = 0; k < n_deferred; ++k) {
      const int a = std::max(y0, deferred[k].y0), b = std::min(y1, deferred[k].y1);
      for (int y = a; y < b; ++y) depth[y] = s.row[y].depth;
    }
  }
  // The sprites over this column, far to near, where they are nearer than
  // what is drawn (the marked rows painted and their depth filled in).
  void sprites(double camera_x) {
    int filled0 = 0, filled1 = 0;  // the rows whose marked depth is filled in (all with keep_depth)
    if (s.keep_depth) filled1 = s.height;
    for (const ProjectedSprite& p : *s.sprites) {
      if (!(camera_x >= p.cx0 && camera_x < p.cx1)) continue;
      const Texture& tex = s.map->textures[static_cast<size_t>(p.texture)];
      const int tw = tex.width, th = tex.height;
      int tu = static_cast<int>(((camera_x * p.ty * s.plane_len - p.tx_scaled) / p.size + 0.5) * tw);
      tu = tu < 0 ? 0 : (tu >= tw ? tw - 1 : tu);
      // Only the rows of the column's opaque texels (a row more each side for the roundings).
      const auto [va, vb] = p.opaque[tu];
      if (va >= vb) continue;
      const double dv = p.ty / s.f / p.size * th;
      const double v0 = (p.z1 - s.eye - (s.horizon - 0.5 - p.y0) * p.ty / s.f) / p.size * th;
      const auto row_of = [](double k) { return static_cast<int>(std::clamp(k, -1e8, 1e8)); };
      const int y0 = std::max(p.y0, p.y0 + row_of(std::floor((va - v0) / dv)) - 1);
      const int y1 = std::min(p.y1, p.y0 + row_of(std::ceil((vb - v0) / dv)) + 1);
      if (y0 >= y1) continue;
      if (filled0 >= filled1) {
        deferred_depth(y0, y1);
        filled0 = y0;
        filled1 = y1;
      } else {  // grow the filled rows to cover [y0, y1): what lies between is filled too
        if (y0 < filled0) deferred_depth(y0, filled0);
        if (y1 > filled1) deferred_depth(filled1, y1);
        filled0 = std::min(filled0, y0);
        filled1 = std::max(filled1, y1);
      }
      const uint32_t* column = tex.texels.data() + static_cast<size_t>(tu) * static_cast<size_t>(th);
      const float d = static_cast<float>(p.ty);
      const uint32_t shade = s.shade_at(p.ty);
      if (th <= 256 && y1 - y0 > th) {
        // A near sprite: its texture column shaded once; 0 marks a
        // transparent texel (a shaded one has alpha 255).
        std::array<uint32_t, 256> lit;
        for (int k = 0; k < th; ++k)
          lit[static_cast<size_t>(k)] = (column[k] >> 24) < 128 ? 0 : shaded(column[k], shade);
        for (int y = y0; y < y1; ++y) {
          if (!(d < depth[y])) continue;
          const int tv = static_cast<int>(v0 + (y - p.y0) * dv);
          const uint32_t texel = lit[static_cast<size_t>(tv < 0 ? 0 : (tv >= th ? th - 1 : tv))];
          if (texel == 0) continue;
          pixels[static_cast<size_t>(y) * stride] = texel;
          depth[y] = d;
        }
        continue;
      }
      for (int y = y0; y < y1; ++y) {
        if (!(d < depth[y])) continue;
        const double v = v0 + (y - p.y0) * dv;
        int tv = static_cast<int>(v);
        tv = tv < 0 ? 0 : (tv >= th ? th - 1 : tv);
        const uint32_t texel = column[tv];
        if ((texel >> 24) < 128) continue;  // transparent (Wolfenstein's binary mask)
        pixels[static_cast<size_t>(y) * stride] = shaded(texel, shade);
        depth[y] = d;
      }
    }
  }
};

// A surface of the rows: the reference height and the textures that match its size.
void row_surface(const Map& map, double z, int16_t reference, std::vector<std::vector<uint32_t>>& rows,
                 RowSurface& out) {
  const Texture& ref = map.textures[static_cast<size_t>(reference)];
  const auto pow2 = [](int n) { return n >= 2 && n <= 4096 && (n & (n - 1)) == 0; };
  out.z = z;
  out.enabled = pow2(ref.width) && pow2(ref.height);
  if (!out.enabled) return;
  out.lw = std::countr_zero(static_cast<unsigned>(ref.width));
  out.lh = std::countr_zero(static_cast<unsigned>(ref.height));
  out.texels.assign(map.textures.size(), nullptr);
  out.matches.assign(map.textures.size(), 0);
  for (size_t k = 0; k < map.textures.size(); ++k) {
    const Texture& t = map.textures[k];
    if (t.width != ref.width || t.height != ref.height) continue;
    if (rows[k].empty()) {  // row-major: texel (u, v) at v * width + u
      rows[k].resize(t.texels.size());
      for (int v = 0; v < t.height; ++v)
        for (int u = 0; u < t.width; ++u)
          rows[k][static_cast<size_t>(v) * static_cast<size_t>(t.width) + static_cast<size_t>(u)] = t.at(u, v);
    }
    out.texels[k] = rows[k].data();
    out.matches[k] = 1;
  }
  const uint32_t* any = out.texels[static_cast<size_t>(reference)];
  for (const uint32_t*& p : out.texels)
    if (!p) p = any;
}

}  // namespace

void render(const Map& map, const View& view, int width, int height, Frame& frame) {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
    throw Error("maze: the frame size must be 1 to 16384 pixels a side");
  if (!(view.hfov > 0 && view.hfov < 180)) throw Error("maze: the horizontal field of view must be in (0, 180)");
  if (!(std::abs(view.pitch) < 85)) throw Error("maze: the pitch must be in (-85, 85) degrees");
  const int ci = static_cast<int>(std::floor(view.x)), cj = static_cast<int>(std::floor(view.y));
  if (!std::isfinite(view.x) || !std::isfinite(view.y) || !map.inside(ci, cj))
    throw Error(fmt::format("maze: the eye {},{} is outside the {}x{} map", view.x, view.y, map.width, map.height));
  if (map.at(ci, cj).kind == CellKind::kSolid)
    throw Error(fmt::format("maze: the eye {},{} is inside a wall (cell {},{})", view.x, view.y, ci, cj));

  frame.width = width;
  frame.height = height;
  const size_t n = static_cast<size_t>(width) * static_cast<size_t>(height);
  frame.rgba.resize(n);
  if (frame.keep_depth) frame.depth.resize(n);
  else frame.depth.clear();

  const double k = std::tan(view.hfov * std::numbers::pi / 360);
  const double f = (width / 2.0) / k;
  const double horizon = height / 2.0 + f * std::tan(view.pitch * std::numbers::pi / 180);
  std::vector<double> inv_row(static_cast<size_t>(height));
  for (int y = 0; y < height; ++y) inv_row[static_cast<size_t>(y)] = f / (horizon - y - 0.5);
  uint32_t shade[kShadeSize];
  for (int s = 0; s < kShadeSize; ++s) {
    const double t = (s + 0.5) / kShadeSteps;
    shade[s] = static_cast<uint32_t>(std::lround(256 / (1 + map.fog * t)));
  }
  const double eye = eye_height(map, view.x, view.y);

  const double theta = view.heading * std::numbers::pi / 180;
  const double dx = std::cos(theta), dy = std::sin(theta);
  const double plx = -dy * k, ply = dx * k;

  // The rows' reference surfaces: the eye cell's floor and ceiling.
  const Cell& eye_cell = map.at(ci, cj);
  std::vector<std::vector<uint32_t>> row_major(map.textures.size());
  RowSurface floor_surface, ceiling_surface;
  row_surface(map, eye_cell.floor, eye_cell.floor_texture, row_major, floor_surface);
  row_surface(map, eye_cell.ceiling, eye_cell.ceiling_texture, row_major, ceiling_surface);
  if (!(eye_cell.ceiling > eye)) ceiling_surface.enabled = false;
  std::vector<RowCast> rows(static_cast<size_t>(height));
  for (int y = 0; y < height; ++y) {
    RowCast& r = rows[static_cast<size_t>(y)];
    const double s = horizon - y - 0.5;
    r.floor = s < 0;
    const RowSurface& surf = r.floor ? floor_surface : ceiling_surface;
    if (s == 0 || !surf.enabled) continue;
    const double t = (surf.z - eye) * inv_row[static_cast<size_t>(y)];
    // The point of column c: eye + t (dir + ((2c + 1)/W - 1) plane).
    const double x0 = view.x + t * (dx + (1.0 / width - 1) * plx), y0 = view.y + t * (dy + (1.0 / width - 1) * ply);
    const double sx = t * plx * 2 / width, sy = t * ply * 2 / width;
    // Bounded so the 32.32 sums of the whole row stay far inside int64 (a
    // row this far is never marked: marked pixels lie in the map).
    if (!(t > 0 && t < 1e7 && std::abs(x0) < 1e8 && std::abs(y0) < 1e8 && std::abs(sx) * width < 1e8 &&
          std::abs(sy) * width < 1e8))
      continue;
    r.fx0 = std::llround(x0 * kOne);
    r.fy0 = std::llround(y0 * kOne);
    r.dfx = std::llround(sx * kOne);
    r.dfy = std::llround(sy * kOne);
    const double ks = t * kShadeSteps;
    r.shade = shade[ks < kShadeSize - 1 ? static_cast<int>(ks) : kShadeSize - 1];
    r.depth = static_cast<float>(t);
    r.ok = true;
  }

  // The sprites in camera space: d = ty dir + tx plane.
  std::vector<ProjectedSprite> sprites;
  sprites.reserve(map.sprites.size());
  for (const Sprite& sp : map.sprites) {
    const double ox = sp.x - view.x, oy = sp.y - view.y;
    const double det = plx * dy - dx * ply;  // = -k (never 0)
    const double tx = (dy * ox - dx * oy) / det;
    const double ty = (-ply * ox + plx * oy) / det;
    if (!(ty > 0.05)) continue;  // behind the eye or at it
    const double half = sp.size / 2 / k;
    const int si = static_cast<int>(std::floor(sp.x)), sj = static_cast<int>(std::floor(sp.y));
    const double z0 = map.inside(si, sj) ? map.at(si, sj).floor : 0;
    sprites.push_back(
        {ty, (tx - half) / ty, (tx + half) / ty, z0, z0 + sp.size, tx * k, sp.size, sp.texture, 0, 0, nullptr});
  }
  // The opaque extent of each column of the sprites' textures.
  std::vector<std::vector<std::pair<int16_t, int16_t>>> opaque(map.textures.size());
  for (ProjectedSprite& p : sprites) {
    std::vector<std::pair<int16_t, int16_t>>& o = opaque[static_cast<size_t>(p.texture)];
    if (o.empty()) {
      const Texture& t = map.textures[static_cast<size_t>(p.texture)];
      o.assign(static_cast<size_t>(t.width), {0, 0});
      for (int u = 0; u < t.width; ++u) {
        int first = -1, last = -1;
        for (int v = 0; v < t.height; ++v)
          if ((t.at(u, v) >> 24) >= 128) {
            if (first < 0) first = v;
            last = v;
          }
        if (first >= 0) o[static_cast<size_t>(u)] = {static_cast<int16_t>(first), static_cast<int16_t>(last + 1)};
      }
    }
    p.opaque = o.data();
  }
  std::stable_sort(sprites.begin(), sprites.end(),
                   [](const ProjectedSprite& a, const ProjectedSprite& b) { return a.ty > b.ty; });

  const FrameSetup setup{&map,         width,           height, view.x,          view.y,
                         eye,          f,               horizon, inv_row.data(),  shade,
                         &sprites,     k,               rows.data(), &floor_surface, &ceiling_surface,
                         frame.keep_depth};
  for (ProjectedSprite& p : sprites) setup.rows((p.z0 - eye) / p.ty, (p.z1 - eye) / p.ty, p.y0, p.y1);
  const double up0 = horizon / f, down0 = (horizon - height) / f;
  const int tiles = (width + kTile - 1) / kTile;
  const size_t stride = static_cast<size_t>(width);
  tbb::parallel_for(tbb::blocked_range<int>(0, tiles), [&](const tbb::blocked_range<int>& r) {
    // A column's depth is kept in the thread's own buffer (in L1: the
    // sprites test it) and copied into the frame only when asked for; the
    // tile's marks, a 64-bit word a row.
    thread_local std::vector<float> tile_depth;  // kTile columns of `height` each
    thread_local std::vector<Run> tile_runs;     // kMaxDeferred a column
    thread_local std::vector<uint64_t> toggles;  // a run [y0, y1) toggles its bit at y0 and at y1
    const size_t h = static_cast<size_t>(height);
    tile_depth.resize(kTile * h);
    tile_runs.resize(kTile * kMaxDeferred);
    toggles.assign(h + 1, 0);
    for (int tile = r.begin(); tile < r.end(); ++tile) {
      const int c0 = tile * kTile, c1 = std::min(width, c0 + kTile);
      int16_t floor_tex = -1, ceiling_tex = -1;
      const auto merge = [](int16_t& into, int16_t t) {
        if (t != -1) into = into == -1 ? t : (into == t ? into : int16_t{-2});
      };
      std::array<bool, kTile> sprited{};
      const auto painter = [&](int c, double rx, double ry) {
        return ColumnPainter{setup, frame.rgba.data() + c, tile_depth.data() + static_cast<size_t>(c - c0) * h,
                             rx, ry, stride, c, tile_runs.data() + static_cast<size_t>(c - c0) * kMaxDeferred};
      };
      std::array<int, kTile> runs{};
      for (int c = c0; c < c1; ++c) {
        const double camera_x = 2 * (c + 0.5) / width - 1;
        bool covered = false;
        for (const ProjectedSprite& sp : sprites) covered = covered || (camera_x >= sp.cx0 && camera_x < sp.cx1);
        sprited[static_cast<size_t>(c - c0)] = covered;
        double rx, ry;
        column_ray(view, c, width, rx, ry);
        ColumnPainter p = painter(c, rx, ry);
        p.need_depth = covered || frame.keep_depth;
        double down = down0, up = up0;
        if (detail::walk(map, view.x, view.y, rx, ry, eye, down, up, p)) p.nothing(down, up);
        if (frame.keep_depth) p.deferred_depth();  // else the sprites fill in what they test
        // A column's runs are disjoint: the rows' marks are the running XOR of the toggles.
        const uint64_t bit = uint64_t{1} << (c - c0);
        for (int q = 0; q < p.n_deferred; ++q) {
          toggles[static_cast<size_t>(p.deferred[q].y0)] ^= bit;
          toggles[static_cast<size_t>(p.deferred[q].y1)] ^= bit;
        }
        runs[static_cast<size_t>(c - c0)] = p.n_deferred;
        merge(floor_tex, p.floor_tex);
        merge(ceiling_tex, p.ceiling_tex);
      }
      // The marked runs, row by row.
      uint64_t marks = 0;
      toggles[static_cast<size_t>(height)] = 0;
      for (int y = 0; y < height; ++y) {
        marks ^= toggles[static_cast<size_t>(y)];
        toggles[static_cast<size_t>(y)] = 0;
        uint64_t bits = marks;
        if (bits == 0) continue;
        const RowCast& rc = rows[static_cast<size_t>(y)];
        const RowSurface& surf = rc.floor ? floor_surface : ceiling_surface;
        const int16_t one = rc.floor ? floor_tex : ceiling_tex;
        uint32_t* out = frame.rgba.data() + static_cast<size_t>(y) * stride;
        while (bits != 0) {
          const int a = std::countr_zero(bits);
          const int len = std::countr_one(bits >> a);
          bits = len + a >= 64 ? 0 : bits & ~(((uint64_t{1} << len) - 1) << a);
          if (one < 0) {
            paint_row_run(setup, rc, out, c0 + a, c0 + a + len);
            continue;
          }
#if defined(__x86_64__) && defined(__GNUC__)
          if (kHaveAvx2) {
            paint_row_run_one_avx2(surf, surf.texels[static_cast<size_t>(one)], rc, out, c0 + a, c0 + a + len);
            continue;
          }
#endif
          paint_row_run_one(surf, surf.texels[static_cast<size_t>(one)], rc, out, c0 + a, c0 + a + len);
        }
      }
      // The sprites, over the finished columns; then the depth, if asked for.
      for (int c = c0; c < c1; ++c) {
        if (!sprited[static_cast<size_t>(c - c0)]) continue;
        ColumnPainter p = painter(c, 0, 0);
        p.n_deferred = runs[static_cast<size_t>(c - c0)];
        p.sprites(2 * (c + 0.5) / width - 1);
      }
      if (frame.keep_depth)
        for (int c = c0; c < c1; ++c) {
          const float* column = tile_depth.data() + static_cast<size_t>(c - c0) * h;
          float* out = frame.depth.data() + c;
          for (size_t y = 0; y < h; ++y) out[y * stride] = column[y];
        }
    }
  });
}

std::vector<float> ray_depth(const Frame& frame, const View& view) {
  std::vector<float> out(frame.depth.size());
  const double k = std::tan(view.hfov * std::numbers::pi / 360);
  const double f = (frame.width / 2.0) / k;
  const double horizon = frame.height / 2.0 + f * std::tan(view.pitch * std::numbers::pi / 180);
  for (int c = 0; c < frame.width; ++c) {
    double rx, ry;
    column_ray(view, c, frame.width, rx, ry);
    const double r2 = rx * rx + ry * ry;
    for (int y = 0; y < frame.height; ++y) {
      const size_t at = static_cast<size_t>(y) * static_cast<size_t>(frame.width) + static_cast<size_t>(c);
      const double s = (horizon - y - 0.5) / f;
      out[at] = static_cast<float>(frame.depth[at] * std::sqrt(r2 + s * s));
    }
  }
  return out;
}

}  // namespace raycast::maze
