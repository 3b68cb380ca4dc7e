// Mass properties with planar faces in closed form (analysis/planar_faces.hpp)
// against closed forms and against the rays alone.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <raycast/mass.hpp>
#include <string>

#include "analysis/planar_faces.hpp"

namespace raycast {
namespace {

constexpr double kPi = std::numbers::pi;

MassProperties weigh(const std::string& text, double tolerance, bool exact_faces, bool openscad = true) {
  LoadOptions load;
  load.facets = openscad ? Facets::kOpenscad : Facets::kAuto;
  MassOptions o;
  o.tolerance = tolerance;
  o.exact_planar_faces = exact_faces;
  return mass_properties(Scene::from_string(text, "planar.csg", load), o);
}

// A regular n-gon of circumradius r.
double polygon_area(int n, double r) { return n / 2.0 * r * r * std::sin(2 * kPi / n); }

TEST(MassPlanar, FacetedPrismsMatchTheirPolygonsAt1e8) {
  // A 120-gon prism with a 60-gon hole through it: the hole's walls cut
  // the outer caps (their fans are left to the rays), the rest is exact.
  const MassProperties m = weigh(
      "difference() { cylinder(r = 10, h = 5, $fn = 120); translate([0, 0, -1]) cylinder(r = 3, h = 7, $fn = 60); }",
      1e-8, true);
  const double v = (polygon_area(120, 10) - polygon_area(60, 3)) * 5;
  EXPECT_TRUE(m.converged) << m.tolerance_reached;
  EXPECT_LE(std::fabs(m.volume.value - v), 1e-8 * v);
  EXPECT_LE(std::fabs(m.volume.value - v), m.volume.error);
  EXPECT_NEAR(m.centroid[2].value, 2.5, 1e-8);
}

TEST(MassPlanar, DisjointRotatedBlocksAreExact) {
  // Six rotated blocks apart from each other: every face exact, so the
  // rays find nothing to integrate, and the volume is the sum to rounding.
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> angle(0, 360), size(0.5, 1.5);
  // One top-level union: one region (per-region figures leave the faces to the rays).
  std::string text = "union() {\n";
  double v = 0;
  for (int i = 0; i < 6; ++i) {
    const double a = size(rng), b = size(rng), c = size(rng);
    v += a * b * c;
    text += "translate([" + std::to_string(4 * (i % 4)) + ", " + std::to_string(4 * (i / 4)) + ", 0]) rotate([" +
            std::to_string(angle(rng)) + ", " + std::to_string(angle(rng)) + ", " + std::to_string(angle(rng)) +
            "]) cube([" + std::to_string(a) + ", " + std::to_string(b) + ", " + std::to_string(c) +
            "], center = true);\n";
  }
  text += "}";
  const MassProperties m = weigh(text, 1e-10, true);
  // std::to_string's six decimals are the sizes the scene has.
  EXPECT_TRUE(m.converged);
  EXPECT_LE(std::fabs(m.volume.value - v), 1e-6 * v);  // the sizes as printed, not as drawn
  const MassProperties rays = weigh(text, 1e-4, false);
  EXPECT_LE(std::fabs(m.volume.value - rays.volume.value), m.volume.error + rays.volume.error);
  // At the same tolerance the rays alone cost far more.
  EXPECT_LT(weigh(text, 1e-4, true).rays * 4, rays.rays);
}

// The closed-form faces and the rays alone agree, within their errors,
// on models where faces touch, cut each other, lie on each other or
// meet curved surfaces.
TEST(MassPlanar, AgreesWithTheRaysWhereFacesMeet) {
  const char* models[] = {
      // Cubes side by side and stacked (coincident faces).
      "union() { cube(1); translate([1, 0, 0]) cube(1); translate([2, 0, 0]) cube(1); translate([0, 0, 1]) "
      "cube([2, 1, 1]); }",
      // Overlapping cubes, a cube minus a turned one.
      "union() { cube(2); translate([1, 1, 1]) rotate([10, 20, 30]) cube(2); }",
      "difference() { cube(3, center = true); rotate([30, 40, 50]) cube(2, center = true); }",
      // A faceted part meeting a true sphere.
      "union() { rotate([20, 0, 10]) cube([1, 2, 3]); translate([0.5, 0, 1]) sphere(1); }",
      "intersection() { cylinder(r = 1.5, h = 2, $fn = 16); translate([0.5, 0, 1]) rotate([40, 0, 0]) cube(2, "
      "center = true); }",
      // A mesh on a block (a face on a face), and two interpenetrating
      // tetrahedra as one polyhedron (its triangles cut each other).
      "union() { cube([2, 2, 1]); polyhedron(points = [[0,0,1],[2,0,1],[0,2,1],[0.5,0.5,2]], faces = "
      "[[0,1,2],[0,3,1],[0,2,3],[1,3,2]]); }",
      "polyhedron(points = [[0,0,0],[2,0,0],[0,2,0],[0,0,2],[1,1,-0.5],[-0.5,1,1],[1,-0.5,1],[1.2,1.2,1.2]],"
      " faces = [[0,1,2],[0,3,1],[0,2,3],[1,3,2],[4,5,6],[4,7,5],[4,6,7],[5,7,6]]);",
  };
  for (const char* model : models) {
    // One region (the top-level union's children are regions, and
    // overlapping regions leave every face to the rays).
    const std::string text = std::string("union() { ") + model + " }";
    const MassProperties a = weigh(text, 1e-7, true, false);
    const MassProperties b = weigh(text, 1e-5, false, false);
    EXPECT_TRUE(a.converged) << text;
    EXPECT_LT(a.volume.error, b.volume.error) << text;
    EXPECT_LE(std::fabs(a.volume.value - b.volume.value), a.volume.error + b.volume.error) << text;
    for (int k = 0; k < 3; ++k)
      EXPECT_LE(std::fabs(a.centroid[k].value - b.centroid[k].value), a.centroid[k].error + b.centroid[k].error)
          << text << " centroid " << k;
    EXPECT_NEAR(a.inertia_centroid[0][0], b.inertia_centroid[0][0], 1e-4 * std::fabs(b.inertia_centroid[0][0]))
        << text;
    EXPECT_NEAR(a.inertia_centroid[0][1], b.inertia_centroid[0][1], 1e-4 * std::fabs(b.inertia_centroid[0][0]))
        << text;
  }
}

// Random poses of a union of overlapping faceted parts: the two ways agree.
TEST(MassPlanar, RandomUnionsAgreeWithTheRays) {
  std::mt19937 rng(2023);
  std::uniform_real_distribution<double> angle(0, 360), offset(-1, 1);
  int poses = 3;
#ifdef __SANITIZE_ADDRESS__
  poses = 1;  // ASan is ~4x slower
#endif
  for (int i = 0; i < poses; ++i) {
    std::string text = "union() { union() {";
    for (int p = 0; p < 3; ++p)
      text += " translate([" + std::to_string(offset(rng)) + ", " + std::to_string(offset(rng)) + ", " +
              std::to_string(offset(rng)) + "]) rotate([" + std::to_string(angle(rng)) + ", " +
              std::to_string(angle(rng)) + ", " + std::to_string(angle(rng)) + "]) " +
              (p == 0 ? "cube([1.5, 1, 0.8], center = true);"
                      : p == 1 ? "cylinder(r = 0.7, h = 1.5, center = true, $fn = 7);" : "sphere(0.8, $fn = 6);");
    text += " } }";
    const MassProperties a = weigh(text, 1e-7, true);
    const MassProperties b = weigh(text, 1e-4, false);
    EXPECT_TRUE(a.converged) << text;
    EXPECT_LE(std::fabs(a.volume.value - b.volume.value), a.volume.error + b.volume.error) << text;
  }
}

// A fine sphere's facets are all exact: the rays have nothing left to
// find, whatever the facet count (the cost is the classification's,
// O(n log n)); its volume is the polyhedron's.
TEST(MassPlanar, AFineSphereCostsFewRays) {
  const MassProperties m = weigh("sphere(10, $fn = 100);", 1e-6, true);
  EXPECT_TRUE(m.converged);
  EXPECT_LT(m.rays, 50000u);
  const MassProperties round = weigh("sphere(10);", 1e-6, true, false);
  EXPECT_LT(m.volume.value, round.volume.value);  // inscribed
  EXPECT_GT(m.volume.value, round.volume.value * (1 - 2e-3));
}

// Whether segment p–q crosses triangle t (Möller & Trumbore 1997).
bool segment_crosses(const Vec3& p, const Vec3& q, const std::array<Vec3, 3>& t) {
  const Vec3 d = q - p, e1 = t[1] - t[0], e2 = t[2] - t[0];
  const Vec3 h = cross(d, e2);
  const double det = dot(e1, h);
  if (std::fabs(det) < 1e-300) return false;
  const Vec3 s = p - t[0];
  const double a = dot(s, h) / det;
  const Vec3 qq = cross(s, e1);
  const double b = dot(d, qq) / det, l = dot(e2, qq) / det;
  return a >= 0 && b >= 0 && a + b <= 1 && l >= 0 && l <= 1;
}

TEST(MassPlanar, TrianglesMeetAgreesWithEdgeCrossings) {
  // Random pairs of triangles in general position: they meet exactly when
  // an edge of one crosses the other, which a brute force checks.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  int meets = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    std::array<Vec3, 3> f, g;
    for (auto& p : f) p = {u(rng), u(rng), u(rng)};
    for (auto& p : g) p = {u(rng), u(rng), 0.3 * u(rng)};
    bool brute = false;
    for (int i = 0; i < 3; ++i)
      brute = brute || segment_crosses(f[i], f[(i + 1) % 3], g) || segment_crosses(g[i], g[(i + 1) % 3], f);
    const bool said = planar::triangles_meet(f, g, 1e-12);
    EXPECT_EQ(said, brute) << trial;
    meets += said ? 1 : 0;
  }
  EXPECT_GT(meets, 200);  // the sample has both kinds
  EXPECT_LT(meets, 3800);
}

}  // namespace
}  // namespace raycast
