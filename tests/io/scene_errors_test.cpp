// Bad scenes give one clear error with file, line and column; never a crash,
// a hang or a silently wrong scene.
#include <gtest/gtest.h>

#include "support/scene_helpers.hpp"

namespace raycast {
namespace {

using testing::load_error;

struct BadScene {
  const char* text;
  const char* expected;  // the start of what() ("bad.csg:LINE:COL: ...") or a substring
  // Test names show the scene text rather than the bytes of the struct.
  friend void PrintTo(const BadScene& b, std::ostream* os) { *os << b.text; }
};

class SceneErrors : public ::testing::TestWithParam<BadScene> {};

TEST_P(SceneErrors, ReportsFileLineColumnAndReason) {
  const std::string err = load_error(GetParam().text);
  ASSERT_FALSE(err.empty()) << "loaded without error: " << GetParam().text;
  EXPECT_NE(err.find(GetParam().expected), std::string::npos) << "got: " << err;
  EXPECT_EQ(err.rfind("bad.csg:", 0), 0u) << err;
}

INSTANTIATE_TEST_SUITE_P(
    All, SceneErrors,
    ::testing::Values(
        // Syntax
        BadScene{"cube(1)", "bad.csg:1:8:"}, BadScene{"cube(1;", "bad.csg:1:7:"},
        BadScene{"union() {\n cube(1);\n", "not closed"}, BadScene{"cube(1);\n}", "bad.csg:2:1:"},
        BadScene{"cube(size = 1e999);", "out of range"},
        BadScene{"x = 3;", "bad.csg:1:"},
        // Unknown things
        BadScene{"cubee(1);", "bad.csg:1:1: unknown node 'cubee'"},
        BadScene{"cube(sise = 1);", "bad.csg:1:6: unknown argument 'sise' for cube()"},
        BadScene{"cube(1, true, 3);", "at most 2 positional"},
        BadScene{"cube(size = 1, size = 2);", "given twice"},
        BadScene{"rotate_extrude() translate([-1, 0]) square(2);", "both sides of the rotation axis"},
        BadScene{"rotate_extrude() translate([1, 0]) circle(2);", "both sides of the rotation axis"},
        BadScene{"rotate_extrude() { translate([-5, 0]) square(2); translate([5, 0]) square(2); }",
                 "both sides of the rotation axis"},
        BadScene{
            "linear_extrude(height = 1) polygon(points = [[0, 0], [1, 0], [0, 1]], paths = [[0, 1, 5]]);",
            "not a point number"},
        BadScene{"linear_extrude(height = 1, scale = -1) square(1);", "must not be negative"},
        BadScene{"resize([10, 0, 0]) halfspace();", "unbounded"},
        // Wrong types and counts
        BadScene{"cube(size = \"big\");",
                 "bad.csg:1:13: cube(): 'size' must be a vector of 3 numbers, found a string"},
        BadScene{"cube(size = [1, 2]);", "a vector of 3 numbers, found a vector of 2"},
        BadScene{"sphere(r = [1]);", "'r' must be a number"},
        BadScene{"cube(1, center = \"yes\");", "true or false"},
        BadScene{"translate([1, 2, 3, 4]) cube(1);", "vector of 2 or 3 numbers"},
        BadScene{"multmatrix([[1, 0, 0], [0, 1, 0]]) cube(1);", "4x4"},
        BadScene{"color(\"notacolour\") cube(1);", "unknown colour name"},
        BadScene{"color(\"#12345\") cube(1);", "bad hex colour"},
        BadScene{"polyhedron(points = [[0, 0, 0], [1, 0, 0], [0, 1, 0]], faces = [[0, 1, 5]]);",
                 "not a point number"},
        BadScene{"polyhedron(points = [[0, 0, 0], [1, 0, 0]], faces = [[0, 1]]);", "fewer than 3 points"},
        // A cube with its top reversed: openscad's STL weighs 8 of 24, CGAL refuses it.
        BadScene{"polyhedron(points = [[0, 0, 0], [4, 0, 0], [4, 3, 0], [0, 3, 0], [0, 0, 2], [4, 0, 2], [4, 3, 2], "
                 "[0, 3, 2]], faces = [[0, 1, 2, 3], [5, 6, 7, 4], [0, 4, 5, 1], [1, 5, 6, 2], [2, 6, 7, 3], "
                 "[3, 7, 4, 0]]);",
                 "bad.csg:1:1: polyhedron(): faces 1 and "},
        BadScene{"quadric(coefficients = [1, 1, 1]);", "a vector of 10 numbers"},
        BadScene{"quadric(coefficients = [1, 1, 1, 0, 0, 0, 0, 0, 0, -1]);", "'bounds'"},
        BadScene{"cube(1) { sphere(1); }", "takes no children"},
        // Bad values
        BadScene{"torus(R = 0, r = 1);", "'R' must be positive"},
        BadScene{"halfspace(normal = [0, 0, 0]);", "must not be zero"},
        BadScene{"multmatrix([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]]) cube(1);",
                 "bottom row"},
        BadScene{"mirror([0, 0, 0]) cube(1);", "must not be zero"},
        BadScene{"rotate(a = 30, v = [0, 0, 0]) cube(1);", "must not be zero"},
        BadScene{"material(density = 0) cube(1);", "'density' must be positive"},
        BadScene{"material(ambient = 2) cube(1);", "between 0 and 1"},
        BadScene{"camera(eye = [0, 0, 1], center = [0, 0, 1]);", "must differ"},
        BadScene{"camera(eye = [0, 0, 5], center = [0, 0, 0], up = [0, 0, 1]);", "parallel"},
        BadScene{"camera(fov = 200);", "between 0 and 180"},
        BadScene{"camera(projection = \"fisheye\");", "\"perspective\" or \"ortho\""},
        BadScene{"light(color = [1, 1, 1]);", "exactly one of 'position'"},
        BadScene{"camera(); camera();", "already has a camera"},
        BadScene{"background(\"red\"); background(\"blue\");", "already has a background"},
        BadScene{"sphere(r = -1, d = 2);", "'r' must not be negative"},
        BadScene{"for (i = [0:3]) cube(1);", "bad.csg:1:1: unknown node 'for'"},
        BadScene{"cube([1, \"a\", 2]);",
                 "bad.csg:1:10: cube(): 'size' must be a vector of 3 numbers, found a string at position 1"},
        BadScene{"difference(1) cube(1);", "difference() takes no positional arguments"},
        BadScene{"union(convexity = \"x\") cube(1);", "'convexity' must be a number"}));

TEST(SceneErrors, MissingFileNamesTheFile) {
  try {
    Scene::load_file("/nonexistent/scene.csg");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scene.csg"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

TEST(SceneErrors, ZeroSizesAreEmptyNotErrors) {
  // As in OpenSCAD: a zero-size primitive is no geometry at all (with a
  // warning: tests/scene/openscad_lenient_test.cpp).
  EXPECT_EQ(load_error("cube(0); sphere(0); cylinder(h = 0, r = 1);"), "");
  EXPECT_TRUE(Scene::from_string("cube([1, 0, 1]);").bounds().empty);
  EXPECT_TRUE(Scene::from_string("").bounds().empty);
}

TEST(SceneErrors, AcceptsWhatOpenscadWrites) {
  const std::string text = R"(
    group() {
      render(convexity = 2) {
        difference() {
          cube(size = [10, 10, 10], center = true);
          cylinder($fn = 0, $fa = 12, $fs = 2, h = 20, r1 = 3, r2 = 3, center = true);
        }
      }
      color([1, 0, 0, 1]) multmatrix([[1, 0, 0, 10], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]) sphere($fn = 0, $fa = 12, $fs = 2, r = 2);
      %cube(5);
      *sphere(50);
    }
  )";
  EXPECT_EQ(load_error(text), "");
  const Scene scene = Scene::from_string(text);
  // '*' subtrees are left out; '%' ones are drawn, not part of the solid.
  ASSERT_EQ(scene.primitive_count(), 4);
  EXPECT_TRUE(scene.primitive(3).background);
  EXPECT_FALSE(scene.primitive(0).background);
  EXPECT_EQ(scene.primitive(1).facets.at("$fa"), 12);
  EXPECT_NEAR(scene.materials()[scene.primitive(2).material].color.r, 1, 0);
}

}  // namespace
}  // namespace raycast
