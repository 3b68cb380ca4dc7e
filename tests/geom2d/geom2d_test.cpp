// The 2-D queries against independent brute force on random inputs (fixed seeds).
#include "raycast/geom2d.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <random>
#include <vector>

#include "raycast/error.hpp"

namespace raycast::geom2d {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double cross_z(Point2 a, Point2 b) { return a.x * b.y - a.y * b.x; }

// A star {n/k}: n points on a circle joined every k-th — self-intersecting for k > 1.
std::vector<Point2> star(int n, int k, double r, Point2 c, double phase) {
  std::vector<Point2> v;
  for (int i = 0; i < n; ++i) {
    const double a = phase + 2 * std::numbers::pi * (i * k % n) / n;
    v.push_back({c.x + r * std::cos(a), c.y + r * std::sin(a)});
  }
  return v;
}

// Brute-force winding number: the sum of the signed angles the edges subtend
// at p, divided by 2π (independent of the crossing rule under test).
double angle_winding(const std::vector<std::vector<Point2>>& contours, Point2 p) {
  double sum = 0;
  for (const auto& c : contours) {
    for (size_t i = 0; i < c.size(); ++i) {
      const Point2 a = c[i], b = c[(i + 1) % c.size()];
      const double ax = a.x - p.x, ay = a.y - p.y, bx = b.x - p.x, by = b.y - p.y;
      sum += std::atan2(ax * by - ay * bx, ax * bx + ay * by);
    }
  }
  return sum / (2 * std::numbers::pi);
}

TEST(Geom2dPolygon, SquareByHand) {
  const std::vector<std::vector<Point2>> sq{{{0, 0}, {1, 0}, {1, 1}, {0, 1}}};
  EXPECT_EQ(winding_number(sq, {0.5, 0.5}), 1);
  EXPECT_EQ(winding_number(sq, {1.5, 0.5}), 0);
  EXPECT_EQ(winding_number(sq, {-0.5, 0.5}), 0);
  const std::vector<std::vector<Point2>> cw{{{0, 0}, {0, 1}, {1, 1}, {1, 0}}};
  EXPECT_EQ(winding_number(cw, {0.5, 0.5}), -1);
  EXPECT_TRUE(contains(cw, {0.5, 0.5}, FillRule::kNonZero));
  EXPECT_TRUE(on_boundary(sq, {1, 0.3}, 1e-12));
  EXPECT_FALSE(on_boundary(sq, {0.5, 0.5}, 0.1));
}

TEST(Geom2dPolygon, PentagramCentreDiffersByRule) {
  // {5/2}: the centre is wound twice — inside by non-zero, outside by even-odd.
  const std::vector<std::vector<Point2>> s{star(5, 2, 1, {0, 0}, 0.1)};
  EXPECT_EQ(winding_number(s, {0, 0}), 2);
  EXPECT_FALSE(contains(s, {0, 0}, FillRule::kEvenOdd));
  EXPECT_TRUE(contains(s, {0, 0}, FillRule::kNonZero));
}

TEST(Geom2dPolygon, RandomStarsAgainstAngleSum) {
  std::mt19937_64 rng(25);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  int tested = 0, differing = 0;
  for (int shape = 0; shape < 40; ++shape) {
    const int n = 5 + static_cast<int>(rng() % 8);
    int k = 1 + static_cast<int>(rng() % static_cast<uint64_t>(n / 2));
    if (std::gcd(n, k) != 1) k = 1;
    std::vector<std::vector<Point2>> contours{star(n, k, 1, {0, 0}, u(rng))};
    if (shape % 3 == 0) contours.push_back(star(7, 3, 0.4, {0.3, -0.2}, u(rng)));  // a second contour
    if (shape % 4 == 0) std::reverse(contours[0].begin(), contours[0].end());
    for (int i = 0; i < 400; ++i) {
      const Point2 p{u(rng), u(rng)};
      if (on_boundary(contours, p, 1e-9)) continue;
      const double w = angle_winding(contours, p);
      const int expected = static_cast<int>(std::lround(w));
      ASSERT_NEAR(w, expected, 1e-6);
      ASSERT_EQ(winding_number(contours, p), expected) << "shape " << shape << " point " << p.x << "," << p.y;
      // Even-odd: parity of crossings of the ray to +x, brute force by ray_segment.
      int crossings = 0;
      for (const auto& c : contours)
        for (size_t j = 0; j < c.size(); ++j) {
          const double t = ray_segment(p, {1, 0}, {c[j], c[(j + 1) % c.size()]});
          if (t > 0 && t != kInf) ++crossings;
        }
      ASSERT_EQ(crossing_count(contours, p) % 2, crossings % 2);
      ASSERT_EQ(contains(contours, p, FillRule::kEvenOdd), crossings % 2 == 1);
      ASSERT_EQ(contains(contours, p, FillRule::kNonZero), expected != 0);
      differing += (expected != 0) != (crossings % 2 == 1);
      ++tested;
    }
  }
  EXPECT_GT(tested, 10000);
  EXPECT_GT(differing, 100);  // the two rules really do differ on these shapes
}

std::vector<Segment2> random_segments(std::mt19937_64& rng, int n, double extent, double length) {
  std::uniform_real_distribution<double> pos(-extent, extent), ang(0, 2 * std::numbers::pi),
      len(0.1 * length, length);
  std::vector<Segment2> s;
  for (int i = 0; i < n; ++i) {
    const Point2 a{pos(rng), pos(rng)};
    const double th = ang(rng), l = len(rng);
    s.push_back({a, {a.x + l * std::cos(th), a.y + l * std::sin(th)}});
  }
  return s;
}

SegmentHit brute_first_hit(const std::vector<Segment2>& segs, Point2 o, Point2 d) {
  SegmentHit best;
  for (size_t i = 0; i < segs.size(); ++i) {
    const double t = ray_segment(o, d, segs[i]);
    if (t >= 0 && t < best.t) {
      best.t = t;
      best.segment = static_cast<int>(i);
    }
  }
  return best;
}

TEST(Geom2dBvh, FirstHitsAgainstBruteForce) {
  std::mt19937_64 rng(7);
  for (const int n : {1, 3, 17, 500, 5000}) {
    const std::vector<Segment2> segs = random_segments(rng, n, 10, 2);
    const SegmentBvh bvh(segs);
    std::uniform_real_distribution<double> pos(-12, 12), ang(0, 2 * std::numbers::pi);
    int hits = 0;
    for (int i = 0; i < 2000; ++i) {
      const Point2 o{pos(rng), pos(rng)};
      const double th = ang(rng);
      const Point2 d{std::cos(th), std::sin(th)};
      const SegmentHit want = brute_first_hit(segs, o, d);
      const SegmentHit got = bvh.first_hit(o, d);
      ASSERT_EQ(got.t, want.t) << "n " << n << " ray " << i;
      if (want.segment >= 0) {
        ++hits;
        // The same distance; a tie (shared end) may pick either segment.
        EXPECT_EQ(ray_segment(o, d, segs[static_cast<size_t>(got.segment)]), want.t);
        EXPECT_NEAR(got.point.x, o.x + want.t * d.x, 1e-12 * (1 + std::abs(got.point.x)));
      }
    }
    if (n >= 500) {
      EXPECT_GT(hits, 1000);
    }
  }
}

TEST(Geom2dBvh, VisitsGrowLogarithmically) {
  // Short segments spread over a square: a ray's visited nodes grow like
  // log n (plus the segments it passes near), far below n.
  std::mt19937_64 rng(11);
  auto mean_visits = [&](int n) {
    const double extent = std::sqrt(n);
    const SegmentBvh bvh(random_segments(rng, n, extent, 0.5));
    std::uniform_real_distribution<double> pos(-extent, extent), ang(0, 2 * std::numbers::pi);
    double sum = 0;
    int hits = 0;
    for (int i = 0; i < 500; ++i) {
      const double th = ang(rng);
      hits += bvh.first_hit({pos(rng), pos(rng)}, {std::cos(th), std::sin(th)}).segment >= 0;
      sum += SegmentBvh::last_visits();
    }
    EXPECT_GT(hits, 250);  // most rays hit, so the visits are a real search
    return sum / 500;
  };
  const double small = mean_visits(1000), large = mean_visits(64000);
  EXPECT_LT(large, 1.0 / 100 * 64000);
  EXPECT_LT(large / small, 4.0);  // 64x the segments, a few times the visits
}

TEST(Geom2dBvh, BatchEqualsSingleAndRefusesNaN) {
  std::mt19937_64 rng(3);
  const std::vector<Segment2> segs = random_segments(rng, 300, 5, 1);
  const SegmentBvh bvh(segs);
  std::vector<Point2> o(3000), d(3000);
  std::uniform_real_distribution<double> pos(-6, 6), ang(0, 7);
  for (size_t i = 0; i < o.size(); ++i) {
    o[i] = {pos(rng), pos(rng)};
    d[i] = {std::cos(ang(rng)), std::sin(ang(rng))};
  }
  std::vector<SegmentHit> one(o.size()), two(o.size());
  bvh.first_hits(o, d, one, 1);
  bvh.first_hits(o, d, two, 0);
  for (size_t i = 0; i < o.size(); ++i) {
    EXPECT_EQ(one[i].t, two[i].t);
    EXPECT_EQ(one[i].segment, two[i].segment);
    EXPECT_EQ(one[i].t, bvh.first_hit(o[i], d[i]).t);
  }
  const std::vector<Segment2> bad{{{0, 0}, {std::nan(""), 1}}};
  EXPECT_THROW(SegmentBvh{bad}, Error);
}

// The distance from eye to the boundary of a star-shaped polygon along d.
double polygon_distance(const std::vector<Point2>& poly, Point2 eye, Point2 d) {
  double best = kInf;
  for (size_t i = 0; i < poly.size(); ++i) {
    const double t = ray_segment(eye, d, {poly[i], poly[(i + 1) % poly.size()]});
    if (t > 1e-12 && t < best) best = t;
  }
  return best;
}

TEST(Geom2dVisibility, AgainstBruteForceRayFans) {
  std::mt19937_64 rng(42);
  for (int scene = 0; scene < 20; ++scene) {
    // Walls that do not cross (the polygon's stated assumption): reject crossers.
    std::vector<Segment2> walls;
    for (const Segment2& s : random_segments(rng, 60, 8, 3)) {
      bool crosses = false;
      for (const Segment2& w : walls) {
        const Point2 d{s.b.x - s.a.x, s.b.y - s.a.y};
        const double t = ray_segment(s.a, d, w);
        if (t >= 0 && t <= 1) crosses = true;
      }
      if (!crosses) walls.push_back(s);
    }
    std::uniform_real_distribution<double> pos(-7, 7);
    Point2 eye{pos(rng), pos(rng)};
    const std::vector<Point2> poly = visibility_polygon(walls, eye, 1);
    ASSERT_GE(poly.size(), 4u);
    // Counter-clockwise: positive area.
    double area = 0;
    for (size_t i = 0; i < poly.size(); ++i) area += cross_z(poly[i], poly[(i + 1) % poly.size()]);
    EXPECT_GT(area, 0);
    // The brute-force fan: every wall and the closing box, nearest hit.
    double lo_x = eye.x, lo_y = eye.y, hi_x = eye.x, hi_y = eye.y;
    for (const Segment2& s : walls) {
      lo_x = std::min({lo_x, s.a.x, s.b.x});
      lo_y = std::min({lo_y, s.a.y, s.b.y});
      hi_x = std::max({hi_x, s.a.x, s.b.x});
      hi_y = std::max({hi_y, s.a.y, s.b.y});
    }
    std::vector<Segment2> all = walls;
    all.push_back({{lo_x - 1, lo_y - 1}, {hi_x + 1, lo_y - 1}});
    all.push_back({{hi_x + 1, lo_y - 1}, {hi_x + 1, hi_y + 1}});
    all.push_back({{hi_x + 1, hi_y + 1}, {lo_x - 1, hi_y + 1}});
    all.push_back({{lo_x - 1, hi_y + 1}, {lo_x - 1, lo_y - 1}});
    std::uniform_real_distribution<double> ang(0, 2 * std::numbers::pi);
    for (int i = 0; i < 720; ++i) {
      const double th = ang(rng);
      const Point2 d{std::cos(th), std::sin(th)};
      const double want = brute_first_hit(all, eye, d).t;
      ASSERT_NEAR(polygon_distance(poly, eye, d), want, 1e-7 * (1 + want)) << "scene " << scene << " angle " << th;
    }
  }
}

}  // namespace
}  // namespace raycast::geom2d
