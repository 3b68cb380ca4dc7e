// The binned-SAH builder, the 4-wide collapse, and every traversal built on
// them (root-union first and any hits, mesh closest crossings, surfaces),
// each checked against brute force.
#include "accel/bvh.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <functional>
#include <random>

#include "csg/csg_tree.hpp"
#include "scene/scene_impl.hpp"
#include "support/scene_helpers.hpp"

namespace raycast {
namespace {

std::vector<Box> random_boxes(std::mt19937& rng, size_t n) {
  std::uniform_real_distribution<double> u(-10, 10), s(0, 0.5);
  std::vector<Box> boxes(n);
  for (Box& b : boxes) {
    const Vec3 c{u(rng), u(rng), u(rng)}, h{s(rng), s(rng), s(rng)};
    b = Box{c - h, c + h};
  }
  return boxes;
}

bool contains(const Box& outer, const Box& inner) {
  return outer.lo.x <= inner.lo.x && outer.lo.y <= inner.lo.y && outer.lo.z <= inner.lo.z &&
         outer.hi.x >= inner.hi.x && outer.hi.y >= inner.hi.y && outer.hi.z >= inner.hi.z;
}

// Every item in exactly one leaf, every box enclosing what is below it,
// leaves no larger than asked, depth within the bound.
void check_tree(const Bvh& bvh, std::span<const Box> boxes, uint32_t max_leaf) {
  ASSERT_EQ(bvh.order.size(), boxes.size());
  std::vector<int> seen(boxes.size(), 0);
  struct Item {
    uint32_t node, depth;
  };
  std::vector<Item> stack{{0, 1}};
  uint32_t depth = 0;
  while (!stack.empty()) {
    const Item it = stack.back();
    stack.pop_back();
    depth = std::max(depth, it.depth);
    const BvhNode& n = bvh.nodes[it.node];
    if (n.count > 0) {
      EXPECT_LE(n.count, max_leaf);
      for (uint32_t i = n.first; i < n.first + n.count; ++i) {
        ++seen[bvh.order[i]];
        EXPECT_TRUE(contains(n.box, boxes[bvh.order[i]]));
      }
      continue;
    }
    for (uint32_t c : {it.node + 1, n.first}) {
      EXPECT_TRUE(contains(n.box, bvh.nodes[c].box));
      stack.push_back({c, it.depth + 1});
    }
  }
  for (int s : seen) EXPECT_EQ(s, 1);
  EXPECT_LE(depth, kMaxBvhDepth);
}

TEST(Bvh, EveryItemOnceAndEveryBoxEnclosesItsContents) {
  std::mt19937 rng(5);
  for (size_t n : {1, 2, 3, 5, 17, 1000, 20000}) {
    const std::vector<Box> boxes = random_boxes(rng, n);
    check_tree(build_bvh(boxes), boxes, 4);
  }
}

TEST(Bvh, SameTreeWithOneThreadOrMany) {
  std::mt19937 rng(6);
  const std::vector<Box> boxes = random_boxes(rng, 30000);
  const Bvh many = build_bvh(boxes, {.parallel_min = 256});
  Bvh one;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = build_bvh(boxes, {.parallel_min = 256});
  }
  EXPECT_EQ(many.order, one.order);
  ASSERT_EQ(many.nodes.size(), one.nodes.size());
  for (size_t i = 0; i < many.nodes.size(); ++i) {
    EXPECT_EQ(many.nodes[i].first, one.nodes[i].first);
    EXPECT_EQ(many.nodes[i].count, one.nodes[i].count);
  }
}

TEST(Bvh, DepthStaysBoundedForAdversarialLayouts) {
  // Exponentially spaced boxes: every SAH split peels off the largest one.
  std::vector<Box> boxes;
  for (int i = 0; i < 400; ++i) {
    const double x = std::ldexp(1.0, i % 60) * (1 + i / 60);
    boxes.push_back(Box{{x, 0, 0}, {x * 1.5, 1, 1}});
  }
  // And thousands of identical ones: no centre separates them.
  for (int i = 0; i < 5000; ++i) boxes.push_back(Box{{0, 0, 0}, {1, 1, 1}});
  check_tree(build_bvh(boxes), boxes, 4);
}

// fuzz_mesh-bvh-bin-overflow: centres a few denormals apart made the bin
// scale overflow, and casting the product to int was undefined (UBSan).
TEST(Bvh, ExtremeCoordinatesBinSafely) {
  for (const double step : {4.9e-324, 1e-310, 1e-300, 1e290}) {
    std::vector<Box> boxes;
    for (int i = 0; i < 40; ++i) {
      const Vec3 c{step * (i % 7), step * (i % 3), step * i};
      boxes.push_back(Box{c, c});
    }
    check_tree(build_bvh(boxes), boxes, 4);
  }
}

TEST(Bvh, WideNodesHoldTheSameLeaves) {
  std::mt19937 rng(7);
  const std::vector<Box> boxes = random_boxes(rng, 5000);
  const Bvh bvh = build_bvh(boxes);
  const std::vector<WideNode> wide = collapse_to_wide(bvh);
  std::vector<int> seen(boxes.size(), 0);
  std::vector<uint32_t> stack{0};
  size_t nodes = 0;
  while (!stack.empty()) {
    const WideNode& n = wide[stack.back()];
    stack.pop_back();
    ++nodes;
    for (int lane = 0; lane < 4; ++lane) {
      const Box lane_box{{n.lo[0][lane], n.lo[1][lane], n.lo[2][lane]},
                         {n.hi[0][lane], n.hi[1][lane], n.hi[2][lane]}};
      if (lane_box.empty()) continue;
      if (!(n.child[lane] & WideNode::kLeaf)) {
        stack.push_back(n.child[lane]);
        continue;
      }
      const uint32_t first = n.child[lane] & ~WideNode::kLeaf;
      for (uint32_t i = first; i < first + n.count[lane]; ++i) {
        ++seen[bvh.order[i]];
        EXPECT_TRUE(contains(lane_box, boxes[bvh.order[i]]));
      }
    }
  }
  for (int s : seen) EXPECT_EQ(s, 1);
  EXPECT_EQ(nodes, wide.size());
  EXPECT_LT(wide.size(), bvh.nodes.size() / 2);  // about a third as many nodes
}

// The double-precision lane test that the float one replaced: the slab test
// with the near plane chosen by the direction's sign, a NaN (a zero
// direction component in a slab's plane) leaving the bound as it was.
unsigned double_lanes(const std::vector<Box>& boxes, const Vec3& o, const Vec3& d, double t0, double t1,
                      double tnear[4]) {
  unsigned mask = 0;
  for (int lane = 0; lane < 4; ++lane) {
    double tn = t0, tf = t1;
    for (int a = 0; a < 3; ++a) {
      const double inv = 1.0 / d[a];
      const bool neg = std::signbit(d[a]);
      const double n = ((neg ? boxes[lane].hi[a] : boxes[lane].lo[a]) - o[a]) * inv;
      const double f = ((neg ? boxes[lane].lo[a] : boxes[lane].hi[a]) - o[a]) * inv;
      tn = n > tn ? n : tn;
      tf = f < tf ? f : tf;
    }
    tnear[lane] = tn;
    mask |= static_cast<unsigned>(tn <= tf) << lane;
  }
  return mask;
}

WideNode node_of(const std::vector<Box>& boxes) {
  WideNode node{};
  for (int lane = 0; lane < 4; ++lane) set_lane_box(node, lane, boxes[lane]);
  return node;
}

// The float lane test against the scalar slab test, including rays lying in
// a slab's plane (zero direction components) and empty lanes: it hits every
// lane the slab test hits, enters no later, and on this grid of exact
// numbers misses what the slab test misses but for the rare touching case.
TEST(Bvh, WideLaneTestAgreesWithTheSlabTest) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-2, 2);
  std::uniform_int_distribution<int> grid(-2, 2);
  std::vector<Box> boxes(4);
  int hits = 0, extra = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    for (int lane = 0; lane < 4; ++lane) {
      Box b{{static_cast<double>(grid(rng)), static_cast<double>(grid(rng)), static_cast<double>(grid(rng))},
            {}};
      b.hi = b.lo + Vec3{1, 1, 1};
      if (lane == 3) b = Box{};  // an empty lane
      boxes[lane] = b;
    }
    const WideNode node = node_of(boxes);
    // Origins and directions on the grid, so rays often lie in box planes.
    Vec3 o{static_cast<double>(grid(rng)), u(rng), static_cast<double>(grid(rng))};
    Vec3 d{static_cast<double>(grid(rng)), static_cast<double>(grid(rng)), u(rng)};
    if (trial % 3 == 0) d.z = 0;
    if (d.x == 0 && d.y == 0 && d.z == 0) d.x = 1;
    const WideRay wray(o, d);
    ASSERT_TRUE(wray.in_range);
    float tnear[4];
    const unsigned mask = intersect_lanes(node, wray, 0, 10, tnear);
    EXPECT_EQ(mask & 8u, 0u) << "an empty lane was hit";
    for (int lane = 0; lane < 4; ++lane) {
      double t0 = 0, t1 = 10;
      const bool slab = !boxes[lane].empty() && clip_to_box(boxes[lane], o, d, t0, t1);
      const bool lane_hit = ((mask >> lane) & 1) != 0;
      if (slab) {
        ASSERT_TRUE(lane_hit) << "trial " << trial << " lane " << lane;
        EXPECT_LE(tnear[lane], t0);
        EXPECT_GE(tnear[lane], t0 - 1e-5 * (1 + std::fabs(t0)));
        ++hits;
      } else {
        extra += lane_hit;
      }
    }
  }
  EXPECT_GT(hits, 2000);
  EXPECT_LT(extra, hits / 100);
}

// Float boxes never lose a hit that the double test on the double boxes
// finds, nor enter later, whatever the magnitudes: boxes from 1e-40 to
// 1e35, origins far away, directions with tiny, huge or zero components,
// ranges that start behind the origin or run to infinity, and boxes that
// the ray only touches (a corner, an edge or a face on the ray).
TEST(Bvh, FloatLanesNeverMissWhatDoubleLanesHit) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-1, 1), ex(-40, 35);
  auto magnitude = [&] { return std::pow(10.0, ex(rng)); };
  int hits = 0, touching = 0;
  for (int trial = 0; trial < 200000; ++trial) {
    const double scale = trial % 4 == 0 ? 1 : magnitude();
    const Vec3 o = Vec3{u(rng), u(rng), u(rng)} * (trial % 5 == 0 ? magnitude() : scale);
    Vec3 d{u(rng), u(rng), u(rng)};
    for (int a = 0; a < 3; ++a) {
      if (trial % 7 == a) d[a] = 0;
      if (trial % 11 == a) d[a] *= 1e-25;
      if (trial % 13 == a) d[a] *= 1e25;
    }
    if (d.x == 0 && d.y == 0 && d.z == 0) d.x = 1;
    std::vector<Box> boxes(4);
    for (int lane = 0; lane < 4; ++lane) {
      Box b;
      if (lane == 3 && trial % 2 == 0) {
        // A box with a corner, edge or face on the ray at a random t.
        const double t = u(rng) * scale;
        const Vec3 p = o + t * d;
        const double size = std::fabs(u(rng)) * (trial % 3 == 0 ? magnitude() : scale);
        b = Box{p, p};
        for (int a = 0; a < 3; ++a) {
          const int side = std::uniform_int_distribution<int>(0, 2)(rng);
          if (side == 0) b.hi[a] += size;
          if (side == 1) b.lo[a] -= size;
          if (side == 2) {
            b.lo[a] -= size;
            b.hi[a] += size;
          }
        }
      } else {
        const Vec3 c = o + u(rng) * scale * d + Vec3{u(rng), u(rng), u(rng)} * scale;
        const double h = std::fabs(u(rng)) * (trial % 3 == 0 ? magnitude() : scale);
        b = Box{c - Vec3{h, h, h}, c + Vec3{h, h, h}};
      }
      boxes[lane] = b;
    }
    const double t0 = trial % 6 == 0 ? -kInf : (trial % 6 == 1 ? -std::fabs(u(rng)) * scale : 0);
    const double t1 = trial % 4 == 0 ? kInf : std::fabs(u(rng)) * scale * 2;
    double dn[4];
    const unsigned dmask = double_lanes(boxes, o, d, t0, t1, dn);
    const WideNode node = node_of(boxes);
    const WideRay wray(o, d);
    float fn[4];
    const unsigned fmask = intersect_lanes(node, wray, float_down(t0), float_up(t1), fn);
    for (int lane = 0; lane < 4; ++lane) {
      if (!((dmask >> lane) & 1)) continue;
      ++hits;
      touching += lane == 3 && trial % 2 == 0;
      ASSERT_TRUE((fmask >> lane) & 1)
          << "trial " << trial << " lane " << lane
          << fmt::format(": o {} {} {} d {} {} {} t {} {}", o.x, o.y, o.z, d.x, d.y, d.z, t0, t1);
      ASSERT_LE(fn[lane], dn[lane]) << "trial " << trial << " lane " << lane;
    }
  }
  EXPECT_GT(hits, 100000);
  EXPECT_GT(touching, 20000);
}

// Rounding a double to float towards either side.
TEST(Bvh, FloatRoundingIsDirected) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1, 1), ex(-320, 300);
  for (int i = 0; i < 100000; ++i) {
    const double x = u(rng) * std::pow(10.0, ex(rng));
    const float lo = float_down(x), hi = float_up(x);
    ASSERT_LE(static_cast<double>(lo), x) << x;
    ASSERT_GE(static_cast<double>(hi), x) << x;
    if (std::fabs(x) <= std::numeric_limits<float>::max() && std::fabs(x) >= 1e-37) {
      EXPECT_LE(static_cast<double>(hi) - static_cast<double>(lo), 2.5e-7 * std::fabs(x)) << x;
    }
  }
  EXPECT_EQ(float_down(0.0), 0.0f);
  EXPECT_EQ(float_up(1.0), 1.0f);
  EXPECT_EQ(float_down(kInf), std::numeric_limits<float>::infinity());
  EXPECT_EQ(float_down(1e300), std::numeric_limits<float>::max());
  EXPECT_EQ(float_up(kInf), std::numeric_limits<float>::infinity());
  EXPECT_EQ(float_down(-kInf), -std::numeric_limits<float>::infinity());
  EXPECT_EQ(float_up(-1e300), -std::numeric_limits<float>::max());
  EXPECT_LT(float_down(-1e-300), 0.0f);
  EXPECT_GT(float_up(1e-300), 0.0f);
}

std::string random_solid(std::mt19937& rng, int i) {
  std::uniform_real_distribution<double> u(-1, 1);
  const std::string at = fmt::format("translate([{}, {}, {}]) rotate([{}, {}, {}]) ", 3 * u(rng), 3 * u(rng),
                                     3 * u(rng), 180 * u(rng), 180 * u(rng), 180 * u(rng));
  switch (i % 7) {
    case 0:
      return at + "cube(0.8, center = true);";
    case 1:
      return at + fmt::format("sphere({});", 0.3 + 0.3 * std::fabs(u(rng)));
    case 2:
      return at + "cylinder(h = 1, r1 = 0.4, r2 = 0.1);";
    case 3:
      return at + "difference() { cube(0.9, center = true); sphere(0.55); }";
    case 4:
      return at + "torus(R = 0.5, r = 0.15);";
    case 5:  // coincident with the next one's face: ties between children
      return "translate([1, 1, 1]) cube(0.5); translate([1, 1, 1.5]) color(\"red\") cube(0.5);";
    default:
      return at +
             "polyhedron(points = [[0.5,0.5,0.5],[0.5,-0.5,-0.5],[-0.5,0.5,-0.5],[-0.5,-0.5,0.5]], faces = "
             "[[0,1,2],[0,3,1],[0,2,3],[1,3,2]]);";
  }
}

// The root union's closest-hit traversal must give the first hit that the
// span evaluator scanning every child gives, and any_hit the same answer.
TEST(RootUnionBvh, SameFirstHitAsScanningEveryChild) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 5; ++trial) {
    std::string text;
    const int n = 10 + 60 * trial;
    for (int i = 0; i < n; ++i) text += random_solid(rng, i) + "\n";
    if (trial % 2 == 1) text += "halfspace(normal = [0, 0, 1], offset = -3);\n";
    const auto with = build_scene(text, "root.csg", BuildOptions{true});
    const auto without = build_scene(text, "root.csg", BuildOptions{false});
    ASSERT_FALSE(with->tree.root_wide.empty());
    ASSERT_TRUE(without->tree.root_wide.empty());
    CsgEvaluator eval;
    int hits = 0;
    for (int r = 0; r < 4000; ++r) {
      const Vec3 o{8 * u(rng), 8 * u(rng), 8 * u(rng)};
      // Some rays start inside, some stop short.
      const RayD ray{o, Vec3{2 * u(rng), 2 * u(rng), 2 * u(rng)} - o, r % 5 == 0 ? 0.3 : 0,
                     r % 3 == 0 ? 0.8 : kInf};
      Span a, b;
      const bool fa = eval.first_hit(with->tree, ray, a), fb = eval.first_hit(without->tree, ray, b);
      ASSERT_EQ(fa, fb) << "trial " << trial << " ray " << r;
      EXPECT_EQ(eval.any_hit(with->tree, ray), fb);
      if (!fa) continue;
      ++hits;
      EXPECT_EQ(a.t_in, b.t_in) << "trial " << trial << " ray " << r
                                << fmt::format(": {:.17g} vs {:.17g}", a.t_in, b.t_in);
      EXPECT_EQ(a.in, b.in) << "trial " << trial << " ray " << r;
    }
    EXPECT_GT(hits, 400);
  }
}

// A sphereflake-like union of bare spheres (the root traversal tests them
// from a compact copy of their transforms): the same first hits, to the
// bit, as testing each through first_span (the copy cleared), from near
// and far eyes, under translations, rotations and non-uniform scales, with
// touching spheres for ties; and, from near eyes, as the span evaluator
// scanning every child. (From far eyes two spheres entered within the
// tolerance of each other can differ there: the scan's dynamic bounding
// cuts the later child's span at the earlier one's entry, where the root
// traversal searches a little further. That is older than the copy.)
TEST(RootUnionBvh, BareSpheresSameAsScanning) {
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> u(-1, 1);
  std::string text;
  for (int i = 0; i < 300; ++i) {
    const double r = 0.2 + 0.2 * std::fabs(u(rng));
    if (i % 3 == 0)
      text += fmt::format("translate([{}, {}, {}]) sphere({});\n", 4 * u(rng), 4 * u(rng), 4 * u(rng), r);
    else if (i % 3 == 1)
      text += fmt::format("translate([{}, {}, {}]) rotate([{}, {}, 0]) scale([1, {}, {}]) sphere({});\n",
                          4 * u(rng), 4 * u(rng), 4 * u(rng), 90 * u(rng), 90 * u(rng), 1.5 + u(rng),
                          1.2 + 0.5 * u(rng), r);
    else  // touching its predecessor's twin: ties
      text += fmt::format("translate([{}, 0, 5]) sphere(0.5); translate([{}, 0, 5]) sphere(0.5);\n", i * 0.01,
                          i * 0.01 + 1);
  }
  const auto with = build_scene(text, "balls.csg", BuildOptions{true});
  const auto plain = build_scene(text, "balls.csg", BuildOptions{true});
  const auto without = build_scene(text, "balls.csg", BuildOptions{false});
  ASSERT_FALSE(with->tree.root_wide.empty());
  int spheres = 0;
  for (CsgTree::RootSphere& s : plain->tree.root_spheres) {
    spheres += s.primitive != CsgTree::RootSphere::kNotSphere;
    s.primitive = CsgTree::RootSphere::kNotSphere;
  }
  EXPECT_EQ(spheres, 400);
  CsgEvaluator eval;
  int hits = 0;
  for (int r = 0; r < 6000; ++r) {
    const bool far = r % 4 == 0;
    const Vec3 o = Vec3{u(rng), u(rng), u(rng)} * (far ? 1e4 : 8);
    const RayD ray{o, Vec3{4 * u(rng), 4 * u(rng), 4 * u(rng)} - o, 0, r % 3 == 0 ? 0.9 : kInf};
    Span a, b, c;
    const bool fa = eval.first_hit(with->tree, ray, a), fb = eval.first_hit(plain->tree, ray, b);
    ASSERT_EQ(fa, fb) << "ray " << r;
    EXPECT_EQ(eval.any_hit(with->tree, ray), fb);
    if (!far) {
      EXPECT_EQ(eval.first_hit(without->tree, ray, c), fa) << "ray " << r;
    }
    if (!fa) continue;
    ++hits;
    EXPECT_EQ(a.t_in, b.t_in) << "ray " << r << fmt::format(": {:.17g} vs {:.17g}", a.t_in, b.t_in);
    EXPECT_EQ(a.in, b.in) << "ray " << r;
    if (far) continue;
    EXPECT_EQ(a.t_in, c.t_in) << "ray " << r << fmt::format(": {:.17g} vs {:.17g}", a.t_in, c.t_in);
    EXPECT_EQ(a.in, c.in) << "ray " << r;
  }
  EXPECT_GT(hits, 1000);
}

// A mesh's closest crossing is the least of all its crossings.
TEST(MeshBvh, ClosestCrossingIsTheNearestOfAll) {
  std::mt19937 rng(10);
  std::uniform_real_distribution<double> u(-1, 1);
  // A bumpy open height field of 2 * 40 * 40 triangles.
  std::vector<Vec3> v;
  std::vector<std::array<uint32_t, 3>> tris;
  const int k = 40;
  for (int j = 0; j <= k; ++j)
    for (int i = 0; i <= k; ++i)
      v.push_back({i * 0.1 - 2, j * 0.1 - 2, 0.3 * std::sin(i * 0.7) * std::cos(j)});
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < k; ++i) {
      const uint32_t a = j * (k + 1) + i, b = a + 1, c = a + k + 1, d = c + 1;
      tris.push_back({a, b, d});
      tris.push_back({a, d, c});
    }
  std::vector<uint32_t> face_of(tris.size());
  for (uint32_t i = 0; i < face_of.size(); ++i) face_of[i] = i;
  const Mesh mesh(v, tris, face_of);
  int hits = 0;
  for (int r = 0; r < 5000; ++r) {
    const Vec3 o{3 * u(rng), 3 * u(rng), 2 + u(rng)};
    const Vec3 d = Vec3{2 * u(rng), 2 * u(rng), 0.3 * u(rng)} - o;
    double best = kInf;
    uint32_t best_tri = 0;
    mesh.for_each_crossing(o, d, 0, kInf, [&](double t, uint32_t tri) {
      if (t < best || (t == best && tri < best_tri)) {
        best = t;
        best_tri = tri;
      }
    });
    double t;
    uint32_t tri;
    const bool found = mesh.closest_crossing(o, d, 0, kInf, t, tri);
    ASSERT_EQ(found, std::isfinite(best)) << "ray " << r;
    // The prepared-ray form, and the any-crossing question over ranges
    // that end before, at and after the nearest crossing.
    const detail::WatertightRay wray(o, d);
    const WideRay wide(o, d);
    double t2 = 0;
    uint32_t tri2 = 0;
    ASSERT_EQ(mesh.closest_crossing(wray, wide, 0, kInf, t2, tri2), found);
    EXPECT_TRUE(mesh.any_crossing(wray, wide, 0, kInf) == found);
    for (double f : {0.5, 0.999999, 1.0, 1.000001}) {
      const double t1 = found ? best * f : 1e3 * f;
      bool any = false;
      mesh.for_each_crossing(o, d, 0, t1, [&](double, uint32_t) { any = true; });
      EXPECT_EQ(mesh.any_crossing(wray, wide, 0, t1), any) << "ray " << r << " f " << f;
    }
    if (!found) continue;
    ++hits;
    EXPECT_EQ(t, best);
    EXPECT_EQ(tri, best_tri);
    EXPECT_EQ(t2, best);
    EXPECT_EQ(tri2, best_tri);
  }
  EXPECT_GT(hits, 1000);
}

// First hits and shadow answers of a scene built with hierarchies (`with`)
// against the plain path (`without`), to the bit, over `count` rays from
// `make_ray`; calls `on_hit` with each hit. Returns how many rays hit.
int expect_same_surface_hits(const Scene::Impl& with, const Scene::Impl& without, int count,
                             const std::function<RayD(int)>& make_ray,
                             const std::function<void(const RayD&, const Span&)>& on_hit = {}) {
  CsgEvaluator eval;
  int hits = 0;
  for (int r = 0; r < count; ++r) {
    const RayD ray = make_ray(r);
    Span a, b;
    const bool fa = eval.first_hit(with.tree, ray, a), fb = eval.first_hit(without.tree, ray, b);
    EXPECT_EQ(fa, fb) << "ray " << r;
    EXPECT_EQ(eval.any_hit(with.tree, ray), fb) << "ray " << r;
    EXPECT_EQ(eval.any_hit(without.tree, ray), fb) << "ray " << r;
    if (!fa || !fb) continue;
    ++hits;
    EXPECT_EQ(a.t_in, b.t_in) << "ray " << r;
    EXPECT_EQ(a.in, b.in) << "ray " << r;
    if (on_hit) on_hit(ray, a);
  }
  return hits;
}

// Many surfaces get a hierarchy of their own: the same first hits as
// testing each one, ties (coincident squares) included.
TEST(Surfaces, HierarchySameFirstHitsAsTestingEach) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::string text;
  for (int i = 0; i < 40; ++i) {
    const std::string at = fmt::format("translate([{}, {}, {}]) rotate([{}, {}, 0]) ", 3 * u(rng), 3 * u(rng),
                                       i % 10 == 0 ? 0.0 : 3 * u(rng), 90 * u(rng), 90 * u(rng));
    const std::string square =
        "polyhedron(points = [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], faces = [[0, 1, 2, 3]]);\n";
    // Untransformed squares (in the world frame, so they share the ray's
    // set-up) lie on top of each other: ties.
    text +=
        (i % 10 == 0 ? std::string("translate([0, 0, 0.5]) ") : (i % 10 == 5 ? std::string() : at)) + square;
  }
  const auto with = build_scene(text, "s.csg", BuildOptions{true});
  const auto without = build_scene(text, "s.csg", BuildOptions{false});
  ASSERT_FALSE(with->tree.surface_wide.empty());
  ASSERT_TRUE(without->tree.surface_wide.empty());
  const int hits = expect_same_surface_hits(*with, *without, 5000, [&](int r) {
    const Vec3 o{6 * u(rng), 6 * u(rng), 6 * u(rng)};
    // Some shadow-like rays stop short.
    return RayD{o, Vec3{2 * u(rng), 2 * u(rng), 2 * u(rng)} - o, 0, r % 3 == 0 ? 0.7 : kInf};
  });
  EXPECT_GT(hits, 1000);
}

// Surfaces that are all in the world frame (an NFF scene's polygons) are
// searched as one mesh: the same first hits as testing each, ties between
// coincident squares of different surfaces going to the lower primitive.
TEST(Surfaces, MergedWorldSurfacesSameFirstHitsAsTestingEach) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-1, 1);
  std::string text;
  for (int i = 0; i < 30; ++i) {
    // Every fifth square lies on the one before it.
    const Vec3 c = i % 5 == 4 ? Vec3{0, 0, 0} : Vec3{3 * u(rng), 3 * u(rng), 3 * u(rng)};
    const Vec3 a = normalize(Vec3{u(rng), u(rng), u(rng)});
    const Vec3 b = normalize(cross(a, Vec3{u(rng), u(rng), u(rng)}));
    std::string points;
    for (const auto& [p, q] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
      const Vec3 v = i % 5 >= 3 ? Vec3{0.7 * p, 0.7 * q, 0.25} : c + a * p + b * q;
      points += fmt::format("{}[{}, {}, {}]", points.empty() ? "" : ", ", v.x, v.y, v.z);
    }
    text += fmt::format("color([{}, 0, 0]) polyhedron(points = [{}], faces = [[0, 1, 2, 3]]);\n", i / 30.0,
                        points);
  }
  const auto with = build_scene(text, "s.csg", BuildOptions{true});
  const auto without = build_scene(text, "s.csg", BuildOptions{false});
  ASSERT_TRUE(with->tree.world_surfaces.has_value());
  ASSERT_FALSE(without->tree.world_surfaces.has_value());
  int ties = 0;
  const int hits = expect_same_surface_hits(
      *with, *without, 5000,
      [&](int r) {
        const Vec3 o{6 * u(rng), 6 * u(rng), 6 * u(rng)};
        return RayD{o, Vec3{2 * u(rng), 2 * u(rng), 2 * u(rng)} - o, 0, r % 3 == 0 ? 0.7 : kInf};
      },
      [&](const RayD& ray, const Span& hit) {
        // A ray through the shared square at z = 0.25 meets twelve surfaces at once.
        const Vec3 p = ray.origin + hit.t_in * ray.dir;
        ties += std::fabs(p.z - 0.25) < 1e-12 && std::fabs(p.x) < 0.7 && std::fabs(p.y) < 0.7;
      });
  EXPECT_GT(hits, 1000);
  EXPECT_GT(ties, 50);
}

// A polyhedron over an n x n grid of squares `step` apart, centred on the
// origin, two triangles a square, heights from `height`; `extra` is added
// to its arguments.
std::string grid_polyhedron(int n, double step, const std::function<double()>& height,
                            const std::string& extra) {
  std::string points, faces;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      points += fmt::format("{}[{}, {}, {}]", points.empty() ? "" : ", ", step * (i - n / 2),
                            step * (j - n / 2), height());
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i;
      faces += fmt::format("{}[{}, {}, {}], [{}, {}, {}]", faces.empty() ? "" : ", ", a, a + 1, a + n + 2, a,
                           a + n + 2, a + n + 1);
    }
  return fmt::format("polyhedron(points = [{}], faces = [{}]{});\n", points, faces, extra);
}

// A single surface in the world frame (a terrain) is searched without the
// per-surface set-up: the same hits as the plain path.
TEST(Surfaces, OneWorldSurfaceSameFirstHitsAsThePlainPath) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1, 1);
  const std::string text = grid_polyhedron(
      12, 1, [&] { return u(rng); }, "");
  const auto with = build_scene(text, "s.csg", BuildOptions{true});
  const auto without = build_scene(text, "s.csg", BuildOptions{false});
  ASSERT_NE(with->tree.world_surface, CsgTree::kNoSurface);
  ASSERT_EQ(without->tree.world_surface, CsgTree::kNoSurface);
  const int hits = expect_same_surface_hits(*with, *without, 5000, [&](int r) {
    const Vec3 o{8 * u(rng), 8 * u(rng), 3 * u(rng)};
    // Grid points as targets: rays through edges and vertices.
    const Vec3 target{std::round(6 * u(rng)), std::round(6 * u(rng)), r % 2 ? 0.0 : u(rng)};
    return RayD{o, target - o, 0, r % 3 == 0 ? 0.7 : kInf};
  });
  EXPECT_GT(hits, 1000);
}

// A small world surface (a ground of at most Mesh::kSmall triangles) is
// searched triangle by triangle without box tests: the same hits as the
// plain path, through its shared edges and corners too, flat and bent, and
// any_hit agrees.
TEST(Surfaces, SmallWorldSurfaceSameFirstHitsAsThePlainPath) {
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const bool flat : {true, false}) {
    // 2 x 2 squares, 8 triangles.
    const std::string text = grid_polyhedron(
        2, 3, [&] { return flat ? -0.5 : 0.4 * u(rng); }, ", surface = true");
    const auto with = build_scene(text, "s.csg", BuildOptions{true});
    const auto without = build_scene(text, "s.csg", BuildOptions{false});
    ASSERT_NE(with->tree.world_surface, CsgTree::kNoSurface);
    ASSERT_TRUE(with->tree.meshes[with->tree.primitives[with->tree.world_surface].mesh].small());
    const int hits = expect_same_surface_hits(*with, *without, 4000, [&](int r) {
      const Vec3 o{8 * u(rng), 8 * u(rng), 4 * u(rng)};
      // Grid points and edges as targets.
      const Vec3 target{3 * std::round(u(rng)), r % 2 ? 3 * std::round(u(rng)) : 3 * u(rng),
                        flat ? -0.5 : 0.0};
      return RayD{o, target - o, 0, r % 3 == 0 ? 0.7 : kInf};
    });
    EXPECT_GT(hits, 1000);
  }
}

// Shadow rays that end at, just short of or just past a flat ground
// (any_hit decides those wholly on one side of its box by their two ends):
// the same answer as first_hit over the same range, which tests the box.
TEST(Surfaces, SegmentsEndingAtAFlatGroundSameAsTheFirstHit) {
  std::mt19937 rng(16);
  std::uniform_real_distribution<double> u(-1, 1);
  const std::string text = grid_polyhedron(
                               2, 3, [] { return -0.5; }, ", surface = true") +
                           "translate([0, 0, 2]) sphere(0.5);";
  const auto scene = build_scene(text, "s.csg", BuildOptions{true});
  ASSERT_EQ(scene->tree.surface_flat_axis, 2);
  CsgEvaluator eval;
  int hits = 0, misses = 0;
  for (int r = 0; r < 20000; ++r) {
    // From above or below the ground (z = -0.5) towards a point of it,
    // stopping a tiny or small relative amount short of it or past it.
    const Vec3 o{4 * u(rng), 4 * u(rng), r % 2 ? 3 * std::fabs(u(rng)) : -0.5 - 3 * std::fabs(u(rng))};
    const Vec3 target{3.5 * u(rng), 3.5 * u(rng), -0.5};
    const double rel = std::pow(10.0, -16 * std::fabs(u(rng)));
    const double t_max = r % 5 == 0 ? 1.0 : 1 + (r % 3 == 0 ? -rel : rel);
    const RayD ray{o, target - o, 0, t_max};
    Span span;
    const bool first = eval.first_hit(scene->tree, ray, span);
    ASSERT_EQ(eval.any_hit(scene->tree, ray), first) << "ray " << r;
    (first ? hits : misses) += 1;
  }
  EXPECT_GT(hits, 5000);
  EXPECT_GT(misses, 5000);
}

// The shadow cache holds the solid that blocked the last ray, and nothing
// after a ray that no solid blocks (the next is then not tested against it
// first).
TEST(RootUnionBvh, ShadowCacheIsClearedByAnUnblockedRay) {
  std::string text;
  for (int i = 0; i < 100; ++i) text += fmt::format("translate([{}, 0, 0]) sphere(0.4);", i);
  const Scene scene = Scene::from_string(text, "s.csg");
  CsgEvaluator eval;
  uint32_t cache = CsgEvaluator::kNoOccluder;
  EXPECT_TRUE(eval.any_hit(scene.impl().tree, RayD{{7, 0, 5}, {0, 0, -1}, 0, 10}, &cache));
  EXPECT_NE(cache, CsgEvaluator::kNoOccluder);
  EXPECT_TRUE(eval.any_hit(scene.impl().tree, RayD{{7.1, 0, 5}, {0, 0, -1}, 0, 10}, &cache));
  EXPECT_FALSE(eval.any_hit(scene.impl().tree, RayD{{7.5, 0, 5}, {0, 0, -1}, 0, 10}, &cache));
  EXPECT_EQ(cache, CsgEvaluator::kNoOccluder);
  EXPECT_TRUE(eval.any_hit(scene.impl().tree, RayD{{7, 0, 5}, {0, 0, -1}, 0, 10}, &cache));
}

// Solids and surfaces together: whichever first_hit searches first (the
// one whose box the ray meets first), the answer is the nearer of the
// solids' and the surfaces' own first hits, a solid winning a tie.
TEST(Surfaces, SolidsAndSurfacesInEitherOrderGiveTheNearer) {
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> u(-1, 1);
  std::string solids, surfaces;
  for (int i = 0; i < 20; ++i)
    solids += fmt::format("translate([{}, {}, {}]) {}\n", 3 * u(rng), 3 * u(rng), 3 * u(rng),
                          i % 2 ? "sphere(0.6);" : "cube(0.8, center = true);");
  // A ground square, one through the solids, and one that lies on a cube's face (ties).
  surfaces +=
      "polyhedron(points = [[-6, -6, -4], [6, -6, -4], [6, 6, -4], [-6, 6, -4]], faces = [[0, 1, 2, 3]]);\n";
  surfaces +=
      "polyhedron(points = [[-5, -5, 0.1], [5, -5, 0.3], [5, 5, 0.2], [-5, 5, 0]], faces = [[0, 1, 2, "
      "3]]);\n";
  solids += "translate([0, 0, 5]) cube(2, center = true);\n";
  surfaces +=
      "polyhedron(points = [[-1, -1, 4], [1, -1, 4], [1, 1, 4], [-1, 1, 4]], faces = [[0, 1, 2, 3]]);\n";
  for (bool bvh : {true, false}) {
    const auto both = build_scene(solids + surfaces, "s.csg", BuildOptions{bvh});
    const auto only_solids = build_scene(solids, "s.csg", BuildOptions{bvh});
    const auto only_surfaces = build_scene(surfaces, "s.csg", BuildOptions{bvh});
    CsgEvaluator eval;
    int solid_wins = 0, surface_wins = 0;
    for (int r = 0; r < 4000; ++r) {
      const Vec3 o{8 * u(rng), 8 * u(rng), 8 * u(rng)};
      const RayD ray{o, Vec3{3 * u(rng), 3 * u(rng), 4 * u(rng)} - o, 0, r % 4 == 0 ? 3.0 : kInf};
      Span h, a, b;
      const bool fh = eval.first_hit(both->tree, ray, h);
      const bool fa = eval.first_hit(only_solids->tree, ray, a),
                 fb = eval.first_hit(only_surfaces->tree, ray, b);
      ASSERT_EQ(fh, fa || fb) << "ray " << r;
      if (!fh) continue;
      const bool solid = fa && (!fb || a.t_in <= b.t_in);
      EXPECT_EQ(h.t_in, solid ? a.t_in : b.t_in) << "ray " << r;
      // (An origin inside a solid gives an entry at the origin, with no surface.)
      if (h.in.is_surface()) {
        EXPECT_EQ(both->tree.primitives[h.in.primitive].surface, !solid) << "ray " << r;
      }
      (solid ? solid_wins : surface_wins) += 1;
    }
    EXPECT_GT(solid_wins, 300);
    EXPECT_GT(surface_wins, 300);
  }
}

// An open mesh is a surface: drawn from both sides, seen by shadow rays,
// part of the bounds, and refused where it would need an inside.
TEST(Surfaces, AnOpenSquareIsHitFromBothSides) {
  const std::string square =
      "polyhedron(points = [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], faces = [[0, 1, 2, 3]]);";
  const Scene scene = Scene::from_string(square + "translate([5, 0, 0]) sphere(1);", "s.csg");
  for (double dz : {-1.0, 1.0}) {
    const Hit hit = scene.first_hit(Ray{{0.3, 0.2, -3 * dz}, {0, 0, dz}});
    ASSERT_TRUE(hit.hit);
    EXPECT_EQ(hit.surface.t, 3);
    EXPECT_EQ(hit.surface.normal.z, -dz);  // facing the ray
  }
  EXPECT_FALSE(scene.first_hit(Ray{{1.5, 0, -3}, {0, 0, 1}}).hit);
  EXPECT_TRUE(scene.first_hit(Ray{{5, 0, -3}, {0, 0, 1}}).hit);
  // A solid in front of the surface wins; the surface in front of a solid wins.
  const Scene both = Scene::from_string(square + "translate([0, 0, 1]) cube(1, center = true);", "s.csg");
  EXPECT_DOUBLE_EQ(both.first_hit(Ray{{0, 0, 3}, {0, 0, -1}}).surface.t, 1.5);
  EXPECT_DOUBLE_EQ(both.first_hit(Ray{{0, 0, -3}, {0, 0, 1}}).surface.t, 3);
  EXPECT_NEAR(scene.bounds().lo.x, -1, 1e-8);
  EXPECT_EQ(scene.stats().open_edges, 4);
  const Scene only = Scene::from_string(square, "s.csg");
  EXPECT_FALSE(only.bounds().empty);
  EXPECT_TRUE(only.first_hit(Ray{{0, 0, 1}, {0, 0, -1}}).hit);
  // Shadow rays: any_hit sees it, and stops short of it when asked.
  CsgEvaluator eval;
  EXPECT_TRUE(eval.any_hit(only.impl().tree, RayD{{0, 0, 1}, {0, 0, -1}, 0, 2}));
  EXPECT_FALSE(eval.any_hit(only.impl().tree, RayD{{0, 0, 1}, {0, 0, -1}, 0, 0.5}));
  EXPECT_NE(testing::load_error("difference() { cube(3, center = true); " + square + " }").find("open"),
            std::string::npos);
  EXPECT_NE(testing::load_error("intersection() { " + square + " cube(3); }").find("boundary edges"),
            std::string::npos);
}

}  // namespace
}  // namespace raycast
