// Distance fields emitted onto a tape (geometry/field/tape.hpp): the field
// nodes of the scene language (rounded_cube, capsule, ellipsoid,
// rounded_cylinder, gyroid), the analytic primitives as fields, and the
// operations on fields (smooth blends, round, shell, twist, bend). Each
// takes the point's coordinates as registers, so a caller composes them
// under transforms by emitting the transformed coordinates first.
//
// Formulas: Quilez, "distance functions" and "smooth minimum"
// (iquilezles.org), the polynomial smooth minimum
// min(a, b) - h² k / 4 with h = max(k - |a - b|, 0) / k; Hart, "Sphere
// tracing" (1996) for which of them are true distances.
#pragma once

#include <array>

#include "geometry/field/tape.hpp"
#include "math/transform.hpp"
#include "math/vec.hpp"

namespace raycast::field {

using Point = std::array<Reg, 3>;

/// Arithmetic on registers of one tape, for writing fields as formulas.
class Emitter {
 public:
  explicit Emitter(Tape& tape) : t_(tape) {}
  Tape& tape() { return t_; }
  Reg c(double v) { return t_.constant(v); }
  Reg add(Reg a, Reg b) { return t_.binary(Op::kAdd, a, b); }
  Reg sub(Reg a, Reg b) { return t_.binary(Op::kSub, a, b); }
  Reg mul(Reg a, Reg b) { return t_.binary(Op::kMul, a, b); }
  Reg div(Reg a, Reg b) { return t_.binary(Op::kDiv, a, b); }
  Reg min(Reg a, Reg b) { return t_.binary(Op::kMin, a, b); }
  Reg max(Reg a, Reg b) { return t_.binary(Op::kMax, a, b); }
  Reg neg(Reg a) { return t_.unary(Op::kNeg, a); }
  Reg abs(Reg a) { return t_.unary(Op::kAbs, a); }
  Reg sqrt(Reg a) { return t_.unary(Op::kSqrt, a); }
  Reg sin(Reg a) { return t_.unary(Op::kSin, a); }
  Reg cos(Reg a) { return t_.unary(Op::kCos, a); }
  Reg atan2(Reg y, Reg x) { return t_.binary(Op::kAtan2, y, x); }
  Reg sq(Reg a) { return t_.power_int(a, 2); }
  Reg length(Reg a, Reg b) { return sqrt(add(sq(a), sq(b))); }
  Reg length(Reg a, Reg b, Reg c3) { return sqrt(add(add(sq(a), sq(b)), sq(c3))); }
  Reg clamp(Reg a, double lo, double hi) { return max(c(lo), min(c(hi), a)); }
  /// p mapped by the affine matrix m (rows 0..2).
  Point affine(const Mat4& m, const Point& p);

 private:
  Tape& t_;
};

/// The largest singular value of m's linear part (its greatest stretch),
/// rounded up: a field of Lipschitz constant L composed with m has L times it.
double largest_singular_value(const Mat4& m);

// ---- Shapes (their local frames are the scene language's) ----
/// A box of `size` with edges and corners rounded by r (r <= half the
/// smallest side), corner at the origin or centred. Exact.
Reg rounded_box(Emitter& e, const Point& p, const Vec3& size, double r, bool center);
/// The points within r of the segment a–b. Exact.
Reg capsule(Emitter& e, const Point& p, const Vec3& a, const Vec3& b, double r);
/// An ellipsoid of radii (rx, ry, rz) about the origin: Quilez's bound
/// k0 (k0 - 1) / k1, a distance near the surface, not far from it.
Reg ellipsoid(Emitter& e, const Point& p, const Vec3& radii);
/// A cylinder of radius r, z in [0, h] (or centred), its rims rounded by
/// `rounding`. Exact.
Reg rounded_cylinder(Emitter& e, const Point& p, double r, double h, double rounding, bool center);
/// A gyroid sheet: sin(kx)cos(ky) + sin(ky)cos(kz) + sin(kz)cos(kx) = 0
/// with k = 2π / period, thickened to `thickness` by its first-order
/// distance |g| / |∇g|.
Reg gyroid(Emitter& e, const Point& p, double period, double thickness);

// ---- The analytic primitives as fields ----
Reg sphere(Emitter& e, const Point& p, double r);                         // exact
Reg box(Emitter& e, const Point& p, const Vec3& lo, const Vec3& hi);      // exact
Reg cone(Emitter& e, const Point& p, double r1, double r2, double h);    // a bound of Lipschitz constant 1 (exact for r1 = r2)
Reg torus(Emitter& e, const Point& p, double major, double minor);      // exact

// ---- Operations ----
Reg smooth_union(Emitter& e, Reg a, Reg b, double r);
Reg smooth_intersection(Emitter& e, Reg a, Reg b, double r);
Reg smooth_difference(Emitter& e, Reg a, Reg b, double r);  // a minus b
/// The point's coordinates twisted about z by `degrees_per_unit` of z.
Point twist(Emitter& e, const Point& p, double degrees_per_unit);
/// The child's x axis bent into a circle of `radius` about the line
/// parallel to y through (0, 0, radius): arc length along it is the
/// child's x, the distance in from it the child's z. The point in the
/// child's frame.
Point bend(Emitter& e, const Point& p, double radius);

}  // namespace raycast::field
