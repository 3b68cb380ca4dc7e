#include "geometry/primitives/torus_intersect.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "math/polynomial.hpp"

namespace raycast {
namespace {

// Relative slack on the bounding sphere and slab. No root lies near their
// surfaces except at a zero-length touch, so widening only costs range.
constexpr double kBoundMargin = 1e-6;

// Rounding-error bound of local_implicit, in ulps of the terms it names;
// about 3× the worst error measured near the surface, so a sign outside the
// bound is certain.
constexpr double kImplicitErrorUlps = 4;

// A crossing whose position rounding leaves uncertain by less than this (in
// units of the torus size) is accepted as is; in a wider band (a grazing
// crossing, where the inside function is flat) Newton goes on with exact
// values.
constexpr double kNarrowBand = 1e-14;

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

// Double-double arithmetic (an unevaluated sum hi + lo; Dekker 1971, and
// Hida, Li & Bailey, "Algorithms for Quad-Double Precision Floating Point
// Arithmetic", 2001), for the rare samples whose sign double precision
// cannot settle.
struct DD {
  double hi, lo;
};

inline DD quick_two_sum(double a, double b) {  // |a| ≥ |b|
  const double s = a + b;
  return {s, b - (s - a)};
}

inline DD two_sum(double a, double b) {
  const double s = a + b, bb = s - a;
  return {s, (a - (s - bb)) + (b - bb)};
}

inline DD dd_add(const DD& x, const DD& y) {
  const DD s = two_sum(x.hi, y.hi);
  return quick_two_sum(s.hi, s.lo + (x.lo + y.lo));
}

inline DD dd_mul(const DD& x, const DD& y) {
  const double p = x.hi * y.hi;
  const double e = std::fma(x.hi, y.hi, -p) + (x.hi * y.lo + x.lo * y.hi);
  return quick_two_sum(p, e);
}

inline DD dd_sqrt(const DD& x) {
  if (!(x.hi > 0)) return {0, 0};
  const double r = std::sqrt(x.hi);
  const double p = r * r, e = std::fma(r, r, -p);
  return quick_two_sum(r, ((x.hi - p) - e + x.lo) / (2 * r));
}

// The inside function at o + t·d, in double-double from the caller's exact
// input ray; *err bounds its error (a few units of ε² times the squared size
// of the terms, generously).
double implicit_dd(double R, double r, const Vec3& o, const Vec3& d, double t, double* err) {
  DD p[3];
  double size = R + r;
  for (int i = 0; i < 3; ++i) {
    const double prod = t * d[i];
    p[i] = dd_add({o[i], 0}, {prod, std::fma(t, d[i], -prod)});
    size = std::max(size, std::abs(o[i]) + std::abs(prod));
  }
  const DD rho = dd_sqrt(dd_add(dd_mul(p[0], p[0]), dd_mul(p[1], p[1])));
  const DD q = dd_add(rho, {-R, 0});
  const DD r2 = quick_two_sum(r * r, std::fma(r, r, -r * r));
  const DD g = dd_add(dd_add(dd_mul(q, q), dd_mul(p[2], p[2])), {-r2.hi, -r2.lo});
  const double eps = std::numeric_limits<double>::epsilon();
  *err = 64 * eps * eps * size * size;
  return g.hi + g.lo;
}

// Classes of a sample of the inside function.
constexpr int kOut = 0, kIn = 1, kUnsure = 2;

// The ray in the local frame (c + s·u, lengths in units of B = R + r),
// together with the caller's ray o + t·d for exact re-evaluation.
struct Frame {
  Vec3 c, u;
  double R, r;  // local radii
  const Vec3& o;
  const Vec3& d;
  double R0, r0;  // original radii
  double t_c, s_per_t, inv_b;

  // The class at s, and the inside function there (in local units) in *g.
  // Where double precision cannot settle the sign, double-double on the
  // input ray itself does (the local copy c + s·u is only accurate to ~ε).
  int classify(double s, double* g) const {
    double err;
    *g = local_implicit(c, u, R, r, s, nullptr, &err);
    if (std::abs(*g) > err) return *g < 0 ? kIn : kOut;
    const double exact = implicit_dd(R0, r0, o, d, t_c + s / s_per_t, &err);
    if (!(std::abs(exact) > err)) return kUnsure;
    *g = exact * inv_b * inv_b;
    return exact < 0 ? kIn : kOut;
  }
};

// A root of the inside function g in the bracket [a, b], where g(a) = ga and
// g(b) = gb have opposite signs, by Newton's method from s safeguarded with
// bisection. g rather than the quartic, because g's roots are simple
// wherever the ray really crosses the surface, and for a thin torus the
// quartic's rounding noise (relative to r²) can move or hide its roots
// while g stays accurate. Where g is lost in rounding (a grazing crossing)
// its value comes from Frame::classify's double-double evaluation.
double refine_root(const Frame& fr, double a, double ga, double b, double gb, double s) {
  if ((ga < 0) == (gb < 0)) return s;
  const bool rising = ga < 0;
  // Local coordinates are O(1), so positions resolve to ~ε absolute.
  const double tol = 2 * std::numeric_limits<double>::epsilon() * (1 + std::max(std::abs(a), std::abs(b)));
  if (!(s > a && s < b)) s = a + 0.5 * (b - a);
  for (int iter = 0; iter < kMaxRefineIterations; ++iter) {
    double dg, err;
    double g = local_implicit(fr.c, fr.u, fr.R, fr.r, s, &dg, &err);
    if (!(std::abs(g) > err)) {
      // Within rounding of the surface. Done if that band is narrow (a clean
      // crossing); otherwise continue with the exact value (dg is still
      // accurate: only g cancels).
      if (std::abs(dg) * kNarrowBand >= err) return s;
      if (fr.classify(s, &g) == kUnsure) return s;  // on the surface to double-double precision
    }
    if (g == 0) return s;
    ((g < 0) == rising ? a : b) = s;
    double s_new = s;
    if (dg != 0) {
      const double newton = g / dg;
      s_new = s - newton;
      if (std::abs(newton) <= tol) return s_new > a && s_new < b ? s_new : s;
    }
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
  // (e.g. Hanrahan, "Ray Tracing Algebraic Surfaces", SIGGRAPH 1983). Writing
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
  // (inside the solid) merge away. guess[k] is the breakpoint before sample
  // k, the starting point for locating a crossing between samples k − 1, k.
  const Frame frame{c, u, big_rs, rs, o, d, R, r, t_c, s_per_t, inv_b};
  double xs[16], gs[16], guess[16];
  int cls[16];  // kIn, kOut or kUnsure per sample
  int ns = 0;
  double pending_bp = lo;
  auto add_sample = [&](double x) {
    if (ns > 0 && !(x > xs[ns - 1])) return;
    xs[ns] = x;
    cls[ns] = frame.classify(x, &gs[ns]);
    guess[ns++] = pending_bp;
  };
  // A cut end is sampled too: on a thin torus a span starting there may end
  // at a root the quartic lost, with the piece's midpoint already outside.
  if (clip_lo) add_sample(lo);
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
  if (clip_hi) add_sample(hi);
  bool in_at[16];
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
  // inside function between the samples ka < kb where the class changes
  // (−1: the range's start lo, ns: its end hi); an unsure sample is itself
  // on the surface to within rounding.
  auto crossing = [&](int ka, int kb) {
    if (ka >= 0 && cls[ka] == kUnsure) return xs[ka];
    if (kb < ns && cls[kb] == kUnsure) return xs[kb];
    double a = lo, ga, b = hi, gb;
    if (ka >= 0) {
      a = xs[ka], ga = gs[ka];
    } else {
      frame.classify(lo, &ga);
    }
    if (kb < ns) {
      b = xs[kb], gb = gs[kb];
    } else {
      frame.classify(hi, &gb);
    }
    const double start = kb < ns && !std::isnan(guess[kb]) ? guess[kb] : 0.5 * (a + b);
    return refine_root(frame, a, ga, b, gb, start);
  };
  LocalSpan local[8];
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

  // Back to t; cut ends are exactly t_min / t_max, and so is a crossing found
  // exactly at one. Rounding in the conversion may push an end a hair past
  // t_min/t_max, or close up a sub-ulp gap or span; clamp, merge and drop.
  auto to_t = [&](double x) {
    if (clip_lo && x == lo) return t_min;
    if (clip_hi && x == hi) return t_max;
    return std::clamp(t_c + x / s_per_t, t_min, t_max);
  };
  int m = 0;
  for (int i = 0; i < n; ++i) {
    TorusSpan span{local[i].enters ? to_t(local[i].s_in) : t_min,
                   local[i].leaves ? to_t(local[i].s_out) : t_max, local[i].enters, local[i].leaves};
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
