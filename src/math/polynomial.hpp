// Real roots of low-degree polynomials, robust enough for ray-surface
// intersection: no closed forms beyond the quadratic, no allocation.
//
// Coefficient convention (all functions here): LOWEST degree first,
//   p(x) = coeffs[0] + coeffs[1]·x + … + coeffs[degree]·x^degree.
#pragma once

namespace raycast {

/// Highest degree real_roots_in_interval accepts.
inline constexpr int kMaxPolyDegree = 8;

/// p(x) by Horner's rule.
double poly_eval(const double* coeffs, int degree, double x);

/// p(x) by Horner's rule, with a bound on its rounding error written to
/// *error_bound: |computed − exact p(x)| ≤ *error_bound for the given
/// (already rounded) coefficients, to first order: Higham's running error
/// bound ("Accuracy and Stability of Numerical Algorithms", 2nd ed., §5.1).
double poly_eval_bounded(const double* coeffs, int degree, double x, double* error_bound);

/// Real roots of a·x² + b·x + c, sorted ascending, written to roots[];
/// returns how many (0, 1 or 2).
///  - A double root (discriminant exactly 0) is returned ONCE (count 1).
///  - a == 0 falls back to the linear b·x + c (one root, or none if b == 0;
///    the identically zero polynomial also gives 0).
///  - No cancellation: q = −½(b + sign(b)·√disc), roots q/a and c/q
///    (Numerical Recipes §5.6), the discriminant with Kahan's fma correction
///    when b² ≈ 4ac, and coefficients pre-scaled by a power of two so b² and
///    4ac cannot overflow.
/// Non-finite coefficients give 0.
int solve_quadratic(double a, double b, double c, double roots[2]);

/// All real roots of p in the closed interval [lo, hi], sorted ascending and
/// distinct, written to roots[] (room for `degree` values); returns how many.
///
/// Method: roots are isolated by recursion on the derivatives. The roots of
/// p^(k+1) split [lo, hi] into pieces on which p^(k) is monotone, so each
/// piece holds at most one root of p^(k); one with a sign change is solved by
/// Halley's method safeguarded by bisection (the bracket always holds the
/// root) to full double precision. This runs as a loop from the lowest
/// derivatives (the quadratic one in closed form) up to p itself. Unlike
/// Ferrari/Cardano it never takes square roots of rounded discriminants, so
/// grazing rays do not lose roots.
///
/// Details the caller may rely on:
///  - Leading zero coefficients are dropped (degree is lowered), so a nominal
///    quartic with coeffs[4] == 0 is solved as a cubic. A tiny but non-zero
///    leading coefficient is fine: nothing divides by it.
///  - A constant polynomial (including the zero polynomial) has no isolated
///    roots: returns 0.
///  - An endpoint lo or hi is a root only when p evaluates to exactly 0 there.
///  - A multiple root: at an interior critical point c (root of p') where
///    |p(c)| is within twice the rounding-error bound of 0, c itself is
///    reported as one root. So an exact double root is returned once, about
///    as accurately as a simple root of p'. Two roots closer than the
///    precision can resolve (≈ 1e-8 relative for a quadratic cluster) merge
///    into that one root; a pair 1e-6 apart is still resolved.
///  - degree must be ≤ kMaxPolyDegree; otherwise, and for lo > hi or NaN or
///    infinite bounds (clip to a finite range first), returns 0.
int real_roots_in_interval(const double* coeffs, int degree, double lo, double hi, double* roots);

/// The building block of real_roots_in_interval, for callers that already
/// know p's critical points (e.g. because they need them too): roots of p in
/// [lo, hi], given `num_breaks` sorted points `breaks` in [lo, hi] such that p
/// is monotone between consecutive points of {lo, breaks…, hi}. Same output
/// conventions as real_roots_in_interval; at most `degree` roots are written.
/// Breaks are treated like the critical points above (a value within the
/// rounding-error bound of 0 there counts as a root).
int real_roots_in_monotone_pieces(const double* coeffs, int degree, const double* breaks, int num_breaks,
                                  double lo, double hi, double* roots);

}  // namespace raycast
