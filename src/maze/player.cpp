// raycast maze — the player's movement: a square body that slides along
// walls (each axis moved on its own, as Wolfenstein 3D did) and never enters
// one. Solid cells and closed doors block their whole cell; thin and
// diagonal walls block only their segment, so the player can stand in the
// free part of their cell.
//
// Moving along one axis at a fixed other coordinate, the centres where the
// body (the open square of half-side r) meets an obstacle form an open
// interval of the moving coordinate: for a box, the box grown by r; for a
// segment A + s (B - A), s in [0, 1], the s whose points are within r of the
// fixed coordinate form an interval, and the interval of centres runs from
// the nearest of those points less r to the farthest plus r (the square
// swept along the segment: their Minkowski sum, a hexagon, cut by the line).
// The move stops at the first interval ahead.
#include <algorithm>
#include <cmath>
#include <limits>

#include "raycast/maze.hpp"

namespace raycast::maze {

bool blocks(const Map& map, int i, int j) {
  if (!map.inside(i, j)) return true;
  const Cell& c = map.at(i, j);
  switch (c.kind) {
    case CellKind::kSolid:
      return true;
    case CellKind::kDoor:
      return c.open < 1;
    default:
      return false;  // empty; thin and diagonal walls block their segment (wall_segment)
  }
}

bool wall_segment(const Map& map, int i, int j, double& ax, double& ay, double& bx, double& by) {
  if (!map.inside(i, j)) return false;
  const Cell& c = map.at(i, j);
  if (c.kind == CellKind::kThin) {
    switch (c.edge) {
      case Edge::kWest:
        ax = bx = i;
        ay = j;
        by = j + 1;
        return true;
      case Edge::kEast:
        ax = bx = i + 1;
        ay = j;
        by = j + 1;
        return true;
      case Edge::kNorth:
        ay = by = j;
        ax = i;
        bx = i + 1;
        return true;
      case Edge::kSouth:
        ay = by = j + 1;
        ax = i;
        bx = i + 1;
        return true;
    }
  }
  if (c.kind == CellKind::kDiagonal) {
    ax = i;
    bx = i + 1;
    ay = c.slash ? j + 1 : j;  // '/' joins (i, j+1) to (i+1, j); '\' (i, j) to (i+1, j+1)
    by = c.slash ? j : j + 1;
    return true;
  }
  return false;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// A segment's stop is this far short of touching: its interval is computed
// with roundings, unlike a box's, whose stop is found to the last bit.
constexpr double kSegmentGap = 1e-9;

// The open interval (lo, hi) of the moving coordinate a where the body at
// (a, b) meets the segment (a0, b0)-(a1, b1) (coordinates in the same
// order); false when it never does at this b.
bool segment_interval(double a0, double b0, double a1, double b1, double b, double r, double& lo, double& hi) {
  double s0 = 0, s1 = 1;
  const double db = b1 - b0;
  if (db == 0) {
    if (!(std::abs(b - b0) < r)) return false;
  } else {
    // The s in [0, 1] with |b - b0 - s db| < r: (p, q) cut to [0, 1].
    double p = (b - r - b0) / db, q = (b + r - b0) / db;
    if (p > q) std::swap(p, q);
    if (!(p < 1 && q > 0)) return false;
    s0 = std::max(s0, p);
    s1 = std::min(s1, q);
  }
  const double e0 = a0 + s0 * (a1 - a0), e1 = a0 + s1 * (a1 - a0);
  lo = std::min(e0, e1) - r;
  hi = std::max(e0, e1) + r;
  return true;
}

// Moves the square's centre along one axis: `a` is the moving coordinate,
// `b` the other; `cell_blocked(ia, ib)` and `segment(ia, ib, a0, b0, a1, b1)`
// in the same order.
template <class Blocked, class Segment>
double move_axis(double a, double b, double d, double r, const Blocked& cell_blocked, const Segment& segment) {
  if (!(d != 0) || !std::isfinite(d)) return a;
  const int b0 = static_cast<int>(std::floor(b - r)), b1 = static_cast<int>(std::ceil(b + r)) - 1;
  double target = a + d;
  // Boxes: the cells, nearest first, as far as the first one that blocks.
  if (d > 0) {
    const int first = static_cast<int>(std::floor(a + r)), last = static_cast<int>(std::floor(target + r));
    for (int ia = first; ia <= last; ++ia) {
      bool hit = false;
      for (int ib = b0; ib <= b1 && !hit; ++ib) hit = cell_blocked(ia, ib);
      if (!hit) continue;
      double stop = ia - r;
      while (stop + r > ia) stop = std::nextafter(stop, -kInf);
      target = stop < a ? a : (stop < target ? stop : target);
      break;
    }
  } else {
    const int first = static_cast<int>(std::ceil(a - r)) - 1, last = static_cast<int>(std::floor(target - r));
    for (int ia = first; ia >= last; --ia) {
      bool hit = false;
      for (int ib = b0; ib <= b1 && !hit; ++ib) hit = cell_blocked(ia, ib);
      if (!hit) continue;
      double stop = ia + 1 + r;
      while (stop - r < ia + 1) stop = std::nextafter(stop, kInf);
      target = stop > a ? a : (stop > target ? stop : target);
      break;
    }
  }
  // Segments in the cells the swept body touches (a segment lies on its cell's edges at most).
  const int lo_cell = static_cast<int>(std::floor(std::min(a, target) - r)) - 1;
  const int hi_cell = static_cast<int>(std::floor(std::max(a, target) + r)) + 1;
  for (int ia = lo_cell; ia <= hi_cell; ++ia)
    for (int ib = b0 - 1; ib <= b1 + 1; ++ib) {
      double sa0, sb0, sa1, sb1;
      if (!segment(ia, ib, sa0, sb0, sa1, sb1)) continue;
      double lo, hi;
      if (!segment_interval(sa0, sb0, sa1, sb1, b, r, lo, hi)) continue;
      if (d > 0 && lo >= a) {
        const double stop = std::max(a, lo - kSegmentGap);
        if (stop < target) target = stop;
      } else if (d < 0 && hi <= a) {
        const double stop = std::min(a, hi + kSegmentGap);
        if (stop > target) target = stop;
      }
    }
  return target;
}

}  // namespace

void move_player(const Map& map, double& x, double& y, double dx, double dy, double radius) {
  // Moves longer than the map are cut to it: the sweep stops at its edge anyway.
  const double limit = map.width + map.height + 2.0;
  dx = std::fmax(-limit, std::fmin(limit, dx));
  dy = std::fmax(-limit, std::fmin(limit, dy));
  x = move_axis(
      x, y, dx, radius, [&](int i, int j) { return blocks(map, i, j); },
      [&](int i, int j, double& a0, double& b0, double& a1, double& b1) {
        return wall_segment(map, i, j, a0, b0, a1, b1);
      });
  y = move_axis(
      y, x, dy, radius, [&](int j, int i) { return blocks(map, i, j); },
      [&](int j, int i, double& a0, double& b0, double& a1, double& b1) {
        return wall_segment(map, i, j, b0, a0, b1, a1);
      });
}

}  // namespace raycast::maze
