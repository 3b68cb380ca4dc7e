// Dual numbers (forward-mode automatic differentiation) over a base number
// type B: double for exact gradients (normals; Newton steps along a ray) or
// Interval for the range of a derivative over a piece of a ray (a piece
// whose derivative interval excludes 0 holds at most one crossing).
// N partial derivatives: 3 for a gradient, 1 for a derivative along a ray.
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <type_traits>

#include "geometry/field/interval.hpp"

namespace raycast::field {

// ---- What the duals need from their base type ----
inline double hull(double a, double) { return a; }  // a tie of two doubles: the first's derivative
inline bool certainly_less(double a, double b) { return a < b; }
inline bool certainly_less(const Interval& a, const Interval& b) { return a.hi < b.lo; }
inline bool may_be_zero(double a) { return a == 0; }
inline bool is_zero(double a) { return a == 0; }
inline bool is_zero(const Interval& a) { return a.lo == 0 && a.hi == 0; }
inline bool may_be_zero(const Interval& a) { return a.lo <= 0 && a.hi >= 0; }
/// Whether floor is constant over the value (no jump).
inline bool floor_is_flat(double) { return true; }
inline bool floor_is_flat(const Interval& a) { return std::floor(a.lo) == std::floor(a.hi); }
/// Whether atan2 may jump over the values (y changes sign where x < 0: its cut).
inline bool crosses_cut(double, double) { return false; }
inline bool crosses_cut(const Interval& y, const Interval& x) { return y.lo < 0 && y.hi >= 0 && x.lo < 0; }
inline double signum_of(double a) { return a > 0 ? 1 : (a < 0 ? -1 : 0); }
inline Interval signum_of(const Interval& a) {
  if (a.lo > 0) return Interval::point(1);
  if (a.hi < 0) return Interval::point(-1);
  return {-1, 1};
}
template <class B>
B unbounded();
template <>
inline double unbounded<double>() {
  return std::numeric_limits<double>::quiet_NaN();
}
template <>
inline Interval unbounded<Interval>() {
  return Interval::whole();
}
inline double pow_int(double a, int n) { return n >= 0 ? small_pow(a, n) : 1 / small_pow(a, -n); }

template <class B, int N>
struct Dual {
  B v;  // uninitialised by default, like a double (a tape's register file)
  std::array<B, N> d;

  static Dual constant(B value) {
    Dual r;
    r.v = value;
    for (auto& x : r.d) x = B{};
    return r;
  }
};

template <class B, int N, class F>
Dual<B, N> chain(const Dual<B, N>& a, B value, F&& scale) {
  Dual<B, N> r;
  r.v = value;
  for (int i = 0; i < N; ++i) r.d[static_cast<size_t>(i)] = scale(a.d[static_cast<size_t>(i)]);
  return r;
}

template <class B, int N>
Dual<B, N> operator+(const Dual<B, N>& a, const Dual<B, N>& b) {
  Dual<B, N> r;
  r.v = a.v + b.v;
  for (size_t i = 0; i < N; ++i) r.d[i] = a.d[i] + b.d[i];
  return r;
}
template <class B, int N>
Dual<B, N> operator-(const Dual<B, N>& a, const Dual<B, N>& b) {
  Dual<B, N> r;
  r.v = a.v - b.v;
  for (size_t i = 0; i < N; ++i) r.d[i] = a.d[i] - b.d[i];
  return r;
}
template <class B, int N>
Dual<B, N> operator-(const Dual<B, N>& a) {
  return chain(a, -a.v, [](const B& x) { return -x; });
}
template <class B, int N>
Dual<B, N> operator*(const Dual<B, N>& a, const Dual<B, N>& b) {
  Dual<B, N> r;
  r.v = a.v * b.v;
  for (size_t i = 0; i < N; ++i) r.d[i] = a.d[i] * b.v + a.v * b.d[i];
  return r;
}
template <class B, int N>
Dual<B, N> operator/(const Dual<B, N>& a, const Dual<B, N>& b) {
  Dual<B, N> r;
  r.v = a.v / b.v;
  for (size_t i = 0; i < N; ++i) r.d[i] = may_be_zero(b.v) ? unbounded<B>() : (a.d[i] - r.v * b.d[i]) / b.v;
  return r;
}
template <class B, int N>
Dual<B, N> sqrt(const Dual<B, N>& a) {
  using std::sqrt;
  const B s = sqrt(a.v);
  const bool flat = may_be_zero(s);
  const B twice = s + s;
  // At 0 the slope is unbounded, unless the argument does not move: sqrt
  // of a constant 0 (the length of max(q, 0) where every q < 0, inside a
  // box's distance) is flat, so the gradient of the rest shows.
  return chain(a, s, [&](const B& x) { return flat ? (is_zero(x) ? B{0} : unbounded<B>()) : x / twice; });
}
template <class B, int N>
Dual<B, N> abs(const Dual<B, N>& a) {
  using std::abs;
  const B s = signum_of(a.v);
  return chain(a, abs(a.v), [&](const B& x) { return x * s; });
}
template <class B, int N>
Dual<B, N> min(const Dual<B, N>& a, const Dual<B, N>& b) {
  using std::min;
  if (certainly_less(b.v, a.v)) return b;
  if (certainly_less(a.v, b.v) || !std::is_same_v<B, Interval>) return a;
  Dual<B, N> r;
  r.v = min(a.v, b.v);
  for (size_t i = 0; i < N; ++i) r.d[i] = hull(a.d[i], b.d[i]);
  return r;
}
template <class B, int N>
Dual<B, N> max(const Dual<B, N>& a, const Dual<B, N>& b) {
  using std::max;
  if (certainly_less(a.v, b.v)) return b;
  if (certainly_less(b.v, a.v) || !std::is_same_v<B, Interval>) return a;
  Dual<B, N> r;
  r.v = max(a.v, b.v);
  for (size_t i = 0; i < N; ++i) r.d[i] = hull(a.d[i], b.d[i]);
  return r;
}
template <class B, int N>
Dual<B, N> floor(const Dual<B, N>& a) {
  using std::floor;
  const bool flat = floor_is_flat(a.v);
  return chain(a, floor(a.v), [&](const B&) { return flat ? B{} : unbounded<B>(); });
}
template <class B, int N>
Dual<B, N> exp(const Dual<B, N>& a) {
  using std::exp;
  const B e = exp(a.v);
  return chain(a, e, [&](const B& x) { return x * e; });
}
template <class B, int N>
Dual<B, N> log(const Dual<B, N>& a) {
  using std::log;
  return chain(a, log(a.v), [&](const B& x) { return may_be_zero(a.v) ? unbounded<B>() : x / a.v; });
}
template <class B, int N>
Dual<B, N> sin(const Dual<B, N>& a) {
  using std::cos;
  using std::sin;
  const B c = cos(a.v);
  return chain(a, sin(a.v), [&](const B& x) { return x * c; });
}
template <class B, int N>
Dual<B, N> cos(const Dual<B, N>& a) {
  using std::cos;
  using std::sin;
  const B s = -sin(a.v);
  return chain(a, cos(a.v), [&](const B& x) { return x * s; });
}
template <class B, int N>
Dual<B, N> tan(const Dual<B, N>& a) {
  using std::tan;
  const B t = tan(a.v);
  const B sec2 = B{1} + t * t;
  return chain(a, t, [&](const B& x) { return x * sec2; });
}
template <class B, int N>
Dual<B, N> pow_int(const Dual<B, N>& a, int n) {
  if (n == 0) return Dual<B, N>::constant(B{1});
  const B lower = pow_int(a.v, n - 1);
  const B value = pow_int(a.v, n);
  const B k = B{static_cast<double>(n)} * lower;
  return chain(a, value, [&](const B& x) { return x * k; });
}
template <class B, int N>
Dual<B, N> pow(const Dual<B, N>& a, const Dual<B, N>& b) {
  // a^b = exp(b log a): d = a^b (b' log a + b a' / a).
  using std::log;
  using std::pow;
  Dual<B, N> r;
  r.v = pow(a.v, b.v);
  const bool bad = may_be_zero(a.v);
  const B la = log(a.v);
  for (size_t i = 0; i < N; ++i)
    r.d[i] = bad ? unbounded<B>() : r.v * (b.d[i] * la + b.v * a.d[i] / a.v);
  return r;
}
template <class B, int N>
Dual<B, N> atan2(const Dual<B, N>& y, const Dual<B, N>& x) {
  using std::atan2;
  Dual<B, N> r;
  r.v = atan2(y.v, x.v);
  const B rr = x.v * x.v + y.v * y.v;
  // Across the cut atan2 jumps by 2π: no derivative bounds that.
  const bool bad = may_be_zero(rr) || crosses_cut(y.v, x.v);
  for (size_t i = 0; i < N; ++i) r.d[i] = bad ? unbounded<B>() : (x.v * y.d[i] - y.v * x.d[i]) / rr;
  return r;
}

}  // namespace raycast::field
