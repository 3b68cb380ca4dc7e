// The light buffer: every box a shadow ray meets is among its cell's
// candidates, rays it cannot answer for are refused, and shadow rays give
// the same answers with it as through the hierarchy; the same about an
// eye, for rays that leave it, and first hits.
#include "accel/light_buffer.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "csg/csg_tree.hpp"
#include "scene/scene_impl.hpp"

namespace raycast {
namespace {

// Boxes of many sizes, some around the light, some across the planes
// through it (where a box's projection onto a face is unbounded).
std::vector<Box> boxes_about(std::mt19937& rng, const Vec3& light, size_t n) {
  std::uniform_real_distribution<double> u(-6, 6), s(0.01, 0.6), big(1, 4);
  std::vector<Box> boxes(n);
  for (size_t k = 0; k < n; ++k) {
    Vec3 c{u(rng), u(rng), u(rng)};
    const double side = k % 17 == 0 ? big(rng) : s(rng);
    const Vec3 h{side, side * (0.5 + s(rng)), side * (0.5 + s(rng))};
    if (k % 23 == 0) c.x = light.x;        // across the plane x = light.x
    if (k % 29 == 0) c = light;            // around the light
    if (k % 31 == 0) c.y = light.y + h.y;  // its face in the plane y = light.y
    boxes[k] = Box{c - h, c + h};
  }
  return boxes;
}

// Whether the cell has `item` for a search up to t1: around the point, or
// an entry within reach.
bool listed(const LightBuffer::Cell& cell, uint32_t item, double t1) {
  if (std::find(cell.around.begin(), cell.around.end(), item) != cell.around.end()) return true;
  for (const LightBuffer::Entry& e : cell.entries)
    if (e.item == item) return e.near <= cell.reach(t1);
  return false;
}

TEST(LightBuffer, ListsEveryBoxTheRayMeets) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-1, 1);
  const Vec3 lights[] = {{0.5, -0.25, 1}, {3, 2, 9}, {40, -30, 25}, {0, 0, 0}};
  for (const Vec3& light : lights) {
    const std::vector<Box> boxes = boxes_about(rng, light, 400);
    const double slack = 1e-6;
    const LightBuffer buffer(boxes, {}, light, slack);
    EXPECT_GE(buffer.cells_per_side(), 1);
    int answered = 0, met = 0;
    for (int r = 0; r < 3000; ++r) {
      // A point on or in a box, or anywhere; the ray leaves it lifted by up
      // to the slack, aimed from the point itself, as a renderer's is.
      const Box& b = boxes[static_cast<size_t>(r) % boxes.size()];
      const Vec3 p =
          r % 3 == 0 ? Vec3{8 * u(rng), 8 * u(rng), 8 * u(rng)}
                     : b.center() + 0.5 * Vec3{u(rng) * b.size().x, u(rng) * b.size().y, u(rng) * b.size().z};
      const double dist = length(light - p);
      if (dist < 4 * slack) continue;
      const Vec3 d = (light - p) / dist;
      const Vec3 lift = normalize(Vec3{u(rng), u(rng), u(rng)}) * (slack * std::fabs(u(rng)));
      const Vec3 o = p + lift;
      const double t1 = dist - slack;
      LightBuffer::Cell cell;
      if (!buffer.lookup(o, d, 0, t1, cell)) continue;
      ++answered;
      const RaySlabs slabs(o, d);
      for (size_t k = 0; k < boxes.size(); ++k) {
        double t0 = 0, t_end = t1;
        if (!clip_to_box(boxes[k], slabs, t0, t_end)) continue;
        ++met;
        ASSERT_TRUE(listed(cell, static_cast<uint32_t>(k), t1))
            << fmt::format("light ({}, {}, {}), ray {}, box {} not listed", light.x, light.y, light.z, r, k);
      }
    }
    EXPECT_GT(answered, 2500);
    EXPECT_GT(met, 1000);
  }
}

TEST(LightBuffer, FromItsPointListsEveryBoxTheRayMeets) {
  std::mt19937 rng(32);
  std::uniform_real_distribution<double> u(-1, 1);
  const Vec3 eyes[] = {{0.5, -0.25, 1}, {3, 2, 9}, {40, -30, 25}, {0, 0, 0}};
  for (const Vec3& eye : eyes) {
    const std::vector<Box> boxes = boxes_about(rng, eye, 400);
    const double slack = 1e-6;
    const LightBuffer buffer(boxes, {}, eye, slack, LightBuffer::Rays::kFrom);
    int met = 0;
    for (int r = 0; r < 3000; ++r) {
      // Toward a box or anywhere, from the eye or within the slack of it,
      // to the end or part of the way.
      const Box& b = boxes[static_cast<size_t>(r) % boxes.size()];
      const Vec3 target = r % 3 == 0 ? Vec3{8 * u(rng), 8 * u(rng), 8 * u(rng)} : b.center();
      const Vec3 o =
          r % 2 ? eye : eye + normalize(Vec3{u(rng), u(rng), u(rng)}) * (slack * std::fabs(u(rng)));
      const Vec3 d = (target - eye) * (r % 5 == 0 ? 3.0 : 1.0);
      if (length(d) < 1e-3) continue;  // a box centred on the eye: no direction
      const double t1 = r % 4 == 0 ? kInf : 2 * std::fabs(u(rng));
      LightBuffer::Cell cell;
      ASSERT_TRUE(buffer.lookup(o, d, 0, t1, cell)) << r;
      const RaySlabs slabs(o, d);
      for (size_t k = 0; k < boxes.size(); ++k) {
        double t0 = 0, t_end = t1;
        if (!clip_to_box(boxes[k], slabs, t0, t_end)) continue;
        ++met;
        ASSERT_TRUE(listed(cell, static_cast<uint32_t>(k), t1))
            << fmt::format("eye ({}, {}, {}), ray {}, box {} not listed", eye.x, eye.y, eye.z, r, k);
      }
    }
    EXPECT_GT(met, 3000);
    // Rays from elsewhere, or from behind the origin, are not its to answer.
    LightBuffer::Cell cell;
    EXPECT_FALSE(buffer.lookup(eye + Vec3{0, 10 * slack, 0}, Vec3{1, 0, 0}, 0, kInf, cell));
    EXPECT_FALSE(buffer.lookup(eye, Vec3{1, 0, 0}, -1, kInf, cell));
    EXPECT_FALSE(buffer.lookup(eye, Vec3{0, 0, 0}, 0, kInf, cell));
  }
}

TEST(LightBuffer, RefusesRaysItCannotAnswerFor) {
  std::mt19937 rng(5);
  const Vec3 light{1, 2, 3};
  const std::vector<Box> boxes = boxes_about(rng, light, 100);
  const double slack = 1e-6;
  const LightBuffer buffer(boxes, {}, light, slack);
  LightBuffer::Cell cell;
  const Vec3 p{-2, 0.5, -1};
  const Vec3 d = normalize(light - p);
  const double dist = length(light - p);
  EXPECT_TRUE(buffer.lookup(p, d, 0, dist, cell));
  // A line that misses the light by ten times the slack.
  EXPECT_FALSE(buffer.lookup(p + Vec3{0, 0, 10 * slack}, d, 0, dist, cell));
  // A ray that goes on past the light.
  EXPECT_FALSE(buffer.lookup(p, d, 0, dist + 10 * slack, cell));
  EXPECT_FALSE(buffer.lookup(p, d, 0, kInf, cell));
  // A ray away from the light, and numbers that are not finite.
  EXPECT_FALSE(buffer.lookup(p, -d, 0, dist, cell));
  EXPECT_FALSE(buffer.lookup(p, Vec3{std::nan(""), 0, 0}, 0, dist, cell));
  EXPECT_FALSE(buffer.lookup(p, Vec3{0, 0, 0}, 0, dist, cell));
}

// Shadow rays from surface points of a union of a few hundred solids
// toward point lights (one inside a solid, one in the planes of many
// boxes, one far off), and rays from anywhere: any_hit with the light
// buffer answers as any_hit through the hierarchy, with and without the
// shadow cache.
TEST(LightBuffer, ShadowRaysSameAsTheHierarchy) {
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> u(-1, 1);
  std::string text;
  for (int i = 0; i < 300; ++i) {
    const Vec3 c{3 * u(rng), 3 * u(rng), 3 * u(rng)};
    const std::string at = fmt::format("translate([{}, {}, {}]) ", c.x, c.y, c.z);
    switch (i % 4) {
      case 0:
        text += at + fmt::format("sphere({});\n", 0.05 + 0.3 * std::fabs(u(rng)));
        break;
      case 1:
        text += at + fmt::format("rotate([{}, {}, 0]) cube({}, center = true);\n", 90 * u(rng), 90 * u(rng),
                                 0.1 + 0.4 * std::fabs(u(rng)));
        break;
      case 2:
        text += at + "difference() { cube(0.4, center = true); sphere(0.25); }\n";
        break;
      default:  // on the grid of the second light: faces in its planes
        text += fmt::format("translate([{}, 0.5, {}]) cube(0.5);\n", std::round(3 * u(rng)),
                            std::round(3 * u(rng)));
    }
  }
  text += "translate([2.5, 2.5, 2.5]) sphere(0.4);\n";
  const auto scene = build_scene(text, "lights.csg", BuildOptions{true});
  const CsgTree& tree = scene->tree;
  ASSERT_FALSE(tree.root_wide.empty());
  const Vec3 lights[] = {{2.5, 2.5, 2.5}, {1, 0.5, 1}, {30, 40, 50}, {0.2, -0.1, 4}};
  const double offset = 1e-6;
  CsgEvaluator eval;
  for (const Vec3& light : lights) {
    const std::optional<LightBuffer> buffer = light_buffer_for(tree, light, offset);
    ASSERT_TRUE(buffer.has_value());
    uint32_t cache_with = CsgEvaluator::kNoOccluder, cache_without = CsgEvaluator::kNoOccluder;
    int shadowed = 0, lit = 0;
    for (int r = 0; r < 4000; ++r) {
      Vec3 o, d;
      double t_max;
      if (r % 4 == 3) {  // from anywhere, up to the light or past it
        o = Vec3{5 * u(rng), 5 * u(rng), 5 * u(rng)};
        const double dist = length(light - o);
        d = (light - o) / dist;
        t_max = r % 8 == 3 ? kInf : dist;
      } else {  // from a surface point seen from an eye, lifted off it
        const Vec3 eye = Vec3{u(rng), u(rng), u(rng)} * 12.0;
        Span hit;
        const RayD view{eye, Vec3{3 * u(rng), 3 * u(rng), 3 * u(rng)} - eye, 0, kInf};
        if (!eval.first_hit(tree, view, hit) || !hit.in.is_surface()) continue;
        const Vec3 p = view.origin + hit.t_in * view.dir;
        Vec3 n = primitive_normal(tree.primitives[hit.in.primitive], tree.shapes(), hit.in.face, p);
        if (dot(n, view.dir) > 0) n = -n;
        const double dist = length(light - p);
        d = (light - p) / dist;
        o = p + n * offset;
        t_max = dist - offset;
      }
      const RayD ray{o, d, 0, t_max};
      const bool with = eval.any_hit(tree, ray, &cache_with, &*buffer);
      ASSERT_EQ(with, eval.any_hit(tree, ray)) << "ray " << r;
      ASSERT_EQ(eval.any_hit(tree, ray, &cache_without), with) << "ray " << r;
      (with ? shadowed : lit) += 1;
    }
    EXPECT_GT(shadowed, 300);
    if (&light != &lights[0]) {  // the first is inside a sphere: all dark
      EXPECT_GT(lit, 300);
    }
  }
}

// First hits from an eye over a union of spheres of every size (touching
// pairs for ties), blocks, a difference and a ground polygon: the same
// surface at the same distance, to the bit, with the eye's buffer as
// through the hierarchy, for rays to the end and stopped short.
TEST(LightBuffer, FirstHitsFromTheEyeSameAsTheHierarchy) {
  std::mt19937 rng(78);
  std::uniform_real_distribution<double> u(-1, 1);
  std::string text =
      "polyhedron(points = [[-9, -9, -3.5], [9, -9, -3.5], [9, 9, -3.5], [-9, 9, -3.5]], "
      "faces = [[0, 1, 2, 3]], surface = true);\n";
  for (int i = 0; i < 300; ++i) {
    const Vec3 c{3 * u(rng), 3 * u(rng), 3 * u(rng)};
    const std::string at = fmt::format("translate([{}, {}, {}]) ", c.x, c.y, c.z);
    switch (i % 4) {
      case 0:
        text += at + fmt::format("sphere({});\n", 0.02 + 0.4 * std::fabs(u(rng)));
        break;
      case 1:
        text += at + fmt::format("rotate([{}, 0, {}]) cube({}, center = true);\n", 90 * u(rng), 90 * u(rng),
                                 0.1 + 0.3 * std::fabs(u(rng)));
        break;
      case 2:
        text += at + "difference() { sphere(0.3); cube(0.3); }\n";
        break;
      default:  // touching twins
        text += fmt::format("translate([{0}, 0, 4]) sphere(0.5); translate([{1}, 0, 4]) sphere(0.5);\n",
                            i * 0.01, i * 0.01 + 1);
    }
  }
  const auto scene = build_scene(text, "eye.csg", BuildOptions{true});
  const CsgTree& tree = scene->tree;
  const Vec3 eyes[] = {{6, -7, 5}, {0.1, 0.2, 0.3}, {0.5, 0, 4}, {300, 200, -100}};
  CsgEvaluator eval;
  for (const Vec3& eye : eyes) {
    const std::optional<LightBuffer> buffer = light_buffer_for(tree, eye, 1e-9, LightBuffer::Rays::kFrom);
    ASSERT_TRUE(buffer.has_value());
    int hits = 0;
    for (int r = 0; r < 5000; ++r) {
      const Vec3 target{3.5 * u(rng), 3.5 * u(rng), 3.5 * u(rng)};
      const RayD ray{eye, r % 3 ? normalize(target - eye) : target - eye, 0, r % 4 == 0 ? 0.6 : kInf};
      Span a, b;
      const bool fa = eval.first_hit(tree, ray, a, &*buffer), fb = eval.first_hit(tree, ray, b);
      ASSERT_EQ(fa, fb) << "ray " << r;
      if (!fa) continue;
      ++hits;
      ASSERT_EQ(a.t_in, b.t_in) << "ray " << r << fmt::format(": {:.17g} vs {:.17g}", a.t_in, b.t_in);
      ASSERT_EQ(a.in, b.in) << "ray " << r;
    }
    EXPECT_GT(hits, 1000);
  }
}

}  // namespace
}  // namespace raycast
