#include "geometry/torus_intersect.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "math/polynomial.hpp"

namespace raycast {
namespace {

// Relative slack on the bounding sphere and slab. No root lies near their
// surfaces except at a zero-length touch, so widening only costs range.
constexpr double kBoundMargin = 1e-6;

// Rounding-error bound of local_implicit, in ulps of the terms below; about
// 4× the worst case of the estimate, so a sign outside it is certain.
constexpr double kImplicitErrorUlps = 8;

// Newton on the inside function converges in a few steps from the quartic's
// root; bisection alone needs ~60 to get to rounding level.
constexpr int kMaxRefineIterations = 80;

// A span in the scaled local parameter s, before conversion to t.
struct LocalSpan {
  double s_in, s_out;
  bool enters, leaves;
};

// The inside function (ρ − R)² + z² − r² at local parameter s; optionally its
// s-derivative, and a bound on its rounding error: each coordinate of c + s·u
// is off by ~ε(|p| + |s|), which moves g by up to 2(|q| + |z|) times that,
// plus ~ε per square.
inline double local_implicit(const Vec3& c, const Vec3& u, double R, double r, double s, double* dg = nullptr,
                             double* err = nullptr) {
  const Vec3 p = c + s * u;
  const double rho = std::sqrt(p.x * p.x + p.y * p.y);
  const double q = rho - R;
  if (dg) *dg = rho > 0 ? 2 * (q * (p.x * u.x + p.y * u.y) / rho + p.z * u.z) : 0;
  if (err) {
    *err = kImplicitErrorUlps * std::numeric_limits<double>::epsilon() *
           ((std::abs(q) + std::abs(p.z)) * (rho + std::abs(p.z) + std::abs(s)) + r * r);
  }
  return q * q + p.z * p.z - r * r;
}

// A root of the inside function g in the bracket [a, b], where g(a) = ga and
// g(b) = gb have opposite signs, by Newton's method from s safeguarded with
// bisection. g rather than the quartic, because g's roots are simple
// wherever the ray really crosses the surface, and for a thin torus the
// quartic's rounding noise (relative to r²) can move or hide its roots
// while g stays accurate.
double refine_root(const Vec3& c, const Vec3& u, double R, double r, double a, double ga, double b, double gb,
                   double s) {
  if ((ga < 0) == (gb < 0)) return s;
  const bool rising = ga < 0;
  const double tol = 2 * std::numeric_limits<double>::epsilon() * (std::abs(a) + std::abs(b));
  if (!(s > a && s < b)) s = a + 0.5 * (b - a);
  for (int iter = 0; iter < kMaxRefineIterations; ++iter) {
    double dg;
    const double g = local_implicit(c, u, R, r, s, &dg);
    if (g == 0) return s;
    ((g < 0) == rising ? a : b) = s;
    const double newton = dg != 0 ? g / dg : 0;
    if (dg != 0 && std::abs(newton) <= tol) return s - newton > a && s - newton < b ? s - newton : s;
    double s_new = s - newton;
    if (dg == 0 || !(s_new > a && s_new < b)) {
      s_new = a + 0.5 * (b - a);
      if (!(s_new > a && s_new < b)) return s;
    }
    s = s_new;
  }
  return s;
}

}  // namespace

double torus_implicit(double R, double r, const Vec3& p) {
  const double q = std::sqrt(p.x * p.x + p.y * p.y) - R;
  return q * q + p.z * p.z - r * r;
}

int intersect_torus(double R, double r, const Vec3& o, const Vec3& d, double t_min, double t_max,
                    TorusSpan spans[2]) {
  if (!(r > 0) || !(R >= 0) || !std::isfinite(R + r)) return 0;
  if (!is_finite(o) || !is_finite(d) || !(t_min < t_max)) return 0;
  const double dd = dot(d, d);
  const double dn = std::sqrt(dd);
  if (!(dn > 0) || !std::isfinite(dn)) return 0;

  // Local frame, so the quartic's coefficients are all O(1) however far the
  // eye is: unit direction u, parameter origin at the ray's point c nearest
  // the centre, lengths in units of B = R + r (the bounding sphere's radius).
  // Local parameter s ↔ t = t_c + s·B/|d|. The fma leaves c on the true line
  // to within rounding of c itself; o + t_c·(d/|d|)·|d| would be off the
  // line by ~1e-16·|o|, which from 1e4 away is a visible shift.
  const double B = R + r, inv_b = 1 / B;
  const double t_c = -dot(o, d) / dd;
  const Vec3 c = Vec3{std::fma(t_c, d.x, o.x), std::fma(t_c, d.y, o.y), std::fma(t_c, d.z, o.z)} * inv_b;
  const Vec3 u = d / dn;
  const double s_per_t = dn * inv_b;
  const double rs = r * inv_b, big_rs = R * inv_b;

  // Range of s inside the bounding sphere |p| ≤ 1 and the slab |z| ≤ r.
  const double uu = dot(u, u), cu = dot(c, u), cc = dot(c, c);
  const double sphere = 1 + kBoundMargin;
  const double h_sq = sphere * sphere - cc;
  if (!(h_sq > 0)) return 0;
  const double h = std::sqrt(h_sq);
  double lo = -cu - h, hi = -cu + h;
  const double slab = rs + kBoundMargin;
  if (u.z != 0) {
    double sa = (-slab - c.z) / u.z, sb = (slab - c.z) / u.z;
    if (sa > sb) std::swap(sa, sb);
    lo = std::max(lo, sa);
    hi = std::min(hi, sb);
  } else if (std::abs(c.z) > slab) {
    return 0;
  }
  const double s_min = (t_min - t_c) * s_per_t, s_max = (t_max - t_c) * s_per_t;
  const bool clip_lo = s_min > lo, clip_hi = s_max < hi;
  if (clip_lo) lo = s_min;
  if (clip_hi) hi = s_max;
  if (!(lo < hi)) return 0;

  // With P(s) = c + s·u, the surface is (|P|² + R² − r²)² − 4R²(x² + y²) = 0
  // (e.g. Hanrahan, "Ray Tracing Algebraic Surfaces", SIGGRAPH 1983;
  // Cychosz, Graphics Gems II, "Intersecting a Ray with a Torus"). Writing
  // |P|² + R² − r² = uu·s² + 2cu·s + e and x² + y² = uxy·s² + 2kxy·s + cxy:
  const double e = cc + big_rs * big_rs - rs * rs;
  const double four_r2 = 4 * big_rs * big_rs;
  const double cxy = c.x * c.x + c.y * c.y;
  const double kxy = c.x * u.x + c.y * u.y;
  const double uxy = u.x * u.x + u.y * u.y;
  const double f[5] = {e * e - four_r2 * cxy, 4 * cu * e - 2 * four_r2 * kxy,
                       4 * cu * cu + 2 * uu * e - four_r2 * uxy, 4 * uu * cu, uu * uu};
  const double df[4] = {f[1], 2 * f[2], 3 * f[3], 4 * f[4]};

  // The quartic's roots and critical points split [lo, hi] into pieces; the
  // inside test is sampled at every piece's midpoint and at every critical
  // point. Sampling the critical points catches a span (or gap) that the
  // quartic's rounding hides: a grazing ray, where the quartic only touches
  // zero; a sphere (R = 0), whose roots are all double; or a thin torus,
  // whose quartic resolves r² only to ~ε(R + r)².
  double crit[3], roots[4];
  const int num_crit = real_roots_in_interval(df, 3, lo, hi, crit);
  const int num_roots = real_roots_in_monotone_pieces(f, 4, crit, num_crit, lo, hi, roots);
  double bp[9];
  bool bp_is_crit[9];
  int nb = 0;
  bp[nb] = lo, bp_is_crit[nb++] = false;
  for (int i = 0, j = 0; i < num_crit || j < num_roots;) {
    const bool take_crit = j == num_roots || (i < num_crit && crit[i] < roots[j]);
    bp[nb] = take_crit ? crit[i++] : roots[j++];
    bp_is_crit[nb++] = take_crit;
  }
  bp[nb] = hi, bp_is_crit[nb++] = false;

  // Classify the samples by the exact inside test. A sample whose value is
  // within rounding of 0 (a touch, or the sliver between two roots there)
  // takes its neighbours' class when they agree, so a touch makes neither a
  // phantom span nor a phantom gap; for R < r the roots on the inner lemon
  // (inside the solid) merge away. guess[k] is a breakpoint between samples
  // k − 1 and k, the starting point for locating a crossing there.
  constexpr signed char kOut = 0, kIn = 1, kUnsure = 2;
  double xs[12], gs[12], guess[12];
  signed char cls[12];
  int ns = 0;
  double pending_bp = lo;
  auto add_sample = [&](double x) {
    if (ns > 0 && !(x > xs[ns - 1])) return;
    double err;
    xs[ns] = x;
    gs[ns] = local_implicit(c, u, big_rs, rs, x, nullptr, &err);
    cls[ns] = std::abs(gs[ns]) <= err ? kUnsure : (gs[ns] < 0 ? kIn : kOut);
    guess[ns++] = pending_bp;
  };
  for (int i = 0; i + 1 < nb; ++i) {
    if (i > 0) {
      if (bp_is_crit[i]) {
        pending_bp = std::numeric_limits<double>::quiet_NaN();
        add_sample(bp[i]);
      }
      pending_bp = bp[i];
    }
    if (bp[i + 1] > bp[i]) add_sample(0.5 * (bp[i] + bp[i + 1]));
  }
  bool in_at[12];
  for (int k = 0; k < ns; ++k) {
    if (cls[k] != kUnsure) {
      in_at[k] = cls[k] == kIn;
      continue;
    }
    int before = kUnsure, after = kUnsure;
    for (int j = k - 1; j >= 0 && before == kUnsure; --j) before = cls[j];
    for (int j = k + 1; j < ns && after == kUnsure; ++j) after = cls[j];
    in_at[k] = before == after && before != kUnsure ? before == kIn : gs[k] < 0;
  }

  // Runs of inside samples are the spans. Each surface end is a root of the
  // inside function between the two samples where the class changes (or
  // between the last sample and the edge of the range).
  // Samples ka < kb (−1: lo, ns: hi); an unsure sample is itself on the
  // surface to within rounding.
  auto crossing = [&](int ka, int kb) {
    if (ka >= 0 && cls[ka] == kUnsure) return xs[ka];
    if (kb < ns && cls[kb] == kUnsure) return xs[kb];
    double a = lo, ga, b = hi, gb;
    if (ka >= 0) {
      a = xs[ka], ga = gs[ka];
    } else {
      ga = local_implicit(c, u, big_rs, rs, lo);
    }
    if (kb < ns) {
      b = xs[kb], gb = gs[kb];
    } else {
      gb = local_implicit(c, u, big_rs, rs, hi);
    }
    const double start = kb < ns && !std::isnan(guess[kb]) ? guess[kb] : 0.5 * (a + b);
    return refine_root(c, u, big_rs, rs, a, ga, b, gb, start);
  };
  LocalSpan local[6];
  int n = 0;
  for (int k = 0; k < ns; ++k) {
    if (!in_at[k] || (k > 0 && in_at[k - 1])) continue;
    LocalSpan& span = local[n++];
    if (k == 0) {
      span.enters = !clip_lo;
      span.s_in = clip_lo ? lo : crossing(-1, 0);
    } else {
      span.enters = true;
      span.s_in = crossing(k - 1, k);
    }
    int last = k;
    while (last + 1 < ns && in_at[last + 1]) ++last;
    if (last + 1 == ns) {
      span.leaves = !clip_hi;
      span.s_out = clip_hi ? hi : crossing(last, ns);
    } else {
      span.leaves = true;
      span.s_out = crossing(last, last + 1);
    }
  }
  // Only rounding at a touch can make more than two spans; remove whichever
  // tiny span or gap is smallest until two remain.
  while (n > 2) {
    int best = 0;
    bool best_is_gap = false;
    double best_len = local[0].s_out - local[0].s_in;
    for (int i = 0; i < n; ++i) {
      const double len = local[i].s_out - local[i].s_in;
      if (len < best_len) best = i, best_is_gap = false, best_len = len;
      if (i + 1 < n) {
        const double gap = local[i + 1].s_in - local[i].s_out;
        if (gap < best_len) best = i, best_is_gap = true, best_len = gap;
      }
    }
    if (best_is_gap) {
      local[best].s_out = local[best + 1].s_out;
      local[best].leaves = local[best + 1].leaves;
      ++best;
    }
    for (int i = best; i + 1 < n; ++i) local[i] = local[i + 1];
    --n;
  }

  // Back to t; cut ends are exactly t_min / t_max.
  // Rounding in the conversion may push an end a hair past t_min/t_max, or
  // close up a sub-ulp gap or span; clamp, merge and drop accordingly.
  int m = 0;
  for (int i = 0; i < n; ++i) {
    TorusSpan span{local[i].enters ? std::max(t_min, t_c + local[i].s_in / s_per_t) : t_min,
                   local[i].leaves ? std::min(t_max, t_c + local[i].s_out / s_per_t) : t_max, local[i].enters,
                   local[i].leaves};
    if (!(span.t_out > span.t_in)) continue;
    if (m > 0 && spans[m - 1].t_out >= span.t_in) {
      spans[m - 1].t_out = span.t_out;
      spans[m - 1].leaves = span.leaves;
      continue;
    }
    spans[m++] = span;
  }
  return m;
}

Vec3 torus_normal(double R, double /*r*/, const Vec3& p) {
  const double rho = std::sqrt(p.x * p.x + p.y * p.y);
  // ∇g/2 = ((ρ − R)/ρ·x, (ρ − R)/ρ·y, z); on the axis only the z part is defined.
  const double s = rho > 0 ? (rho - R) / rho : 0;
  const Vec3 n{s * p.x, s * p.y, p.z};
  if (n.x == 0 && n.y == 0 && n.z == 0) return {0, 0, 1};
  return normalize(n);
}

}  // namespace raycast
