// Axis-aligned boxes (Roth's enclosures) and the ray's parameter interval.
#pragma once

#include <limits>

#include "math/transform.hpp"
#include "math/vec.hpp"

namespace raycast {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// A ray o + t·d for t in [t_min, t_max]. d need not be unit length; t is in
/// units of |d| and stays the same number in every local frame (rays are
/// transformed, never renormalised).
struct RayD {
  Vec3 origin;
  Vec3 dir;
  double t_min = 0;
  double t_max = kInf;
};

/// Closed axis-aligned box; empty when lo > hi on any axis. Infinite bounds
/// are allowed (half-spaces).
struct Box {
  Vec3 lo{kInf, kInf, kInf};
  Vec3 hi{-kInf, -kInf, -kInf};

  static Box everything() { return {{-kInf, -kInf, -kInf}, {kInf, kInf, kInf}}; }
  bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
  bool bounded() const { return !empty() && is_finite(lo) && is_finite(hi); }
  void extend(const Vec3& p) {
    lo = vmin(lo, p);
    hi = vmax(hi, p);
  }
  void extend(const Box& b) {
    lo = vmin(lo, b.lo);
    hi = vmax(hi, b.hi);
  }
  Vec3 size() const { return hi - lo; }
  Vec3 center() const { return (lo + hi) * 0.5; }
};

/// True when p is in the open box (not on its boundary).
inline bool strictly_inside(const Box& b, const Vec3& p) {
  return p.x > b.lo.x && p.x < b.hi.x && p.y > b.lo.y && p.y < b.hi.y && p.z > b.lo.z && p.z < b.hi.z;
}

/// True when p is in the closed box.
inline bool inside_closed(const Box& b, const Vec3& p) {
  return p.x >= b.lo.x && p.x <= b.hi.x && p.y >= b.lo.y && p.y <= b.hi.y && p.z >= b.lo.z && p.z <= b.hi.z;
}

inline Box intersect(const Box& a, const Box& b) { return {vmax(a.lo, b.lo), vmin(a.hi, b.hi)}; }
inline Box merge(Box a, const Box& b) {
  a.extend(b);
  return a;
}

/// The box grown by a relative 1e-9 on each axis, so that it encloses its
/// contents despite rounding.
Box padded(Box b);

/// The world box of a local box under an affine map (its eight corners),
/// padded.
Box transform_box(const Mat4& world_from_local, const Box& local);

/// Clips [t0, t1] to the part of the ray inside the box (slab method, Kay &
/// Kajiya 1986). Returns false when nothing is left. Rays parallel to a slab
/// are handled without 0·inf.
inline bool clip_to_box(const Box& b, const Vec3& o, const Vec3& d, double& t0, double& t1) {
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) {
      if (o[a] < b.lo[a] || o[a] > b.hi[a]) return false;
      continue;
    }
    const double inv = 1.0 / d[a];
    double tn = (b.lo[a] - o[a]) * inv;
    double tf = (b.hi[a] - o[a]) * inv;
    if (tn > tf) std::swap(tn, tf);
    if (tn > t0) t0 = tn;
    if (tf < t1) t1 = tf;
    if (t0 > t1) return false;
  }
  return true;
}

/// A ray with its reciprocal direction, computed once per ray for the many
/// box tests on its way through a tree (no division per box).
struct RaySlabs {
  Vec3 o, d, inv;
  RaySlabs(const Vec3& origin, const Vec3& dir)
      : o(origin), d(dir), inv{1.0 / dir.x, 1.0 / dir.y, 1.0 / dir.z} {}
};

/// clip_to_box with the reciprocal direction precomputed.
inline bool clip_to_box(const Box& b, const RaySlabs& r, double& t0, double& t1) {
  for (int a = 0; a < 3; ++a) {
    if (r.d[a] == 0) {
      if (r.o[a] < b.lo[a] || r.o[a] > b.hi[a]) return false;
      continue;
    }
    double tn = (b.lo[a] - r.o[a]) * r.inv[a];
    double tf = (b.hi[a] - r.o[a]) * r.inv[a];
    if (tn > tf) std::swap(tn, tf);
    if (tn > t0) t0 = tn;
    if (tf < t1) t1 = tf;
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace raycast
