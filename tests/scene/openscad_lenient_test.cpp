// OpenSCAD 2021.01 is lenient: it ignores or skips, with a warning, what it
// cannot draw (a 2-D object in a 3-D scene, a transform with inf in it, a
// cube of size 0, ...). raycast does the same, each warning located at
// file:line:col, and LoadOptions::strict (--strict, --hardwarnings) turns
// each into an error. Every case below was tried with openscad 2021.01: what
// it leaves is what the model keeps (tests/data/openscad-compat/warn_*.scad
// weigh it against openscad's STL).
#include <gtest/gtest.h>

#include <raycast/scene.hpp>
#include <string>

namespace raycast {
namespace {

struct Lenient {
  const char* text;
  const char* warning;  // the start of the one warning: "bad.csg:LINE:COL: ..."
  // What is left: the bounds' upper corner (the cube(5) every case but the
  // empty ones keeps), or nothing.
  bool empty = false;
  friend void PrintTo(const Lenient& c, std::ostream* os) { *os << c.text; }
};

class OpenscadLenient : public ::testing::TestWithParam<Lenient> {};

TEST_P(OpenscadLenient, WarnsWithItsLocationAndSkips) {
  const Lenient& c = GetParam();
  const Scene scene = Scene::from_string(c.text, "bad.csg");
  // One warning; an empty result also says the whole model is empty.
  ASSERT_FALSE(scene.warnings().empty());
  if (!c.empty) {
    EXPECT_EQ(scene.warnings().size(), 1u) << scene.warnings().back();
  }
  EXPECT_EQ(scene.warnings()[0].rfind(c.warning, 0), 0u) << scene.warnings()[0];
  if (c.empty) {
    EXPECT_TRUE(scene.bounds().empty || scene.segments(Ray{{0.5, 0.5, -10}, {0, 0, 1}}).empty());
  } else {
    // The cube(5) is all that is left: a ray along z through it, and none
    // through where the skipped object would be.
    ASSERT_FALSE(scene.bounds().empty);
    // (bounds are padded by a relative 1e-8 for rounding)
    EXPECT_NEAR(scene.bounds().hi.x, 5, 1e-7);
    EXPECT_NEAR(scene.bounds().hi.z, 5, 1e-7);
    const std::vector<Segment> through = scene.segments(Ray{{0.5, 0.5, -10}, {0, 0, 1}});
    ASSERT_EQ(through.size(), 1u);
    EXPECT_NEAR(through[0].in.t, 10, 1e-9);
    EXPECT_NEAR(through[0].out.t, 15, 1e-9);
  }
}

TEST_P(OpenscadLenient, StrictRefusesWithTheSameMessage) {
  const Lenient& c = GetParam();
  LoadOptions strict;
  strict.strict = true;
  try {
    Scene::from_string(c.text, "bad.csg", strict);
    FAIL() << "loaded under --strict: " << c.text;
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(c.warning, 0), 0u) << what;
    EXPECT_NE(what.find("(an error under --strict)"), std::string::npos) << what;
  }
}

INSTANTIATE_TEST_SUITE_P(
    All, OpenscadLenient,
    ::testing::Values(
        // 2-D objects in a 3-D scene; 3-D objects under an extrusion.
        Lenient{"cube(5);\nsquare(3);", "bad.csg:2:1: square() is a 2-D object in a 3-D scene: ignored"},
        Lenient{"cube(5);\ntranslate([9, 0, 0]) circle(3);", "bad.csg:2:22: circle() is a 2-D object"},
        Lenient{"cube(5);\nlinear_extrude(height = 1) { translate([9, 0]) cube(3); }",
                "bad.csg:2:48: cube() is a 3-D object under linear_extrude(), which takes 2-D objects: "
                "ignored"},
        Lenient{"cube(5);\nrotate_extrude() sphere(1);", "bad.csg:2:18: sphere() is a 3-D object under "
                                                         "rotate_extrude()"},
        Lenient{"cube(5);\nlinear_extrude(height = 1) linear_extrude(height = 2) square(1);",
                "bad.csg:2:28: linear_extrude() is a 3-D object under linear_extrude()"},
        // Colours outside [0, 1] (clamped; the cube stays).
        Lenient{"color([2, 0, 0.5]) cube(5);", "bad.csg:1:8: color(): colour component 2 is outside [0, 1]"},
        Lenient{"color(\"red\", alpha = 5) cube(5);", "bad.csg:1:22: color(): 'alpha' 5 is outside [0, 1]"},
        Lenient{"color([0, nan, 0]) cube(5);", "bad.csg:1:11: color(): colour component nan"},
        // Transforms with inf, nan or a zero scale.
        Lenient{"cube(5);\nmultmatrix([[1, 0, nan, 0], [0, 1, nan, 0], [0, 0, inf, 0], [0, 0, 0, 1]]) cube(1);",
                "bad.csg:2:1: multmatrix(): the transform is not finite (inf or nan): its children are skipped"},
        Lenient{"cube(5);\nscale([1, 0, 1]) translate([9, 0, 0]) cube(1);",
                "bad.csg:2:1: scale(): the transform flattens space"},
        Lenient{"cube(5);\nscale([1e300, 1e300, 1e300]) scale([1e300, 1e300, 1e300]) cube(1);",
                "bad.csg:2:30: scale(): the transform is not finite"},
        Lenient{"cube(5);\nlinear_extrude(height = 1) scale([0, 1]) square(1);",
                "bad.csg:2:28: scale(): the transform flattens the 2-D object"},
        // Degenerate primitives.
        Lenient{"cube(5);\ntranslate([9, 0, 0]) cube(0);", "bad.csg:2:27: cube(): 'size' is 0: nothing is drawn"},
        Lenient{"cube(5);\ntranslate([9, 0, 0]) cube(-1);", "bad.csg:2:27: cube(): 'size' is -1"},
        Lenient{"cube(5);\ntranslate([9, 0, 0]) cube([1, inf, 1]);",
                "bad.csg:2:31: cube(): 'size' is not finite (inf)"},
        Lenient{"cube(5);\ntranslate([9, 0, 0]) sphere(r = inf);",
                "bad.csg:2:33: sphere(): 'r' is not finite (inf)"},
        Lenient{"cube(5);\ntranslate([9, 0, 0]) sphere(r = -2);", "bad.csg:2:33: sphere(): 'r' is -2"},
        Lenient{"cube(5);\ntranslate([9, 0, 0]) cylinder(h = 0, r = 1);", "bad.csg:2:35: cylinder(): 'h' is 0"},
        Lenient{"cube(5);\ntranslate([9, 0, 0]) cylinder(h = 1, r1 = 0, r2 = 0);",
                "bad.csg:2:22: cylinder(): both radii are 0"},
        Lenient{"cube(5);\ntranslate([9, 0, 0]) cylinder(h = 1, d = -2);", "bad.csg:2:42: cylinder(): 'd' is -2"},
        Lenient{"cube(5);\npolyhedron(points = [], faces = []);",
                "bad.csg:2:1: polyhedron(): it has no points: nothing is drawn"},
        Lenient{"cube(5);\nresize(newsize = [inf, 2, 2]) sphere(1);",
                "bad.csg:2:18: resize(): a 'newsize' that is negative or not finite"},
        Lenient{"cube(5);\nresize([-1, 0, 0]) cube(1);", "bad.csg:2:8: resize(): a 'newsize'"},
        // Empty results weigh 0.
        Lenient{"hull();", "bad.csg:1:1: hull() of nothing is empty: it weighs 0", true},
        Lenient{"minkowski(convexity = 0);", "bad.csg:1:1: minkowski() of nothing is empty", true},
        Lenient{"intersection() {\n  cube(1);\n  translate([5, 0, 0]) cube(1);\n}",
                "bad.csg:1:1: the model is empty (", true},
        Lenient{"intersection() {\n  rotate([0, 0, 45]) cube(2, center = true);\n  translate([1.6, 1.6, 0]) "
                "cube(1, center = true);\n}",
                "bad.csg:1:1: the model is empty (its intersection() leaves nothing", true}));

// A warning each: a model with several lenient parts lists them in order.
TEST(OpenscadLenient, EveryWarningIsListedInOrder) {
  const Scene scene = Scene::from_string("cube(5);\nsquare(1);\ncube(0);\ncolor([9, 0, 0]) cube(1);", "m.csg");
  ASSERT_EQ(scene.warnings().size(), 3u);
  EXPECT_EQ(scene.warnings()[0].rfind("m.csg:2:1: square()", 0), 0u) << scene.warnings()[0];
  EXPECT_EQ(scene.warnings()[1].rfind("m.csg:3:6: cube()", 0), 0u) << scene.warnings()[1];
  EXPECT_EQ(scene.warnings()[2].rfind("m.csg:4:8: color()", 0), 0u) << scene.warnings()[2];
}

// What is not lenient stays an error, strict or not.
TEST(OpenscadLenient, AnOrdinaryModelHasNoWarnings) {
  const Scene scene = Scene::from_string(
      "difference() { cube(10, center = true); cylinder(h = 12, r = 3, center = true); }\n"
      "linear_extrude(height = 2, scale = 0) square(3);",
      "ok.csg");
  EXPECT_TRUE(scene.warnings().empty()) << scene.warnings()[0];
}

}  // namespace
}  // namespace raycast
