// OpenSCAD's 2-D subtrees under linear_extrude and rotate_extrude, made
// exact: extrusion commutes with the 2-D booleans (at every height, or every
// angle, it is a one-to-one map of the plane), so a 2-D union, difference or
// intersection becomes the same 3-D operator over the extruded leaves, and
// each leaf is one exact primitive:
//  - linear_extrude of an affinely mapped circle with a uniform scale is an
//    affinely mapped cone frustum (the scale moves the centre linearly with
//    height: a shear), of a square with scale 1 an affinely mapped block,
//    of a polygon a closed prism mesh (its faces are flat, even tapered);
//  - rotate_extrude of a circle is a torus, of a polygon a solid of
//    revolution (kRevolve: its edges sweep cone frusta); an angle below 360
//    intersects the full revolution with a wedge of two half-spaces.
#pragma once

#include <cmath>

#include "math/transform.hpp"

namespace raycast {

/// A 2-D affine map p -> A p + t (OpenSCAD applies a 4x4 matrix to a 2-D
/// object through its x/y part).
struct Affine2 {
  double a = 1, b = 0, c = 0, d = 1;  // A = [a b; c d]
  double tx = 0, ty = 0;

  static Affine2 from(const Mat4& m) {
    return {m.m[0][0], m.m[0][1], m.m[1][0], m.m[1][1], m.m[0][3], m.m[1][3]};
  }
  double det() const { return a * d - b * c; }
  void apply(double x, double y, double& ox, double& oy) const {
    ox = a * x + b * y + tx;
    oy = c * x + d * y + ty;
  }
  /// This map after `inner` (this ∘ inner).
  Affine2 operator*(const Affine2& inner) const {
    return {a * inner.a + b * inner.c, a * inner.b + b * inner.d,        c * inner.a + d * inner.c,
            c * inner.b + d * inner.d, a * inner.tx + b * inner.ty + tx, c * inner.tx + d * inner.ty + ty};
  }
  /// Whether A is a rotation (or reflection) times a uniform scale, to a
  /// relative 1e-12: a circle stays a circle, of radius r·sqrt(|det|).
  bool is_similarity() const {
    const double n = a * a + b * b + c * c + d * d;
    return std::fabs(a * b + c * d) <= 1e-12 * n && std::fabs((a * a + c * c) - (b * b + d * d)) <= 1e-12 * n;
  }
};

/// The local frame of a linear_extrude'd circle as a cone frustum
/// (cylinder primitive, z in [0, h], radii r at z = 0 and s·r at z = h):
/// a 2-D point p at height z of the extrusion lands at k(z)·p with
/// k(z) = 1 + (s − 1) z / h, so the circle A u + t becomes the frustum's
/// disc A v + k(z) t: an affine map whose z column shears by (s − 1) t / h.
inline Mat4 extruded_circle_frame(const Affine2& f, double s, double h, double z0) {
  Mat4 m;
  m.m[0] = {f.a, f.b, (s - 1) * f.tx / h, f.tx};
  m.m[1] = {f.c, f.d, (s - 1) * f.ty / h, f.ty};
  m.m[2] = {0, 0, 1, z0};
  return m;
}

/// A square (or any 2-D box) under linear_extrude with scale 1: the 2-D
/// map in x/y, the extrusion's z range along z.
inline Mat4 extruded_frame(const Affine2& f, double z0) {
  Mat4 m;
  m.m[0] = {f.a, f.b, 0, f.tx};
  m.m[1] = {f.c, f.d, 0, f.ty};
  m.m[2] = {0, 0, 1, z0};
  return m;
}

}  // namespace raycast
