#include "accel/light_buffer.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "accel/bvh.hpp"  // float_down
#include "core/tolerances.hpp"

namespace raycast {

namespace {

// Face f looks along axis f / 2, positive for even f; its u and v are the
// other two axes in order.
constexpr int kOther[3][2] = {{1, 2}, {0, 2}, {0, 1}};

// Limits on one light's buffer: cells per face side, stored cells, and
// entries (beyond a few per item, the cells are finer than they need be).
constexpr int kMaxSide = 2048;
constexpr size_t kMaxCells = size_t{1} << 21;
constexpr size_t kEntriesPerItem = 24;
// About one cell across the typical item.
constexpr double kCellsAcrossItem = 1.0;

double distance_to_box(const Box& b, const Vec3& p) {
  double s = 0;
  for (int a = 0; a < 3; ++a) {
    const double d = std::max({b.lo[a] - p[a], 0.0, p[a] - b.hi[a]});
    s += d * d;
  }
  return std::sqrt(s);
}

// The cell of face coordinate u in [-1, 1] (u may be a little outside
// after widening): floor((u + 1) / 2 · n), clamped.
int cell_of(double u, int n) {
  const double x = (u + 1) * 0.5 * n;
  if (!(x > 0)) return 0;
  if (x >= n) return n - 1;
  return static_cast<int>(x);
}

// The range of u = q / z over q in [q0, q1] and z in [z0, z1], z1 > 0 and
// z0 possibly <= 0 (then the part of the box in front of the face's plane,
// whose u grows without bound as z goes to 0 unless q keeps one sign).
void face_range(double q0, double q1, double z0, double z1, double& lo, double& hi) {
  if (z0 > 0) {
    lo = std::min(q0 / z0, q0 / z1);
    hi = std::max(q1 / z0, q1 / z1);
  } else {
    lo = q0 >= 0 ? q0 / z1 : -kInf;
    hi = q1 <= 0 ? q1 / z1 : kInf;
  }
  // Rounding: a relative 2^-52 or so per operation, far inside this.
  lo -= tolerance::kFaceCoordinateSlack + 1e-12 * std::fabs(lo);
  hi += tolerance::kFaceCoordinateSlack + 1e-12 * std::fabs(hi);
}

// An item's footprint on one face, in face coordinates; for a sphere also
// its cone, the direction of its centre and its half-angle (angle < 0: not
// a sphere), and the least cosine between the axis and the centre of a
// cell it may reach (cos_reach <= 0: every cell of the rectangle).
struct Footprint {
  uint32_t item;
  int face;
  double u0, u1, v0, v1;
  float near;
  Vec3 axis;
  double angle;
  double cos_reach = -2;
};

}  // namespace

LightBuffer::LightBuffer(std::span<const Box> boxes, std::span<const Sphere> spheres, const Vec3& light,
                         double slack, Rays rays)
    : light_(light), slack_(slack), rays_(rays) {
  double scale = std::max({std::fabs(light.x), std::fabs(light.y), std::fabs(light.z)});
  for (const Box& b : boxes)
    scale = std::max({scale, std::fabs(b.lo.x), std::fabs(b.lo.y), std::fabs(b.lo.z), std::fabs(b.hi.x),
                      std::fabs(b.hi.y), std::fabs(b.hi.z)});
  // A ray's point in an item is within the slack of a point in the item's
  // box on the exact ray from the light (its line's miss), and within twice
  // the slack of the light itself if it lies past the light's nearest
  // point; the 1e-12 of the scale covers the rounding of the differences
  // and quotients below.
  const double widen = 2 * slack + 1e-12 * scale;
  const Vec3 pad{widen, widen, widen};

  std::vector<Footprint> prints;
  std::vector<double> sizes;
  for (size_t k = 0; k < boxes.size(); ++k) {
    const auto item = static_cast<uint32_t>(k);
    const Box b{boxes[k].lo - pad, boxes[k].hi + pad};
    if (inside_closed(b, light)) {
      around_.push_back(item);
      continue;
    }
    sizes.push_back(length(b.size()) / length(b.center() - light));
    float near = float_down(distance_to_box(b, light));
    // A sphere (widened the same way) that the light is outside: its cone
    // of directions, and its nearest point.
    Vec3 axis;
    double angle = -1;
    if (!spheres.empty() && spheres[k].radius >= 0) {
      const Vec3 to = spheres[k].center - light;
      const double dist = length(to), r = spheres[k].radius + widen;
      if (dist > r) {
        axis = to / dist;
        angle = std::asin(r / dist);
        near = std::max(near, float_down((dist - r) * (1 - 1e-12)));
      }
    }
    for (int f = 0; f < 6; ++f) {
      const int a = f / 2;
      const bool positive = f % 2 == 0;
      const double z0 = positive ? b.lo[a] - light[a] : light[a] - b.hi[a];
      const double z1 = positive ? b.hi[a] - light[a] : light[a] - b.lo[a];
      if (!(z1 > 0)) continue;  // wholly behind this face
      const int ub = kOther[a][0], vb = kOther[a][1];
      Footprint p{item, f, 0, 0, 0, 0, near, axis, angle};
      face_range(b.lo[ub] - light[ub], b.hi[ub] - light[ub], z0, z1, p.u0, p.u1);
      face_range(b.lo[vb] - light[vb], b.hi[vb] - light[vb], z0, z1, p.v0, p.v1);
      if (p.u0 > 1 || p.u1 < -1 || p.v0 > 1 || p.v1 < -1) continue;  // outside the face's cone
      prints.push_back(p);
    }
  }

  // Nearest the light first, so that the (stable) counting sort below
  // leaves every cell's entries in that order.
  std::sort(prints.begin(), prints.end(), [](const Footprint& x, const Footprint& y) {
    return x.near < y.near || (x.near == y.near && x.item < y.item);
  });
  // Cells about as wide as the median item, fewer when the limits say so.
  int n = 1;
  if (!sizes.empty()) {
    std::nth_element(sizes.begin(), sizes.begin() + static_cast<ptrdiff_t>(sizes.size() / 2), sizes.end());
    const double typical = sizes[sizes.size() / 2];
    const double side = typical > 0 ? kCellsAcrossItem * 2 / typical : kMaxSide;
    n = static_cast<int>(std::clamp(std::ceil(side), 1.0, static_cast<double>(kMaxSide)));
  }
  struct Cells {
    int i0, i1, j0, j1;
  };
  std::vector<Cells> cells(prints.size());
  const size_t max_entries = kEntriesPerItem * boxes.size() + 4096;
  for (;; n = std::max(1, n / 2)) {
    faces_ = {};
    std::array<Cells, 6> face_cells;
    face_cells.fill(Cells{n, -1, n, -1});
    size_t entries = 0;
    for (size_t k = 0; k < prints.size(); ++k) {
      const Footprint& p = prints[k];
      Cells& c = cells[k];
      c = {cell_of(p.u0, n), cell_of(p.u1, n), cell_of(p.v0, n), cell_of(p.v1, n)};
      entries += static_cast<size_t>(c.i1 - c.i0 + 1) * static_cast<size_t>(c.j1 - c.j0 + 1);
      Cells& fc = face_cells[static_cast<size_t>(p.face)];
      fc = {std::min(fc.i0, c.i0), std::max(fc.i1, c.i1), std::min(fc.j0, c.j0), std::max(fc.j1, c.j1)};
    }
    size_t stored = 0;
    for (size_t f = 0; f < 6; ++f) {
      const Cells& fc = face_cells[f];
      if (fc.i1 < fc.i0) continue;
      faces_[f] = {fc.i0, fc.j0, fc.i1 - fc.i0 + 1, fc.j1 - fc.j0 + 1, static_cast<uint32_t>(stored)};
      stored += static_cast<size_t>(faces_[f].w) * static_cast<size_t>(faces_[f].h);
    }
    if ((entries <= max_entries && stored <= kMaxCells) || n == 1) {
      n_ = n;
      // A sphere's cone meets a cell only if the cell's centre is within
      // the cone's angle plus the cell's own angular radius, which is at
      // most its half diagonal in face coordinates (projecting the face
      // plane, at distance 1 or more, onto the unit sphere shortens
      // distances); the slack is for rounding.
      const double cell_radius = std::sqrt(2.0) / n + tolerance::kFaceCoordinateSlack;
      for (Footprint& p : prints)
        if (p.angle >= 0) p.cos_reach = std::cos(std::min(p.angle + cell_radius, std::numbers::pi));
      // The cells each footprint reaches, then a counting sort of the
      // entries into their cells. A sphere reaches cell (i, j) if the
      // direction w through its centre has dot(w, axis) >= cos_reach |w|,
      // squared here (no root); w is (u_i, v_j, ±1) in the face's axes.
      std::vector<double> centre(static_cast<size_t>(n));
      for (int i = 0; i < n; ++i) centre[static_cast<size_t>(i)] = (i + 0.5) * 2 / n - 1;
      std::vector<uint32_t> reached, first_reached(prints.size() + 1, 0);
      reached.reserve(entries);
      for (size_t k = 0; k < prints.size(); ++k) {
        const Footprint& p = prints[k];
        const Face& face = faces_[static_cast<size_t>(p.face)];
        const Cells& c = cells[k];
        const int a = p.face / 2;
        const double wa = (p.face % 2 == 0 ? 1 : -1) * p.axis[a], ub = p.axis[kOther[a][0]],
                     vb = p.axis[kOther[a][1]], cos2 = p.cos_reach * p.cos_reach;
        for (int j = c.j0; j <= c.j1; ++j)
          for (int i = c.i0; i <= c.i1; ++i) {
            if (p.cos_reach > 0) {
              const double u = centre[static_cast<size_t>(i)], v = centre[static_cast<size_t>(j)];
              const double d = wa + u * ub + v * vb;
              if (!(d > 0 && d * d >= cos2 * (1 + u * u + v * v))) continue;
            }
            reached.push_back(face.first + static_cast<uint32_t>((j - face.j0) * face.w + (i - face.i0)));
          }
        first_reached[k + 1] = static_cast<uint32_t>(reached.size());
      }
      cell_start_.assign(stored + 1, 0);
      for (uint32_t cell : reached) ++cell_start_[cell + 1];
      for (size_t c = 0; c < stored; ++c) cell_start_[c + 1] += cell_start_[c];
      entries_.resize(reached.size());
      std::vector<uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
      for (size_t k = 0; k < prints.size(); ++k)
        for (uint32_t r = first_reached[k]; r < first_reached[k + 1]; ++r)
          entries_[fill[reached[r]]++] = {prints[k].near, prints[k].item};
      return;
    }
  }
}

bool LightBuffer::lookup(const Vec3& origin, const Vec3& dir, double t0, double t1, Cell& out) const {
  const double dd = dot(dir, dir);
  const double len = std::sqrt(dd);
  Vec3 w;  // the direction from the point along which the ray's points lie
  if (rays_ == Rays::kToward) {
    // Where the line comes nearest the light, and how near.
    const double closest = dot(light_ - origin, dir) / dd;
    const Vec3 miss = origin + closest * dir - light_;
    if (!(dot(miss, miss) <= slack_ * slack_)) return false;  // also NaN
    if (!((t1 - closest) * len <= slack_)) return false;      // runs past the light
    w = -dir;
    // Every point of the ray lies within this of the light (the miss, plus
    // the way from t0 to the nearest point, plus what lies past it).
    out.reach_fixed = std::max(closest - t0, 0.0) * len * (1 + 1e-12) + 2 * slack_;
    out.reach_per_t = 0;
  } else {
    // Its points are origin + t·dir, within the miss plus t·|dir| of the
    // point, and off the exact ray from the point along dir by the miss.
    const Vec3 miss = origin - light_;
    if (!(dot(miss, miss) <= slack_ * slack_) || !(t0 >= 0) || !(dd > 0) || !std::isfinite(dd)) return false;
    w = dir;
    out.reach_fixed = 2 * slack_;
    out.reach_per_t = len * (1 + 1e-12);
  }
  // The cell of that direction.
  const double ax = std::fabs(w.x), ay = std::fabs(w.y), az = std::fabs(w.z);
  const int a = ax >= ay && ax >= az ? 0 : (ay >= az ? 1 : 2);
  const Face& face = faces_[2 * static_cast<size_t>(a) + (w[a] < 0 ? 1 : 0)];
  const double inv = 1 / std::fabs(w[a]);
  const int i = cell_of(w[kOther[a][0]] * inv, n_) - face.i0;
  const int j = cell_of(w[kOther[a][1]] * inv, n_) - face.j0;
  out.around = around_;
  out.entries = {};
  if (i < 0 || i >= face.w || j < 0 || j >= face.h) return true;
  const size_t cell =
      face.first + static_cast<size_t>(j) * static_cast<size_t>(face.w) + static_cast<size_t>(i);
  out.entries =
      std::span<const Entry>(entries_).subspan(cell_start_[cell], cell_start_[cell + 1] - cell_start_[cell]);
  return true;
}

}  // namespace raycast
