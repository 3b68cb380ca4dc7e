// Roth's classification tables: union, intersection and difference of two
// span lists, checked case by case and against point sampling.
#include "spans/span_list.hpp"

#include <gtest/gtest.h>

#include <random>

namespace raycast {
namespace {

SpanList make(std::initializer_list<std::pair<double, double>> spans, uint32_t prim) {
  SpanList l;
  for (auto [a, b] : spans) l.append({a, b, {prim, 0}, {prim, 1}}, SpanTolerance{0, 0});
  return l;
}

std::vector<std::pair<double, double>> intervals(const SpanList& l) {
  std::vector<std::pair<double, double>> v;
  for (const Span& s : l) v.push_back({s.t_in, s.t_out});
  return v;
}

using V = std::vector<std::pair<double, double>>;

SpanList apply(SetOp op, const SpanList& a, const SpanList& b) {
  SpanList out;
  combine(op, a, b, SpanTolerance{}, out);
  return out;
}

TEST(SpanList, UnionTable) {
  // Disjoint, overlapping, nested, touching.
  EXPECT_EQ(intervals(apply(SetOp::kUnion, make({{0, 1}}, 0), make({{2, 3}}, 1))), (V{{0, 1}, {2, 3}}));
  EXPECT_EQ(intervals(apply(SetOp::kUnion, make({{0, 2}}, 0), make({{1, 3}}, 1))), (V{{0, 3}}));
  EXPECT_EQ(intervals(apply(SetOp::kUnion, make({{0, 3}}, 0), make({{1, 2}}, 1))), (V{{0, 3}}));
  EXPECT_EQ(intervals(apply(SetOp::kUnion, make({{0, 1}}, 0), make({{1, 2}}, 1))), (V{{0, 2}}));
  EXPECT_EQ(intervals(apply(SetOp::kUnion, make({}, 0), make({{1, 2}}, 1))), (V{{1, 2}}));
}

TEST(SpanList, IntersectionTable) {
  EXPECT_EQ(intervals(apply(SetOp::kIntersection, make({{0, 1}}, 0), make({{2, 3}}, 1))), V{});
  EXPECT_EQ(intervals(apply(SetOp::kIntersection, make({{0, 2}}, 0), make({{1, 3}}, 1))), (V{{1, 2}}));
  EXPECT_EQ(intervals(apply(SetOp::kIntersection, make({{0, 3}}, 0), make({{1, 2}}, 1))), (V{{1, 2}}));
  EXPECT_EQ(intervals(apply(SetOp::kIntersection, make({{0, 1}}, 0), make({{1, 2}}, 1))), V{});
  EXPECT_EQ(intervals(apply(SetOp::kIntersection, make({{0, 4}}, 0), make({{1, 2}, {3, 5}}, 1))),
            (V{{1, 2}, {3, 4}}));
}

TEST(SpanList, DifferenceTable) {
  EXPECT_EQ(intervals(apply(SetOp::kDifference, make({{0, 1}}, 0), make({{2, 3}}, 1))), (V{{0, 1}}));
  EXPECT_EQ(intervals(apply(SetOp::kDifference, make({{0, 2}}, 0), make({{1, 3}}, 1))), (V{{0, 1}}));
  EXPECT_EQ(intervals(apply(SetOp::kDifference, make({{0, 3}}, 0), make({{1, 2}}, 1))), (V{{0, 1}, {2, 3}}));
  EXPECT_EQ(intervals(apply(SetOp::kDifference, make({{1, 2}}, 0), make({{0, 3}}, 1))), V{});
  // Coincident faces: A = [0, 2], B = [0, 1] leaves [1, 2] and no sliver.
  EXPECT_EQ(intervals(apply(SetOp::kDifference, make({{0, 2}}, 0), make({{0, 1}}, 1))), (V{{1, 2}}));
  EXPECT_EQ(intervals(apply(SetOp::kDifference, make({{0, 2}}, 0), make({{0, 2}}, 1))), V{});
}

TEST(SpanList, SurfacesFollowTheCause) {
  // A − B: the hole's far wall is B's exit surface.
  const SpanList d = apply(SetOp::kDifference, make({{0, 3}}, 0), make({{1, 2}}, 1));
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].in, (SurfaceRef{0, 0}));
  EXPECT_EQ(d[0].out, (SurfaceRef{1, 0}));  // entering B ends the first span
  EXPECT_EQ(d[1].in, (SurfaceRef{1, 1}));   // leaving B starts the second
  EXPECT_EQ(d[1].out, (SurfaceRef{0, 1}));
}

TEST(SpanList, SliversBelowToleranceVanish) {
  // Faces that should coincide but differ by rounding.
  const SpanTolerance tol{0, 1e-9};
  SpanList out;
  combine(SetOp::kDifference, make({{1.0, 2.0}}, 0), make({{1.0 + 1e-13, 1.5}}, 1), tol, out);
  EXPECT_EQ(intervals(out), (V{{1.5, 2.0}}));
  combine(SetOp::kUnion, make({{1.0, 2.0}}, 0), make({{2.0 + 1e-13, 3.0}}, 1), tol, out);
  EXPECT_EQ(intervals(out).size(), 1u);
}

bool inside(const SpanList& l, double t) {
  for (const Span& s : l)
    if (t > s.t_in && t < s.t_out) return true;
  return false;
}

TEST(SpanList, RandomListsAgreeWithPointSampling) {
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> grid(0, 40);  // integer ends: many ties
  for (int trial = 0; trial < 3000; ++trial) {
    SpanList lists[2];
    for (int k = 0; k < 2; ++k) {
      std::vector<int> ends;
      const int n = std::uniform_int_distribution<int>(0, 4)(rng) * 2;
      for (int i = 0; i < n; ++i) ends.push_back(grid(rng));
      std::sort(ends.begin(), ends.end());
      for (int i = 0; i + 1 < n; i += 2) {
        if (ends[i] < ends[i + 1])
          lists[k].append({double(ends[i]), double(ends[i + 1]), {0, 0}, {0, 0}}, {});
      }
    }
    for (SetOp op : {SetOp::kUnion, SetOp::kIntersection, SetOp::kDifference}) {
      const SpanList r = apply(op, lists[0], lists[1]);
      for (double t = -0.25; t < 41; t += 0.5) {
        const bool a = inside(lists[0], t), b = inside(lists[1], t);
        const bool want = op == SetOp::kUnion ? (a || b) : op == SetOp::kIntersection ? (a && b) : (a && !b);
        ASSERT_EQ(inside(r, t), want) << "trial " << trial << " op " << int(op) << " t " << t;
      }
      for (size_t i = 0; i < r.size(); ++i) {
        ASSERT_LT(r[i].t_in, r[i].t_out);
        if (i > 0) {
          ASSERT_LT(r[i - 1].t_out, r[i].t_in);  // disjoint and not touching
        }
      }
    }
  }
}

}  // namespace
}  // namespace raycast
