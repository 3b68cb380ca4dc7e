// Lines and ellipses through followed edge points, and the segmentation of
// a chain of points into them.
#include "render/edges_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "math/polynomial.hpp"

namespace raycast {

namespace {

// Tolerances of the fitting, in pixels or relative, named for what they bound.
constexpr double kFullTurnSlack = 1e-9;         // radians: an arc sweeping 2π less this is a whole ellipse
constexpr double kSingularDeterminant = 1e-13;  // relative to the entries' size cubed: a singular 3×3 matrix
constexpr double kDegenerateChord = 1e-9;       // pixels: a chord this short has no direction to measure from
constexpr double kMinEllipseCondition = 1e-12;  // (4ac - b²) / |v|² at most this: not an ellipse
constexpr double kDegenerateEnd = 1e-12;        // pixels: a line this short takes its fit's direction

}  // namespace

ImagePoint EdgeElement::at(double theta) const {
  const double c = std::cos(rotation), s = std::sin(rotation);
  const double x = rx * std::cos(theta), y = ry * std::sin(theta);
  return {center.x + c * x - s * y, center.y + s * x + c * y};
}

bool EdgeElement::closed() const {
  return kind == Kind::kArc && std::fabs(sweep) >= 2 * std::numbers::pi - kFullTurnSlack;
}

namespace edges {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2 * std::numbers::pi;

using Mat3 = std::array<std::array<double, 3>, 3>;

ImagePoint sub(ImagePoint a, ImagePoint b) { return {a.x - b.x, a.y - b.y}; }
double dot2(ImagePoint a, ImagePoint b) { return a.x * b.x + a.y * b.y; }
double cross2(ImagePoint a, ImagePoint b) { return a.x * b.y - a.y * b.x; }
double dist2(ImagePoint a, ImagePoint b) { return std::hypot(a.x - b.x, a.y - b.y); }

double det3(const Mat3& m) {
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
         m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

// The inverse by the adjugate; false when the matrix is singular against the
// size of its entries.
bool invert3(const Mat3& m, Mat3& inv) {
  const double d = det3(m);
  double scale = 0;
  for (const auto& row : m)
    for (double v : row) scale = std::max(scale, std::fabs(v));
  if (!(std::fabs(d) > kSingularDeterminant * scale * scale * scale)) return false;
  inv[0][0] = (m[1][1] * m[2][2] - m[1][2] * m[2][1]) / d;
  inv[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) / d;
  inv[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) / d;
  inv[1][0] = (m[1][2] * m[2][0] - m[1][0] * m[2][2]) / d;
  inv[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) / d;
  inv[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) / d;
  inv[2][0] = (m[1][0] * m[2][1] - m[1][1] * m[2][0]) / d;
  inv[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) / d;
  inv[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) / d;
  return true;
}

Mat3 mul3(const Mat3& a, const Mat3& b) {
  Mat3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r[i][j] += a[i][k] * b[k][j];
  return r;
}

// Eberly's bisection for the root of the distance equation (see the header).
double distance_root(double r0, double z0, double z1, double g) {
  const double n0 = r0 * z0;
  double s0 = z1 - 1, s1 = g < 0 ? 0 : std::hypot(n0, z1) - 1, s = 0;
  for (int i = 0; i < 1100; ++i) {
    s = 0.5 * (s0 + s1);
    if (s == s0 || s == s1) break;
    const double ratio0 = n0 / (s + r0), ratio1 = z1 / (s + 1);
    g = ratio0 * ratio0 + ratio1 * ratio1 - 1;
    if (g > 0)
      s0 = s;
    else if (g < 0)
      s1 = s;
    else
      break;
  }
  return s;
}

// Nearest point (x0, x1) of the axis-aligned ellipse with semi-axes
// e0 >= e1 > 0 to the first-quadrant point (y0, y1).
double first_quadrant_distance(double e0, double e1, double y0, double y1, double& x0, double& x1) {
  if (y1 > 0) {
    if (y0 > 0) {
      const double z0 = y0 / e0, z1 = y1 / e1, g = z0 * z0 + z1 * z1 - 1;
      if (g == 0) {
        x0 = y0;
        x1 = y1;
        return 0;
      }
      const double r0 = (e0 / e1) * (e0 / e1);
      const double sbar = distance_root(r0, z0, z1, g);
      x0 = r0 * y0 / (sbar + r0);
      x1 = y1 / (sbar + 1);
      return std::hypot(x0 - y0, x1 - y1);
    }
    x0 = 0;
    x1 = e1;
    return std::fabs(y1 - e1);
  }
  const double numer0 = e0 * y0, denom0 = e0 * e0 - e1 * e1;
  if (numer0 < denom0) {
    const double xde0 = numer0 / denom0;
    x0 = e0 * xde0;
    x1 = e1 * std::sqrt(std::max(0.0, 1 - xde0 * xde0));
    return std::hypot(x0 - y0, x1);
  }
  x0 = e0;
  x1 = 0;
  return std::fabs(y0 - e0);
}

// The point of the line nearest p.
ImagePoint project(const Line& l, ImagePoint p) {
  const double s = dot2(sub(p, l.point), l.dir);
  return {l.point.x + s * l.dir.x, l.point.y + s * l.dir.y};
}

// The chain index where a piece [i, j] is split: the point farthest from the
// chord (from the first point when the chord is degenerate, as in a loop).
int split_index(std::span<const ImagePoint> q, int i, int j) {
  const ImagePoint chord = sub(q[j], q[i]);
  const double len = std::hypot(chord.x, chord.y);
  int best = i + 1;
  double best_d = -1;
  for (int k = i + 1; k < j; ++k) {
    const ImagePoint v = sub(q[k], q[i]);
    const double d = len > kDegenerateChord ? std::fabs(cross2(chord, v)) / len : std::hypot(v.x, v.y);
    if (d > best_d) {
      best_d = d;
      best = k;
    }
  }
  return best;
}

// Segments the open chain q: split until each piece fits, then merge
// neighbours that fit together.
// Followed points are accurate to a few hundredths of a pixel, so a true
// line or conic fits them far closer than the drawing tolerance. Splitting
// first at this strict tolerance keeps a line that runs tangentially into an
// arc (a silhouette into a rim) out of the arc; the loose tolerance then
// only joins pieces of curves that are neither (intersection curves).
constexpr double kStrict = 0.15;
constexpr int kExactPoints = 10;  // a piece this long that fits strictly is a true line or conic

std::vector<Piece> segment_open(std::span<const ImagePoint> q, const FitLimits& limits) {
  std::vector<Piece> out;
  const int m = static_cast<int>(q.size());
  if (m == 0) return out;
  auto sub_span = [&](int i, int j) { return q.subspan(i, j - i + 1); };
  auto emit = [&](Piece p, int i, int j) {
    p.first = i;
    p.last = j;
    out.push_back(p);
  };
  if (m == 1) {
    Piece p;
    p.element.a = p.element.b = q[0];
    p.line = {q[0], {1, 0}, 0};
    emit(p, 0, 0);
    return out;
  }
  FitLimits strict = limits;
  strict.tolerance = std::min(limits.tolerance, kStrict);
  // An explicit stack (a chain may be long and wiggly), left pieces first.
  std::vector<std::pair<int, int>> stack{{0, m - 1}};
  while (!stack.empty()) {
    const auto [i, j] = stack.back();
    stack.pop_back();
    Piece p, p2;
    if (fit_segment(sub_span(i, j), strict, p)) {
      emit(p, i, j);
      continue;
    }
    if (j - i < 2) {  // two coincident points, or two far apart: a line anyway
      fit_segment(sub_span(i, j), FitLimits{1e300, limits.max_radius}, p);
      emit(p, i, j);
      continue;
    }
    if (fit_arc(sub_span(i, j), false, strict, p)) {
      emit(p, i, j);
      continue;
    }
    const int k = split_index(q, i, j);
    // A corner between two straight runs: split there and stop.
    if (fit_segment(sub_span(i, k), strict, p) && fit_segment(sub_span(k, j), strict, p2)) {
      emit(p, i, k);
      emit(p2, k, j);
      continue;
    }
    stack.push_back({k, j});
    stack.push_back({i, k});
  }
  // Merge neighbours: pieces split by the farthest-point rule need not
  // break where the curve does. First strictly, then loosely, where a long
  // piece that fits strictly keeps its kind.
  for (const bool loose : {false, true}) {
    const FitLimits& lim = loose ? limits : strict;
    for (bool changed = true; changed;) {
      changed = false;
      for (size_t n = 0; n + 1 < out.size(); ++n) {
        const Piece& a = out[n];
        const Piece& b = out[n + 1];
        const bool a_line = a.element.kind == EdgeElement::Kind::kLine;
        const bool b_line = b.element.kind == EdgeElement::Kind::kLine;
        bool as_line = a_line && b_line;
        if (loose && a_line != b_line) {
          const bool a_exact = a.last - a.first + 1 >= kExactPoints;
          const bool b_exact = b.last - b.first + 1 >= kExactPoints;
          if (a_exact && b_exact) continue;
          // The short piece joins the long one, as the long one's kind.
          as_line = (a.last - a.first >= b.last - b.first) ? a_line : b_line;
        }
        // A short line into a long arc (or the reverse) joins it only if
        // the arc or line is true through it: a tangent line stays apart.
        const FitLimits& kind_lim = a_line != b_line ? strict : lim;
        Piece merged;
        const bool ok = as_line ? fit_segment(sub_span(a.first, b.last), kind_lim, merged)
                                : fit_arc(sub_span(a.first, b.last), false, kind_lim, merged);
        if (!ok) continue;
        merged.first = a.first;
        merged.last = b.last;
        out[n] = merged;
        out.erase(out.begin() + static_cast<std::ptrdiff_t>(n) + 1);
        changed = true;
      }
    }
  }
  return out;
}

// Puts the shared end of two consecutive lines at their intersection when
// it is near the shared point (a corner of the outline).
void snap_corner(Piece& a, Piece& b, ImagePoint shared) {
  const bool a_line = a.element.kind == EdgeElement::Kind::kLine;
  const bool b_line = b.element.kind == EdgeElement::Kind::kLine;
  if (a_line != b_line) {
    // A line running into an arc (usually tangentially, as a silhouette
    // into a rim): the line takes the arc's end, so the outline stays
    // connected; the arc keeps its exact ellipse.
    ImagePoint& line_end = a_line ? a.element.b : b.element.a;
    const ImagePoint arc_end = a_line ? b.element.a : a.element.b;
    if (dist2(line_end, arc_end) <= 1.5) line_end = arc_end;
    return;
  }
  if (!a_line) return;
  const double s = cross2(a.line.dir, b.line.dir);
  if (std::fabs(s) < 0.02) return;
  const double u = cross2(sub(b.line.point, a.line.point), b.line.dir) / s;
  const ImagePoint x{a.line.point.x + u * a.line.dir.x, a.line.point.y + u * a.line.dir.y};
  if (dist2(x, shared) > 2) return;
  a.element.b = x;
  b.element.a = x;
}

}  // namespace

ImagePoint Ellipse::at(double theta) const {
  EdgeElement e;
  e.center = center;
  e.rx = rx;
  e.ry = ry;
  e.rotation = rotation;
  return e.at(theta);
}

ImagePoint Ellipse::tangent(double theta) const {
  const double c = std::cos(rotation), s = std::sin(rotation);
  const double x = -rx * std::sin(theta), y = ry * std::cos(theta);
  const ImagePoint t{c * x - s * y, s * x + c * y};
  const double len = std::hypot(t.x, t.y);
  return len > 0 ? ImagePoint{t.x / len, t.y / len} : ImagePoint{1, 0};
}

bool fit_line(std::span<const ImagePoint> points, Line& line) {
  const size_t n = points.size();
  if (n < 2) return false;
  ImagePoint m{0, 0};
  for (const ImagePoint& p : points) {
    m.x += p.x;
    m.y += p.y;
  }
  m.x /= static_cast<double>(n);
  m.y /= static_cast<double>(n);
  double sxx = 0, sxy = 0, syy = 0;
  for (const ImagePoint& p : points) {
    const double dx = p.x - m.x, dy = p.y - m.y;
    sxx += dx * dx;
    sxy += dx * dy;
    syy += dy * dy;
  }
  if (!(sxx + syy > 0)) return false;
  // The principal axis of the scatter matrix.
  const double angle = 0.5 * std::atan2(2 * sxy, sxx - syy);
  line.point = m;
  line.dir = {std::cos(angle), std::sin(angle)};
  line.max_distance = 0;
  for (const ImagePoint& p : points)
    line.max_distance = std::max(line.max_distance, std::fabs(cross2(line.dir, sub(p, m))));
  return true;
}

bool fit_segment(std::span<const ImagePoint> points, const FitLimits& limits, Piece& piece) {
  Line line;
  if (!fit_line(points, line) || line.max_distance > limits.tolerance) return false;
  // Orient the line from the first point to the last and require the points
  // to advance along it (a hairpin narrower than the tolerance is no line).
  if (dot2(sub(points.back(), points.front()), line.dir) < 0) line.dir = {-line.dir.x, -line.dir.y};
  double reach = -1e300;
  for (const ImagePoint& p : points) {
    const double s = dot2(sub(p, line.point), line.dir);
    if (s < reach - limits.tolerance) return false;
    reach = std::max(reach, s);
  }
  piece = Piece{};
  piece.line = line;
  piece.element.kind = EdgeElement::Kind::kLine;
  piece.element.a = project(line, points.front());
  piece.element.b = project(line, points.back());
  return true;
}

bool fit_ellipse(std::span<const ImagePoint> points, Ellipse& ellipse) {
  const size_t n = points.size();
  if (n < 6) return false;
  double mx = 0, my = 0;
  for (const ImagePoint& p : points) {
    mx += p.x;
    my += p.y;
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double spread = 0;
  for (const ImagePoint& p : points) spread += (p.x - mx) * (p.x - mx) + (p.y - my) * (p.y - my);
  const double s = std::sqrt(spread / static_cast<double>(n));
  if (!(s > 0)) return false;
  // Scatter matrices of the quadratic part [u², uv, v²] and the linear part
  // [u, v, 1] (Halíř and Flusser's S1, S2, S3).
  Mat3 s1{}, s2{}, s3{};
  for (const ImagePoint& p : points) {
    const double u = (p.x - mx) / s, v = (p.y - my) / s;
    const double d1[3] = {u * u, u * v, v * v}, d2[3] = {u, v, 1};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        s1[i][j] += d1[i] * d1[j];
        s2[i][j] += d1[i] * d2[j];
        s3[i][j] += d2[i] * d2[j];
      }
  }
  Mat3 s3_inv;
  if (!invert3(s3, s3_inv)) return false;  // collinear points
  Mat3 s2t{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s2t[i][j] = s2[j][i];
  Mat3 t = mul3(s3_inv, s2t);
  for (auto& row : t)
    for (double& v : row) v = -v;
  Mat3 m = mul3(s2, t);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m[i][j] += s1[i][j];
  // Premultiply by the inverse of the constraint matrix (4ac - b² = 1).
  const Mat3 reduced{{{m[2][0] / 2, m[2][1] / 2, m[2][2] / 2},
                      {-m[1][0], -m[1][1], -m[1][2]},
                      {m[0][0] / 2, m[0][1] / 2, m[0][2] / 2}}};
  // Its eigenvalues: roots of λ³ − tr λ² + c λ − det.
  const double tr = reduced[0][0] + reduced[1][1] + reduced[2][2];
  const double c2 = reduced[0][0] * reduced[1][1] - reduced[0][1] * reduced[1][0] +
                    reduced[0][0] * reduced[2][2] - reduced[0][2] * reduced[2][0] +
                    reduced[1][1] * reduced[2][2] - reduced[1][2] * reduced[2][1];
  const double coeffs[4] = {-det3(reduced), c2, -tr, 1};
  double bound = 0;
  for (const auto& row : reduced)
    bound = std::max(bound, std::fabs(row[0]) + std::fabs(row[1]) + std::fabs(row[2]));
  if (!(bound > 0) || !std::isfinite(bound)) return false;
  double roots[3];
  const int count = real_roots_in_interval(coeffs, 3, -1.01 * bound, 1.01 * bound, roots);
  double best[3] = {0, 0, 0};
  double best_cond = 0;
  for (int r = 0; r < count; ++r) {
    // The eigenvector: the largest cross product of two rows of (M − λI).
    Mat3 a = reduced;
    for (int i = 0; i < 3; ++i) a[i][i] -= roots[r];
    double v[3] = {0, 0, 0}, v_len = 0;
    for (int p = 0; p < 3; ++p) {
      const auto& x = a[p];
      const auto& y = a[(p + 1) % 3];
      const double c[3] = {x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]};
      const double len = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
      if (len > v_len) {
        v_len = len;
        std::copy(c, c + 3, v);
      }
    }
    if (!(v_len > 0)) continue;
    const double cond = (4 * v[0] * v[2] - v[1] * v[1]) / (v_len * v_len);
    if (cond > best_cond) {
      best_cond = cond;
      std::copy(v, v + 3, best);
    }
  }
  if (!(best_cond > kMinEllipseCondition)) return false;
  const double a = best[0], b = best[1], c = best[2];
  const double d = t[0][0] * a + t[0][1] * b + t[0][2] * c;
  const double e = t[1][0] * a + t[1][1] * b + t[1][2] * c;
  const double f = t[2][0] * a + t[2][1] * b + t[2][2] * c;
  // The conic a u² + b uv + c v² + d u + e v + f = 0 to centre, axes, angle.
  const double den = b * b - 4 * a * c;
  if (!(den < 0)) return false;
  const double cu = (2 * c * d - b * e) / den, cv = (2 * a * e - b * d) / den;
  const double fc = a * cu * cu + b * cu * cv + c * cv * cv + d * cu + e * cv + f;
  const double phi = 0.5 * std::atan2(b, a - c);
  const double cp = std::cos(phi), sp = std::sin(phi);
  const double l1 = a * cp * cp + b * cp * sp + c * sp * sp;
  const double l2 = a * sp * sp - b * cp * sp + c * cp * cp;
  const double q1 = -fc / l1, q2 = -fc / l2;
  if (!(q1 > 0) || !(q2 > 0) || !std::isfinite(q1) || !std::isfinite(q2)) return false;
  ellipse.center = {mx + s * cu, my + s * cv};
  ellipse.rx = s * std::sqrt(q1);
  ellipse.ry = s * std::sqrt(q2);
  ellipse.rotation = phi;
  return std::isfinite(ellipse.center.x) && std::isfinite(ellipse.center.y);
}

double ellipse_distance(const Ellipse& e, ImagePoint p, double& theta) {
  const double cr = std::cos(e.rotation), sr = std::sin(e.rotation);
  const double dx = p.x - e.center.x, dy = p.y - e.center.y;
  const double x = dx * cr + dy * sr, y = -dx * sr + dy * cr;  // in the ellipse's frame
  const bool swap = e.rx < e.ry;
  const double e0 = swap ? e.ry : e.rx, e1 = swap ? e.rx : e.ry;
  const double y0 = swap ? y : x, y1 = swap ? x : y;
  double x0, x1;
  const double d = first_quadrant_distance(e0, e1, std::fabs(y0), std::fabs(y1), x0, x1);
  x0 = std::copysign(x0, y0);
  x1 = std::copysign(x1, y1);
  const double nx = swap ? x1 : x0, ny = swap ? x0 : x1;
  theta = std::atan2(ny / e.ry, nx / e.rx);
  return d;
}

bool fit_arc(std::span<const ImagePoint> points, bool closed, const FitLimits& limits, Piece& piece) {
  Ellipse e;
  if (!fit_ellipse(points, e)) return false;
  const double r_max = std::max(e.rx, e.ry);
  if (!(r_max <= limits.max_radius) || !(std::min(e.rx, e.ry) > 0)) return false;
  // Every point near the ellipse, advancing one way around it, without gaps
  // the fit would bridge blindly.
  double theta_prev = 0, theta_first = 0, total = 0;
  double forward = 0, backward = 0;
  // Junctions leave gaps of a few pixels between the points of chains
  // joined through them; more than that the fit would bridge blindly.
  const double max_gap = 10;            // pixels between consecutive points
  const double max_back = 0.5 / r_max;  // radians: under half a pixel of backward motion
  std::vector<double> steps;
  steps.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    double theta;
    if (ellipse_distance(e, points[i], theta) > limits.tolerance) return false;
    if (i == 0) {
      theta_first = theta;
    } else {
      const double step = std::remainder(theta - theta_prev, kTwoPi);
      if (dist2(points[i], points[i - 1]) > max_gap || std::fabs(step) > kPi / 4) return false;
      steps.push_back(step);
      total += step;
      (step > 0 ? forward : backward) += std::fabs(step);
    }
    theta_prev = theta;
  }
  const double sign = forward >= backward ? 1 : -1;
  for (double step : steps)
    if (step * sign < -max_back) return false;
  if (closed) {
    const double step = std::remainder(theta_first - theta_prev, kTwoPi);
    if (step * sign < -max_back || dist2(points.front(), points.back()) > max_gap ||
        std::fabs(step) > kPi / 4)
      return false;
    total += step;
    if (std::fabs(std::fabs(total) - kTwoPi) > 0.5) return false;
    total = sign * kTwoPi;
  } else if (std::fabs(total) > kTwoPi) {
    return false;
  }
  piece = Piece{};
  piece.ellipse = e;
  EdgeElement& el = piece.element;
  el.kind = EdgeElement::Kind::kArc;
  el.center = e.center;
  el.rx = e.rx;
  el.ry = e.ry;
  el.rotation = e.rotation;
  el.theta0 = theta_first;
  el.sweep = total;
  el.a = el.at(el.theta0);
  el.b = el.at(el.theta0 + el.sweep);
  return true;
}

std::vector<Piece> fit_chain(std::span<const ImagePoint> points, bool closed, const FitLimits& limits) {
  const int n = static_cast<int>(points.size());
  if (n == 0) return {};
  if (!closed || n < 3) {
    std::vector<Piece> pieces = segment_open(points, limits);
    for (size_t i = 0; i + 1 < pieces.size(); ++i)
      snap_corner(pieces[i], pieces[i + 1], points[pieces[i].last]);
    return pieces;
  }
  Piece whole;
  if (fit_arc(points, true, limits, whole)) {
    whole.first = 0;
    whole.last = n;
    return {whole};
  }
  // Open the loop at a point far from point 0 (likely a corner), fit, and
  // if the pieces on both sides of that start fit together, reopen the loop
  // where the last piece begins and fit again.
  int start = 0;
  {
    double far = -1;
    for (int i = 0; i < n; ++i) {
      const double d = dist2(points[i], points[0]);
      if (d > far) {
        far = d;
        start = i;
      }
    }
  }
  std::vector<ImagePoint> open(static_cast<size_t>(n) + 1);
  std::vector<Piece> pieces;
  for (int attempt = 0; attempt < 2; ++attempt) {
    for (int i = 0; i <= n; ++i) open[i] = points[(start + i) % n];
    pieces = segment_open(open, limits);
    if (attempt == 1 || pieces.size() < 2) break;
    const Piece& last = pieces.back();
    const Piece& first = pieces.front();
    std::vector<ImagePoint> joined(open.begin() + last.first, open.end());
    joined.insert(joined.end(), open.begin() + 1, open.begin() + first.last + 1);
    Piece merged;
    const bool lines =
        last.element.kind == EdgeElement::Kind::kLine && first.element.kind == EdgeElement::Kind::kLine;
    if (!(lines ? fit_segment(joined, limits, merged) : fit_arc(joined, false, limits, merged))) break;
    start = (start + last.first) % n;
  }
  for (size_t i = 0; i + 1 < pieces.size(); ++i) snap_corner(pieces[i], pieces[i + 1], open[pieces[i].last]);
  if (pieces.size() > 1) snap_corner(pieces.back(), pieces.front(), open[0]);
  // Back to the caller's indices (a piece may wrap past the last point).
  for (Piece& p : pieces) {
    p.first = (p.first + start) % n;
    p.last = (p.last + start) % n;
  }
  return pieces;
}

void move_piece_end(Piece& piece, bool at_end, ImagePoint p) {
  EdgeElement& e = piece.element;
  if (e.kind == EdgeElement::Kind::kLine) {
    (at_end ? e.b : e.a) = project(piece.line, p);
    return;
  }
  if (e.closed()) return;
  double theta;
  ellipse_distance(piece.ellipse, p, theta);
  if (at_end) {
    const double end = e.theta0 + e.sweep;
    e.sweep += std::remainder(theta - end, kTwoPi);
    e.b = e.at(e.theta0 + e.sweep);
  } else {
    const double delta = std::remainder(theta - e.theta0, kTwoPi);
    e.theta0 += delta;
    e.sweep -= delta;
    e.a = e.at(e.theta0);
  }
}

ImagePoint piece_end_direction(const Piece& piece, bool at_end) {
  const EdgeElement& e = piece.element;
  if (e.kind == EdgeElement::Kind::kLine) {
    ImagePoint d = at_end ? sub(e.b, e.a) : sub(e.a, e.b);
    const double len = std::hypot(d.x, d.y);
    if (len > kDegenerateEnd) return {d.x / len, d.y / len};
    return at_end ? piece.line.dir : ImagePoint{-piece.line.dir.x, -piece.line.dir.y};
  }
  const double sign = e.sweep >= 0 ? 1 : -1;
  const ImagePoint t = piece.ellipse.tangent(at_end ? e.theta0 + e.sweep : e.theta0);
  return at_end ? ImagePoint{sign * t.x, sign * t.y} : ImagePoint{-sign * t.x, -sign * t.y};
}

}  // namespace edges
}  // namespace raycast
