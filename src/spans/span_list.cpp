#include "spans/span_list.hpp"

#include <limits>

namespace raycast {

namespace {

bool classify(SetOp op, bool in_a, bool in_b) {
  switch (op) {
    case SetOp::kUnion:
      return in_a || in_b;
    case SetOp::kIntersection:
      return in_a && in_b;
    case SetOp::kDifference:
      return in_a && !in_b;
  }
  return false;
}

// Walks one list's boundaries in order: t_in, t_out, t_in, ...
struct EventCursor {
  const SpanList& list;
  size_t index = 0;  // boundary number: span index * 2 + (0 in, 1 out)

  double t() const {
    if (index >= 2 * list.size()) return std::numeric_limits<double>::infinity();
    const Span& s = list[index / 2];
    return (index & 1) ? s.t_out : s.t_in;
  }
  SurfaceRef surface() const {
    const Span& s = list[index / 2];
    return (index & 1) ? s.out : s.in;
  }
  bool done() const { return index >= 2 * list.size(); }
  bool inside() const { return (index & 1) != 0; }  // after passing t_in, before t_out
};

}  // namespace

void combine(SetOp op, const SpanList& a, const SpanList& b, const SpanTolerance& tol, SpanList& out) {
  out.clear();
  // Roth's early outs on whole lists.
  if (op == SetOp::kUnion) {
    if (a.empty() || b.empty()) {
      const SpanList& only = a.empty() ? b : a;
      for (const Span& s : only) out.append(s, tol);
      return;
    }
  } else if (a.empty() || (op == SetOp::kIntersection && b.empty())) {
    return;
  } else if (op == SetOp::kDifference && b.empty()) {
    for (const Span& s : a) out.append(s, tol);
    return;
  }

  EventCursor ca{a}, cb{b};
  bool inside = false;
  Span open{};
  while (!ca.done() || !cb.done()) {
    const double t = std::min(ca.t(), cb.t());
    // Take every event at this t from both lists; remember which surfaces
    // changed so the result's boundary can name one of them.
    SurfaceRef from_a{}, from_b{};
    bool moved_a = false, moved_b = false;
    while (!ca.done() && ca.t() == t) {
      from_a = ca.surface();
      moved_a = true;
      ++ca.index;
    }
    while (!cb.done() && cb.t() == t) {
      from_b = cb.surface();
      moved_b = true;
      ++cb.index;
    }
    const bool now = classify(op, ca.inside(), cb.inside());
    if (now == inside) continue;
    // When both changed at once: a union's operands come in any order (a
    // BVH folds them nearest first), so it takes the one that does not
    // depend on it (union_tie); the others keep the first operand's surface.
    const SurfaceRef surface = moved_a && moved_b && op == SetOp::kUnion ? union_tie(from_a, from_b)
                               : moved_a                                 ? from_a
                                                                         : from_b;
    if (now) {
      open.t_in = t;
      open.in = surface;
    } else {
      open.t_out = t;
      open.out = surface;
      out.append(open, tol);
    }
    inside = now;
  }
}

}  // namespace raycast
