// Mass properties against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <raycast/mass.hpp>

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

INSTANTIATE_TEST_SUITE_P(DefaultAndTight, MassClosedForms, ::testing::Values(Case{0, 1e-4}, Case{1e-6, 1e-6}),
                         [](const ::testing::TestParamInfo<Case>& p) {
                           return p.param.tolerance == 0 ? "Default" : "Tolerance1e6";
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
