// raycast maze — the column walk: Amanatides & Woo's DDA ("A Fast Voxel
// Traversal Algorithm for Ray Tracing", Eurographics 1987) through the map's
// cells, with a vertical window per column as in the Build and Doom engines'
// clip arrays (Roth's t[]/S[] list of crossings, kept only while visible).
//
// The window is a range of slopes s = (z - eye) / t, the vertical view of
// the column still to be filled: (down, up]. Every surface met (a floor, a
// ceiling, a wall face) covers a range of slopes; what of it lies inside the
// window is visible, and the window then shrinks past it. Floors shrink it
// from below, ceilings from above, a full-height wall closes it.
//
// Exactness: a crossing of the line x = k is t = (k - px) / rx, computed
// afresh at each step (no accumulated sums), so every distance is the
// correctly rounded quotient; ties (a cell corner) step in x first.
#pragma once

#include <cmath>
#include <limits>

#include "raycast/maze.hpp"

namespace raycast::maze::detail {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The slope of height dz seen at distance t (t = 0: straight up or down).
inline double slope(double dz, double t) {
  if (t > 0) return dz / t;
  return dz < 0 ? -kInf : (dz > 0 ? kInf : 0);
}

inline double frac(double v) { return v - std::floor(v); }

// A wall face, as the visitor sees it.
struct Face {
  Hit hit;
  double z0 = 0, z1 = 0;  // bottom and top
  double lo = 0, hi = 0;  // its visible slopes (lo, hi], inside the window
  const Cell* cell = nullptr;
  bool wall = true;  // false: the riser of a floor step or a lowered ceiling
  bool upper = false;
};

// The bottom of a cell's open space (a solid block's top) and its top.
inline double low_of(const Cell& c) { return c.kind == CellKind::kSolid ? c.height : c.floor; }
inline double high_of(const Cell& c) { return c.ceiling; }

// Where the ray meets the wall inside a thin, door or diagonal cell within
// [t_in, t_out]; false when it does not (or passes an open door's gap).
inline bool inner_wall(const Cell& c, int i, int j, double px, double py, double rx, double ry, double t_in,
                       double t_out, Hit& hit) {
  double t = kInf, u = 0;
  Side side = Side::kThin;
  switch (c.kind) {
    case CellKind::kThin: {
      const bool vertical = c.edge == Edge::kWest || c.edge == Edge::kEast;
      if (vertical) {
        if (rx == 0) return false;
        t = ((c.edge == Edge::kWest ? i : i + 1) - px) / rx;
        u = py + t * ry - j;
      } else {
        if (ry == 0) return false;
        t = ((c.edge == Edge::kNorth ? j : j + 1) - py) / ry;
        u = px + t * rx - i;
      }
      break;
    }
    case CellKind::kDoor: {
      side = Side::kDoor;
      if (c.door_along_y) {
        if (rx == 0) return false;
        t = (i + 0.5 - px) / rx;
        u = py + t * ry - j;
      } else {
        if (ry == 0) return false;
        t = (j + 0.5 - py) / ry;
        u = px + t * rx - i;
      }
      if (!(t >= t_in && t <= t_out)) return false;
      u = u < 0 ? 0 : (u >= 1 ? std::nextafter(1.0, 0.0) : u);
      if (u < c.open) return false;  // through the gap the slid panel leaves
      break;
    }
    case CellKind::kDiagonal: {
      side = Side::kDiagonal;
      // '/': x + y = i + j + 1; '\': x - y = i - j.
      const double denom = c.slash ? rx + ry : rx - ry;
      if (denom == 0) return false;
      t = c.slash ? (i + j + 1 - px - py) / denom : (i - j - px + py) / denom;
      u = px + t * rx - i;
      break;
    }
    default:
      return false;
  }
  if (!(t >= t_in && t <= t_out)) return false;
  u = u < 0 ? 0 : (u >= 1 ? std::nextafter(1.0, 0.0) : u);
  hit = Hit{i, j, side, t, u};
  return true;
}

// Walks the ray (px, py) + t (rx, ry) through the map with the window
// (down, up]. The visitor's calls, near to far:
//   floor(cell, z, t_a, t_b, lo, hi)    a floor at height z seen for t in [t_a, t_b]
//   ceiling(cell, z, t_a, t_b, lo, hi)  likewise
//   face(const Face&)                   a wall face (every wall; visible or not: lo >= hi)
// Returns true when the ray left the map with the window still open (the
// rest of the window, (down, up] as left here, sees nothing), false when
// the window closed.
template <class Visitor>
bool walk(const Map& m, double px, double py, double rx, double ry, double eye, double& down, double& up,
          Visitor& v) {
  int i = static_cast<int>(std::floor(px)), j = static_cast<int>(std::floor(py));
  if (!m.inside(i, j)) return true;
  const int sx = rx > 0 ? 1 : -1, sy = ry > 0 ? 1 : -1;
  double x_line = rx > 0 ? i + 1 : i, y_line = ry > 0 ? j + 1 : j;
  double t_in = 0;
  const Cell* c = &m.at(i, j);

  // Floor and ceiling of `cell` for t in [ta, tb].
  auto span = [&](const Cell& cell, double ta, double tb) {
    const double lo_z = low_of(cell), hi_z = high_of(cell);
    if (lo_z < eye) {
      const double sa = slope(lo_z - eye, ta), sb = slope(lo_z - eye, tb);
      const double a = sa > down ? sa : down, b = sb < up ? sb : up;
      if (b > a) v.floor(cell, lo_z, ta, tb, a, b);
      if (sb > down) down = sb;
    }
    if (hi_z > eye) {
      const double sa = slope(hi_z - eye, ta), sb = slope(hi_z - eye, tb);
      const double a = sb > down ? sb : down, b = sa < up ? sa : up;
      if (b > a) v.ceiling(cell, hi_z, ta, tb, a, b);
      if (sb < up) up = sb;
    }
    return up > down;
  };
  // A face from z0 to z1 at distance t that closes the window from below
  // (a wall, a riser) or from above (a lowered ceiling).
  auto face = [&](Face f, double t) {
    const double s0 = slope(f.z0 - eye, t), s1 = slope(f.z1 - eye, t);
    f.lo = s0 > down ? s0 : down;
    f.hi = s1 < up ? s1 : up;
    v.face(f);
    if (f.upper) {
      if (s0 < up) up = s0;
    } else if (s1 > down) {
      down = s1;
    }
    return up > down;
  };

  for (;;) {
    const double tx = rx != 0 ? (x_line - px) / rx : kInf;
    const double ty = ry != 0 ? (y_line - py) / ry : kInf;
    const bool step_x = tx <= ty;  // a corner: x first
    const double t_out = step_x ? tx : ty;
    if (c->kind == CellKind::kThin || c->kind == CellKind::kDoor || c->kind == CellKind::kDiagonal) {
      Hit h;
      if (inner_wall(*c, i, j, px, py, rx, ry, t_in, t_out, h)) {
        if (!span(*c, t_in, h.distance)) return false;
        Face f;
        f.hit = h;
        f.z0 = c->floor;
        f.z1 = c->height;
        f.cell = c;
        if (!face(f, h.distance)) return false;
        t_in = h.distance;
      }
    }
    if (t_out == kInf) return true;  // a zero ray; cannot happen for a camera ray
    if (!span(*c, t_in, t_out)) return false;
    Side side;
    if (step_x) {
      i += sx;
      x_line += sx;
      side = Side::kX;
    } else {
      j += sy;
      y_line += sy;
      side = Side::kY;
    }
    if (!m.inside(i, j)) return true;
    const Cell* n = &m.at(i, j);
    const double lo_c = low_of(*c), lo_n = low_of(*n), hi_c = high_of(*c), hi_n = high_of(*n);
    if (n->kind == CellKind::kSolid || lo_n > lo_c) {
      Face f;
      f.hit = Hit{i, j, side, t_out, side == Side::kX ? frac(py + t_out * ry) : frac(px + t_out * rx)};
      f.z0 = lo_c;
      f.z1 = lo_n;
      f.cell = n;
      f.wall = n->kind == CellKind::kSolid;
      if (!face(f, t_out)) return false;
    }
    if (hi_n < hi_c) {
      Face f;
      f.hit = Hit{i, j, side, t_out, side == Side::kX ? frac(py + t_out * ry) : frac(px + t_out * rx)};
      f.z0 = hi_n;
      f.z1 = hi_c;
      f.cell = n;
      f.wall = false;
      f.upper = true;
      if (!face(f, t_out)) return false;
    }
    c = n;
    t_in = t_out;
  }
}

}  // namespace raycast::maze::detail
