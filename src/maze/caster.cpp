// raycast maze — camera rays and the list of wall crossings of a column.
#include <cmath>
#include <numbers>

#include "maze/walk.hpp"
#include "raycast/maze.hpp"

namespace raycast::maze {

const char* side_name(Side s) {
  switch (s) {
    case Side::kX:
      return "x";
    case Side::kY:
      return "y";
    case Side::kThin:
      return "thin";
    case Side::kDoor:
      return "door";
    case Side::kDiagonal:
      return "diagonal";
  }
  return "";
}

void column_ray(const View& view, int c, int width, double& rx, double& ry) {
  const double theta = view.heading * std::numbers::pi / 180;
  const double dx = std::cos(theta), dy = std::sin(theta);
  const double k = std::tan(view.hfov * std::numbers::pi / 360);
  const double px = -dy * k, py = dx * k;
  const double camera_x = 2 * (c + 0.5) / width - 1;
  rx = dx + camera_x * px;
  ry = dy + camera_x * py;
}

double eye_height(const Map& map, double x, double y) {
  const int i = static_cast<int>(std::floor(x)), j = static_cast<int>(std::floor(y));
  if (!map.inside(i, j)) return 0.5;
  return map.at(i, j).floor + 0.5;
}

namespace {

struct Recorder {
  std::vector<Hit>* hits;
  void floor(const Cell&, double, double, double, double, double) {}
  void ceiling(const Cell&, double, double, double, double, double) {}
  void face(const detail::Face& f) {
    if (!f.wall) return;
    if (hits->empty() || f.hi > f.lo) hits->push_back(f.hit);
  }
};

}  // namespace

std::vector<Hit> cast_ray(const Map& map, double px, double py, double rx, double ry, double eye_z,
                          double down_slope, double up_slope, bool* left_map) {
  std::vector<Hit> hits;
  Recorder r{&hits};
  const bool left = detail::walk(map, px, py, rx, ry, eye_z, down_slope, up_slope, r);
  if (left_map) *left_map = left;
  return hits;
}

std::vector<ColumnHits> cast_columns(const Map& map, const View& view, int width, int height) {
  std::vector<ColumnHits> out(static_cast<size_t>(width));
  const double f = (width / 2.0) / std::tan(view.hfov * std::numbers::pi / 360);
  const double horizon = height / 2.0 + f * std::tan(view.pitch * std::numbers::pi / 180);
  const double up = horizon / f, down = (horizon - height) / f;
  const double eye = eye_height(map, view.x, view.y);
  for (int c = 0; c < width; ++c) {
    double rx, ry;
    column_ray(view, c, width, rx, ry);
    std::vector<Hit> hits = cast_ray(map, view.x, view.y, rx, ry, eye, down, up);
    ColumnHits& col = out[static_cast<size_t>(c)];
    if (hits.empty()) continue;
    col.hit = true;
    col.first = hits[0];
    col.behind.assign(hits.begin() + 1, hits.end());
  }
  return out;
}

}  // namespace raycast::maze
