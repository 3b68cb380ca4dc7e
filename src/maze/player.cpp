// raycast maze — the player's movement: a square body that slides along
// walls (each axis moved on its own, as Wolfenstein 3D did) and never enters one.
#include <cmath>
#include <limits>

#include "raycast/maze.hpp"

namespace raycast::maze {

bool blocks(const Map& map, int i, int j) {
  if (!map.inside(i, j)) return true;
  const Cell& c = map.at(i, j);
  switch (c.kind) {
    case CellKind::kEmpty:
      return false;
    case CellKind::kDoor:
      return c.open < 1;
    default:
      // Thin and diagonal walls block their whole cell (a simplification:
      // the body is a square, not a segment test).
      return true;
  }
}

namespace {

// Moves the square's centre along one axis: `a` is the moving coordinate,
// `b` the other; `cell_blocked(ia, ib)` in the same order.
template <class Blocked>
double move_axis(double a, double b, double d, double r, const Blocked& cell_blocked) {
  if (!(d != 0) || !std::isfinite(d)) return a;
  const int b0 = static_cast<int>(std::floor(b - r)), b1 = static_cast<int>(std::ceil(b + r)) - 1;
  double target = a + d;
  if (d > 0) {
    const int first = static_cast<int>(std::floor(a + r)), last = static_cast<int>(std::floor(target + r));
    for (int ia = first; ia <= last; ++ia) {
      bool hit = false;
      for (int ib = b0; ib <= b1 && !hit; ++ib) hit = cell_blocked(ia, ib);
      if (!hit) continue;
      double stop = ia - r;
      while (stop + r > ia) stop = std::nextafter(stop, -std::numeric_limits<double>::infinity());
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
      while (stop - r < ia + 1) stop = std::nextafter(stop, std::numeric_limits<double>::infinity());
      target = stop > a ? a : (stop > target ? stop : target);
      break;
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
  x = move_axis(x, y, dx, radius, [&](int i, int j) { return blocks(map, i, j); });
  y = move_axis(y, x, dy, radius, [&](int j, int i) { return blocks(map, i, j); });
}

}  // namespace raycast::maze
