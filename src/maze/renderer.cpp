// raycast maze — frames: one ray per screen column (walk.hpp), textured
// walls, floors and ceilings painted as the walk meets them, then the
// sprites, far to near, tested against the depth buffer.
//
// Vertically a pixel row y has the slope s(y) = (horizon - (y + 0.5)) / f
// (square pixels, f = (W/2) / tan(hfov/2), looking up or down by moving the
// horizon: shearing). A surface visible over the slopes (lo, hi] covers the
// rows whose slope lies in it, so neighbouring surfaces share no row and
// leave none out.
#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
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
constexpr int kColumnsPerTask = 16;  // a task's columns share the cache lines of their rows

// Multiplies the colour channels by s / 256 (alpha kept).
inline uint32_t shaded(uint32_t c, uint32_t s) {
  const uint32_t rb = ((c & 0x00ff00ffu) * s >> 8) & 0x00ff00ffu;
  const uint32_t g = ((c & 0x0000ff00u) * s >> 8) & 0x0000ff00u;
  return rb | g | 0xff000000u;
}

struct ProjectedSprite {
  double ty;        // perpendicular distance
  double cx0, cx1;  // camera_x range it covers
  double z0, z1;    // bottom and top heights
  double tx_scaled;  // tx * |plane|: the centre's lateral offset scaled to world units at ty
  double size;
  int texture;
};

struct FrameSetup {
  const Map* map;
  int width, height;
  double px, py, eye, f, horizon;
  const double* inv_row;    // f / (horizon - y - 0.5)
  const uint32_t* shade;    // 256 / (1 + fog t), by t * kShadeSteps
  const std::vector<ProjectedSprite>* sprites;
  double plane_len;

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

// Paints one column as the walk reports its surfaces.
struct ColumnPainter {
  const FrameSetup& s;
  uint32_t* pixels;  // this column's first pixel; rows are `stride` apart
  float* depth;      // this column's depth, row by row
  double rx, ry;
  size_t stride;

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
      depth[y] = static_cast<float>(t);
    }
  }
  void floor(const Cell& c, double z, double ta, double tb, double lo, double hi) {
    flat(s.map->textures[static_cast<size_t>(c.floor_texture)], z, ta, tb, lo, hi);
  }
  void ceiling(const Cell& c, double z, double ta, double tb, double lo, double hi) {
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
    const bool pow2 = (th & (th - 1)) == 0;
    const float d = static_cast<float>(t);
    for (int y = y0; y < y1; ++y, v += dv) {
      int tv = static_cast<int>(v);
      tv = tv < 0 ? 0 : tv;
      tv = pow2 ? tv & (th - 1) : tv % th;
      pixels[static_cast<size_t>(y) * stride] = shaded(column[tv], shade);
      depth[y] = d;
    }
  }
  void nothing(double lo, double hi) {
    int y0, y1;
    s.rows(lo, hi, y0, y1);
    for (int y = y0; y < y1; ++y) {
      pixels[static_cast<size_t>(y) * stride] = s.map->sky;
      depth[y] = std::numeric_limits<float>::infinity();
    }
  }

  // The sprites over this column, far to near, where they are nearer than what is drawn.
  void sprites(double camera_x) {
    for (const ProjectedSprite& p : *s.sprites) {
      if (!(camera_x >= p.cx0 && camera_x < p.cx1)) continue;
      const Texture& tex = s.map->textures[static_cast<size_t>(p.texture)];
      const int tw = tex.width, th = tex.height;
      int tu = static_cast<int>(((camera_x * p.ty * s.plane_len - p.tx_scaled) / p.size + 0.5) * tw);
      tu = tu < 0 ? 0 : (tu >= tw ? tw - 1 : tu);
      const uint32_t* column = tex.texels.data() + static_cast<size_t>(tu) * static_cast<size_t>(th);
      int y0, y1;
      s.rows((p.z0 - s.eye) / p.ty, (p.z1 - s.eye) / p.ty, y0, y1);
      const double dv = p.ty / s.f / p.size * th;
      double v = (p.z1 - s.eye - (s.horizon - 0.5 - y0) * p.ty / s.f) / p.size * th;
      const float d = static_cast<float>(p.ty);
      const uint32_t shade = s.shade_at(p.ty);
      for (int y = y0; y < y1; ++y, v += dv) {
        if (!(d < depth[y])) continue;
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

  // The sprites in camera space: d = ty dir + tx plane.
  const double theta = view.heading * std::numbers::pi / 180;
  const double dx = std::cos(theta), dy = std::sin(theta);
  const double plx = -dy * k, ply = dx * k;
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
    sprites.push_back({ty, (tx - half) / ty, (tx + half) / ty, z0, z0 + sp.size, tx * k, sp.size, sp.texture});
  }
  std::stable_sort(sprites.begin(), sprites.end(),
                   [](const ProjectedSprite& a, const ProjectedSprite& b) { return a.ty > b.ty; });

  const FrameSetup setup{&map, width, height, view.x, view.y, eye, f, horizon, inv_row.data(), shade, &sprites, k};
  const double up0 = horizon / f, down0 = (horizon - height) / f;
  const int tasks = (width + kColumnsPerTask - 1) / kColumnsPerTask;
  const size_t rows = static_cast<size_t>(height);
  tbb::parallel_for(tbb::blocked_range<int>(0, tasks), [&](const tbb::blocked_range<int>& r) {
    // A column's depth is kept in the thread's own buffer (in L1: the
    // sprites test it) and copied into the frame only when asked for:
    // writing it there too doubled the frame's memory traffic.
    thread_local std::vector<float> column_depth;
    column_depth.resize(rows);
    for (int task = r.begin(); task < r.end(); ++task)
      for (int c = task * kColumnsPerTask; c < std::min(width, (task + 1) * kColumnsPerTask); ++c) {
        double rx, ry;
        column_ray(view, c, width, rx, ry);
        ColumnPainter p{setup, frame.rgba.data() + c, column_depth.data(), rx, ry, static_cast<size_t>(width)};
        double down = down0, up = up0;
        if (detail::walk(map, view.x, view.y, rx, ry, eye, down, up, p)) p.nothing(down, up);
        if (!sprites.empty()) p.sprites(2 * (c + 0.5) / width - 1);
        if (frame.keep_depth) {
          float* out = frame.depth.data() + c;
          for (size_t y = 0; y < rows; ++y) out[y * static_cast<size_t>(width)] = column_depth[y];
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
