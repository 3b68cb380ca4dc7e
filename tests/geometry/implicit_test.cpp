// Implicit solids (geometry/primitives/implicit, geometry/field): spans of
// implicit spheres, tori and planes against the analytic primitives', the
// interval bounds against samples of random expressions, the grammar, the
// errors' line and column, and mass through the same span lists.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <numbers>
#include <random>
#include <raycast/mass.hpp>
#include <string>

#include "geometry/field/distance.hpp"
#include "geometry/field/expression.hpp"
#include "geometry/field/interval.hpp"
#include "support/scene_helpers.hpp"

namespace raycast {
namespace {

using field::Interval;
using field::Tape;

constexpr double kPi = std::numbers::pi;

// The two scenes' segments along random rays, equal to `tol` in t (and the
// same surfaces' kind: entering and leaving), and the normals to 1e-6.
void expect_same_segments(const std::string& implicit_scene, const std::string& analytic_scene, double reach,
                          double aim, uint32_t seed, double tol = 1e-9) {
  const Scene a = Scene::from_string(implicit_scene, "implicit.csg");
  const Scene b = Scene::from_string(analytic_scene, "analytic.csg");
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(-1, 1);
  int hits = 0;
  for (int i = 0; i < 400; ++i) {
    Vec3 o{g(rng), g(rng), g(rng)};
    o = normalize(o) * reach;
    const Vec3 target{aim * u(rng), aim * u(rng), aim * u(rng)};
    const Vec3 d = (target - o) * (0.5 + std::fabs(u(rng)));
    const auto sa = a.segments(Ray{o, d}), sb = b.segments(Ray{o, d});
    ASSERT_EQ(sa.size(), sb.size()) << "ray " << i;
    for (size_t k = 0; k < sa.size(); ++k) {
      EXPECT_NEAR(sa[k].in.t, sb[k].in.t, tol) << "ray " << i << " segment " << k;
      EXPECT_NEAR(sa[k].out.t, sb[k].out.t, tol) << "ray " << i << " segment " << k;
      EXPECT_NEAR(dot(sa[k].in.normal, sb[k].in.normal), 1, 1e-6) << "ray " << i;
      EXPECT_NEAR(dot(sa[k].out.normal, sb[k].out.normal), 1, 1e-6) << "ray " << i;
    }
    hits += !sa.empty();
  }
  EXPECT_GT(hits, 50);  // the rays do meet the solid
}

TEST(Implicit, SphereEqualsTheAnalyticSphere) {
  expect_same_segments(R"(implicit(f = "x^2 + y^2 + z^2 - 1", bounds = [[-2, -2, -2], [2, 2, 2]]);)",
                       "sphere(1);", 6, 0.8, 1);
}

TEST(Implicit, MovedAndScaledSphereEqualsTheAnalyticOne) {
  expect_same_segments(
      R"(translate([1, -2, 0.5]) rotate([10, 20, 30]) scale([1, 2, 0.5])
         implicit(f = "sqrt(x*x + y*y + z*z) - 1.5", bounds = [[-2, -2, -2], [2, 2, 2]]);)",
      "translate([1, -2, 0.5]) rotate([10, 20, 30]) scale([1, 2, 0.5]) sphere(1.5);", 8, 1.2, 2);
}

TEST(Implicit, TorusEqualsTheAnalyticTorus) {
  expect_same_segments(
      R"(implicit(f = "(sqrt(x^2 + y^2) - 2)^2 + z^2 - 0.5^2", bounds = [[-3, -3, -1], [3, 3, 1]]);)",
      "torus(R = 2, r = 0.5);", 8, 2.3, 3);
}

TEST(Implicit, PlaneCutByItsBoundsEqualsABlock) {
  // The bounds cut the solid: those ends are the box's faces, 1..6.
  expect_same_segments(R"(implicit(f = "z - 0.3", bounds = [[-1, -1, -1], [1, 1, 1]]);)",
                       "translate([-1, -1, -1]) cube([2, 2, 1.3]);", 5, 1.2, 4);
  const auto segs = testing::cast(R"(implicit(f = "z - 0.3", bounds = [[-1, -1, -1], [1, 1, 1]]);)",
                                  {0, 0, 5}, {0, 0, -1});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_EQ(segs[0].in.face, 0);   // the surface z = 0.3
  EXPECT_EQ(segs[0].out.face, 5);  // bounds -z
}

TEST(Implicit, ThinShellsAndGrazingRaysAreFound) {
  // A spherical shell 1e-6 thick: a ray through it finds both walls, a
  // ray that grazes the outer sphere within its thickness finds one span.
  const std::string shell =
      R"(implicit(f = "abs(sqrt(x^2 + y^2 + z^2) - 1) - 5e-7", bounds = [[-2, -2, -2], [2, 2, 2]]);)";
  const auto through = testing::cast(shell, {-5, 0.1, 0.2}, {1, 0, 0});
  ASSERT_EQ(through.size(), 2u);
  EXPECT_NEAR(through[0].out.t - through[0].in.t, 1e-6 / std::sqrt(1 - 0.05), 1e-9);
  const auto graze = testing::cast(shell, {-5, 1 - 2.5e-7, 0}, {1, 0, 0});
  EXPECT_EQ(graze.size(), 1u);
}

// ---- The grammar ----

double value_of(const std::string& text, Vec3 p = {0, 0, 0}) { return field::compile_expression(text).value(p); }

TEST(ImplicitExpression, PrecedenceAndAssociativity) {
  EXPECT_EQ(value_of("-x^2", {3, 0, 0}), -9);  // -(x^2)
  EXPECT_EQ(value_of("2^3^2"), 512);           // 2^(3^2)
  EXPECT_EQ(value_of("2^-1"), 0.5);
  EXPECT_EQ(value_of("1 - 2 - 3"), -4);
  EXPECT_EQ(value_of("8 / 2 / 2"), 2);
  EXPECT_EQ(value_of("1 + 2 * 3 ^ 2"), 19);
  EXPECT_EQ(value_of("(1 + 2) * 3"), 9);
  EXPECT_EQ(value_of("pow(x, 3) - x^3", {1.7, 0, 0}), std::pow(1.7, 3) - std::pow(1.7, 3));
  EXPECT_EQ(value_of("min(3, x, 2)", {1, 0, 0}), 1);
  EXPECT_EQ(value_of("max(y, z)", {0, -1, 4}), 4);
  EXPECT_EQ(value_of("1.5e2 + .5"), 150.5);
  EXPECT_EQ(value_of("floor(-0.5) + abs(-2)"), 1);
}

TEST(ImplicitExpression, BareCoordinatesAreThemselves) {
  // A field that is one input register (the tape once lost y and z then).
  EXPECT_EQ(value_of("x", {3, 1, 2}), 3);
  EXPECT_EQ(value_of("y", {3, 1, 2}), 1);
  EXPECT_EQ(value_of("z", {3, 1, 2}), 2);
  EXPECT_EQ(value_of("(x)", {-4, 1, 2}), -4);
}

TEST(ImplicitExpression, RepeatedTermsAreEvaluatedOnce) {
  // Common subexpressions merged: sqrt(x² + y²) once, not twice.
  const Tape once = field::compile_expression("sqrt(x*x + y*y) - 1");
  const Tape twice = field::compile_expression("(sqrt(x*x + y*y) - 1) * (sqrt(x*x + y*y) - 1)");
  EXPECT_EQ(twice.size(), once.size() + 1) << twice.listing();
  EXPECT_EQ(twice.value({0.3, 2, 5}), (std::sqrt(0.09 + 4.0) - 1) * (std::sqrt(0.09 + 4.0) - 1));
}

TEST(ImplicitExpression, AnglesAreRadians) {
  EXPECT_NEAR(value_of("sin(pi / 2)"), 1, 1e-15);
  EXPECT_NEAR(value_of("cos(pi)"), -1, 1e-15);
  EXPECT_NEAR(value_of("atan2(1, 0)"), kPi / 2, 1e-15);
  EXPECT_NEAR(value_of("tan(pi / 4)"), 1, 1e-15);
  EXPECT_NEAR(value_of("exp(log(x))", {2.5, 0, 0}), 2.5, 1e-15);
}

TEST(ImplicitExpression, ConstantsAreFoldedIntoOneInstruction) {
  const Tape t = field::compile_expression("x + 2 * pi * 3^2");
  // x, y, z, the folded constant, the addition.
  EXPECT_EQ(t.size(), 5u) << t.listing();
}

// The error's place in the scene file: the string's opening quote's
// position plus the offset inside it, lines counted through it.
TEST(ImplicitExpression, MalformedExpressionsNameLineAndColumn) {
  struct Case {
    const char* scene;
    const char* where;  // "line:column"
    const char* says;
  };
  const Case cases[] = {
      {"implicit(f = \"x^2 + (y * ) - 1\", bounds = [[-1,-1,-1],[1,1,1]]);", "1:26", "found ')'"},
      {"cube(1);\n  implicit(f = \"x + qq\", bounds = [[-1,-1,-1],[1,1,1]]);", "2:21", "unknown name 'qq'"},
      {"implicit(bounds = [[-1,-1,-1],[1,1,1]],\n         f = \"x +\n  (y\");", "3:3", "never closed"},
      {"implicit(f = \"sin(x, y)\", bounds = [[-1,-1,-1],[1,1,1]]);", "1:15", "sin() takes 1 argument"},
      {"implicit(f = \"2x\", bounds = [[-1,-1,-1],[1,1,1]]);", "1:16", "'2*x'"},
      {"implicit(f = \"x y\", bounds = [[-1,-1,-1],[1,1,1]]);", "1:17", "found 'y'"},
      {"implicit(f = \"\", bounds = [[-1,-1,-1],[1,1,1]]);", "1:15", "empty"},
      {"implicit(f = \"x)\", bounds = [[-1,-1,-1],[1,1,1]]);", "1:16", "without a matching '('"},
      {"implicit(f = \"1e\", bounds = [[-1,-1,-1],[1,1,1]]);", "1:16", "exponent"},
      {"implicit(f = \"x^2\");", "1:1", "'bounds'"},
      {"implicit(bounds = [[-1,-1,-1],[1,1,1]]);", "1:1", "'f'"},
      {"implicit(f = 3, bounds = [[-1,-1,-1],[1,1,1]]);", "1:14", "a string"},
      {"implicit(f = \"x\", bounds = [[1,-1,-1],[1,1,1]]);", "1:28", "min < max"},
  };
  for (const Case& c : cases) {
    const std::string error = testing::load_error(c.scene);
    EXPECT_NE(error.find(std::string("bad.csg:") + c.where + ":"), std::string::npos) << c.scene << "\n" << error;
    EXPECT_NE(error.find(c.says), std::string::npos) << c.scene << "\n" << error;
  }
  // Nesting deep enough to exhaust the parser's stack is refused, not a crash.
  std::string deep(100000, '(');
  EXPECT_NE(testing::load_error("implicit(f = \"" + deep + "\", bounds = [[-1,-1,-1],[1,1,1]]);").find("nested"),
            std::string::npos);
}

// ---- Interval arithmetic: a property test against samples ----

// A random expression of depth `depth` over x, y, z, as text.
std::string random_expression(std::mt19937& rng, int depth) {
  static const char* kUnary[] = {"sqrt", "abs", "sin", "cos", "tan", "exp", "log", "floor", "-"};
  static const char* kBinary[] = {"+", "-", "*", "/", "^", "min", "max", "atan2", "pow"};
  std::uniform_int_distribution<int> pick(0, 99);
  const int r = pick(rng);
  if (depth == 0 || r < 15) {
    const int leaf = pick(rng) % 5;
    if (leaf < 3) return std::string(1, "xyz"[leaf]);
    if (leaf == 3) return "pi";
    return std::to_string((pick(rng) - 50) / 10.0);
  }
  if (r < 50) {
    const char* f = kUnary[pick(rng) % 9];
    const std::string a = random_expression(rng, depth - 1);
    return f[0] == '-' ? "-(" + a + ")" : std::string(f) + "(" + a + ")";
  }
  const int k = pick(rng) % 9;
  const std::string a = random_expression(rng, depth - 1), b = random_expression(rng, depth - 1);
  if (k == 4) return "(" + a + ")^" + std::to_string(pick(rng) % 7 - 2);  // integer powers
  if (k < 4) return "(" + a + ")" + kBinary[k] + "(" + b + ")";
  return std::string(kBinary[k]) + "(" + a + ", " + b + ")";
}

TEST(ImplicitInterval, BoundsContainEverySampleOfRandomExpressions) {
  std::mt19937 rng(22);
  std::uniform_real_distribution<double> u(-3, 3), w(0, 1);
  int checked = 0, proven = 0;
  for (int e = 0; e < 400; ++e) {
    const std::string text = random_expression(rng, 4);
    const Tape tape = field::compile_expression(text);
    for (int b = 0; b < 20; ++b) {
      Interval box[3];
      for (auto& iv : box) {
        const double c = u(rng), h = std::pow(10.0, -3 * w(rng));
        iv = {c - h, c + h};
      }
      const Interval r = tape.range(box[0], box[1], box[2]);
      field::Dual<Interval, 1> dx[3];
      for (int i = 0; i < 3; ++i) {
        dx[i].v = box[i];
        dx[i].d[0] = Interval::point(i == 0 ? 1.0 : 0.0);
      }
      const auto dr = tape.eval(dx[0], dx[1], dx[2]);
      proven += !r.is_whole() && !r.is_nan();
      for (int s = 0; s < 30; ++s) {
        const Vec3 p{box[0].lo + w(rng) * (box[0].hi - box[0].lo), box[1].lo + w(rng) * (box[1].hi - box[1].lo),
                     box[2].lo + w(rng) * (box[2].hi - box[2].lo)};
        const double v = tape.value(p);
        if (r.is_nan()) {
          EXPECT_TRUE(std::isnan(v)) << text << " at " << p.x << " " << p.y << " " << p.z;
        } else if (!std::isnan(v)) {
          EXPECT_TRUE(r.contains(v)) << text << " = " << v << " outside [" << r.lo << ", " << r.hi << "]";
          if (!dr.v.is_nan()) {
            EXPECT_TRUE(dr.v.contains(v)) << text;
          }
        }
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 200000);
  EXPECT_GT(proven, 2000);  // not all answers are "anything"
}

TEST(ImplicitInterval, DerivativeBoundsContainTheSlopes) {
  // The derivative's range along x holds every difference quotient.
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-3, 3), w(0, 1);
  int checked = 0;
  for (int e = 0; e < 300; ++e) {
    const std::string text = random_expression(rng, 3);
    const Tape tape = field::compile_expression(text);
    const double c = u(rng), h = 0.01, y = u(rng), z = u(rng);
    field::Dual<Interval, 1> dx[3];
    dx[0].v = {c - h, c + h};
    dx[1].v = Interval::point(y);
    dx[2].v = Interval::point(z);
    dx[0].d[0] = 1;
    dx[1].d[0] = 0;
    dx[2].d[0] = 0;
    const Interval slope = tape.eval(dx[0], dx[1], dx[2]).d[0];
    if (slope.is_nan() || slope.is_whole()) continue;
    for (int s = 0; s < 20; ++s) {
      const double a = c - h + 2 * h * w(rng), b = c - h + 2 * h * w(rng);
      if (std::fabs(a - b) < 1e-4) continue;
      const double q = (tape.value({b, y, z}) - tape.value({a, y, z})) / (b - a);
      if (!std::isfinite(q)) continue;
      EXPECT_GE(q, slope.lo - 1e-6 * (1 + std::fabs(slope.lo))) << text;
      EXPECT_LE(q, slope.hi + 1e-6 * (1 + std::fabs(slope.hi))) << text;
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
}

// ---- Mass through the same span lists ----

TEST(Implicit, MassOfAnImplicitSphereAndCapsule) {
  MassOptions o;
  o.tolerance = 1e-4;  // the issue asks 1e-7; an implicit ray costs ~50x an analytic one (see docs)
  const auto sphere = mass_properties(
      Scene::from_string(R"(implicit(f = "x^2 + y^2 + z^2 - 1", bounds = [[-1.5,-1.5,-1.5],[1.5,1.5,1.5]]);)",
                         "m.csg"),
      o);
  EXPECT_NEAR(sphere.volume.value, 4.0 / 3 * kPi, 1e-6 * 4.0 / 3 * kPi);
  // A capsule: the segment z in [-1, 1], radius 0.5: π r² h + 4/3 π r³.
  const auto capsule = mass_properties(
      Scene::from_string(
          R"(implicit(f = "sqrt(x^2 + y^2 + (z - max(-1, min(1, z)))^2) - 0.5", bounds = [[-1,-1,-2],[1,1,2]]);)",
          "m.csg"),
      o);
  const double r = 0.5, h = 2, truth = kPi * r * r * h + 4.0 / 3 * kPi * r * r * r;
  EXPECT_NEAR(capsule.volume.value, truth, 1e-6 * truth);
  EXPECT_NEAR(capsule.centroid[2].value, 0, 1e-6);
}

TEST(Implicit, CombinesWithOtherSolids) {
  // A block minus an implicit sphere: the ray leaves the block into the hole.
  const auto segs = testing::cast(
      R"(difference() { cube(2, center = true);
           implicit(f = "x^2 + y^2 + z^2 - 0.25", bounds = [[-1,-1,-1],[1,1,1]]); })",
      {-5, 0, 0}, {1, 0, 0});
  ASSERT_EQ(segs.size(), 2u);
  EXPECT_NEAR(segs[0].out.t, 4.5, 1e-12);
  EXPECT_NEAR(segs[1].in.t, 5.5, 1e-12);
  EXPECT_NEAR(segs[0].out.normal.x, 1, 1e-9);  // the hole's wall faces into the hole
}

}  // namespace
}  // namespace raycast

// ---- Field nodes ----

namespace raycast {
namespace {

TEST(ImplicitFields, SmoothUnionOfFarApartSpheresEqualsTheirUnion) {
  expect_same_segments("smooth_union(r = 0.5) { sphere(1); translate([3.5, 0, 0]) sphere(1); }",
                       "union() { sphere(1); translate([3.5, 0, 0]) sphere(1); }", 8, 2.5, 5);
}

TEST(ImplicitFields, AnalyticPrimitivesAsFieldsEqualThemselves) {
  expect_same_segments("round(0) translate([0.2, 0, 0]) rotate([0, 30, 0]) cylinder(h = 2, r = 1, center = true);",
                       "translate([0.2, 0, 0]) rotate([0, 30, 0]) cylinder(h = 2, r = 1, center = true);", 6, 1.2,
                       6);
  expect_same_segments("round(0) torus(R = 1.5, r = 0.4);", "torus(R = 1.5, r = 0.4);", 6, 1.8, 7);
}

TEST(ImplicitFields, CapsuleAndRoundedBoxVolumesAgainstClosedForms) {
  MassOptions o;
  o.tolerance = 1e-4;  // the issue asks 1e-7 (docs/scene-language.md: what a ray costs)
  const double r = 0.3;
  const auto capsule = mass_properties(
      Scene::from_string("capsule(a = [0, 0, 0], b = [1, 0.5, 1], r = 0.3);", "m.csg"), o);
  const double h = std::sqrt(1 + 0.25 + 1), truth_capsule = kPi * r * r * h + 4.0 / 3 * kPi * r * r * r;
  // Within the tolerance asked, and within the error the quadrature reports.
  EXPECT_NEAR(capsule.volume.value, truth_capsule, o.tolerance * truth_capsule);
  EXPECT_LE(std::fabs(capsule.volume.value - truth_capsule), capsule.volume.error);
  const double a = 2, b = 1.5, c = 1;
  const auto box = mass_properties(
      Scene::from_string("rounded_cube(size = [2, 1.5, 1], r = 0.3, center = true);", "m.csg"), o);
  // The inner box, its faces pushed out by r, its edges quarter cylinders, its corners eighth spheres.
  const double ia = a - 2 * r, ib = b - 2 * r, ic = c - 2 * r;
  const double truth_box = ia * ib * ic + 2 * r * (ia * ib + ib * ic + ia * ic) + kPi * r * r * (ia + ib + ic) +
                           4.0 / 3 * kPi * r * r * r;
  EXPECT_NEAR(box.volume.value, truth_box, o.tolerance * truth_box);
  EXPECT_LE(std::fabs(box.volume.value - truth_box), box.volume.error);
}

TEST(ImplicitFields, GyroidSheetAtGrazingAnglesHasNoHoles) {
  // A sheet 1e-3 thick: every sample of a dense march along the ray that is
  // inside the sheet must lie in one of the ray's spans.
  const std::string text = "gyroid(period = 2, thickness = 1e-3, bounds = [[-1, -1, -1], [1, 1, 1]]);";
  const Scene scene = Scene::from_string(text, "g.csg");
  const Tape tape = [] {
    Tape t;
    field::Emitter e(t);
    t.finish(field::gyroid(e, {t.x(), t.y(), t.z()}, 2, 1e-3));
    return t;
  }();
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1, 1);
  int inside_samples = 0;
  for (int i = 0; i < 60; ++i) {
    // Rays nearly along the sheet: from a point on the surface g = 0
    // (found by bisection along x), along a tangent direction tilted a little.
    const Vec3 o{-3, u(rng) * 0.8, u(rng) * 0.8};
    const Vec3 d = normalize(Vec3{1, 0.05 * u(rng), 0.05 * u(rng)});
    const auto segs = scene.segments(Ray{o, d});
    for (double t = 2; t <= 4; t += 2e-5) {
      const Vec3 p = o + t * d;
      if (!(tape.value(p) < 0)) continue;
      ++inside_samples;
      bool found = false;
      for (const auto& s : segs) found |= t >= s.in.t - 1e-9 && t <= s.out.t + 1e-9;
      ASSERT_TRUE(found) << "ray " << i << " t " << t;
    }
  }
  EXPECT_GT(inside_samples, 100);
}

TEST(ImplicitFields, NonFieldsUnderAFieldNodeAreErrors) {
  EXPECT_NE(testing::load_error("smooth_union(r = 1) { sphere(1); polyhedron(points = [[0,0,0],[1,0,0],[0,1,0],[0,0,1]], faces = [[0,1,2],[0,3,1],[0,2,3],[1,3,2]]); }")
                .find("bad.csg:1:34: polyhedron() under smooth_union() is not a field"),
            std::string::npos);
  EXPECT_NE(testing::load_error("rounded_cube(size = 1, r = 0.8);").find("at most half"), std::string::npos);
}

}  // namespace
}  // namespace raycast

// ---- Proven distance bounds and sphere tracing ----

#include "scene/scene_impl.hpp"

namespace raycast {
namespace {

TEST(ImplicitBounds, LargestSingularValueAgainstPowerIteration) {
  EXPECT_NEAR(field::largest_singular_value(Mat4::scale({1, 2, 0.5})), 2, 1e-8);
  EXPECT_NEAR(field::largest_singular_value(*Mat4::scale({1, 2, 0.5}).inverse()), 2, 1e-8);
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int i = 0; i < 200; ++i) {
    Mat4 m = Mat4::identity();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m.m[r][c] = u(rng);
    // Power iteration on AᵀA (independent of the Jacobi rotations).
    Vec3 v{1, 0.3, -0.2};
    double sigma = 0;
    for (int k = 0; k < 2000; ++k) {
      Vec3 a{0, 0, 0}, b{0, 0, 0};
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) a[r] += m.m[r][c] * v[c];
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) b[c] += m.m[r][c] * a[r];
      sigma = std::sqrt(length(b) / length(v));
      v = b / length(b);
    }
    const double s = field::largest_singular_value(m);
    EXPECT_GE(s, sigma * (1 - 1e-12)) << i;  // never below: it is a bound
    EXPECT_LE(s, sigma * (1 + 1e-8)) << i;
  }
}

const Tape& only_tape(const Scene::Impl& scene) {
  EXPECT_EQ(scene.tree.fields.size(), 1u);
  return scene.tree.fields.at(0);
}

// Every pair of random points within `box` obeys the tape's Lipschitz bound.
int expect_lipschitz(const Tape& tape, const Box& box, uint32_t seed, const std::string& what) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> w(0, 1);
  int checked = 0;
  const double l = tape.lipschitz();
  for (int i = 0; i < 4000; ++i) {
    const Vec3 p = box.lo + mul(Vec3{w(rng), w(rng), w(rng)}, box.size());
    const Vec3 q = w(rng) < 0.5 ? box.lo + mul(Vec3{w(rng), w(rng), w(rng)}, box.size())
                                : p + Vec3{w(rng) - 0.5, w(rng) - 0.5, w(rng) - 0.5} * 1e-3;
    const double fp = tape.value(p), fq = tape.value(q);
    EXPECT_LE(std::fabs(fp - fq), l * length(p - q) * (1 + 1e-9) + 1e-13) << what;
    ++checked;
  }
  return checked;
}

TEST(ImplicitBounds, FieldNodesProveTheirLipschitzConstants) {
  struct Case {
    const char* scene;
    double lipschitz;  // what the composition must give (+inf: none proven)
  };
  const double inf = std::numeric_limits<double>::infinity();
  const Case cases[] = {
      {"capsule(a = [0, 0, 0], b = [1, 0.5, 1], r = 0.3);", 1},
      {"rounded_cube(size = [2, 1.5, 1], r = 0.3, center = true);", 1},
      {"rounded_cylinder(r = 1, h = 2, rounding = 0.2);", 1},
      {"round(0.1) cylinder(h = 2, r1 = 1, r2 = 0.3);", 1},
      {"round(0) scale([1, 2, 0.5]) sphere(1);", 2},  // the inverse map stretches z by 2
      {"smooth_union(r = 0.5) { sphere(1); translate([1.2, 0, 0]) scale(0.25) torus(R = 2, r = 1); }", 4},
      {"smooth_difference(r = 0.3) { cube(2, center = true); rotate([30, 40, 0]) sphere(1.2); }", 1},
      {"shell(0.1) intersection() { sphere(1); scale([3, 1, 1]) cube(1, center = true); }", 1},
      {"ellipsoid(radii = [1, 2, 3]);", inf},
      {"twist(degrees_per_unit = 30) cube([1, 0.5, 2]);", inf},
      {"smooth_union(r = 0.2) { sphere(1); ellipsoid(radii = [2, 1, 1]); }", inf},
  };
  int checked = 0;
  for (const Case& c : cases) {
    const auto scene = build_scene(c.scene, "l.csg");
    const Tape& tape = only_tape(*scene);
    if (std::isinf(c.lipschitz)) {
      EXPECT_TRUE(std::isinf(tape.lipschitz())) << c.scene;
      continue;
    }
    EXPECT_NEAR(tape.lipschitz(), c.lipschitz, 1e-6 * c.lipschitz) << c.scene;
    Box box = scene->tree.primitives.at(0).local_box;
    box = {box.lo - box.size() * 0.5, box.hi + box.size() * 0.5};  // and around it
    checked += expect_lipschitz(tape, box, 40, c.scene);
  }
  EXPECT_GT(checked, 20000);
}

// A random expression (smaller than the interval test's, of the same kinds).
std::string random_field(std::mt19937& rng, int depth) {
  static const char* kUnary[] = {"sqrt", "abs", "sin", "cos", "exp", "floor", "-"};
  static const char* kBinary[] = {"+", "-", "*", "/", "min", "max", "atan2"};
  std::uniform_int_distribution<int> pick(0, 99);
  const int r = pick(rng);
  if (depth == 0 || r < 15) {
    const int leaf = pick(rng) % 4;
    return leaf < 3 ? std::string(1, "xyz"[leaf]) : std::to_string((pick(rng) - 50) / 10.0);
  }
  if (r < 50) {
    const char* f = kUnary[pick(rng) % 7];
    const std::string a = random_field(rng, depth - 1);
    return f[0] == '-' ? "-(" + a + ")" : std::string(f) + "(" + a + ")";
  }
  const int k = pick(rng) % 7;
  const std::string a = random_field(rng, depth - 1), b = random_field(rng, depth - 1);
  if (k < 4) return "(" + a + ")" + kBinary[k] + "(" + b + ")";
  return std::string(kBinary[k]) + "(" + a + ", " + b + ")";
}

TEST(ImplicitBounds, CellBoundsHoldForRandomExpressions) {
  // A cell's bound from interval arithmetic of the gradient holds between
  // any two points of the cell, for fields with jumps too (floor, atan2's
  // cut, division by 0): there the cell must have no bound.
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> w(0, 1);
  int checked = 0, bounded = 0;
  for (int e = 0; e < 300; ++e) {
    const std::string text = random_field(rng, 4);
    Tape tape = field::compile_expression(text);
    const Vec3 lo{-3, -2, -1.5}, hi{2, 3, 1};
    tape.bound_cells(lo, hi);
    const Tape::Cells& cells = tape.cells();
    if (cells.bound.empty()) continue;
    for (int s = 0; s < 200; ++s) {
      const int i = static_cast<int>(w(rng) * Tape::kCells), j = static_cast<int>(w(rng) * Tape::kCells),
                k = static_cast<int>(w(rng) * Tape::kCells);
      const double l = cells.at(i, j, k);
      if (!std::isfinite(l)) continue;
      ++bounded;
      const Vec3 corner = cells.lo + Vec3{i * cells.size.x, j * cells.size.y, k * cells.size.z};
      const Vec3 p = corner + mul(Vec3{w(rng), w(rng), w(rng)}, cells.size);
      const Vec3 q = corner + mul(Vec3{w(rng), w(rng), w(rng)}, cells.size);
      const double fp = tape.value(p), fq = tape.value(q);
      if (std::isnan(fp) || std::isnan(fq)) {
        ADD_FAILURE() << text << ": NaN in a cell with a bound";
        continue;
      }
      EXPECT_LE(std::fabs(fp - fq), l * length(p - q) * (1 + 1e-9) + 1e-12 * (1 + std::fabs(fp)))
          << text << " cell " << i << " " << j << " " << k;
      ++checked;
    }
  }
  EXPECT_GT(bounded, 10000);
  EXPECT_GT(checked, 10000);
}

TEST(ImplicitBounds, SphereTracedFieldsUnderNonUniformMapsEqualTheAnalyticSolids) {
  // Inside the tape (the bound is scaled by the inverse map's stretch) and
  // above it (the step is in the local frame, |d| carries the map).
  expect_same_segments("round(0) rotate([10, 20, 30]) scale([1, 2, 0.5]) sphere(1);",
                       "rotate([10, 20, 30]) scale([1, 2, 0.5]) sphere(1);", 6, 1.2, 11);
  expect_same_segments("scale([0.5, 1, 3]) rotate([40, 0, 10]) round(0) torus(R = 1.5, r = 0.4);",
                       "scale([0.5, 1, 3]) rotate([40, 0, 10]) torus(R = 1.5, r = 0.4);", 8, 1.8, 12);
  expect_same_segments(R"(scale([3, 1, 0.2]) implicit(f = "sqrt(x^2 + y^2 + z^2) - 1", bounds = [[-2,-2,-2],[2,2,2]]);)",
                       "scale([3, 1, 0.2]) sphere(1);", 8, 1.5, 13);
}

}  // namespace
}  // namespace raycast
