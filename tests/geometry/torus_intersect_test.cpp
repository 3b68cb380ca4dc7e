#include "geometry/primitives/torus_intersect.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

namespace raycast {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<TorusSpan> spans_of(double R, double r, const Vec3& o, const Vec3& d, double t_min = -kInf,
                                double t_max = kInf) {
  TorusSpan s[2];
  const int n = intersect_torus(R, r, o, d, t_min, t_max, s);
  EXPECT_GE(n, 0);
  EXPECT_LE(n, 2);
  return {s, s + std::clamp(n, 0, 2)};
}

struct Want {
  double t_in, t_out;
  bool enters = true, leaves = true;
};

void expect_spans(const std::vector<TorusSpan>& got, const std::vector<Want>& want, double tol) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    SCOPED_TRACE("span " + std::to_string(i));
    EXPECT_NEAR(got[i].t_in, want[i].t_in, tol);
    EXPECT_NEAR(got[i].t_out, want[i].t_out, tol);
    EXPECT_EQ(got[i].enters, want[i].enters);
    EXPECT_EQ(got[i].leaves, want[i].leaves);
  }
}

// ---------------------------------------------------------------------------
// Reference: the inside function in long double along the exact input ray,
// and a search for the places where a claimed classification is violated.

using LD = long double;

struct RefRay {
  LD ox, oy, oz, dx, dy, dz, R, r;
  RefRay(double R_, double r_, const Vec3& o, const Vec3& d)
      : ox(o.x), oy(o.y), oz(o.z), dx(d.x), dy(d.y), dz(d.z), R(R_), r(r_) {}
  LD g(LD t) const {
    const LD x = ox + t * dx, y = oy + t * dy, z = oz + t * dz;
    const LD q = std::sqrt(x * x + y * y) - R;
    return q * q + z * z - r * r;
  }
};

// Length of the longest stretch of [a, b] that contradicts want_inside
// (g > 0 where inside is claimed, g < 0 where outside is), found by refining
// every local extreme of a coarse sampling with a golden-section search and
// bisecting out to the edges of the offending stretch.
LD worst_violation(const RefRay& ref, LD a, LD b, bool want_inside) {
  if (!(b > a)) return 0;
  auto h = [&](LD t) { return want_inside ? ref.g(t) : -ref.g(t); };
  constexpr int kN = 24;
  LD ts[kN + 1], hs[kN + 1];
  for (int i = 0; i <= kN; ++i) {
    ts[i] = i == kN ? b : a + (b - a) * i / kN;
    hs[i] = h(ts[i]);
  }
  LD worst = 0;
  for (int i = 0; i <= kN; ++i) {
    if ((i > 0 && hs[i] < hs[i - 1]) || (i < kN && hs[i] < hs[i + 1])) continue;
    // Golden-section search for the maximum of h near sample i.
    LD lo = ts[std::max(i - 1, 0)], hi = ts[std::min(i + 1, kN)];
    const LD phi = 0.6180339887498948482L;
    LD x1 = hi - phi * (hi - lo), x2 = lo + phi * (hi - lo);
    LD h1 = h(x1), h2 = h(x2);
    for (int it = 0; it < 50; ++it) {
      if (h1 < h2) {
        lo = x1, x1 = x2, h1 = h2;
        x2 = lo + phi * (hi - lo), h2 = h(x2);
      } else {
        hi = x2, x2 = x1, h2 = h1;
        x1 = hi - phi * (hi - lo), h1 = h(x1);
      }
    }
    LD tm = ts[i], hm = hs[i];
    if (h1 > hm) tm = x1, hm = h1;
    if (h2 > hm) tm = x2, hm = h2;
    if (!(hm > 0)) continue;
    // The offending stretch is the run of h > 0 around tm: step out from tm
    // geometrically to the first point with h ≤ 0, then bisect; or it runs
    // to the end of [a, b].
    auto edge = [&](int step) {
      const LD end = step > 0 ? b : a;
      const LD span = std::abs(end - tm);
      LD inner = tm, outer = end;
      for (LD delta = span * 1e-15L; delta < span; delta *= 2) {
        const LD t = tm + step * delta;
        if (!(h(t) > 0)) {
          outer = t;
          break;
        }
        inner = t;
      }
      if (outer == end && h(end) > 0) return end;
      for (int it = 0; it < 80; ++it) {
        const LD mid = 0.5L * (inner + outer);
        (h(mid) > 0 ? inner : outer) = mid;
      }
      return inner;
    };
    worst = std::max(worst, edge(1) - edge(-1));
  }
  return worst;
}

// The minimum of g (of −g if !of_g) over [a, b] (coarse sampling, then a
// golden-section search around the smallest sample).
LD extreme_value(const RefRay& ref, LD a, LD b, bool of_g) {
  auto h = [&](LD t) { return of_g ? ref.g(t) : -ref.g(t); };
  constexpr int kN = 24;
  int best = 0;
  LD best_h = INFINITY, ts[kN + 1];
  for (int i = 0; i <= kN; ++i) {
    ts[i] = i == kN ? b : a + (b - a) * i / kN;
    const LD v = h(ts[i]);
    if (v < best_h) best_h = v, best = i;
  }
  LD lo = ts[std::max(best - 1, 0)], hi = ts[std::min(best + 1, kN)];
  const LD phi = 0.6180339887498948482L;
  LD x1 = hi - phi * (hi - lo), x2 = lo + phi * (hi - lo);
  LD h1 = h(x1), h2 = h(x2);
  for (int it = 0; it < 60; ++it) {
    if (h1 > h2) {
      lo = x1, x1 = x2, h1 = h2;
      x2 = lo + phi * (hi - lo), h2 = h(x2);
    } else {
      hi = x2, x2 = x1, h2 = h1;
      x1 = hi - phi * (hi - lo), h1 = h(x1);
    }
  }
  return std::min({best_h, h1, h2});
}

struct Stats {
  LD worst_violation = 0;  // relative to the torus size
  LD worst_end_g = 0;      // |g| at a surface end, relative to (R + r)²
  long rays = 0, spans = 0;
};

// The longest misclassified stretch of a ray allowed, relative to the torus
// size (R + r). The requirement is ~1e-6; the implementation achieves ~1e-10
// on these rays, so this leaves room for other compilers' rounding only.
constexpr double kMaxViolation = 1e-8;

// Checks one ray against the reference and returns a description of the
// first problem, or "" if none.
std::string check_ray(double R, double r, const Vec3& o, const Vec3& d, double t_min, double t_max,
                      Stats& stats, bool dense = false) {
  TorusSpan s[2];
  const int n = intersect_torus(R, r, o, d, t_min, t_max, s);
  ++stats.rays;
  stats.spans += n;
  if (n < 0 || n > 2) return "bad count";
  const RefRay ref(R, r, o, d);
  const LD B = static_cast<LD>(R) + r;
  const LD dn = std::sqrt(ref.dx * ref.dx + ref.dy * ref.dy + ref.dz * ref.dz);
  const LD to_rel = dn / B;  // t difference → fraction of the torus size
  // Structure: sorted, disjoint, inside [t_min, t_max], flags consistent.
  for (int i = 0; i < n; ++i) {
    if (!(s[i].t_in < s[i].t_out)) return "empty span";
    if (i > 0 && !(s[i - 1].t_out < s[i].t_in)) return "spans not disjoint and sorted";
    if (s[i].t_in < t_min || s[i].t_out > t_max) return "span outside [t_min, t_max]";
    if (!s[i].enters && s[i].t_in != t_min) return "cut start not at t_min";
    if (!s[i].leaves && s[i].t_out != t_max) return "cut end not at t_max";
  }
  // Range to examine: [t_min, t_max] within a slightly enlarged bounding sphere.
  const LD tc = -(ref.ox * ref.dx + ref.oy * ref.dy + ref.oz * ref.dz) / (dn * dn);
  const LD cx = ref.ox + tc * ref.dx, cy = ref.oy + tc * ref.dy, cz = ref.oz + tc * ref.dz;
  const LD rad = B * 1.001L;
  const LD h_sq = rad * rad - (cx * cx + cy * cy + cz * cz);
  if (!(h_sq > 0)) return n == 0 ? "" : "span outside the bounding sphere";
  const LD half = std::sqrt(h_sq) / dn;
  const LD lo = std::max<LD>(t_min, tc - half), hi = std::min<LD>(t_max, tc + half);
  if (!(lo < hi)) return n == 0 ? "" : "span outside the bounding sphere";
  // Ends on the surface.
  for (int i = 0; i < n; ++i) {
    if (s[i].t_in < lo || s[i].t_out > hi) return "span outside the bounding sphere";
    if (s[i].enters) stats.worst_end_g = std::max(stats.worst_end_g, std::abs(ref.g(s[i].t_in)) / (B * B));
    if (s[i].leaves) stats.worst_end_g = std::max(stats.worst_end_g, std::abs(ref.g(s[i].t_out)) / (B * B));
  }
  // No phantoms: every span holds an inside point and every gap between
  // spans an outside one, to within the reference's own rounding.
  const LD ref_noise = 16 * std::numeric_limits<LD>::epsilon() * B *
                       (std::abs(ref.ox) + std::abs(ref.oy) + std::abs(ref.oz) + B +
                        dn * std::max(std::abs(static_cast<LD>(lo)), std::abs(static_cast<LD>(hi))));
  for (int i = 0; i < n; ++i) {
    if (extreme_value(ref, s[i].t_in, s[i].t_out, true) > ref_noise) return "phantom span";
    if (i > 0 && extreme_value(ref, s[i - 1].t_out, s[i].t_in, false) > ref_noise) return "phantom gap";
  }
  // Spans inside, gaps outside.
  LD worst = 0;
  LD prev = lo;
  for (int i = 0; i < n; ++i) {
    worst = std::max(worst, worst_violation(ref, prev, s[i].t_in, false));
    worst = std::max(worst, worst_violation(ref, s[i].t_in, s[i].t_out, true));
    prev = s[i].t_out;
  }
  worst = std::max(worst, worst_violation(ref, prev, hi, false));
  worst *= to_rel;
  stats.worst_violation = std::max(stats.worst_violation, worst);
  if (worst > kMaxViolation) {
    char msg[80];
    std::snprintf(msg, sizeof msg, "misclassified stretch of relative length %.3g",
                  static_cast<double>(worst));
    return msg;
  }
  if (dense) {
    // Brute force: 1e5 samples; a disagreement is allowed only right at a
    // reported end or where the reference itself is within rounding of 0.
    constexpr int kSamples = 100000;
    for (int k = 0; k <= kSamples; ++k) {
      const LD t = lo + (hi - lo) * k / kSamples;
      const LD g = ref.g(t);
      bool in = false;
      LD nearest_end = INFINITY;
      for (int i = 0; i < n; ++i) {
        in = in || (t >= s[i].t_in && t <= s[i].t_out);
        nearest_end = std::min({nearest_end, std::abs(t - s[i].t_in), std::abs(t - s[i].t_out)});
      }
      if ((g < 0) != in && std::abs(g) > 1e-12L * B * B && nearest_end * to_rel > 1e-9L) {
        return "dense sample at t=" + std::to_string(static_cast<double>(t)) + " disagrees";
      }
    }
  }
  return "";
}

// ---------------------------------------------------------------------------
// Analytic cases on the torus R = 3, r = 1.

TEST(TorusIntersect, RayAlongXAxis) {
  const Vec3 o{-10, 0, 0}, d{1, 0, 0};
  expect_spans(spans_of(3, 1, o, d), {{6, 8}, {12, 14}}, 1e-13);
  expect_spans(spans_of(3, 1, o, d, 7, kInf), {{7, 8, false, true}, {12, 14}}, 1e-13);
  expect_spans(spans_of(3, 1, o, d, -kInf, 13), {{6, 8}, {12, 13, true, false}}, 1e-13);
  expect_spans(spans_of(3, 1, o, d, 9, 11), {}, 0);   // in the hole
  expect_spans(spans_of(3, 1, o, d, 15, 20), {}, 0);  // past it
  expect_spans(spans_of(3, 1, o, -d), {{-14, -12}, {-8, -6}}, 1e-13);
}

TEST(TorusIntersect, NonUnitDirectionScalesT) {
  expect_spans(spans_of(3, 1, {-10, 0, 0}, {2, 0, 0}), {{3, 4}, {6, 7}}, 1e-13);
  expect_spans(spans_of(3, 1, {-10, 0, 0}, {1e-3, 0, 0}), {{6000, 8000}, {12000, 14000}}, 1e-9);
  expect_spans(spans_of(3, 1, {10, 0, 0}, {-4, 0, 0}), {{1.5, 2}, {3, 3.5}}, 1e-13);
  expect_spans(spans_of(3, 1, {0, -10, 0}, {0, 1e3, 0}), {{6e-3, 8e-3}, {12e-3, 14e-3}}, 1e-16);
}

TEST(TorusIntersect, RayAlongZThroughTube) {
  expect_spans(spans_of(3, 1, {3, 0, 0}, {0, 0, 1}), {{-1, 1}}, 1e-14);
  expect_spans(spans_of(3, 1, {3, 0, -5}, {0, 0, 0.5}), {{8, 12}}, 1e-13);
  for (double theta : {0.3, 1.7, 3.0, -2.2}) {
    const Vec3 o{3 * std::cos(theta), 3 * std::sin(theta), 7};
    expect_spans(spans_of(3, 1, o, {0, 0, -1}), {{6, 8}}, 1e-13);
  }
  expect_spans(spans_of(3, 1, {0, 0, -5}, {0, 0, 1}), {}, 0);  // the axis, through the hole
}

TEST(TorusIntersect, RayStartingInside) {
  expect_spans(spans_of(3, 1, {3, 0, 0}, {-1, 0, 0}, 0, kInf), {{0, 1, false, true}, {5, 7}}, 1e-14);
  expect_spans(spans_of(3, 1, {3, 0, 0}, {1, 0, 0}, 0, kInf), {{0, 1, false, true}}, 1e-14);
  expect_spans(spans_of(3, 1, {3, 0, 0}, {-1, 0, 0}, -kInf, 0), {{-1, 0, true, false}}, 1e-14);
  expect_spans(spans_of(3, 1, {3, 0, 0}, {0, 0, 1}, -0.5, 0.5), {{-0.5, 0.5, false, false}}, 0);
  expect_spans(spans_of(3, 1, {3, 0, 0}, {0, 0, 1}, 2, 5), {}, 0);
  // A crossing exactly at t_max or t_min counts as a crossing.
  expect_spans(spans_of(3, 1, {3, 0, 0}, {0, 0, 1}, 0, 1), {{0, 1, false, true}}, 0);
  expect_spans(spans_of(3, 1, {3, 0, 0}, {0, 0, 1}, -1, 0), {{-1, 0, true, false}}, 0);
  expect_spans(spans_of(3, 1, {3, 0, 0}, {0, 0, 1}, -1, 1), {{-1, 1, true, true}}, 0);
}

TEST(TorusIntersect, FarEye) {
  // From 1e4 away the quartic in raw t would have coefficients up to 1e16.
  const double w = std::sqrt(0.75);  // z = 0.5: (|x| − 3)² = 0.75
  for (double dist : {1e3, 1e4, 1e6}) {
    SCOPED_TRACE(dist);
    const double tol = 4e-15 * dist;
    expect_spans(spans_of(3, 1, {-dist, 0, 0.5}, {1, 0, 0}),
                 {{dist - 3 - w, dist - 3 + w}, {dist + 3 - w, dist + 3 + w}}, tol);
    // The same line with |d| = 3.
    expect_spans(spans_of(3, 1, Vec3{-dist, 0, 0.5}, {3, 0, 0}),
                 {{(dist - 3 - w) / 3, (dist - 3 + w) / 3}, {(dist + 3 - w) / 3, (dist + 3 + w) / 3}}, tol);
  }
  // An eye 1e4 away on a diagonal, aimed at the tube's core point (3, 0, 0),
  // reached at t = 1: some span straddles t = 1, with both ends on the
  // surface, and the whole ray agrees with the reference.
  const Vec3 target{3, 0, 0};
  const Vec3 eye = target + normalize({1, 2, 0.5}) * 1e4;
  const Vec3 d = target - eye;
  const std::vector<TorusSpan> got = spans_of(3, 1, eye, d);
  ASSERT_FALSE(got.empty());
  bool straddles = false;
  for (const TorusSpan& s : got) {
    straddles = straddles || (s.t_in < 1 && s.t_out > 1);
    for (double t : {s.t_in, s.t_out}) EXPECT_NEAR(torus_implicit(3, 1, eye + t * d), 0, 1e-10);
  }
  Stats stats;
  EXPECT_EQ(check_ray(3, 1, eye, d, -kInf, kInf, stats, true), "");
  EXPECT_TRUE(straddles);
}

// Grazing rays: exactly tangent, and 1e-9 to either side.

TEST(TorusIntersect, TangentToTubeTop) {
  for (double e : {0.0, 1e-9, -1e-9}) {
    SCOPED_TRACE(e);
    const double z = 1 + e;
    // Along x at height z: touches the top circle at x = ±3.
    std::vector<TorusSpan> got = spans_of(3, 1, {-10, 0, z}, {1, 0, 0});
    if (e >= 0) {
      expect_spans(got, {}, 0);
    } else {
      const double w = std::sqrt((1 - z) * (1 + z));  // (|x| − 3)² ≤ 1 − z²
      expect_spans(got, {{7 - w, 7 + w}, {13 - w, 13 + w}}, 1e-12);
    }
    // Along x over y = 3: tangent to the top circle at (0, 3, z). The top
    // circle is parabolic and this is its asymptotic direction, so the
    // contact is of fourth order, g ≈ x⁴/36 − (1 − z²): in double precision
    // alone the ends would be uncertain by ~1e-9.
    got = spans_of(3, 1, {-10, 3, z}, {1, 0, 0});
    if (e >= 0) {
      expect_spans(got, {}, 0);
    } else {
      const double w = std::sqrt((1 - z) * (1 + z));
      const double x = std::sqrt(6 * w + w * w);  // √(x² + 9) ≤ 3 + w
      expect_spans(got, {{10 - x, 10 + x}}, 1e-12);
    }
  }
}

TEST(TorusIntersect, TangentToOuterEquator) {
  for (double e : {0.0, 1e-9, -1e-9}) {
    SCOPED_TRACE(e);
    const double y = 4 + e;
    const std::vector<TorusSpan> got = spans_of(3, 1, {-10, y, 0}, {1, 0, 0});
    if (e >= 0) {
      expect_spans(got, {}, 0);
    } else {
      const double x = std::sqrt((4 - y) * (4 + y));
      expect_spans(got, {{10 - x, 10 + x}}, 1e-11);
    }
  }
}

TEST(TorusIntersect, TangentToInnerEquatorFromTheTube) {
  // The line y = 2 in the equatorial plane runs through the tube and touches
  // the hole at x = 0: one span, not two.
  for (double e : {0.0, 1e-9, -1e-9}) {
    SCOPED_TRACE(e);
    const double y = 2 + e;
    const double x_out = std::sqrt((4 - y) * (4 + y));
    const std::vector<TorusSpan> got = spans_of(3, 1, {-10, y, 0}, {1, 0, 0});
    if (e >= 0) {
      expect_spans(got, {{10 - x_out, 10 + x_out}}, 1e-12);
    } else {
      const double x_in = std::sqrt((2 - y) * (2 + y));
      expect_spans(got, {{10 - x_out, 10 - x_in}, {10 + x_in, 10 + x_out}}, 1e-11);
    }
  }
}

TEST(TorusIntersect, TangentToHoleFromInside) {
  // The vertical line x = 2 lies in the hole and touches the inner equator.
  for (double e : {0.0, 1e-9, -1e-9}) {
    SCOPED_TRACE(e);
    const double x = 2 + e;
    const std::vector<TorusSpan> got = spans_of(3, 1, {x, 0, -10}, {0, 0, 1});
    if (e <= 0) {
      expect_spans(got, {}, 0);
    } else {
      const double z = std::sqrt((x - 2) * (4 - x));  // (x − 3)² + z² ≤ 1
      expect_spans(got, {{10 - z, 10 + z}}, 1e-11);
    }
  }
}

TEST(TorusIntersect, LinesThroughTheInnerSaddle) {
  // Every line through (2, 0, 0) in the tangent plane x = 2 touches the
  // saddle there: along z it stays outside, along y inside, and along the
  // asymptotic directions tan α = √2 (zero normal curvature) the contact is
  // of fourth order (the cubic term vanishes by symmetry): a quadruple root.
  // Perturbing such a line by one ulp opens or closes a span of ~ε^¼ ≈ 1e-4
  // of the torus, so double precision alone cannot classify it; these are
  // the cases the double-double check of uncertain samples is for.
  Stats stats;
  const double asymptotic = std::atan(std::sqrt(2.0));
  for (double alpha : {0.0, 0.3, asymptotic - 1e-6, asymptotic, asymptotic + 1e-6, 1.2, std::numbers::pi / 2,
                       std::numbers::pi - asymptotic, -asymptotic}) {
    for (double e : {0.0, 1e-9, -1e-9, 1e-12, -1e-12}) {
      const Vec3 dir{0, std::sin(alpha), std::cos(alpha)};
      for (double back : {0.0, 0.5, 10.0, 1e3}) {
        const Vec3 o = Vec3{2 + e, 0, 0} - back * dir;
        for (double t_min : {-kInf, 0.0}) {
          const std::string err = check_ray(3, 1, o, dir, t_min, kInf, stats, back == 10);
          EXPECT_EQ(err, "") << "alpha " << alpha << " e " << e << " back " << back;
        }
      }
    }
  }
}

// Other shapes.

TEST(TorusIntersect, SpindleTorus) {
  // R = 1 < r = 2: the rays below cross the inner "lemon" surface, which is
  // inside the solid and must not split the span.
  expect_spans(spans_of(1, 2, {-10, 0, 0}, {1, 0, 0}), {{7, 13}}, 1e-13);
  expect_spans(spans_of(1, 2, {0, 0, -10}, {0, 0, 1}), {{10 - std::sqrt(3.0), 10 + std::sqrt(3.0)}}, 1e-13);
  const double x = 1 + std::sqrt(3.0);  // at z = 1: (|x| − 1)² ≤ 3
  expect_spans(spans_of(1, 2, {-10, 0, 1}, {1, 0, 0}), {{10 - x, 10 + x}}, 1e-13);
  // From inside the lemon: one span, cut at the start.
  const std::vector<TorusSpan> got = spans_of(1, 2, {0.5, 0.2, 0.1}, {0.3, -0.4, 1}, 0, kInf);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_FALSE(got[0].enters);
  EXPECT_TRUE(got[0].leaves);
  EXPECT_NEAR(torus_implicit(1, 2, Vec3{0.5, 0.2, 0.1} + got[0].t_out * Vec3{0.3, -0.4, 1}), 0, 1e-14);
  EXPECT_NEAR(torus_normal(1, 2, {0, 0, std::sqrt(3.0)}).z, 1, 0);
}

TEST(TorusIntersect, HornTorusAndSphere) {
  // R = r: the tube touches itself at the origin, which is in the solid.
  expect_spans(spans_of(1, 1, {-10, 0, 0}, {1, 0, 0}), {{8, 12}}, 1e-13);
  expect_spans(spans_of(1, 1, {0, 0, -10}, {0, 0, 1}), {}, 0);
  // R = 0 is a sphere; the quartic is (|p|² − r²)², all double roots.
  expect_spans(spans_of(0, 1, {-10, 0, 0}, {1, 0, 0}), {{9, 11}}, 1e-13);
  const double w = std::sqrt(0.75);
  expect_spans(spans_of(0, 1, {-10, 0.5, 0}, {1, 0, 0}), {{10 - w, 10 + w}}, 1e-13);
  expect_spans(spans_of(0, 1, {-10, 1, 0}, {1, 0, 0}), {}, 0);
  expect_spans(spans_of(0, 2, {0, 0, 0}, {0, 1, 1}, 0, kInf), {{0, std::sqrt(2.0), false, true}}, 1e-13);
}

TEST(TorusIntersect, InvalidInput) {
  EXPECT_TRUE(spans_of(3, 0, {-10, 0, 0}, {1, 0, 0}).empty());
  EXPECT_TRUE(spans_of(-1, 1, {-10, 0, 0}, {1, 0, 0}).empty());
  EXPECT_TRUE(spans_of(3, 1, {-10, 0, 0}, {0, 0, 0}).empty());
  EXPECT_TRUE(spans_of(3, 1, {-10, 0, 0}, {1, 0, 0}, 5, 5).empty());
  EXPECT_TRUE(spans_of(3, 1, {-10, 0, 0}, {1, 0, 0}, 9, 5).empty());
  EXPECT_TRUE(spans_of(3, 1, {-10, 0, 0}, {1, 0, 0}, std::nan(""), 5).empty());
  EXPECT_TRUE(spans_of(3, 1, {std::nan(""), 0, 0}, {1, 0, 0}).empty());
  EXPECT_TRUE(spans_of(kInf, 1, {-10, 0, 0}, {1, 0, 0}).empty());
}

TEST(TorusNormal, OutwardGradient) {
  auto near = [](const Vec3& a, const Vec3& b) { return length(a - b) < 1e-15; };
  EXPECT_TRUE(near(torus_normal(3, 1, {4, 0, 0}), {1, 0, 0}));
  EXPECT_TRUE(near(torus_normal(3, 1, {2, 0, 0}), {-1, 0, 0}));
  EXPECT_TRUE(near(torus_normal(3, 1, {0, 3, 1}), {0, 0, 1}));
  EXPECT_TRUE(near(torus_normal(3, 1, {0, -3, -1}), {0, 0, -1}));
  const double c = std::sqrt(0.5);
  EXPECT_TRUE(near(torus_normal(3, 1, {0, 3 + c, c}), {0, c, c}));
  // Matches the normalized finite-difference gradient elsewhere.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uni(-4, 4);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 p{uni(rng), uni(rng), uni(rng) / 4};
    const double h = 1e-6;
    const Vec3 grad{
        (torus_implicit(3, 1, p + Vec3{h, 0, 0}) - torus_implicit(3, 1, p - Vec3{h, 0, 0})) / (2 * h),
        (torus_implicit(3, 1, p + Vec3{0, h, 0}) - torus_implicit(3, 1, p - Vec3{0, h, 0})) / (2 * h),
        (torus_implicit(3, 1, p + Vec3{0, 0, h}) - torus_implicit(3, 1, p - Vec3{0, 0, h})) / (2 * h)};
    EXPECT_LT(length(torus_normal(3, 1, p) - normalize(grad)), 1e-6) << p.x << " " << p.y << " " << p.z;
  }
  // Degenerate points: the axis and the core circle.
  EXPECT_TRUE(near(torus_normal(1, 2, {0, 0, 1.5}), {0, 0, 1}));
  EXPECT_TRUE(near(torus_normal(1, 2, {0, 0, -1.5}), {0, 0, -1}));
  EXPECT_TRUE(near(torus_normal(0, 1, {0, 0, -1}), {0, 0, -1}));
  EXPECT_NEAR(length(torus_normal(3, 1, {0, 0, 0})), 1, 1e-15);
  EXPECT_NEAR(length(torus_normal(3, 1, {3, 0, 0})), 1, 1e-15);
}

// ---------------------------------------------------------------------------
// Property test against the long-double reference.

struct Shape {
  double R, r;
};

// Ring tori fat and thin (R/r up to 1e5), horn, spindle, sphere, and the
// same shape at three scales.
constexpr Shape kShapes[] = {{3, 1}, {1, 0.25}, {10, 0.1}, {1, 1e-3},  {100, 1e-3},
                             {1, 1}, {0.5, 1},  {0, 1},    {300, 100}, {3e-3, 1e-3}};

Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> gauss;
  Vec3 v;
  do v = {gauss(rng), gauss(rng), gauss(rng)};
  while (length(v) < 1e-3);
  return normalize(v);
}

TEST(TorusIntersect, RandomRaysAgainstReference) {
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> unit(0, 1);
  auto uni = [&](double a, double b) { return a + (b - a) * unit(rng); };
  auto log_uni = [&](double a, double b) { return std::exp(uni(std::log(a), std::log(b))); };
  Stats stats;
  int failures = 0;
  constexpr int kRays = 120000;
  for (int i = 0; i < kRays; ++i) {
    const Shape shape = kShapes[i % std::size(kShapes)];
    const double R = shape.R, r = shape.r, B = R + r;
    Vec3 o, d;
    const int kind = static_cast<int>(unit(rng) * 6);
    // A surface point (θ, φ) on the solid's boundary (ρ ≥ 0 for a spindle)
    // and its outward normal.
    auto surface_point = [&](Vec3* n) {
      double theta, phi;
      do theta = uni(-std::numbers::pi, std::numbers::pi), phi = uni(-std::numbers::pi, std::numbers::pi);
      while (R + r * std::cos(phi) < 0);
      const double rho = R + r * std::cos(phi);
      *n = {std::cos(phi) * std::cos(theta), std::cos(phi) * std::sin(theta), std::sin(phi)};
      return Vec3{rho * std::cos(theta), rho * std::sin(theta), r * std::sin(phi)};
    };
    auto tangent_ray = [&](const Vec3& q, const Vec3& n) {
      Vec3 t = random_unit(rng);
      t = normalize(t - dot(t, n) * n);
      const double offset = unit(rng) < 0.2 ? 0.0 : std::copysign(B * log_uni(1e-12, 1e-5), uni(-1, 1));
      const double back = unit(rng) < 0.1 ? 0.0 : log_uni(1e-3 * B, 1e3);
      d = t;
      o = q + offset * n - back * t;
    };
    switch (kind) {
      case 0:  // anywhere near, any direction
        o = {uni(-2 * B, 2 * B), uni(-2 * B, 2 * B), uni(-2 * B, 2 * B)};
        d = random_unit(rng);
        break;
      case 1: {  // far away, aimed into the bounding box
        o = random_unit(rng) * log_uni(0.5 * B, 1e3);
        d = Vec3{uni(-B, B), uni(-B, B), uni(-r, r)} - o;
        break;
      }
      case 2: {  // nearly tangent at a random surface point
        Vec3 n;
        const Vec3 q = surface_point(&n);
        tangent_ray(q, n);
        break;
      }
      case 3: {  // nearly tangent at the special circles: tube top/bottom, outer and inner equator
        const double theta = uni(-std::numbers::pi, std::numbers::pi);
        const Vec3 radial{std::cos(theta), std::sin(theta), 0};
        const int which = static_cast<int>(unit(rng) * 4);
        Vec3 q, n;
        if (which == 0) q = R * radial + Vec3{0, 0, r}, n = {0, 0, 1};
        if (which == 1) q = R * radial - Vec3{0, 0, r}, n = {0, 0, -1};
        if (which == 2) q = (R + r) * radial, n = radial;
        if (which == 3) {
          if (R < r) {
            q = R * radial + Vec3{0, 0, r}, n = {0, 0, 1};
          } else {
            q = (R - r) * radial, n = -radial;
          }
        }
        tangent_ray(q, n);
        break;
      }
      case 4:  // near the axis, through the hole
        o = {uni(-0.1, 0.1) * r, uni(-0.1, 0.1) * r, std::copysign(log_uni(1e-3 * B, 1e3), uni(-1, 1))};
        d = Vec3{uni(-0.01, 0.01), uni(-0.01, 0.01), -o.z};
        break;
      default: {  // starting inside the solid: a random point of a tube cross-section
        double rho;
        do {
          const double theta = uni(-std::numbers::pi, std::numbers::pi),
                       phi = uni(-std::numbers::pi, std::numbers::pi);
          const double k = r * std::sqrt(unit(rng));
          rho = R + k * std::cos(phi);
          o = {rho * std::cos(theta), rho * std::sin(theta), k * std::sin(phi)};
        } while (rho < 0 || !(torus_implicit(R, r, o) < 0));
        d = random_unit(rng);
        break;
      }
    }
    d = d * (std::pow(10.0, uni(-3, 3)) / length(d));
    double t_min = -kInf, t_max = kInf;
    const double mode = unit(rng);
    if (mode < 0.2) {
      t_min = 0;
    } else if (mode < 0.5) {
      const double tc = -dot(o, d) / dot(d, d), scale = B / length(d);
      t_min = tc + uni(-1.5, 1.5) * scale;
      t_max = t_min + uni(0, 2) * scale;
    }
    const std::string err = check_ray(R, r, o, d, t_min, t_max, stats, i % 1000 == 0);
    if (!err.empty() && ++failures <= 10) {
      ADD_FAILURE() << err << "\n  R=" << R << " r=" << r << std::hexfloat << " o={" << o.x << ", " << o.y
                    << ", " << o.z << "} d={" << d.x << ", " << d.y << ", " << d.z << "} t=[" << t_min << ", "
                    << t_max << "]";
    }
  }
  EXPECT_EQ(failures, 0);
  std::printf(
      "  %ld rays, %ld spans; worst misclassified stretch %.3g of the torus size, worst |g| at an end %.3g\n",
      stats.rays, stats.spans, static_cast<double>(stats.worst_violation),
      static_cast<double>(stats.worst_end_g));
}

}  // namespace
}  // namespace raycast
