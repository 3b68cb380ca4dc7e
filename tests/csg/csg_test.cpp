// CSG classification through the whole evaluator: analytic cases, coincident
// faces, early outs, deep trees, and random trees against point sampling.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "scene/scene_impl.hpp"
#include "support/point_classifier.hpp"
#include "support/scene_helpers.hpp"

namespace raycast {
namespace {

using testing::cast;

TEST(Csg, DrilledCubeHasTheHole) {
  const auto segs = cast("difference() { cube(10, center = true); cylinder(r = 3, h = 20, center = true); }",
                         {-20, 0, 0}, {1, 0, 0});
  ASSERT_EQ(segs.size(), 2u);
  EXPECT_DOUBLE_EQ(segs[0].in.point.x, -5);
  EXPECT_NEAR(segs[0].out.point.x, -3, 1e-14);
  // The far wall of the hole faces into the hole: its outward normal is -x.
  EXPECT_NEAR(segs[1].in.normal.x, -1, 1e-14);
  EXPECT_NEAR(segs[1].in.point.x, 3, 1e-14);
}

TEST(Csg, DifferenceIsFirstMinusAllOthers) {
  const auto segs =
      cast("difference() { cube([10, 1, 1]); cube([2, 1, 1]); translate([8, 0, 0]) cube([2, 1, 1]); }",
           {-5, 0.5, 0.5}, {1, 0, 0});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_DOUBLE_EQ(segs[0].in.point.x, 2);
  EXPECT_DOUBLE_EQ(segs[0].out.point.x, 8);
}

TEST(Csg, IntersectionOfThree) {
  const auto segs = cast(
      "intersection() { cube(4, center = true); sphere(2.5); rotate([0, 90, 0]) cylinder(r = 1, h = 10, "
      "center = true); }",
      {-10, 0, 0}, {1, 0, 0});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_DOUBLE_EQ(segs[0].in.point.x, -2);  // the cube's face, inside sphere and cylinder
}

TEST(Csg, CoincidentFacesLeaveNoSliver) {
  // difference(){cube(2); cube(1);}: the small cube shares three faces.
  const Scene scene = Scene::from_string("difference() { cube(2); cube(1); }");
  // Along a shared face plane (z = 0, y = 0.5): consistent, no zero-length spans.
  for (double y : {0.0, 0.25, 0.5, 1.0, 1.5}) {
    for (double z : {0.0, 0.5, 1.0, 2.0}) {
      const auto segs = cast(scene, {-3, y, z}, {1, 0, 0});
      for (const Segment& s : segs) EXPECT_LT(s.in.t, s.out.t);
      if (y > 0 && y < 1 && z > 0 && z < 1) {
        ASSERT_EQ(segs.size(), 1u) << y << " " << z;
        EXPECT_DOUBLE_EQ(segs[0].in.point.x, 1);  // enters by the hole's wall, not the removed face
        EXPECT_EQ(scene.primitive(segs[0].in.primitive).type, "cube");
        EXPECT_EQ(segs[0].in.primitive, 1);
      }
    }
  }
  // Straight down through the notch: the removed corner is empty.
  const auto segs = cast(scene, {0.5, 0.5, 5}, {0, 0, -1});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_DOUBLE_EQ(segs[0].in.point.z, 2);
  EXPECT_DOUBLE_EQ(segs[0].out.point.z, 1);
}

TEST(Csg, CoincidentFacesThroughDifferentTransformsLeaveNoSliver) {
  // The subtracted cube's face at x = 1 is reached through a rotation, so it
  // differs from the outer face by rounding, not exactly.
  const Scene scene = Scene::from_string(
      "difference() { cube(2, center = true); rotate([0, 0, 90]) rotate([0, 0, -90]) "
      "rotate([0, 0, 33]) rotate([0, 0, -33]) translate([0, -2, -2]) cube([1, 4, 4]); }");
  for (int i = 0; i < 50; ++i) {
    const double y = -0.9 + i * 0.036;
    const auto segs = cast(scene, {10, y, 0.1}, {-1, 0, 0});
    ASSERT_EQ(segs.size(), 1u) << y;
    EXPECT_NEAR(segs[0].in.point.x, 0, 1e-12);
  }
}

TEST(Csg, UnionMergesTouchingSpans) {
  const auto segs = cast("union() { cube(1); translate([1, 0, 0]) cube(1); }", {-1, 0.5, 0.5}, {1, 0, 0});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_DOUBLE_EQ(segs[0].out.point.x, 2);
}

TEST(Csg, FirstHitMatchesFirstSegment) {
  const Scene scene = Scene::from_string(
      "union() { difference() { sphere(3); cube(3.5, center = true); } translate([4, 0, 0]) sphere(1); "
      "intersection() { translate([0, 4, 0]) cube(2, center = true); translate([0, 4.5, 0]) sphere(1.2); } "
      "}");
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  int hits = 0;
  for (int i = 0; i < 5000; ++i) {
    const Vec3 o{12 * u(rng), 12 * u(rng), 12 * u(rng)};
    const Vec3 target{4 * u(rng), 4 * u(rng), 3 * u(rng)};
    const Ray ray{o, target - o};
    const auto segs = scene.segments(ray);
    const Hit hit = scene.first_hit(ray);
    ASSERT_EQ(hit.hit, !segs.empty());
    if (!hit.hit) continue;
    ++hits;
    EXPECT_DOUBLE_EQ(hit.surface.t, segs[0].in.t);
    EXPECT_EQ(hit.surface.primitive, segs[0].in.primitive);
  }
  EXPECT_GT(hits, 1000);
}

TEST(Csg, BatchQueriesMatchSingleQueries) {
  const Scene scene = Scene::load_file(RAYCAST_SOURCE_DIR "/examples/ujoint.csg");
  std::vector<Ray> rays;
  for (int i = 0; i < 2000; ++i) {
    const double a = i * 0.0031;
    rays.push_back({{30 * std::cos(a * 7), 30 * std::sin(a * 7), -15 + 30 * a / 6.2},
                    {-std::cos(a * 7), -std::sin(a * 7), 0.1}});
  }
  std::vector<Hit> hits(rays.size());
  scene.first_hits(rays, hits);
  std::vector<Segment> segs;
  std::vector<size_t> offsets;
  scene.segments(rays, segs, offsets);
  ASSERT_EQ(offsets.size(), rays.size() + 1);
  int hit_count = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    const auto single = scene.segments(rays[i]);
    ASSERT_EQ(single.size(), offsets[i + 1] - offsets[i]);
    for (size_t k = 0; k < single.size(); ++k) EXPECT_EQ(single[k].in.t, segs[offsets[i] + k].in.t);
    EXPECT_EQ(hits[i].hit, !single.empty());
    hit_count += hits[i].hit;
  }
  EXPECT_GT(hit_count, 100);
}

TEST(Csg, TreeOneHundredThousandLevelsDeep) {
  // 100,000 nested differences, each removing a thinner slab: the evaluator
  // and the builder use explicit stacks, so this neither overflows nor crawls.
  constexpr int kDepth = 100000;
  std::string text;
  text.reserve(kDepth * 40);
  for (int i = 0; i < kDepth; ++i) text += "translate([0, 0, 0]) union() {\n";
  text += "cube(1);\n";
  for (int i = 0; i < kDepth; ++i) text += "}\n";
  const Scene scene = Scene::from_string(text);
  EXPECT_EQ(scene.stats().depth, 2 * kDepth + 1);
  const auto segs = cast(scene, {-1, 0.5, 0.5}, {1, 0, 0});
  ASSERT_EQ(segs.size(), 1u);

  // Deep, and not simplifiable: a chain of intersections with differences.
  std::string chain;
  for (int i = 0; i < kDepth; ++i)
    chain += (i % 2 ? "intersection() { cube(10, center = true);\n" : "difference() {\n");
  chain += "sphere(2);\n";
  for (int i = kDepth; i-- > 0;) chain += (i % 2 ? "}\n" : "translate([100, 0, 0]) cube(1); }\n");
  const Scene deep = Scene::from_string(chain);
  EXPECT_GT(deep.stats().csg_depth, kDepth / 2);
  const auto s2 = cast(deep, {-5, 0, 0}, {1, 0, 0});
  ASSERT_EQ(s2.size(), 1u);
  EXPECT_DOUBLE_EQ(s2[0].in.point.x, -2);
}

// ---- Random trees against point sampling -------------------------------

std::string random_primitive(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  const Vec3 c{1.5 * u(rng), 1.5 * u(rng), 1.5 * u(rng)};
  const std::string at = fmt::format("translate([{}, {}, {}]) rotate([{}, {}, {}]) scale([{}, {}, {}]) ", c.x,
                                     c.y, c.z, 180 * u(rng), 180 * u(rng), 180 * u(rng), 1 + 0.5 * u(rng),
                                     1 + 0.5 * u(rng), 1 + 0.5 * u(rng));
  switch (std::uniform_int_distribution<int>(0, 5)(rng)) {
    case 0:
      return at + "cube(1.5, center = true);";
    case 1:
      return at + "sphere(1);";
    case 2:
      return at + "cylinder(h = 2, r1 = 0.8, r2 = 0.3, center = true);";
    case 3:
      return at + "torus(R = 0.9, r = 0.35);";
    case 4:
      return at +
             "polyhedron(points = [[1,1,1],[1,-1,-1],[-1,1,-1],[-1,-1,1]], faces = "
             "[[0,1,2],[0,3,1],[0,2,3],[1,3,2]]);";
    default:
      return at +
             "quadric(coefficients = [1, 1, -1, 0, 0, 0, 0, 0, 0, -0.2], bounds = [[-1, -1, -1], [1, 1, "
             "1]]);";
  }
}

std::string random_tree(std::mt19937& rng, int depth) {
  if (depth == 0 || std::uniform_int_distribution<int>(0, 3)(rng) == 0) return random_primitive(rng);
  static const char* kOps[] = {"union", "intersection", "difference"};
  std::string s = std::string(kOps[std::uniform_int_distribution<int>(0, 2)(rng)]) + "() {\n";
  const int n = std::uniform_int_distribution<int>(2, 3)(rng);
  for (int i = 0; i < n; ++i) s += random_tree(rng, depth - 1) + "\n";
  return s + "}";
}

TEST(Csg, RandomTreesAgreeWithPointSampling) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(-1, 1);
  int checked = 0, inside_samples = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const std::string text = random_tree(rng, 3);
    const Scene scene = Scene::from_string(text);
    const Scene::Impl& impl = scene.impl();
    if (impl.tree.nodes.empty()) continue;
    for (int r = 0; r < 60; ++r) {
      const Vec3 o{6 * u(rng), 6 * u(rng), 6 * u(rng)};
      const Vec3 d = normalize(Vec3{u(rng), u(rng), u(rng)} * 1.5 - o);
      const auto segs = scene.segments({o, d});
      // Sample along the ray; skip points within 1e-6 of a span end, where
      // rounding may legitimately decide either way.
      for (double t = 0; t < 14; t += 0.013) {
        bool near_end = false, in_spans = false;
        for (const Segment& s : segs) {
          near_end |= std::fabs(t - s.in.t) < 1e-6 || std::fabs(t - s.out.t) < 1e-6;
          in_spans |= t > s.in.t && t < s.out.t;
        }
        if (near_end) continue;
        const bool truth = testing::classify_point(impl.tree, 0, o + t * d);
        ASSERT_EQ(in_spans, truth) << "trial " << trial << " ray " << r << " t " << t << "\n" << text;
        ++checked;
        inside_samples += truth;
      }
    }
  }
  EXPECT_GT(checked, 100000);
  EXPECT_GT(inside_samples, 5000);
}

// Children whose box the ray's range misses are passed over without a frame
// of their own: the spans and first hits must be the very same as when each
// is visited and folded in empty, on random trees and on drilled blocks
// whose holes share the block's faces and each other's (ties).
TEST(Csg, PassingOverMissedChildrenChangesNothing) {
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<std::string> scenes;
  for (int i = 0; i < 40; ++i) scenes.push_back(random_tree(rng, 3));
  for (int i = 0; i < 6; ++i) {
    std::string holes;
    for (int k = 0; k < 12; ++k) {
      const double x = std::uniform_int_distribution<int>(0, 7)(rng) * 0.5, y = 0.5 * (k % 8);
      // Through the whole block (caps on its faces), some twice.
      holes += fmt::format("translate([{}, {}, 0]) cylinder(h = 1, r = 0.2);\n", x, y);
      if (k % 4 == 0) holes += fmt::format("translate([{}, {}, 0]) cylinder(h = 1, r = 0.2);\n", x, y);
    }
    scenes.push_back(fmt::format("difference() {{ cube([4, 4, 1]);\n{}}}\n", holes) +
                     "intersection() { translate([5, 0, 0]) cube(2); translate([5.5, 0, 0]) sphere(1.5); }");
  }
  CsgEvaluator visit, pass;
  visit.set_pass_over_missed_children(false);
  int compared = 0;
  for (const std::string& text : scenes) {
    const Scene scene = Scene::from_string(text);
    const CsgTree& tree = scene.impl().tree;
    if (tree.nodes.empty()) continue;
    for (int r = 0; r < 300; ++r) {
      const Vec3 o{6 * u(rng), 6 * u(rng), 6 * u(rng)};
      // Some along the grid of holes, lying in faces.
      const Vec3 d = r % 5 == 0 ? Vec3{0, 0, 1} : Vec3{u(rng), u(rng), u(rng)} * 1.5 - o;
      const RayD ray{r % 5 == 0 ? Vec3{0.5 * (r % 9), 0.5 * (r % 7), -2} : o, d, 0, r % 3 == 0 ? 4 : kInf};
      SpanList a, b;
      visit.all_spans(tree, ray, a);
      pass.all_spans(tree, ray, b);
      ASSERT_EQ(a.size(), b.size()) << text;
      for (size_t k = 0; k < a.size(); ++k) {
        EXPECT_EQ(a[k].t_in, b[k].t_in);
        EXPECT_EQ(a[k].t_out, b[k].t_out);
        EXPECT_EQ(a[k].in, b[k].in);
        EXPECT_EQ(a[k].out, b[k].out);
      }
      Span fa, fb;
      const bool ha = visit.first_hit(tree, ray, fa), hb = pass.first_hit(tree, ray, fb);
      ASSERT_EQ(ha, hb);
      if (ha) {
        EXPECT_EQ(fa.t_in, fb.t_in);
        EXPECT_EQ(fa.in, fb.in);
      }
      compared += !a.empty();
    }
  }
  EXPECT_GT(compared, 2000);
}

}  // namespace
}  // namespace raycast

namespace raycast {
namespace {

// The BVH over union children must not change a single span: compare with
// the plain in-order scan on union-heavy random scenes.
TEST(UnionBvh, SameSpansAsScanningEveryChild) {
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 6; ++trial) {
    std::string text = "difference() { union() {\n";
    const int n = 20 + 30 * trial;
    for (int i = 0; i < n; ++i) text += random_primitive(rng) + "\n";
    text += "}\n translate([0.3, 0, 0]) union() {";
    for (int i = 0; i < 12; ++i)
      text += "translate([" + std::to_string(u(rng) * 2) + ", 0, 0]) sphere(0.3);\n";
    text += "} }";
    const auto with = build_scene(text, "bvh.csg", BuildOptions{true});
    const auto without = build_scene(text, "bvh.csg", BuildOptions{false});
    ASSERT_FALSE(with->tree.bvh.empty());
    ASSERT_TRUE(without->tree.bvh.empty());
    CsgEvaluator eval;
    SpanList a, b;
    int spans = 0;
    for (int r = 0; r < 3000; ++r) {
      const Vec3 o{6 * u(rng), 6 * u(rng), 6 * u(rng)};
      const RayD ray{o, Vec3{u(rng), u(rng), u(rng)} * 2 - o, 0, kInf};
      eval.all_spans(with->tree, ray, a);
      eval.all_spans(without->tree, ray, b);
      ASSERT_EQ(a.size(), b.size()) << "trial " << trial << " ray " << r;
      for (size_t k = 0; k < a.size(); ++k) {
        EXPECT_NEAR(a[k].t_in, b[k].t_in, 1e-12 * (1 + std::fabs(b[k].t_in)));
        EXPECT_NEAR(a[k].t_out, b[k].t_out, 1e-12 * (1 + std::fabs(b[k].t_out)));
      }
      spans += static_cast<int>(a.size());
      Span ha, hb;
      const bool fa = eval.first_hit(with->tree, ray, ha), fb = eval.first_hit(without->tree, ray, hb);
      ASSERT_EQ(fa, fb);
      if (fa) {
        EXPECT_NEAR(ha.t_in, hb.t_in, 1e-12 * (1 + std::fabs(hb.t_in)));
      }
    }
    EXPECT_GT(spans, 500);
  }
}

}  // namespace
}  // namespace raycast
