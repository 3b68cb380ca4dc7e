// Mass properties against closed forms.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <raycast/mass.hpp>
#include <string>

namespace raycast {
namespace {

constexpr double kPi = std::numbers::pi;

MassProperties weigh(const std::string& text, double tolerance = 0) {
  MassOptions o;
  if (tolerance > 0) o.tolerance = tolerance;
  return mass_properties(Scene::from_string(text, "mass.csg"), o);
}

// Relative comparison, and the reported error must cover the true one.
void expect_estimate(const Estimate& e, double truth, double rel, const char* what) {
  EXPECT_NEAR(e.value, truth, rel * std::fabs(truth)) << what;
  EXPECT_LE(std::fabs(e.value - truth), std::max(e.error, 1e-14 * std::fabs(truth)) * 1.0001)
      << what << " error estimate";
}

void expect_matrix(const Matrix3& m, const Matrix3& truth, double abs_tol, const char* what) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(m[i][j], truth[i][j], abs_tol) << what << " [" << i << "][" << j << "]";
}

Matrix3 diag(double a, double b, double c) { return {{{a, 0, 0}, {0, b, 0}, {0, 0, c}}}; }

struct Case {
  double tolerance;  // 0: default settings
  double rel;        // required accuracy
};

class MassClosedForms : public ::testing::TestWithParam<Case> {};

TEST_P(MassClosedForms, Block) {
  const auto [tol, rel] = GetParam();
  const double a = 2, b = 3, c = 5;
  const MassProperties m = weigh("translate([1, 2, 3]) cube([2, 3, 5]);", tol);
  const double v = a * b * c;
  expect_estimate(m.volume, v, rel, "volume");
  expect_estimate(m.centroid[0], 2, rel, "cx");
  expect_estimate(m.centroid[1], 3.5, rel, "cy");
  expect_estimate(m.centroid[2], 5.5, rel, "cz");
  expect_matrix(m.inertia_centroid,
                diag(v * (b * b + c * c) / 12, v * (a * a + c * c) / 12, v * (a * a + b * b) / 12),
                rel * v * 25, "I about the centroid");
}

TEST_P(MassClosedForms, Sphere) {
  const auto [tol, rel] = GetParam();
  const double r = 1.5, v = 4.0 / 3 * kPi * r * r * r;
  const MassProperties m = weigh("translate([0.5, 0, 0]) sphere(1.5);", tol);
  expect_estimate(m.volume, v, rel, "volume");
  expect_estimate(m.centroid[0], 0.5, rel, "cx");
  const double i = 0.4 * v * r * r;
  expect_matrix(m.inertia_centroid, diag(i, i, i), rel * 10 * i, "I");
  // About the origin: the parallel-axis theorem moves Iyy and Izz by m·0.5².
  expect_matrix(m.inertia_origin, diag(i, i + v * 0.25, i + v * 0.25), rel * 10 * i, "I origin");
}

TEST_P(MassClosedForms, Cylinder) {
  const auto [tol, rel] = GetParam();
  const double r = 1, h = 4, v = kPi * r * r * h;
  const MassProperties m = weigh("cylinder(r = 1, h = 4);", tol);
  expect_estimate(m.volume, v, rel, "volume");
  expect_estimate(m.centroid[2], 2, rel, "cz");
  const double ixx = v * (3 * r * r + h * h) / 12, izz = v * r * r / 2;
  expect_matrix(m.inertia_centroid, diag(ixx, ixx, izz), rel * 10 * ixx, "I");
}

TEST_P(MassClosedForms, Cone) {
  const auto [tol, rel] = GetParam();
  const double r = 1.2, h = 3, v = kPi * r * r * h / 3;
  const MassProperties m = weigh("cylinder(r1 = 1.2, r2 = 0, h = 3);", tol);
  expect_estimate(m.volume, v, rel, "volume");
  expect_estimate(m.centroid[2], h / 4, rel, "cz");  // a quarter of the height above the base
  const double ixx = v * (3 * r * r / 20 + 3 * h * h / 80), izz = 0.3 * v * r * r;
  expect_matrix(m.inertia_centroid, diag(ixx, ixx, izz), rel * 10 * ixx, "I");
}

TEST_P(MassClosedForms, Torus) {
  const auto [tol, rel] = GetParam();
  const double R = 3, r = 1, v = 2 * kPi * kPi * R * r * r;  // Pappus
  const MassProperties m = weigh("torus(R = 3, r = 1);", tol);
  expect_estimate(m.volume, v, rel, "volume");
  const double ixx = v * (R * R / 2 + 5.0 / 8 * r * r), izz = v * (R * R + 0.75 * r * r);
  expect_matrix(m.inertia_centroid, diag(ixx, ixx, izz), rel * 10 * izz, "I");
}

TEST_P(MassClosedForms, TranslatedAndRotatedBlock) {
  const auto [tol, rel] = GetParam();
  // A 1 x 2 x 4 block turned 90° about z (so 2 x 1 x 4) and moved to (5, 0, 0):
  // about the origin Izz gains m·5² and Iyy too (parallel axes).
  const MassProperties m =
      weigh("translate([5, 0, 0]) rotate([0, 0, 90]) cube([1, 2, 4], center = true);", tol);
  const double v = 8, ixx = v * (1 + 16) / 12, iyy = v * (4 + 16) / 12, izz = v * (4 + 1) / 12;
  expect_estimate(m.volume, v, rel, "volume");
  expect_matrix(m.inertia_centroid, diag(ixx, iyy, izz), rel * 100, "I centroid");
  expect_matrix(m.inertia_origin, diag(ixx, iyy + 25 * v, izz + 25 * v), rel * 1000, "I origin");
}

TEST_P(MassClosedForms, SphereMinusCube) {
  const auto [tol, rel] = GetParam();
  const double r = 2, s = 1.5;
  const MassProperties m = weigh("difference() { sphere(2); cube(1.5, center = true); }", tol);
  const double vs = 4.0 / 3 * kPi * r * r * r, vc = s * s * s;
  expect_estimate(m.volume, vs - vc, rel, "volume");
  const double i = 0.4 * vs * r * r - vc * s * s / 6;
  expect_matrix(m.inertia_centroid, diag(i, i, i), rel * 10 * i, "I");
}

TEST_P(MassClosedForms, TwoMaterialsWithDensities) {
  const auto [tol, rel] = GetParam();
  const MassProperties m = weigh(
      "material(name = \"steel\", density = 7.85) cube([2, 2, 2]);"
      "material(name = \"aluminium\", density = 2.7) translate([4, 0, 0]) cube([2, 2, 1]);",
      tol);
  expect_estimate(m.volume, 12, rel, "volume");
  expect_estimate(m.mass, 8 * 7.85 + 4 * 2.7, rel, "mass");
  // Centre of mass: (7.85·8·1 + 2.7·4·5) / mass along x.
  expect_estimate(m.centroid[0], (7.85 * 8 * 1 + 2.7 * 4 * 5) / (8 * 7.85 + 4 * 2.7), rel, "cx");
  ASSERT_EQ(m.regions.size(), 2u);
  EXPECT_NEAR(m.regions[0].mass.value, 8 * 7.85, rel * 100);
  EXPECT_NEAR(m.regions[1].volume.value, 4, rel * 10);
  EXPECT_TRUE(m.overlaps.empty());
}

INSTANTIATE_TEST_SUITE_P(DefaultAndTight, MassClosedForms,
                         ::testing::Values(Case{0, 1e-4}, Case{1e-6, 1e-6}, Case{1e-10, 1e-10}),
                         [](const ::testing::TestParamInfo<Case>& p) {
                           return p.param.tolerance == 0      ? std::string("Default")
                                  : p.param.tolerance == 1e-6 ? std::string("Tolerance1e6")
                                                              : std::string("Tolerance1e10");
                         });

TEST(Mass, OverlapsAreReportedWithTheirPair) {
  const MassProperties m = weigh("cube(2); translate([1, 0, 0]) cube(2);");
  expect_estimate(m.volume, 12, 1e-5, "volume of the union");
  ASSERT_EQ(m.overlaps.size(), 1u);
  EXPECT_NEAR(m.overlaps[0].volume, 4, 1e-4);
  EXPECT_EQ(m.overlaps[0].a, "cube@1");
}

TEST(Mass, UnboundedAndOpenSolidsAreErrors) {
  EXPECT_THROW(weigh("halfspace(normal = [0, 0, 1]);"), Error);
  EXPECT_THROW(
      weigh("polyhedron(points = [[0,0,0],[1,0,0],[0,1,0],[0,0,1]], faces = [[0,1,2],[0,3,1],[0,2,3]]);"),
      Error);
  EXPECT_THROW(weigh(""), Error);
  // A half-space cut by a block is bounded and fine.
  expect_estimate(weigh("intersection() { halfspace(normal = [0, 0, 1], offset = 0.5); cube(1); }").volume,
                  0.5, 1e-5, "half a cube");
}

TEST(Mass, UjointMatchesItsClosedForm) {
  // docs/benchmarks.md derives it: two yokes 2·(36 + 21.78π), the cross 4.096 + 3.2π.
  MassOptions o;
  o.tolerance = 1e-5;  // already 3e-8 true error (bench/mass_accuracy.sh); 1e-6 takes seconds
  const MassProperties m = mass_properties(Scene::load_file(RAYCAST_SOURCE_DIR "/examples/ujoint.csg"), o);
  expect_estimate(m.volume, 76.096 + 46.76 * kPi, 1e-6, "volume");
  ASSERT_EQ(m.regions.size(), 2u);
  EXPECT_EQ(m.regions[0].name, "steel");
  EXPECT_NEAR(m.regions[0].volume.value, 72 + 43.56 * kPi, 1e-4);
  EXPECT_NEAR(m.regions[1].mass.value, 8.8 * (4.096 + 3.2 * kPi), 1e-3);
}

TEST(Mass, ClosedPolyhedronMatchesItsVolume) {
  // A tetrahedron with edges 1 along the axes: volume 1/6, centroid (1/4, 1/4, 1/4).
  const MassProperties m = weigh(
      "polyhedron(points = [[0,0,0],[1,0,0],[0,1,0],[0,0,1]], faces = [[0,1,2],[0,3,1],[0,2,3],[1,3,2]]);");
  expect_estimate(m.volume, 1.0 / 6, 1e-5, "volume");
  expect_estimate(m.centroid[0], 0.25, 1e-5, "cx");
}

TEST(Mass, FixedResolutionAndThreadsGiveTheSameAnswer) {
  MassOptions o;
  o.resolution = 8;
  o.threads = 1;
  const Scene scene = Scene::from_string("torus(R = 3, r = 1);");
  const MassProperties a = mass_properties(scene, o);
  o.threads = 2;
  const MassProperties b = mass_properties(scene, o);
  EXPECT_EQ(a.volume.value, b.volume.value);
  EXPECT_EQ(a.rays, b.rays);
  EXPECT_NEAR(a.volume.value, 2 * kPi * kPi * 3, 1e-2 * a.volume.value);
  MassOptions adaptive;
  adaptive.threads = 1;
  const MassProperties c = mass_properties(scene, adaptive);
  adaptive.threads = 2;
  EXPECT_EQ(c.volume.value, mass_properties(scene, adaptive).volume.value);
}

}  // namespace
}  // namespace raycast

namespace raycast {
namespace {

// A rotated block's footprint narrows to a corner between two rows of
// samples: the corners are sample points, so nothing near them is lost
// (this lost 7e-5 of the volume at 45 degrees, reporting 1.6e-8).
TEST(Mass, RotatedBlocksLoseNothingAtTheirCorners) {
  for (const char* text : {"rotate([0, 0, 30]) cube([3, 4, 2]);", "rotate([0, 0, 45]) cube([3, 4, 2]);",
                           "rotate([10, 20, 45]) cube([3, 4, 2]);"}) {
    const MassProperties m = weigh(text);
    expect_estimate(m.volume, 24, 1e-7, text);
  }
}

}  // namespace
}  // namespace raycast

namespace raycast {
namespace {

// The generic entry point over a caller's rays: a ball of radius 2 at
// (1, 0, 0) given by its chords in closed form, as a volume or an implicit
// solid would give them.
TEST(MassSource, AnalyticBallThroughTheGenericEntryPoint) {
  MassSource src;
  src.lo = {-1, -2, -2};
  src.hi = {3, 2, 2};
  src.segments = [](double x, double y, bool, std::vector<MassSegment>& out) {
    const double q = 4 - (x - 1) * (x - 1) - y * y;
    if (q > 0) out.push_back({-std::sqrt(q), std::sqrt(q), 2.5, -1, 1, 2});
    return 1;
  };
  const MassProperties m = mass_properties(src);
  const double v = 4.0 / 3 * kPi * 8;
  expect_estimate(m.volume, v, 1e-6, "volume");
  expect_estimate(m.mass, 2.5 * v, 1e-6, "mass");
  expect_estimate(m.centroid[0], 1, 1e-6, "cx");
  EXPECT_GT(m.rays, 1000u);
}

}  // namespace
}  // namespace raycast

namespace raycast {
namespace {

// Adaptive results say whether they reached the tolerance asked.
void expect_converged(const MassProperties& m, double tolerance, const std::string& what) {
  EXPECT_TRUE(m.adaptive) << what;
  EXPECT_TRUE(m.converged) << what << ": reached " << m.tolerance_reached << ", " << m.reason;
  EXPECT_EQ(m.tolerance, tolerance) << what;
  EXPECT_LE(m.tolerance_reached, tolerance) << what;
  EXPECT_LE(m.volume.error, tolerance * m.volume.value) << what;
}

TEST(Mass, ClosedFormsAtTolerance1e10ReachIt) {
  for (const char* text :
       {"cube([2, 3, 5]);", "sphere(1.5);", "cylinder(r = 1, h = 4);", "cylinder(r1 = 1.2, r2 = 0, h = 3);",
        "torus(R = 3, r = 1);", "difference() { sphere(2); cube(1.5, center = true); }"})
    expect_converged(weigh(text, 1e-10), 1e-10, text);
}

// OpenSCAD's rotate([a, b, c]): about x by a, then y by b, then z by c.
Matrix3 rotation(double a, double b, double c) {
  const double ra = a * kPi / 180, rb = b * kPi / 180, rc = c * kPi / 180;
  const Matrix3 x{{{1, 0, 0}, {0, std::cos(ra), -std::sin(ra)}, {0, std::sin(ra), std::cos(ra)}}};
  const Matrix3 y{{{std::cos(rb), 0, std::sin(rb)}, {0, 1, 0}, {-std::sin(rb), 0, std::cos(rb)}}};
  const Matrix3 z{{{std::cos(rc), -std::sin(rc), 0}, {std::sin(rc), std::cos(rc), 0}, {0, 0, 1}}};
  auto mul = [](const Matrix3& p, const Matrix3& q) {
    Matrix3 r{};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) r[i][j] += p[i][k] * q[k][j];
    return r;
  };
  return mul(z, mul(y, x));
}

// Every primitive with a closed-form volume, with its centroid in its own
// frame, and how many random poses each gets at 1e-6 and at 1e-9 (the
// full 20 where the whole test stays within its time; see docs/mass.md).
struct Shape {
  const char* name;
  const char* text;
  double volume;
  std::array<double, 3> centroid;
  int poses_1e6, poses_1e9;
};

const Shape kShapes[] = {
    {"block", "cube([1.5, 2, 2.5], center = true)", 1.5 * 2 * 2.5, {0, 0, 0}, 20, 5},
    {"sphere", "sphere(1.2)", 4.0 / 3 * kPi * 1.2 * 1.2 * 1.2, {0, 0, 0}, 20, 20},
    {"ellipsoid", "scale([1, 1.6, 0.7]) sphere(1)", 4.0 / 3 * kPi * 1.6 * 0.7, {0, 0, 0}, 20, 20},
    {"cylinder", "cylinder(r = 0.8, h = 2.5, center = true)", kPi * 0.64 * 2.5, {0, 0, 0}, 20, 5},
    // A cone's centroid is a quarter of its height above the base. Its
    // apex costs millions of rays in a general pose: few poses.
    {"cone", "cylinder(r1 = 1, r2 = 0, h = 2)", kPi * 2 / 3, {0, 0, 0.5}, 2, 0},
    {"torus", "torus(R = 2, r = 0.6)", 2 * kPi* kPi * 2 * 0.36, {0, 0, 0}, 10, 5},
};

// Random rotations about all three axes and random translations: the true
// error of the volume and of the centroid is within the estimate, every time.
void random_poses(double tolerance, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(0, 360), offset(-4, 4);
  for (const Shape& shape : kShapes) {
    int poses = tolerance > 1e-8 ? shape.poses_1e6 : shape.poses_1e9;
#ifdef __SANITIZE_ADDRESS__
    poses = std::min(poses, 2);  // ASan is ~4x slower: a sample of the poses there
#endif
    for (int i = 0; i < poses; ++i) {
      const double a = angle(rng), b = angle(rng), c = angle(rng);
      const std::array<double, 3> t{offset(rng), offset(rng), offset(rng)};
      const std::string text = "translate([" + std::to_string(t[0]) + ", " + std::to_string(t[1]) + ", " +
                               std::to_string(t[2]) + "]) rotate([" + std::to_string(a) + ", " +
                               std::to_string(b) + ", " + std::to_string(c) + "]) " + shape.text + ";";
      // std::to_string rounds to 6 decimals: the pose is what the text says.
      const Matrix3 r =
          rotation(std::stod(std::to_string(a)), std::stod(std::to_string(b)), std::stod(std::to_string(c)));
      const MassProperties m = weigh(text, tolerance);
      expect_converged(m, tolerance, text);
      EXPECT_LE(std::fabs(m.volume.value - shape.volume), m.volume.error) << text;
      for (int k = 0; k < 3; ++k) {
        double cx = std::stod(std::to_string(t[k]));
        for (int j = 0; j < 3; ++j) cx += r[k][j] * shape.centroid[j];
        EXPECT_LE(std::fabs(m.centroid[k].value - cx), m.centroid[k].error) << text << " centroid " << k;
      }
    }
  }
}

TEST(MassPoses, EstimatesCoverTheErrorAt1e6) { random_poses(1e-6, 27); }
TEST(MassPoses, EstimatesCoverTheErrorAt1e9) { random_poses(1e-9, 2027); }

// Far from the origin the coordinates' rounding is larger than 1e-12 of
// the volume: the figures come with that error, and say so.
TEST(Mass, AnUnreachableToleranceSaysSo) {
  const MassProperties m = weigh("translate([1e6, -2e6, 1e6]) sphere(1);", 1e-12);
  EXPECT_TRUE(m.adaptive);
  EXPECT_FALSE(m.converged);
  EXPECT_EQ(m.reason, "precision_floor");
  EXPECT_GT(m.tolerance_reached, 1e-12);
  EXPECT_EQ(m.tolerance, 1e-12);
  const double v = 4.0 / 3 * kPi;
  EXPECT_LE(std::fabs(m.volume.value - v), m.volume.error);
  EXPECT_LE(m.volume.error, 1e-7 * v);  // the best that can be done, not a give-up
}

// A budget returns the best estimate so far, with its (honest) error.
TEST(Mass, BudgetsStopEarlyWithAnHonestError) {
  MassOptions o;
  o.tolerance = 1e-10;
  o.max_rays = 20000;
  const MassProperties m =
      mass_properties(Scene::from_string("rotate([20, 30, 40]) torus(R = 2.5, r = 0.8);"), o);
  EXPECT_FALSE(m.converged);
  EXPECT_EQ(m.reason, "ray_budget");
  const double v = 2 * kPi * kPi * 2.5 * 0.64;
  EXPECT_LE(std::fabs(m.volume.value - v), m.volume.error);
  EXPECT_GT(m.tolerance_reached, 1e-10);
  o.max_rays = 0;
  o.max_seconds = 1e-9;
  EXPECT_EQ(mass_properties(Scene::from_string("torus(R = 3, r = 1);"), o).reason, "time_budget");
}

TEST(Mass, FixedResolutionHasNoConvergence) {
  MassOptions o;
  o.resolution = 4;
  const MassProperties m = mass_properties(Scene::from_string("sphere(1);"), o);
  EXPECT_FALSE(m.adaptive);
}

// Neumaier summation: a million equal terms added one by one lose nothing.
TEST(Mass, CompensatedSumsKeepEveryDigit) {
  // Through the generic entry point: a thin slab whose integrand is a
  // constant 0.1 (not exact in binary) over many samples.
  MassSource src;
  src.lo = {0, 0, 0};
  src.hi = {1, 1, 0.1};
  src.segments = [](double, double, bool, std::vector<MassSegment>& out) {
    out.push_back({0, 0.1, 1, -1, 1, 2});
    return 1;
  };
  MassOptions o;
  o.resolution = 300;  // 300² cells of 15² rays: 20 M terms
  const MassProperties m = mass_properties(src, o);
  EXPECT_NEAR(m.volume.value, 0.1, 1e-15);
}

}  // namespace
}  // namespace raycast
