#include "math/polynomial.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace raycast {
namespace {

constexpr double kUnitRoundoff = 0.5 * std::numeric_limits<double>::epsilon();

// Enough for Halley/Newton to converge from any bracket and for pure
// bisection to shrink a bracket by 2^-100; the loop normally ends in 3 or 4.
constexpr int kMaxIterations = 100;

// Drops exactly-zero leading coefficients.
int effective_degree(const double* c, int degree) {
  while (degree > 0 && c[degree] == 0) --degree;
  return degree;
}

// p(x), p'(x) and p''(x)/2 in one Horner pass.
inline void eval_with_derivatives(const double* c, int n, double x, double* f, double* df, double* half_ddf) {
  double p = c[n], dp = 0, ddp = 0;
  for (int i = n - 1; i >= 0; --i) {
    ddp = ddp * x + dp;
    dp = dp * x + p;
    p = p * x + c[i];
  }
  *f = p;
  *df = dp;
  *half_ddf = ddp;
}

// The root of p in (a, b), where p(a) = fa and p(b) = fb are non-zero with
// opposite signs. Halley's method (cubically convergent; see e.g. Traub,
// "Iterative Methods for the Solution of Equations", 1964), falling back to
// bisection whenever the iterate leaves the bracket or the steps stop
// halving (the "rtsafe" safeguard, Press et al., Numerical Recipes 3rd ed.
// §9.4). The bracket [a, b] always contains a sign change, so the result is
// within it.
double solve_bracketed(const double* c, int n, double a, double b, double fa, double fb) {
  const bool rising = fa < 0;
  // Start at the secant point: exact for a linear piece, close on a short one.
  double x = a + (b - a) * (fa / (fa - fb));
  if (!(x > a && x < b)) x = a + 0.5 * (b - a);
  double step = b - a, step_old = step;
  for (int iter = 0; iter < kMaxIterations; ++iter) {
    double f, df, half_ddf;
    eval_with_derivatives(c, n, x, &f, &df, &half_ddf);
    if (f == 0) return x;
    if ((f < 0) == rising) {
      a = x;
    } else {
      b = x;
    }
    step_old = step;
    double x_new = x;
    const bool smooth_ok = df != 0 && std::abs(2 * f) <= std::abs(step_old * df);
    if (smooth_ok) {
      const double newton = f / df;
      // Halley: Newton's step divided by 1 − ½·newton·p''/p'; plain Newton
      // when that factor is far from 1 (far from the root).
      const double curv = half_ddf / df;  // p''/(2p')
      const double denom = 1 - newton * curv;
      step = denom > 0.5 && denom < 2 ? newton / denom : newton;
      x_new = x - step;
      // Converged when the step is a few ulps (rounding noise in p may then
      // point it either way, even out of the bracket), or when the error
      // left after it, below |p''/(2p')|·step², is under an ulp.
      if (std::abs(step) <= 4 * kUnitRoundoff * std::abs(x)) return x_new > a && x_new < b ? x_new : x;
      if (x_new > a && x_new < b && std::abs(curv) * step * step <= kUnitRoundoff * std::abs(x_new))
        return x_new;
    }
    if (!smooth_ok || !(x_new > a && x_new < b)) {
      x_new = a + 0.5 * (b - a);
      step = x_new - x;
      // a and b are adjacent doubles: x (one of them) is as good as it gets.
      if (!(x_new > a && x_new < b)) return x;
    }
    if (x_new == x) return x;
    x = x_new;
  }
  return x;
}

}  // namespace

double poly_eval(const double* coeffs, int degree, double x) {
  double y = coeffs[degree];
  for (int i = degree - 1; i >= 0; --i) y = y * x + coeffs[i];
  return y;
}

double poly_eval_bounded(const double* coeffs, int degree, double x, double* error_bound) {
  double y = coeffs[degree];
  double mu = 0.5 * std::abs(y);
  const double ax = std::abs(x);
  for (int i = degree - 1; i >= 0; --i) {
    y = y * x + coeffs[i];
    mu = ax * mu + std::abs(y);
  }
  *error_bound = kUnitRoundoff * (2 * mu - std::abs(y));
  return y;
}

int solve_quadratic(double a, double b, double c, double roots[2]) {
  if (!std::isfinite(a) || !std::isfinite(b) || !std::isfinite(c)) return 0;
  const double m = std::max(std::abs(a), std::max(std::abs(b), std::abs(c)));
  if (m == 0) return 0;
  // Scale by a power of two (exact) so the largest coefficient is in [½, 1):
  // b² and 4ac then cannot overflow, and the roots are unchanged.
  int e;
  std::frexp(m, &e);
  a = std::ldexp(a, -e);
  b = std::ldexp(b, -e);
  c = std::ldexp(c, -e);
  if (a == 0) {
    if (b == 0) return 0;
    roots[0] = -c / b;
    return 1;
  }
  // b² − 4ac. When the two nearly cancel, add back the rounding errors of
  // both products, which fma gives exactly (Kahan, "On the Cost of
  // Floating-Point Computation Without Extra-Precise Arithmetic", 2004).
  const double p = b * b, q = 4 * a * c;
  double disc = p - q;
  if (3 * std::abs(disc) < p + q) {
    const double dp = std::fma(b, b, -p);
    const double dq = std::fma(4 * a, c, -q);
    disc += dp - dq;
  }
  if (disc < 0) return 0;
  if (disc == 0) {
    roots[0] = -0.5 * b / a;
    return 1;
  }
  // q has the sign of b, so b and ±√disc never cancel; the second root comes
  // from Vieta's product x₁x₂ = c/a.
  const double qq = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  double r0 = qq / a, r1 = c / qq;
  if (r0 > r1) std::swap(r0, r1);
  int n = 0;
  if (std::isfinite(r0)) roots[n++] = r0;
  if (std::isfinite(r1) && (n == 0 || r1 > roots[0])) roots[n++] = r1;
  return n;
}

int real_roots_in_monotone_pieces(const double* coeffs, int degree, const double* breaks, int num_breaks,
                                  double lo, double hi, double* roots) {
  const int cap = degree;
  const int n = effective_degree(coeffs, degree);
  if (n <= 0 || !(lo <= hi) || !std::isfinite(lo) || !std::isfinite(hi)) return 0;
  int count = 0;
  auto emit = [&](double x) {
    if (count < cap && (count == 0 || x > roots[count - 1])) roots[count++] = x;
  };
  double a = lo;
  double fa = poly_eval(coeffs, n, lo);
  for (int i = 0; i <= num_breaks; ++i) {
    double b, fb;
    if (i < num_breaks) {
      b = std::min(std::max(breaks[i], a), hi);
      // At a critical point a value lost in rounding noise is a (multiple)
      // root; 2× covers the bound being first order only.
      double bound;
      fb = poly_eval_bounded(coeffs, n, b, &bound);
      if (std::abs(fb) <= 2 * bound) fb = 0;
    } else {
      b = hi;
      fb = poly_eval(coeffs, n, hi);
    }
    if (fa == 0) {
      emit(a);
    } else if (fb != 0 && (fa < 0) != (fb < 0)) {
      emit(solve_bracketed(coeffs, n, a, b, fa, fb));
    }
    a = b;
    fa = fb;
  }
  if (fa == 0) emit(a);
  return count;
}

int real_roots_in_interval(const double* coeffs, int degree, double lo, double hi, double* roots) {
  if (degree < 0 || degree > kMaxPolyDegree) return 0;
  const int n = effective_degree(coeffs, degree);
  if (n == 0 || !(lo <= hi) || !std::isfinite(lo) || !std::isfinite(hi)) return 0;
  // deriv[k] = p^(k), of degree n − k with a non-zero leading coefficient.
  double deriv[kMaxPolyDegree][kMaxPolyDegree + 1];
  for (int i = 0; i <= n; ++i) deriv[0][i] = coeffs[i];
  for (int k = 1; k < n; ++k) {
    for (int i = 0; i <= n - k; ++i) deriv[k][i] = (i + 1) * deriv[k - 1][i + 1];
  }
  // Upward from the lowest derivatives: the roots of p^(k+1) are the breaks
  // between the monotone pieces of p^(k). The roots of the linear or
  // quadratic p^(n−2) only supply breaks, so they come in closed form; where
  // that quadratic just touches zero the formula may drop the double root,
  // which is harmless: p^(n−2) keeps its sign there, so p^(n−3) stays
  // monotone across it.
  double buf_a[kMaxPolyDegree], buf_b[kMaxPolyDegree];
  double* breaks = buf_a;
  double* next = buf_b;
  int num_breaks = 0;
  if (n == 2) {
    const double x = -deriv[1][0] / deriv[1][1];  // root of the linear p'
    if (x > lo && x < hi) breaks[num_breaks++] = x;
  } else if (n >= 3) {
    const double* quad = deriv[n - 2];
    double q[2];
    const int nq = solve_quadratic(quad[2], quad[1], quad[0], q);
    for (int i = 0; i < nq; ++i) {
      if (q[i] > lo && q[i] < hi) breaks[num_breaks++] = q[i];
    }
  }
  for (int k = n - 3; k >= 1; --k) {
    num_breaks = real_roots_in_monotone_pieces(deriv[k], n - k, breaks, num_breaks, lo, hi, next);
    std::swap(breaks, next);
  }
  return real_roots_in_monotone_pieces(coeffs, n, breaks, num_breaks, lo, hi, roots);
}

}  // namespace raycast
