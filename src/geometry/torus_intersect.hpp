// Ray / torus intersection as inside spans, robust at grazing angles and for
// far-away eyes.
#pragma once

#include "math/vec.hpp"

namespace raycast {

/// One maximal interval [t_in, t_out] of the ray parameter inside the solid.
struct TorusSpan {
  double t_in = 0, t_out = 0;  // t_in < t_out
  bool enters = false;         // t_in is a crossing of the surface; false: cut off at t_min
  bool leaves = false;         // t_out is a crossing of the surface; false: cut off at t_max
};

/// The torus's inside function (√(x²+y²) − R)² + z² − r²: negative inside,
/// zero on the surface, positive outside.
double torus_implicit(double R, double r, const Vec3& p);

/// Torus around the Z axis through the origin: major radius R (centre of the
/// tube to the axis), minor radius r. The solid is
///   { p : (√(x²+y²) − R)² + z² ≤ r² }.
/// The ray is o + t·d (d need not be unit length; t is in units of |d|).
///
/// Writes the maximal intervals of t where the ray is inside the solid,
/// intersected with [t_min, t_max], to spans[], sorted and disjoint, and
/// returns how many (0, 1 or 2; a line crosses the surface at most 4 times).
/// A span reaching past t_min starts exactly at t_min with enters == false;
/// likewise t_max and leaves. t_min/t_max may be ±infinity. Spans of zero
/// length (tangent touches) are dropped, so t_in < t_out always.
///
/// Valid for any R ≥ 0 and r > 0: R > r ring, R == r horn, R < r spindle
/// (the inner "lemon" surface is interior to the solid and never reported),
/// R == 0 sphere. Invalid input (r ≤ 0, R < 0, non-finite values, d == 0,
/// t_min ≥ t_max or NaN) gives 0.
///
/// Accuracy: ends are accurate to ~1e-15·(R + r)/|d| in t plus the rounding
/// of o + t·d itself; a span thinner than ~1e-8·(R + r) (a ray grazing the
/// surface by ~1e-16 of the torus size) may be lost or, symmetrically, a
/// phantom of that size may appear where the ray touches the surface. Very
/// thin tori (R/r ≳ 1e4) lose accuracy: the quartic has to resolve r² from
/// terms of size (R + r)².
int intersect_torus(double R, double r, const Vec3& o, const Vec3& d, double t_min, double t_max,
                    TorusSpan spans[2]);

/// Outward unit normal at p (the normalized gradient of torus_implicit):
/// p minus the nearest point of the tube's core circle. On the Z axis (the
/// tips of a spindle torus) it is ±Z by the sign of z; at a point where the
/// gradient vanishes (the core circle, or the origin) it returns +Z.
Vec3 torus_normal(double R, double r, const Vec3& p);

}  // namespace raycast
