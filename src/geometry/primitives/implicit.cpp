#include "geometry/primitives/implicit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "geometry/field/expression.hpp"
#include "geometry/primitive.hpp"
#include "geometry/primitive_support.hpp"

namespace raycast {

using namespace primitive_support;
using field::Dual;
using field::Interval;
using field::Tape;

MadePrimitive ImplicitShape::make(const PrimitiveArgs& args) {
  const auto text = args.string("f");
  if (!text) args.fail("f", "'f' (the field, a string such as \"x^2 + y^2 + z^2 - 1\") is required");
  const auto b = args.corners("bounds");
  if (!b) args.fail("bounds", "'bounds' [[xmin, ymin, zmin], [xmax, ymax, zmax]] is required");
  const auto [lo, hi] = *b;
  if (!(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z))
    args.fail("bounds", "'bounds' must have min < max on every axis");
  Tape tape;
  try {
    tape = field::compile_expression(*text);
  } catch (const field::SyntaxError& e) {
    args.fail_in_string("f", e.offset(), e.what());
  }
  if (tape.too_long())
    args.fail("f", fmt::format("the expression compiles to {} operations, more than the {} allowed",
                               tape.size(), Tape::kMaxLength));
  tape.bound_cells(lo, hi);  // an expression's only bounds: its gradient's, cell by cell
  Primitive prim;
  prim.type = PrimitiveType::kImplicit;
  prim.local_box = {lo, hi};
  MadePrimitive made = MadePrimitive::primitive(prim);
  made.field = std::move(tape);
  return made;
}

std::string ImplicitShape::face_name(uint32_t face) {
  return face == 0 ? std::string("surface")
                   : (face <= 6 ? fmt::format("bounds {}", kBoxFaceNames[face - 1]) : "?");
}

namespace {

// The deepest halving of a ray's range in the box (2^-60 of it is below the
// last bits of t) and the most pieces one ray may take: past it, pieces are
// decided by the signs at their ends (a field that proves nothing anywhere,
// such as one that is NaN on a whole region's border, ends in bounded time).
constexpr int kMaxDepth = 60;
constexpr int kMaxPieces = 2048;

struct Marcher {
  const Tape& tape;
  Vec3 o, d;

  double sample(double t) const { return tape.value(o + t * d); }

  // Every computed sample point on [a, b] lies between its ends' computed
  // points (rounding is monotonic), so these boxes hold them all.
  void coordinate_ranges(double a, double b, Interval r[3]) const {
    const Vec3 pa = o + a * d, pb = o + b * d;
    for (int i = 0; i < 3; ++i) r[i] = {std::min(pa[i], pb[i]), std::max(pa[i], pb[i])};
  }
  Interval range(double a, double b) const {
    Interval r[3];
    coordinate_ranges(a, b, r);
    return tape.range(r[0], r[1], r[2]);
  }
  // The range of d/dt f(o + t d) over [a, b].
  Interval slope(double a, double b) const {
    Interval r[3];
    coordinate_ranges(a, b, r);
    Dual<Interval, 1> x[3];
    for (int i = 0; i < 3; ++i) {
      x[i].v = r[i];
      x[i].d[0] = Interval::point(d[i]);
    }
    return tape.eval(x[0], x[1], x[2]).d[0];
  }
  // The crossing in [a, b], whose ends lie on opposite sides (`a_inside`
  // for a's): Newton steps kept inside the shrinking bracket, halving when
  // a step leaves it, until a step no longer moves t.
  double refine(double a, double b, bool a_inside) const {
    double t = a + 0.5 * (b - a);
    for (int i = 0; i < 100; ++i) {
      Dual<double, 1> x[3];
      const Vec3 p = o + t * d;
      for (int k = 0; k < 3; ++k) {
        x[k].v = p[k];
        x[k].d[0] = d[k];
      }
      const Dual<double, 1> g = tape.eval(x[0], x[1], x[2]);
      if (g.v == 0) return t;
      if ((g.v < 0) == a_inside)
        a = t;
      else
        b = t;
      double next = t - g.v / g.d[0];
      if (!(next > a && next < b)) next = a + 0.5 * (b - a);
      if (!(next > a && next < b)) return t;  // the bracket is down to adjacent doubles
      const double step = std::fabs(next - t);
      t = next;
      // A few ulps of t: the rest is the field's rounding (2e-16 |t| was
      // below one ulp, so the bracket was halved down to adjacent doubles).
      if (step <= 1e-15 * std::fabs(t)) break;
    }
    return t;
  }
};

}  // namespace

void ImplicitShape::intersect(const Primitive& prim, uint32_t id, PrimitiveShapes shapes, const Vec3& o,
                              const Vec3& d, double t0, double t1, const SpanTolerance& tol, SpanList& out) {
  if (prim.mesh >= shapes.fields.size()) return;
  const Box& box = prim.local_box;
  // The line's range in the box, with the faces it enters and leaves by;
  // a line in a face's plane is inside by the nudge (as for blocks).
  double ta = -kInf, tb = kInf;
  uint32_t fa = 0, fb = 0;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) {
      if (o[a] < box.lo[a] || o[a] > box.hi[a]) return;
      if ((o[a] == box.lo[a] && !nudged_inside(prim.nudge[a], true)) ||
          (o[a] == box.hi[a] && !nudged_inside(prim.nudge[a], false)))
        return;
      continue;
    }
    const double tl = (box.lo[a] - o[a]) / d[a], th = (box.hi[a] - o[a]) / d[a];
    const auto face_lo = static_cast<uint32_t>(2 * a), face_hi = face_lo + 1;
    const double near = d[a] > 0 ? tl : th, far = d[a] > 0 ? th : tl;
    if (near > ta) {
      ta = near;
      fa = d[a] > 0 ? face_lo : face_hi;
    }
    if (far < tb) {
      tb = far;
      fb = d[a] > 0 ? face_hi : face_lo;
    }
  }
  // An unbounded field (a gyroid without bounds) is searched over the
  // query's range, which an intersection makes finite.
  if (!std::isfinite(ta)) ta = std::max(ta, t0);
  if (!std::isfinite(tb)) tb = std::min(tb, t1);
  if (!(ta < tb) || !std::isfinite(ta) || !std::isfinite(tb) || ta > t1 || tb < t0) return;

  const Tape& tape = shapes.fields[prim.mesh];
  const Marcher m{tape, o, d};
  const SurfaceRef surface{id, 0};
  bool started = false, inside = false;
  double span_start = 0;
  SurfaceRef start_ref;
  auto set_state = [&](bool in, double t, SurfaceRef ref) {
    if (!started) {
      started = true;
      inside = in;
      span_start = ta;
      start_ref = SurfaceRef{id, 1 + fa};
      return;
    }
    if (in == inside) return;
    if (in) {
      span_start = t;
      start_ref = ref;
    } else {
      append_clipped({span_start, t, start_ref, ref}, t0, t1, tol, out);
    }
    inside = in;
  };
  // A piece at most one crossing can be in: its ends' signs say whether it is.
  auto settle_by_ends = [&](double a, double b) {
    const bool ia = m.sample(a) < 0, ib = m.sample(b) < 0;
    set_state(ia, a, surface);
    if (ia != ib) set_state(ib, m.refine(a, b, ia), surface);
  };

  // ---- Root isolation by intervals over [a, b] (a window of the ray, or all of it) ----
  struct Piece {
    double a, b;
    int depth;
  };
  int pieces = 0;
  const double min_width = 1e-13 * (std::fabs(ta) + std::fabs(tb) + (tb - ta));
  // Returns false when the rest of the ray lies beyond the query.
  auto isolate = [&](double a0, double b0) {
    Piece stack[kMaxDepth + 2];
    int top = 0;
    stack[top++] = {a0, b0, 0};
    while (top > 0) {
      const Piece p = stack[--top];
      if (p.a >= t1 && started) return false;  // the rest lies beyond the query; the pieces before are the same
      ++pieces;
      if (p.b < t0 && started) {
        // Wholly before the query: only the state at its end matters.
        set_state(m.sample(p.b) < 0, p.b, surface);
        continue;
      }
      const Interval r = m.range(p.a, p.b);
      if (r.is_nan() || r.lo >= 0) {  // no point inside (NaN counts as outside)
        set_state(false, p.a, surface);
        continue;
      }
      if (r.hi < 0) {
        set_state(true, p.a, surface);
        continue;
      }
      const Interval s = m.slope(p.a, p.b);
      const bool monotonic = s.lo > 0 || s.hi < 0;
      if (!monotonic && !s.is_nan()) {
        // The mean-value form: f(t) is within max|f'| · (b - a) / 2 of f at
        // the middle, which proves a sign where the plain range has lost it
        // to dependency (x - min(x, 1) over a piece is as wide as twice it).
        const double mid = p.a + 0.5 * (p.b - p.a);
        const double fm = m.sample(mid);
        const double reach = std::max(std::fabs(s.lo), std::fabs(s.hi)) * (0.5 * (p.b - p.a)) * (1 + 1e-12);
        if (std::fabs(fm) > reach) {
          set_state(fm < 0, p.a, surface);
          continue;
        }
      }
      if (monotonic || p.depth >= kMaxDepth || p.b - p.a <= min_width || pieces >= kMaxPieces) {
        settle_by_ends(p.a, p.b);
        continue;
      }
      const double mid = p.a + 0.5 * (p.b - p.a);
      stack[top++] = {mid, p.b, p.depth + 1};
      stack[top++] = {p.a, mid, p.depth + 1};
    }
    return true;
  };

  if (!tape.has_bounds()) {
    // No distance bound: intervals all the way.
    isolate(ta, tb);
  } else {
    // ---- Sphere tracing where a distance bound is proven ----
    // Hart, "Sphere tracing" (1996): with |f(p) - f(q)| <= L |p - q|, no
    // surface is within |f(p)| / L of p. The bound is the tape's, in its
    // own (local) frame, so a step in t is |f| / (L |d|) with d the local
    // direction: a non-uniform transform above the primitive is in |d|
    // (it scales the step by the inverse map's stretch along the ray, never
    // more than its largest singular value allows). The cells' bounds hold
    // in their cells only, so steps stop at cell walls (a 3-D DDA over the
    // kCells³ grid, Amanatides & Woo 1987). Where the steps get short (a
    // surface or a near miss ahead), a window of the ray goes to the
    // interval isolation, which finds every crossing there and refines it.
    const double global = tape.lipschitz();
    const Tape::Cells& cells = tape.cells();
    const bool grid = !cells.bound.empty();
    const double dn = length(d);
    const double window = (tb - ta) / 8, short_step = window / 4;
    int cell[3] = {0, 0, 0}, dir[3] = {0, 0, 0};
    double next[3] = {kInf, kInf, kInf}, delta[3] = {kInf, kInf, kInf};
    // The cell of the point at t, and the t where the ray leaves it on each axis.
    auto locate = [&](double t) {
      const Vec3 p = o + t * d;
      for (int a = 0; a < 3; ++a) {
        const int c = static_cast<int>(std::floor((p[a] - cells.lo[a]) / cells.size[a]));
        cell[a] = std::clamp(c, 0, Tape::kCells - 1);
        dir[a] = d[a] > 0 ? 1 : (d[a] < 0 ? -1 : 0);
        if (dir[a] == 0) continue;
        const double wall = cells.lo[a] + cells.size[a] * (cell[a] + (dir[a] > 0 ? 1 : 0));
        next[a] = (wall - o[a]) / d[a];
        delta[a] = cells.size[a] / std::fabs(d[a]);
      }
    };
    if (grid) locate(ta);
    int steps = 0;
    constexpr int kMaxSteps = 4096;
    double t = ta;
    while (t < tb) {
      if (t >= t1 && started) break;
      double limit = tb, lip = global;
      if (grid) {
        // Step the DDA to the cell holding t.
        for (;;) {
          int a = 0;
          if (next[1] < next[a]) a = 1;
          if (next[2] < next[a]) a = 2;
          if (next[a] > t) break;
          cell[a] += dir[a];
          next[a] += delta[a];
          if (cell[a] < 0 || cell[a] >= Tape::kCells) {  // left the grid by rounding: find the cell again
            locate(t);
            for (int k = 0; k < 3; ++k)
              if (next[k] <= t) next[k] = std::nextafter(t, kInf);
            break;
          }
        }
        limit = std::min({tb, next[0], next[1], next[2]});
        lip = std::min(lip, cells.at(cell[0], cell[1], cell[2]));
      }
      if (++steps > kMaxSteps) {  // a long crawl: the intervals take the rest
        if (!isolate(t, tb)) break;
        t = tb;
        break;
      }
      const double f = m.sample(t);
      // The step, shortened by a relative 1e-9 against the rounding of f and L.
      const double step = std::fabs(f) / (lip * dn) * (1 - 1e-9);
      if (std::isfinite(lip) && std::isfinite(f) && f != 0 && step >= short_step) {
        set_state(f < 0, t, surface);
        t = std::min(t + step, limit);
        continue;
      }
      if (std::isfinite(lip) && std::isfinite(f) && f != 0 && t + step >= limit) {
        set_state(f < 0, t, surface);  // the step reaches the cell's wall
        t = limit;
        continue;
      }
      // Short steps: a surface or a near miss ahead, or no bound in this cell.
      const double end = std::min(tb, t + window);
      if (!isolate(t, end)) break;
      t = end;
    }
  }
  if (started && inside) append_clipped({span_start, tb, start_ref, SurfaceRef{id, 1 + fb}}, t0, t1, tol, out);
}

Vec3 ImplicitShape::normal(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& world_p) {
  if (face != 0) return normal_to_world(prim, box_face_normal(face - 1));
  Vec3 n{0, 0, 1};
  if (prim.mesh < shapes.fields.size()) {
    const auto g = shapes.fields[prim.mesh].gradient(to_local_point(prim, world_p));
    const Vec3 grad{g.d[0], g.d[1], g.d[2]};
    // A flat point of the field (a cone's apex) has no gradient: any unit
    // vector will do (the caller orients it by the ray), never a zero one.
    if (dot(grad, grad) > 0 && std::isfinite(dot(grad, grad))) n = grad;
  }
  return normal_to_world(prim, n);
}

bool ImplicitShape::contains(const Primitive& prim, PrimitiveShapes shapes, const Vec3& p) {
  return prim.mesh < shapes.fields.size() && strictly_inside(prim.local_box, p) &&
         shapes.fields[prim.mesh].value(p) < 0;
}

Uv ImplicitShape::uv(const Primitive& prim, PrimitiveShapes, uint32_t face, const Vec3& p) {
  if (face == 0)
    return {unit(p.x, prim.local_box.lo.x, prim.local_box.hi.x),
            unit(p.y, prim.local_box.lo.y, prim.local_box.hi.y)};
  return face <= 6 ? box_face_uv(prim.local_box, face - 1, p) : Uv{};
}

}  // namespace raycast
