// Closed triangle meshes (polyhedron), classified by crossing parity.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "accel/bvh.hpp"
#include "accel/wide_traversal.hpp"
#include "math/box.hpp"

namespace raycast {

namespace detail {
struct WatertightRay;
}

/// A triangle mesh in its local frame with a bounding volume hierarchy over
/// its triangles. `face_of` maps each triangle to the polygon it came from.
class Mesh {
 public:
  Mesh(std::vector<Vec3> vertices, std::vector<std::array<uint32_t, 3>> triangles,
       std::vector<uint32_t> face_of);

  const std::vector<Vec3>& vertices() const { return vertices_; }
  const std::vector<std::array<uint32_t, 3>>& triangles() const { return triangles_; }
  uint32_t face_of(uint32_t triangle) const { return face_of_[triangle]; }
  const Box& bounds() const { return bounds_; }
  /// Edges used by an odd number of triangles: 0 for a closed mesh, whose
  /// crossing parity then tells inside from outside.
  size_t boundary_edges() const { return boundary_edges_; }
  Vec3 triangle_normal(uint32_t triangle) const;
  double build_ms() const { return build_ms_; }  // the BVH's build time
  /// Nearest-crossing ties go to the lower face_of value instead of the
  /// lower triangle (a mesh that merges others, whose face_of numbers
  /// their triangles in the order that decides ties among them).
  void order_ties_by_face() { ties_by_face_ = true; }

  /// Every crossing of the line o + t·d with the surface, t in [t0, t1], as
  /// (t, triangle) pairs in `out`, unsorted. Watertight: a ray through an
  /// edge or vertex counts each sheet of the surface exactly once.
  template <class Sink>
  void for_each_crossing(const Vec3& o, const Vec3& d, double t0, double t1, Sink&& sink) const;

  /// The nearest crossing with t in [t0, t1] (an open surface's first hit):
  /// nearest boxes first, t1 shrinking as crossings are found. Returns
  /// false when there is none.
  bool closest_crossing(const Vec3& o, const Vec3& d, double t0, double t1, double& t,
                        uint32_t& triangle) const;
  /// The same with the ray already prepared for both tests (the meshes of
  /// a scene's surfaces that are in the world frame share them).
  bool closest_crossing(const detail::WatertightRay& wray, const WideRay& wide, double t0, double t1,
                        double& t, uint32_t& triangle) const;
  /// Whether there is any crossing with t in [t0, t1] (a shadow ray's
  /// question): stops at the first one found.
  bool any_crossing(const detail::WatertightRay& wray, const WideRay& wide, double t0, double t1) const;

  /// Meshes of at most this many triangles (a ground polygon) are searched
  /// triangle by triangle, without the box tests and so without a WideRay
  /// (small_closest_crossing, small_any_crossing): the same answers.
  static constexpr size_t kSmall = 8;
  bool small() const { return corners_.size() <= kSmall; }
  bool small_closest_crossing(const detail::WatertightRay& wray, double t0, double t1, double& t,
                              uint32_t& triangle) const;
  bool small_any_crossing(const detail::WatertightRay& wray, double t0, double t1) const;

 private:
  void build();
  template <bool kAny>
  bool nearest_crossing(const detail::WatertightRay& wray, const WideRay& wide, double t0, double t1,
                        double& t, uint32_t& triangle) const;
  // Whether triangle i (leaf order) is crossed in [t0, t1] before the
  // nearest so far (found: at t, by `triangle`); on a tie the lower face
  // (ties_by_face_) or triangle wins, whatever the order of the search.
  bool crossed_before(const detail::WatertightRay& wray, uint32_t i, double t0, double t1, bool found,
                      double t, uint32_t triangle, double& ti) const;

  std::vector<Vec3> vertices_;
  std::vector<std::array<uint32_t, 3>> triangles_;
  std::vector<uint32_t> face_of_;
  std::vector<WideNode> nodes_;  // over triangles_, which are in leaf order
  // Each triangle's corners, in leaf order: the per-ray loop reads them
  // one after another instead of through the index array, and picks their
  // coordinates by the ray's axis permutation with a plain indexed load.
  struct Corners {
    double v[3][3];  // corner, then x y z
  };
  std::vector<Corners> corners_;
  std::vector<Vec3> normals_;  // triangle_normal, in leaf order
  Box bounds_;
  size_t boundary_edges_ = 0;
  double build_ms_ = 0;
  bool ties_by_face_ = false;

  friend struct MeshAccess;
};

namespace detail {
/// Watertight ray/triangle test (Woop, Benthin, Wald 2013, "Watertight
/// Ray/Triangle Intersection", JCGT 2(1)) in double precision, with
/// symbolic perturbation for edge values that come out exactly zero: the
/// ray is moved by an infinitesimal (δ, δ²) in the sheared plane, so it is
/// never on an edge and parity stays exact through edges and vertices.
struct WatertightRay {
  int kx, ky, kz;
  double sx, sy, sz;
  Vec3 o;
  double ox, oy, oz;  // o[kx], o[ky], o[kz]
  explicit WatertightRay(const Vec3& origin, const Vec3& d);
  /// With 1 / d at hand (the same divisions, so the same numbers).
  WatertightRay(const Vec3& origin, const Vec3& d, const Vec3& reciprocal);
  bool intersect(const Vec3& a, const Vec3& b, const Vec3& c, double& t) const;
  /// The same test with the corners as x, y, z arrays (bit for bit the same
  /// operations).
  bool intersect(const double* a, const double* b, const double* c, double& t) const;
  /// The test on the corners relative to the origin, permuted (A[kx], ...).
  bool intersect_permuted(double akx, double aky, double akz, double bkx, double bky, double bkz, double ckx,
                          double cky, double ckz, double& t) const;
};

// Sign of the edge function P×Q, with the point perturbed by (δ, δ²) when it
// is exactly zero: sign(P.y − Q.y), then sign(Q.x − P.x).
inline int edge_sign(double e, double px, double py, double qx, double qy) {
  if (e > 0) return 1;
  if (e < 0) return -1;
  if (py != qy) return py > qy ? 1 : -1;
  if (qx != px) return qx > px ? 1 : -1;
  return 0;  // degenerate edge
}

inline bool WatertightRay::intersect(const Vec3& a, const Vec3& b, const Vec3& c, double& t) const {
  const Vec3 A = a - o, B = b - o, C = c - o;
  return intersect_permuted(A[kx], A[ky], A[kz], B[kx], B[ky], B[kz], C[kx], C[ky], C[kz], t);
}

inline bool WatertightRay::intersect(const double* a, const double* b, const double* c, double& t) const {
  return intersect_permuted(a[kx] - ox, a[ky] - oy, a[kz] - oz, b[kx] - ox, b[ky] - oy, b[kz] - oz,
                            c[kx] - ox, c[ky] - oy, c[kz] - oz, t);
}

inline bool WatertightRay::intersect_permuted(double akx, double aky, double akz, double bkx, double bky,
                                              double bkz, double ckx, double cky, double ckz,
                                              double& t) const {
  const double Ax = akx - sx * akz, Ay = aky - sy * akz;
  const double Bx = bkx - sx * bkz, By = bky - sy * bkz;
  const double Cx = ckx - sx * ckz, Cy = cky - sy * ckz;
  // Edge functions: U for edge B→C, V for C→A, W for A→B (point at origin).
  const double U = Bx * Cy - By * Cx;
  const double V = Cx * Ay - Cy * Ax;
  const double W = Ax * By - Ay * Bx;
  const int su = edge_sign(U, Bx, By, Cx, Cy);
  const int sv = edge_sign(V, Cx, Cy, Ax, Ay);
  const int sw = edge_sign(W, Ax, Ay, Bx, By);
  if (su == 0 || sv == 0 || sw == 0) return false;
  if (su != sv || sv != sw) return false;
  const double det = U + V + W;
  if (det == 0) return false;
  const double T = U * (sz * akz) + V * (sz * bkz) + W * (sz * ckz);
  t = T / det;
  return std::isfinite(t);
}

}  // namespace detail

template <class Sink>
void Mesh::for_each_crossing(const Vec3& o, const Vec3& d, double t0, double t1, Sink&& sink) const {
  if (nodes_.empty()) return;
  const detail::WatertightRay wray(o, d);
  const WideRay wide(o, d);
  const float t0f = float_down(t0), t1f = float_up(t1);
  wide_every_leaf(
      nodes_.data(), wide, t0f, t1f, [&](uint32_t first, uint32_t count) __attribute__((always_inline)) {
        for (uint32_t i = first; i < first + count; ++i) {
          const auto& c = corners_[i].v;
          double t;
          if (wray.intersect(c[0], c[1], c[2], t) && t >= t0 && t <= t1) sink(t, i);
        }
      });
}

}  // namespace raycast
