// OpenSCAD's 2-D objects under linear_extrude and rotate_extrude, cast
// exactly, against closed forms; --facets; '%'; resize().
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <raycast/mass.hpp>

#include "support/scene_helpers.hpp"

namespace raycast {
namespace {

constexpr double kPi = std::numbers::pi;

double volume(const std::string& text, Facets facets = Facets::kAuto) {
  LoadOptions options;
  options.facets = facets;
  return mass_properties(Scene::from_string(text, "extrude.csg", options)).volume.value;
}

void expect_volume(const std::string& text, double truth, Facets facets = Facets::kAuto, double rel = 1e-6) {
  EXPECT_NEAR(volume(text, facets), truth, rel * truth) << text;
}

// The n-gon of circumradius r has area n/2 r² sin(2π/n).
double ngon_area(int n, double r) { return n / 2.0 * r * r * std::sin(2 * kPi / n); }

TEST(LinearExtrude, CircleIsARoundCylinder) {
  expect_volume("linear_extrude(height = 10) circle(r = 3);", kPi * 9 * 10);
  // centre = true: z from -5 to 5. A ray down the axis enters at z = 5.
  const auto segs =
      testing::cast("linear_extrude(height = 10, center = true) circle(r = 3);", {0, 0, 20}, {0, 0, -1});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_NEAR(segs[0].in.t, 15, 1e-12);
  EXPECT_NEAR(segs[0].out.t, 25, 1e-12);
}

TEST(LinearExtrude, UniformScaleOfAnOffCentreCircleIsAShearedFrustum) {
  // The circle at (4, 0) radius 2 goes to (2, 0) radius 1 at the top: the
  // frustum's volume, and the top circle where the scale puts it.
  const std::string text = "linear_extrude(height = 6, scale = 0.5) translate([4, 0]) circle(r = 2);";
  expect_volume(text, kPi * 6 / 3 * (4 + 2 + 1));
  const auto segs = testing::cast(text, {-10, 0, 6 - 1e-9}, {1, 0, 0});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_NEAR(segs[0].in.point.x, 1, 1e-6);
  EXPECT_NEAR(segs[0].out.point.x, 3, 1e-6);
}

TEST(LinearExtrude, RotatedSquareAndPolygonWithAHole) {
  expect_volume("linear_extrude(height = 2) rotate(30) square([3, 4], center = true);", 24);
  // Paths: the outer square and a square hole (even-odd).
  expect_volume(
      "linear_extrude(height = 3) polygon(points = [[0, 0], [10, 0], [10, 10], [0, 10], [2, 2], [5, 2], [5, "
      "5], "
      "[2, 5]], paths = [[0, 1, 2, 3], [4, 5, 6, 7]]);",
      (100 - 9) * 3);
  // A concave polygon (an L).
  expect_volume("linear_extrude(height = 1) polygon([[0, 0], [4, 0], [4, 1], [1, 1], [1, 4], [0, 4]]);", 7);
}

TEST(LinearExtrude, TwoDBooleansBecomeThreeDBooleans) {
  expect_volume("linear_extrude(height = 2) difference() { square(10); translate([5, 5]) circle(r = 3); }",
                (100 - kPi * 9) * 2);
  expect_volume(
      "linear_extrude(height = 2) intersection() { square(10); translate([10, 10]) circle(r = 4); }",
      kPi * 16 / 4 * 2);
  expect_volume("linear_extrude(height = 2) { square(4); translate([2, 0]) square(4); }", 24 * 2);
}

TEST(LinearExtrude, TaperToAPointIsAPyramid) {
  expect_volume("linear_extrude(height = 9, scale = 0) square(4, center = true);", 16 * 9 / 3.0);
  expect_volume("linear_extrude(height = 9, scale = 0) circle(r = 2);", kPi * 4 * 9 / 3);
}

TEST(RotateExtrude, CircleIsATorus) {
  const double R = 5, r = 1.5;
  const std::string torus = "rotate_extrude() translate([5, 0]) circle(r = 1.5);";
  expect_volume(torus, 2 * kPi * kPi * R * r * r);
  expect_volume("rotate_extrude(angle = 90) translate([5, 0]) circle(r = 1.5);", kPi * kPi * R * r * r / 2);
  expect_volume("rotate_extrude(angle = 270) translate([5, 0]) circle(r = 1.5);",
                2 * kPi * kPi * R * r * r * 0.75);
  // A negative angle sweeps clockwise: the quarter below the x axis.
  const std::string below = "rotate_extrude(angle = -90) translate([5, 0]) circle(r = 1.5);";
  expect_volume(below, kPi * kPi * R * r * r / 2);
  EXPECT_TRUE(Scene::from_string(below).first_hit(Ray{{3.5, -3.5, 10}, {0, 0, -1}}).hit);
  EXPECT_FALSE(Scene::from_string(below).first_hit(Ray{{3.5, 3.5, 10}, {0, 0, -1}}).hit);
}

TEST(RotateExtrude, LeavesCutAtTheAxisAreClippedToIt) {
  // A quarter disc, cut from a circle across the axis: a half ball.
  expect_volume("rotate_extrude() intersection() { square([5, 5]); circle(r = 5); }", 2.0 / 3 * kPi * 125);
  // A square across the axis, cut by another: the tube of the part at x >= 0.
  expect_volume("rotate_extrude() intersection() { translate([-2, 0]) square([5, 1]); square([10, 1]); }",
                kPi * 9);
  // At x <= 0 the mirror image sweeps the same solid.
  expect_volume("rotate_extrude() translate([-6, 0]) square([2, 1]);", kPi * (36 - 16));
}

TEST(Facets, AutoMakesSmallFnPolygons) {
  // $fn = 6: a hex prism, as OpenSCAD means it (auto and openscad); exact: round.
  const std::string hex = "cylinder(r = 5, h = 3, $fn = 6);";
  expect_volume(hex, ngon_area(6, 5) * 3);
  expect_volume(hex, ngon_area(6, 5) * 3, Facets::kOpenscad);
  expect_volume(hex, kPi * 25 * 3, Facets::kExact);
  // A large $fn asks for a round cylinder in auto.
  expect_volume("cylinder(r = 5, h = 3, $fn = 64);", kPi * 25 * 3);
  // OpenSCAD's default ($fa 12, $fs 2): r = 5 gives ceil(max(min(30, 15.7), 5)) = 16 sides.
  expect_volume("cylinder(r = 5, h = 3, $fn = 0, $fa = 12, $fs = 2);", ngon_area(16, 5) * 3,
                Facets::kOpenscad);
  expect_volume("linear_extrude(height = 2) circle(r = 3, $fn = 4);", ngon_area(4, 3) * 2);
}

TEST(Modifiers, BackgroundIsDrawnButNotWeighed) {
  const std::string text = "cube(2); %translate([5, 0, 0]) cube(2);";
  expect_volume(text, 8);
  EXPECT_TRUE(Scene::from_string(text).first_hit(Ray{{6, 1, 10}, {0, 0, -1}}).hit);
  EXPECT_EQ(Scene::from_string(text).regions().size(), 1u);
  // '*' disables, '!' keeps only its subtree, '#' is part of the solid.
  expect_volume("cube(2); *cube(10);", 8);
  expect_volume("cube(2); !translate([5, 0, 0]) cube(3);", 27);
  expect_volume("#cube(2);", 8);
}

TEST(Resize, ScalesByTheChildsRealBounds) {
  // auto: the sphere keeps its shape (an r = 10 sphere).
  expect_volume("resize([20, 0, 0], auto = true) sphere(r = 5);", 4.0 / 3 * kPi * 1000);
  // Without auto only x stretches: an ellipsoid 10 x 5 x 5 in semi-axes.
  expect_volume("resize([20, 0, 0]) sphere(r = 5);", 4.0 / 3 * kPi * 10 * 5 * 5);
  // A difference is smaller than its first operand: 4 x 10 x 10 made 30 x 10 x 5.
  expect_volume(
      "resize([30, 10, 5]) difference() { cube(10, center = true); translate([5, 0, 0]) cube(12, center = "
      "true); }",
      30 * 10 * 5);
  // A rotated cylinder's bounds are its circle's, not its rotated box's.
  expect_volume("resize([10, 0, 0]) rotate([0, 0, 30]) cylinder(r = 2, h = 3);", kPi * 4 * 3 * 2.5);
}

}  // namespace
}  // namespace raycast
