// Span lists: Roth's t[]/S[] arrays. The sorted, disjoint intervals of a ray
// that lie inside a solid, each with the surfaces it enters and leaves by.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "core/tolerances.hpp"

namespace raycast {

/// Roth's surface pointer: which primitive, which of its faces. kNone marks an
/// end that is not a surface crossing: the ray started (or stopped) inside.
struct SurfaceRef {
  static constexpr uint32_t kNone = 0xffffffffu;
  uint32_t primitive = kNone;
  uint32_t face = 0;

  bool is_surface() const { return primitive != kNone; }
  friend bool operator==(const SurfaceRef&, const SurfaceRef&) = default;
};

/// One interval [t_in, t_out] inside a solid, t_in < t_out.
struct Span {
  double t_in;
  double t_out;
  SurfaceRef in;
  SurfaceRef out;
};

/// Cuts the span to [t0, t1]; an end cut off is no surface (kNone).
inline void clip_span(Span& s, double t0, double t1) {
  if (s.t_in < t0) {
    s.t_in = t0;
    s.in = {};
  }
  if (s.t_out > t1) {
    s.t_out = t1;
    s.out = {};
  }
}

/// How close two parameters must be to count as one: spans shorter than this
/// are dropped and gaps shorter than this are closed, so coincident faces
/// computed through different transforms leave no slivers. It is relative to
/// the size of the coordinates involved, never a fixed global epsilon:
/// eps(t) = base + rel·|t|, with base scaled by the ray origin's magnitude.
struct SpanTolerance {
  double base = 0;
  double rel = tolerance::kSpanRelative;

  double at(double t) const { return base + rel * std::fabs(t); }
};

/// A span list reused across rays (clear() keeps the capacity), so the
/// per-ray path allocates only until the longest list seen so far.
class SpanList {
 public:
  void clear() { spans_.clear(); }
  bool empty() const { return spans_.empty(); }
  size_t size() const { return spans_.size(); }
  const Span& operator[](size_t i) const { return spans_[i]; }
  Span& operator[](size_t i) { return spans_[i]; }
  const Span& front() const { return spans_.front(); }
  const Span& back() const { return spans_.back(); }
  const Span* begin() const { return spans_.data(); }
  const Span* end() const { return spans_.data() + spans_.size(); }
  void truncate(size_t n) { spans_.resize(n); }
  void swap(SpanList& other) noexcept { spans_.swap(other.spans_); }

  /// Whether append() keeps a span: longer than the tolerance. (An infinite
  /// end, a half-space's, is measured at the finite one.)
  static bool long_enough(const Span& s, const SpanTolerance& tol) {
    return s.t_out - s.t_in > tol.at(std::isfinite(s.t_out) ? s.t_out : s.t_in);
  }

  /// Appends a span that starts at or after the last one ends. A span shorter
  /// than the tolerance is dropped; one that starts within the tolerance of
  /// the previous end is merged into it.
  void append(const Span& s, const SpanTolerance& tol) {
    if (!long_enough(s, tol)) return;
    if (!spans_.empty() && s.t_in - spans_.back().t_out <= tol.at(s.t_in)) {
      if (s.t_out > spans_.back().t_out) {
        spans_.back().t_out = s.t_out;
        spans_.back().out = s.out;
      }
      return;
    }
    spans_.push_back(s);
  }

 private:
  std::vector<Span> spans_;
};

enum class SetOp : uint8_t { kUnion, kIntersection, kDifference };

/// Which of two union operands' surfaces names a boundary both reach at the
/// same t, independent of their order: "not a surface" (the ray started or
/// stopped inside one of them, so it is inside the union there), else the
/// lower primitive index, then face.
inline SurfaceRef union_tie(const SurfaceRef& a, const SurfaceRef& b) {
  if (!a.is_surface() || !b.is_surface()) return SurfaceRef{};
  return a.primitive < b.primitive || (a.primitive == b.primitive && a.face <= b.face) ? a : b;
}

/// out = a op b (Roth's classification of two span lists, as a merge of
/// their in/out events). out must not alias a or b. All events at one t are
/// taken together, so touching and coincident spans classify consistently.
void combine(SetOp op, const SpanList& a, const SpanList& b, const SpanTolerance& tol, SpanList& out);

}  // namespace raycast
