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
/// likewise t_max and leaves. A crossing exactly at t_min or t_max counts as
/// a crossing (t_in == t_min, enters == true). t_min/t_max may be ±infinity.
/// Touches (tangent rays) give no zero-length span, and a ray that touches
/// the surface from inside gets one span, not two: t_in < t_out always.
///
/// Valid for any R ≥ 0 and r > 0: R > r ring (thin ones too), R == r horn,
/// R < r spindle (the inner "lemon" surface is interior to the solid and
/// never reported), R == 0 sphere. Invalid input (r ≤ 0, R < 0, non-finite
/// values, d == 0 or |d| beyond ~1e±150, t_min ≥ t_max or NaN) gives 0.
///
/// Method: the quartic (|p|² + R² − r²)² − 4R²(x² + y²) in a local frame
/// (shifted to the ray's point nearest the centre, scaled by R + r) only
/// proposes breakpoints, its roots and critical points; the inside function
/// itself, sampled between and at them, decides the spans, and locates each
/// end by safeguarded Newton. Where the inside function's sign is lost in
/// double rounding (touches, grazing rays, lines of fourth-order contact)
/// it is re-evaluated in double-double on the input ray.
///
/// Accuracy: an end is accurate to a few ulps of t, or ~1e-15·(R + r)/|d|
/// in t, whichever is larger, except at grazing crossings where the surface
/// position along the ray is itself ill-conditioned. In tests against a
/// long-double reference (≥ 2 million random, aimed, near-tangent, through-
/// the-hole rays, eyes up to 1e3 away, R/r up to 1e5) no misclassified
/// stretch exceeded ~1e-10 of the torus size.
int intersect_torus(double R, double r, const Vec3& o, const Vec3& d, double t_min, double t_max,
                    TorusSpan spans[2]);

/// Outward unit normal at p (the normalized gradient of torus_implicit):
/// p minus the nearest point of the tube's core circle. On the Z axis (the
/// tips of a spindle torus) it is ±Z by the sign of z; at a point where the
/// gradient vanishes (the core circle, or the origin) it returns +Z.
Vec3 torus_normal(double R, double r, const Vec3& p);

}  // namespace raycast
