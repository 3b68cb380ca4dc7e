// Interval arithmetic for implicit solids (geometry/primitives/implicit):
// an Interval holds every value an expression can take over a box of
// inputs, rounded outward, so a piece of a ray whose interval excludes 0
// is proven to hold no surface (Moore, "Interval Analysis", 1966; the use
// for ray casting implicit surfaces is Mitchell's, "Robust ray
// intersection with interval arithmetic", Graphics Interface 1990).
//
// Rounding: + - * / and sqrt are correctly rounded (IEEE 754), so one
// relative 2^-52 outward covers them; libm's exp, log, sin, cos, tan,
// atan2 and pow are within a few ulps in glibc, and get 2^-49. An exact
// zero is not widened (a rounded sum is zero only when exact). A result
// that comes out NaN (inf - inf, 0 · inf) becomes the whole line.
// Where an operation's domain is partly left (sqrt or log of an interval
// reaching below 0, a division by an interval holding 0, pow of a base
// reaching below 0) the result is the whole line too: "nothing is proven
// here", and the caller subdivides, deciding the smallest pieces by point
// samples. Where it is wholly left, the result is NaN: every sample there
// is NaN (which counts as outside), and NaN propagates through every
// operation, as the point evaluation's NaN does (min and max included).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace raycast::field {

struct Interval {
  double lo, hi;  // uninitialised by default: a tape's register file is not zeroed per sample

  // cppcheck-suppress uninitMemberVar
  Interval() = default;
  constexpr Interval(double v) : lo(v), hi(v) {}  // NOLINT(google-explicit-constructor): a point
  constexpr Interval(double l, double h) : lo(l), hi(h) {}

  static constexpr double kInf = std::numeric_limits<double>::infinity();
  static Interval whole() { return {-kInf, kInf}; }
  /// Outside the domain everywhere (sqrt of a negative): every sample is NaN.
  static Interval nan() { return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()}; }
  bool is_nan() const { return std::isnan(lo); }
  static Interval point(double v) { return {v, v}; }
  bool contains(double v) const { return lo <= v && v <= hi; }
  bool is_whole() const { return lo == -kInf && hi == kInf; }
};

namespace interval_detail {
inline constexpr double kBasic = 0x1p-52;  // correctly rounded operations
inline constexpr double kLibm = 0x1p-49;   // libm's functions
inline double down(double x, double k = kBasic) { return x - std::fabs(x) * k; }
inline double up(double x, double k = kBasic) { return x + std::fabs(x) * k; }
inline Interval out(double lo, double hi, double k = kBasic) {
  Interval r{down(lo, k), up(hi, k)};
  if (std::isnan(r.lo) || std::isnan(r.hi)) return Interval::whole();
  return r;
}
/// Whether some phase + k·period (k an integer) lies in [lo, hi], with a
/// margin for the rounding of the division (a doubtful case says yes: that
/// only widens the result).
inline bool hits_phase(double lo, double hi, double phase, double period) {
  const double m = 1e-12 * (std::fabs(lo) + std::fabs(hi) + 1);
  const double k = std::ceil((lo - m - phase) / period);
  return phase + k * period <= hi + m;
}
}  // namespace interval_detail

inline Interval hull(const Interval& a, const Interval& b) {
  return {std::min(a.lo, b.lo), std::max(a.hi, b.hi)};
}

inline bool either_nan(const Interval& a, const Interval& b) { return a.is_nan() || b.is_nan(); }

inline Interval operator+(const Interval& a, const Interval& b) {
  if (either_nan(a, b)) return Interval::nan();
  return interval_detail::out(a.lo + b.lo, a.hi + b.hi);
}
inline Interval operator-(const Interval& a, const Interval& b) {
  if (either_nan(a, b)) return Interval::nan();
  return interval_detail::out(a.lo - b.hi, a.hi - b.lo);
}
inline Interval operator-(const Interval& a) { return {-a.hi, -a.lo}; }
inline Interval operator*(const Interval& a, const Interval& b) {
  if (either_nan(a, b)) return Interval::nan();
  const double p[4] = {a.lo * b.lo, a.lo * b.hi, a.hi * b.lo, a.hi * b.hi};
  for (double v : p)
    if (std::isnan(v)) return Interval::whole();
  return interval_detail::out(std::min({p[0], p[1], p[2], p[3]}), std::max({p[0], p[1], p[2], p[3]}));
}
inline Interval operator/(const Interval& a, const Interval& b) {
  if (either_nan(a, b)) return Interval::nan();
  if (!(b.lo > 0 || b.hi < 0)) return Interval::whole();
  const double p[4] = {a.lo / b.lo, a.lo / b.hi, a.hi / b.lo, a.hi / b.hi};
  for (double v : p)
    if (std::isnan(v)) return Interval::whole();
  return interval_detail::out(std::min({p[0], p[1], p[2], p[3]}), std::max({p[0], p[1], p[2], p[3]}));
}

inline Interval sqrt(const Interval& a) {
  if (a.is_nan() || a.hi < 0) return Interval::nan();
  if (a.lo < 0) return Interval::whole();
  return interval_detail::out(std::sqrt(a.lo), std::sqrt(a.hi));
}
inline Interval abs(const Interval& a) {
  if (a.is_nan()) return a;
  if (a.lo >= 0) return a;
  if (a.hi <= 0) return -a;
  return {0, std::max(-a.lo, a.hi)};
}
inline Interval min(const Interval& a, const Interval& b) {
  if (either_nan(a, b)) return Interval::nan();
  return {std::min(a.lo, b.lo), std::min(a.hi, b.hi)};
}
inline Interval max(const Interval& a, const Interval& b) {
  if (either_nan(a, b)) return Interval::nan();
  return {std::max(a.lo, b.lo), std::max(a.hi, b.hi)};
}
inline Interval floor(const Interval& a) { return {std::floor(a.lo), std::floor(a.hi)}; }  // NaN stays NaN
inline Interval exp(const Interval& a) {
  if (a.is_nan()) return a;
  Interval r = interval_detail::out(std::exp(a.lo), std::exp(a.hi), interval_detail::kLibm);
  r.lo = std::max(r.lo, 0.0);
  return r;
}
inline Interval log(const Interval& a) {
  if (a.is_nan() || a.hi < 0) return Interval::nan();
  if (a.lo < 0) return Interval::whole();
  return interval_detail::out(std::log(a.lo), std::log(a.hi), interval_detail::kLibm);
}
/// x^n for an integer n (x·x·…: even powers are never negative).
/// a^n for n >= 0, by multiplication for the small powers (libm's pow costs
/// some 50 ns; a² is one correctly rounded product, a³ within 2 ulps).
inline double small_pow(double a, int n) {
  switch (n) {
    case 0:
      return 1;
    case 1:
      return a;
    case 2:
      return a * a;
    case 3:
      return a * a * a;
    case 4: {
      const double s = a * a;
      return s * s;
    }
    default:
      return std::pow(a, n);
  }
}

inline Interval pow_int(const Interval& a, int n) {
  using interval_detail::kLibm;
  using interval_detail::out;
  if (a.is_nan()) return a;
  if (n == 0) return Interval::point(1);
  if (n < 0) return Interval::point(1) / pow_int(a, -n);
  const double l = small_pow(a.lo, n), h = small_pow(a.hi, n);  // within 2 ulps, under kLibm
  if (n % 2 == 1) return out(l, h, kLibm);
  if (a.lo >= 0) return out(l, h, kLibm);
  if (a.hi <= 0) return out(h, l, kLibm);
  return {0, interval_detail::up(std::max(l, h), kLibm)};
}
/// a^b for real b: exp(b log a) where a > 0.
inline Interval pow(const Interval& a, const Interval& b) {
  if (b.lo == b.hi && b.lo == std::nearbyint(b.lo) && std::fabs(b.lo) <= 1024)
    return pow_int(a, static_cast<int>(b.lo));
  if (either_nan(a, b)) return Interval::nan();
  if (!(a.lo > 0)) return Interval::whole();
  return exp(b * log(a));
}

inline Interval cos(const Interval& a) {
  using std::numbers::pi;
  if (a.is_nan()) return a;
  if (!(a.hi - a.lo < 2 * pi) || std::fabs(a.lo) > 1e15 || std::fabs(a.hi) > 1e15) return {-1, 1};
  const double c0 = std::cos(a.lo), c1 = std::cos(a.hi);
  double lo = std::min(c0, c1) - 1e-15, hi = std::max(c0, c1) + 1e-15;
  if (interval_detail::hits_phase(a.lo, a.hi, 0, 2 * pi)) hi = 1;
  if (interval_detail::hits_phase(a.lo, a.hi, pi, 2 * pi)) lo = -1;
  return {std::max(lo, -1.0), std::min(hi, 1.0)};
}
inline Interval sin(const Interval& a) {
  using std::numbers::pi;
  if (a.is_nan()) return a;
  if (!(a.hi - a.lo < 2 * pi) || std::fabs(a.lo) > 1e15 || std::fabs(a.hi) > 1e15) return {-1, 1};
  const double s0 = std::sin(a.lo), s1 = std::sin(a.hi);
  double lo = std::min(s0, s1) - 1e-15, hi = std::max(s0, s1) + 1e-15;
  if (interval_detail::hits_phase(a.lo, a.hi, pi / 2, 2 * pi)) hi = 1;
  if (interval_detail::hits_phase(a.lo, a.hi, -pi / 2, 2 * pi)) lo = -1;
  return {std::max(lo, -1.0), std::min(hi, 1.0)};
}
inline Interval tan(const Interval& a) {
  using std::numbers::pi;
  if (a.is_nan()) return a;
  if (!(a.hi - a.lo < pi) || std::fabs(a.lo) > 1e15 || std::fabs(a.hi) > 1e15) return Interval::whole();
  if (interval_detail::hits_phase(a.lo, a.hi, pi / 2, pi)) return Interval::whole();
  const double t0 = std::tan(a.lo), t1 = std::tan(a.hi);
  return interval_detail::out(t0 - 1e-15 * (1 + t0 * t0), t1 + 1e-15 * (1 + t1 * t1), interval_detail::kLibm);
}
/// atan2(y, x): off the branch cut (y = 0, x <= 0) the angle over a box is
/// extreme at its corners.
inline Interval atan2(const Interval& y, const Interval& x) {
  using std::numbers::pi;
  if (either_nan(y, x)) return Interval::nan();
  if (y.lo <= 0 && y.hi >= 0 && x.lo <= 0) return {-pi, pi};
  const double a[4] = {std::atan2(y.lo, x.lo), std::atan2(y.lo, x.hi), std::atan2(y.hi, x.lo),
                       std::atan2(y.hi, x.hi)};
  const double lo = std::min({a[0], a[1], a[2], a[3]}), hi = std::max({a[0], a[1], a[2], a[3]});
  return {std::max(-pi, lo - 1e-15), std::min(pi, hi + 1e-15)};
}

}  // namespace raycast::field
