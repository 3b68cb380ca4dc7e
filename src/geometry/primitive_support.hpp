// Pieces that several primitive kinds share (geometry/primitives/*): turning
// candidate crossings into classified spans, the range worth classifying,
// and the texture-coordinate helpers. Internal to geometry/.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "core/tolerances.hpp"
#include "geometry/primitive.hpp"

namespace raycast::primitive_support {

using tolerance::kClassificationMargin;
using tolerance::kCrossingReach;

/// A candidate surface crossing: where, and on which face.
struct Breakpoint {
  double t;
  uint32_t face;
};

/// Turns candidate surface crossings into spans: the ray is split at every
/// breakpoint in [t0, t1] (inclusive, so that a range clipped exactly to a
/// surface still names it) and each piece is classified by the exact inside
/// test at a point inside it. A tangent (double) root then makes no phantom
/// span, and a crossing of two surfaces at one t (a rim) needs no special case.
template <class Inside>
void spans_from_breakpoints(Breakpoint* bp, int n, double t0, double t1, uint32_t id, Inside&& inside,
                            const SpanTolerance& tol, SpanList& out) {
  // Insertion sort: there are at most eight breakpoints.
  for (int i = 1; i < n; ++i)
    for (int j = i; j > 0 && bp[j].t < bp[j - 1].t; --j) std::swap(bp[j], bp[j - 1]);
  double prev_t = t0;
  SurfaceRef prev_ref{};
  auto piece = [&](double t, SurfaceRef ref) {
    // Not the midpoint: a symmetric setting can put a tangent (double) root,
    // which makes no breakpoint, exactly there, where the value is 0. The
    // golden-section point is as good anywhere else in the piece.
    if (t > prev_t && inside(prev_t + 0.381966011250105 * (t - prev_t)))
      out.append({prev_t, t, prev_ref, ref}, tol);
    prev_t = t;
    prev_ref = ref;
  };
  for (int i = 0; i < n; ++i) {
    if (!(bp[i].t >= t0 && bp[i].t <= t1)) continue;
    piece(bp[i].t, SurfaceRef{id, bp[i].face});
  }
  piece(t1, SurfaceRef{});
}

/// Appends the part of a span within [t0, t1]; a cut end names no surface.
inline void append_clipped(Span s, double t0, double t1, const SpanTolerance& tol, SpanList& out) {
  if (s.t_out <= t0 || s.t_in >= t1) return;
  clip_span(s, t0, t1);
  out.append(s, tol);
}

/// The part of [t0, t1] worth classifying: the local box's range, widened by
/// kClassificationMargin so that a surface lying on the box (a
/// cap, a clipping plane) gives a breakpoint strictly inside and keeps its
/// name; the ray's own ends are kept where they cut tighter. `mid` is the
/// middle of the whole line's range in the box. False when the ray misses.
bool classification_range(const Box& box, const Vec3& o, const Vec3& d, double& t0, double& t1, double& mid);

/// Roots of a t² + b t + c in the local frame, as breakpoints on `face`,
/// shifted by `shift`; returns how many.
int add_quadratic_roots(double a, double b, double c, uint32_t face, double shift, Breakpoint* bp);

/// x mod 1 in [0, 1); a value that rounds to 1, or a non-finite one, gives 0.
double wrap01(double x);
/// Angle around the z axis as a fraction of a turn, atan2(y, x) / 2π + 0.5,
/// in [0, 1); 0.5 on the axis.
double turn(double y, double x);
/// (x - lo) / (hi - lo) clamped to [0, 1]; 0 for an empty or infinite range.
double unit(double x, double lo, double hi);
/// Texture coordinates on face 0..5 (-x, +x, -y, +y, -z, +z) of box b
/// (the table in render/texture.hpp).
Uv box_face_uv(const Box& b, uint32_t face, const Vec3& p);
/// The outward normal of face 0..5 (-x, +x, -y, +y, -z, +z) of a box.
inline Vec3 box_face_normal(uint32_t face) {
  Vec3 n{0, 0, 0};
  n[static_cast<int>(face / 2)] = (face & 1) ? 1 : -1;
  return n;
}
/// The names of those faces.
inline constexpr const char* kBoxFaceNames[6] = {"-x", "+x", "-y", "+y", "-z", "+z"};

}  // namespace raycast::primitive_support
