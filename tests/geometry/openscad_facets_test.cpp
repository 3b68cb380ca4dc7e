// OpenSCAD 2021.01's faceting: fragment counts, closed outward meshes,
// closed-form volumes of the polygonal solids, and the volume and vertices
// of openscad's own export of the same models (when openscad is installed).
#include "geometry/openscad_facets.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "geometry/mesh.hpp"
#include "io/mesh_io.hpp"
#include "support/shell.hpp"

namespace raycast {
namespace {

using Loops = std::vector<std::vector<Vec2>>;
constexpr double kPi = std::numbers::pi;

// The area of a regular n-gon of circumradius r.
double ngon_area(double r, int n) { return n / 2.0 * r * r * std::sin(2 * kPi / n); }

// Closed (no odd edge) and outward (positive volume) as raycast's Mesh sees it.
void expect_closed_outward(const MeshData& m) {
  ASSERT_FALSE(m.triangles.empty());
  ASSERT_EQ(m.triangles.size(), m.face_of.size());
  Mesh mesh(m.vertices, m.triangles, m.face_of);
  EXPECT_EQ(mesh.boundary_edges(), 0u);
  EXPECT_GT(mesh_volume(mesh.vertices(), mesh.triangles()), 0);
}

std::vector<Vec2> translated(std::vector<Vec2> loop, double dx, double dy) {
  for (Vec2& p : loop) p = {p.x + dx, p.y + dy};
  return loop;
}

std::vector<Vec2> rect(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

// Fragment counts checked against openscad 2021.01 (Debian 12): each row was
// exported as `cylinder(r = R, h = 1, $fn = FN, $fs = FS, $fa = FA);` with
// `openscad -o f.off f.scad`, and the OFF header's vertex count halved.
TEST(OpenscadFacets, FragmentCountsAsOpenscadMakesThem) {
  struct Case {
    double r, fn, fs, fa;
    int fragments;
  };
  const Case cases[] = {
      {1, 0, 2, 12, 5},         // the minimum of 5
      {10, 0, 2, 12, 30},       // $fa decides: 360/12
      {5, 0, 2, 12, 16},        // $fs decides: ceil(2π·5/2) = ceil(15.7)
      {100, 0, 2, 12, 30},      //
      {10, 0, 0.5, 5, 72},      //
      {0.5, 0, 0.1, 1, 32},     // ceil(31.4)
      {3, 0, 1, 1, 19},         // ceil(18.85)
      {1, 0, 2, 100, 5},        // min(3.6, 3.14) raised to 5
      {1, 2, 2, 12, 3},         // $fn < 3 is 3
      {1, 3.7, 2, 12, 3},       // $fn is truncated
      {1, 6.9, 2, 12, 6},       //
      {1, 64, 2, 12, 64},       //
      {2.5, 0, 0.3, 12, 30},    //
      {0.001, 0, 0.01, 12, 5},  //
      {5e-7, 0, 2, 12, 3},      // below GRID_FINE (2^-20): 3
      {5e-7, 10, 2, 12, 3},     // ... even with $fn
      {7, 0, 2, 7, 22},         // ceil(21.99)
  };
  for (const Case& c : cases)
    EXPECT_EQ(openscad_fragments(c.r, c.fn, c.fs, c.fa), c.fragments)
        << "r " << c.r << " $fn " << c.fn << " $fs " << c.fs << " $fa " << c.fa;
  EXPECT_EQ(openscad_fragments(1, INFINITY, 2, 12), 3);
  EXPECT_EQ(openscad_fragments(1, NAN, 2, 12), 3);
}

TEST(OpenscadFacets, RotateExtrudeAndLinearExtrudeCounts) {
  // rotate_extrude: fragments of the largest radius, times angle/360, floored, at least 1.
  EXPECT_EQ(openscad_rotate_extrude_fragments(4, 360, 0, 2, 12), 13);
  EXPECT_EQ(openscad_rotate_extrude_fragments(4, 90, 0, 2, 12), 3);  // 13/4
  EXPECT_EQ(openscad_rotate_extrude_fragments(4, 90, 5, 2, 12), 1);  // 5/4
  EXPECT_EQ(openscad_rotate_extrude_fragments(4, -180, 24, 2, 12), 12);
  // An angle <= -360 or > 360 is 360 (rotateextrude.cc).
  EXPECT_EQ(openscad_rotate_extrude_fragments(4, 1000, 24, 2, 12), 24);
  EXPECT_EQ(openscad_rotate_extrude_fragments(4, -360, 24, 2, 12), 24);
  // linear_extrude: one slice unless the scale is non-uniform; then 6 for
  // square([5, 3]) scaled [2, 0.5] over 10 at $fs = 2 (openscad makes 6
  // intermediate levels: ceil(√(27.25 + 100)/2)).
  const Loops sq = {rect(0, 0, 5, 3)};
  EXPECT_EQ(openscad_linear_extrude_slices(sq, 10, {0.5, 0.5}, 0, 2), 1);
  EXPECT_EQ(openscad_linear_extrude_slices(sq, 10, {2, 0.5}, 0, 2), 6);
  EXPECT_EQ(openscad_linear_extrude_slices(sq, 10, {2, 0.5}, 4, 2), 4);
}

TEST(OpenscadFacets, TrigIsExactAtSpecialAngles) {
  EXPECT_EQ(openscad_sin_degrees(0), 0);
  EXPECT_EQ(openscad_sin_degrees(30), 0.5);
  EXPECT_EQ(openscad_sin_degrees(90), 1);
  EXPECT_EQ(openscad_sin_degrees(180), 0);
  EXPECT_EQ(openscad_sin_degrees(-90), -1);
  EXPECT_EQ(openscad_cos_degrees(90), 0);
  EXPECT_EQ(openscad_cos_degrees(60), 0.5);
  EXPECT_EQ(openscad_cos_degrees(180), -1);
  EXPECT_EQ(openscad_cos_degrees(270), 0);
  EXPECT_NEAR(openscad_sin_degrees(17), std::sin(17 * kPi / 180), 1e-16);
  EXPECT_NEAR(openscad_cos_degrees(-377), std::cos(-377 * kPi / 180), 1e-15);
}

TEST(OpenscadFacets, CirclePlacesPointsFromPlusXCounterClockwise) {
  const auto c = openscad_circle(2, 4);
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c[0], (Vec2{2, 0}));
  EXPECT_EQ(c[1], (Vec2{0, 2}));
  EXPECT_EQ(c[2], (Vec2{-2, 0}));
  EXPECT_EQ(c[3], (Vec2{0, -2}));
  const auto h = openscad_circle(1, 6);
  EXPECT_DOUBLE_EQ(h[1].x, 0.5);
  EXPECT_DOUBLE_EQ(h[1].y, std::sqrt(3) / 2);
  EXPECT_TRUE(openscad_circle(0, 6).empty());
}

TEST(OpenscadFacets, CylindersAndConesAreClosedPrismsAndPyramids) {
  for (int n : {3, 4, 5, 6, 7, 12, 64}) {
    SCOPED_TRACE(n);
    const MeshData prism = openscad_cylinder_mesh(5, 5, 3, false, n);
    expect_closed_outward(prism);
    EXPECT_EQ(prism.vertices.size(), 2u * n);
    EXPECT_NEAR(mesh_volume(prism), ngon_area(5, n) * 3, 1e-12 * 75 * n);
    const MeshData frustum = openscad_cylinder_mesh(4, 2, 5, true, n);
    expect_closed_outward(frustum);
    const double a1 = ngon_area(4, n), a2 = ngon_area(2, n);
    EXPECT_NEAR(mesh_volume(frustum), 5.0 / 3 * (a1 + a2 + std::sqrt(a1 * a2)), 1e-11 * a1);
    const MeshData cone = openscad_cylinder_mesh(3, 0, 4, false, n);
    expect_closed_outward(cone);
    EXPECT_EQ(cone.vertices.size(), n + 1u);  // one apex
    EXPECT_NEAR(mesh_volume(cone), ngon_area(3, n) * 4 / 3, 1e-12 * 36 * n);
    const MeshData inverted = openscad_cylinder_mesh(0, 3, 4, true, n);
    expect_closed_outward(inverted);
    EXPECT_NEAR(mesh_volume(inverted), ngon_area(3, n) * 4 / 3, 1e-12 * 36 * n);
  }
  EXPECT_TRUE(openscad_cylinder_mesh(1, 1, 0, false, 8).triangles.empty());
  EXPECT_TRUE(openscad_cylinder_mesh(0, 0, 1, false, 8).triangles.empty());
  EXPECT_TRUE(openscad_cylinder_mesh(-1, 1, 1, false, 8).triangles.empty());
}

TEST(OpenscadFacets, SphereIsStackedFrusta) {
  for (int n : {3, 4, 5, 6, 7, 8, 30, 64}) {
    SCOPED_TRACE(n);
    const double r = 2;
    const MeshData s = openscad_sphere_mesh(r, n);
    expect_closed_outward(s);
    const int rings = (n + 1) / 2;
    EXPECT_EQ(s.vertices.size(), size_t(rings) * n);
    double v = 0;
    for (int i = 0; i + 1 < rings; ++i) {
      const double p0 = kPi * (i + 0.5) / rings, p1 = kPi * (i + 1.5) / rings;
      const double a0 = ngon_area(r * std::sin(p0), n), a1 = ngon_area(r * std::sin(p1), n);
      v += (r * std::cos(p0) - r * std::cos(p1)) / 3 * (a0 + a1 + std::sqrt(a0 * a1));
    }
    EXPECT_NEAR(mesh_volume(s), v, 1e-12 * n);
  }
}

TEST(OpenscadFacets, RotateExtrudeIsPappusForPolygons) {
  // Every horizontal section of the sweep is an annulus between n-gons, so
  // the volume is n·sin(α)·(area)·(centroid radius), α the fragment's angle.
  const Loops sq = {rect(3, -1, 4, 1)};  // area 2, centroid radius 3.5
  for (int n : {3, 5, 8, 24}) {
    SCOPED_TRACE(n);
    const MeshData full = openscad_rotate_extrude_mesh(sq, 360, n);
    expect_closed_outward(full);
    EXPECT_NEAR(mesh_volume(full), n * std::sin(2 * kPi / n) * 2 * 3.5, 1e-11);
    const MeshData quarter = openscad_rotate_extrude_mesh(sq, 90, n);
    expect_closed_outward(quarter);
    EXPECT_NEAR(mesh_volume(quarter), n * std::sin(kPi / 2 / n) * 2 * 3.5, 1e-11);
    const MeshData back = openscad_rotate_extrude_mesh(sq, -120, n);
    expect_closed_outward(back);
    EXPECT_NEAR(mesh_volume(back), n * std::sin(2 * kPi / 3 / n) * 2 * 3.5, 1e-11);
  }
  // Touching the axis: one vertex per axis point, still closed.
  const Loops axis = {rect(0, 0, 2, 1)};  // area 2, centroid radius 1
  for (double angle : {360.0, 90.0, 270.0}) {
    SCOPED_TRACE(angle);
    const int n = 7;
    const MeshData m = openscad_rotate_extrude_mesh(axis, angle, n);
    expect_closed_outward(m);
    EXPECT_NEAR(mesh_volume(m), n * std::sin(angle * kPi / 180 / n) * 2 * 1, 1e-11);
  }
  // A hole (either orientation of either loop): even-odd, by parity and by volume.
  Loops holed = {rect(2, 0, 6, 4), rect(3, 1, 5, 3)};
  std::reverse(holed[0].begin(), holed[0].end());
  const MeshData h = openscad_rotate_extrude_mesh(holed, 360, 10);
  Mesh mesh(h.vertices, h.triangles, h.face_of);
  EXPECT_EQ(mesh.boundary_edges(), 0u);
  EXPECT_NEAR(mesh_volume(h), 10 * std::sin(2 * kPi / 10) * (16 * 4 - 4 * 4), 1e-10);
  // Left of the axis sweeps the same way.
  const Loops left = {rect(-4, -1, -3, 1)};
  const MeshData l = openscad_rotate_extrude_mesh(left, 360, 8);
  expect_closed_outward(l);
  EXPECT_NEAR(mesh_volume(l), 8 * std::sin(2 * kPi / 8) * 2 * 3.5, 1e-11);
  EXPECT_TRUE(openscad_rotate_extrude_mesh(sq, 0, 8).triangles.empty());
  // -360 is a full turn, as OpenSCAD makes it: no end caps.
  const MeshData minus = openscad_rotate_extrude_mesh(sq, -360, 8);
  expect_closed_outward(minus);
  EXPECT_EQ(minus.triangles.size(), openscad_rotate_extrude_mesh(sq, 360, 8).triangles.size());
}

TEST(OpenscadFacets, LinearExtrudeIsPrismOrFrustum) {
  // An L (concave) with a collinear point and a repeated point, clockwise.
  Loops el = {{{0, 0}, {0, 3}, {1, 3}, {1, 1}, {2, 1}, {3, 1}, {3, 1}, {3, 0}}};
  const double area = 5;
  const MeshData prism = openscad_linear_extrude_mesh(el, 2, false, {1, 1});
  expect_closed_outward(prism);
  EXPECT_NEAR(mesh_volume(prism), area * 2, 1e-12);
  for (double s : {0.5, 2.0, 0.0}) {
    SCOPED_TRACE(s);
    const MeshData f = openscad_linear_extrude_mesh(el, 3, true, {s, s});
    expect_closed_outward(f);
    EXPECT_NEAR(mesh_volume(f), area * 3 * (1 + s + s * s) / 3, 1e-12);
  }
  // A square with a square hole, both counter-clockwise: even-odd.
  const Loops holed = {rect(-2, -2, 2, 2), rect(-1, -1, 1, 1)};
  const MeshData h = openscad_linear_extrude_mesh(holed, 1, false, {1, 1});
  expect_closed_outward(h);
  EXPECT_NEAR(mesh_volume(h), 12, 1e-12);
  // Non-uniform scale, several slices: closed, and near the smooth ruled
  // solid's 15·10·∫(1 + t)(1 − t/2) dt = 162.5.
  const MeshData nu = openscad_linear_extrude_mesh({rect(0, 0, 5, 3)}, 10, false, {2, 0.5}, 6);
  expect_closed_outward(nu);
  EXPECT_NEAR(mesh_volume(nu), 162.5, 1.0);
  // One zero scale squashes the top to a segment; still a closed shell.
  const MeshData wedge = openscad_linear_extrude_mesh({rect(-1, -1, 1, 1)}, 2, false, {1, 0}, 1);
  Mesh wm(wedge.vertices, wedge.triangles, wedge.face_of);
  EXPECT_EQ(wm.boundary_edges(), 0u);
  EXPECT_NEAR(mesh_volume(wedge), 4.0, 1e-12);  // a wedge: 4·2/2
  EXPECT_TRUE(openscad_linear_extrude_mesh(el, 0, false, {1, 1}).triangles.empty());
}

// --- Against openscad itself -------------------------------------------------

bool have_openscad() { return testing::shell("command -v openscad >/dev/null 2>&1").status == 0; }

// Exports `scad` with openscad to STL (openscad 2021.01 writes 6 significant
// digits to STL and OFF alike) and reads it with raycast's reader.
MeshData openscad_export(const std::string& name, const std::string& scad) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "openscad_facets";
  std::filesystem::create_directories(dir);
  const std::string in = (dir / (name + ".scad")).string(), out = (dir / (name + ".stl")).string();
  std::ofstream(in) << scad << "\n";
  std::filesystem::remove(out);
  const auto r = testing::shell("openscad -o '" + out + "' '" + in + "' 2>&1");
  EXPECT_EQ(r.status, 0) << r.out;
  return read_mesh_file(out);
}

double size_of(const MeshData& m) {
  Vec3 lo = m.vertices.front(), hi = lo;
  for (const Vec3& v : m.vertices) lo = vmin(lo, v), hi = vmax(hi, v);
  return length(hi - lo);
}

// Every vertex of `a` within `tol` of one of `b`'s.
size_t unmatched(const MeshData& a, const MeshData& b, double tol) {
  size_t missing = 0;
  for (const Vec3& p : a.vertices) {
    bool found = false;
    for (const Vec3& q : b.vertices)
      if (length(p - q) <= tol) {
        found = true;
        break;
      }
    missing += !found;
  }
  return missing;
}

// Vertices of `a` with no vertex of `b` that agrees in every coordinate to
// within the rounding of 6 significant digits (5e-6 relative).
size_t unmatched_rounded(const MeshData& a, const MeshData& b) {
  auto close = [](double x, double y) { return std::fabs(x - y) <= 5.1e-6 * std::fabs(x) + 1e-12; };
  size_t missing = 0;
  for (const Vec3& p : a.vertices)
    missing += std::none_of(b.vertices.begin(), b.vertices.end(), [&](const Vec3& q) {
      return close(p.x, q.x) && close(p.y, q.y) && close(p.z, q.z);
    });
  return missing;
}

void expect_same_as_openscad(const std::string& name, const std::string& scad, const MeshData& ours) {
  SCOPED_TRACE(name + ": " + scad);
  expect_closed_outward(ours);
  const MeshData theirs = openscad_export(name, scad);
  ASSERT_FALSE(theirs.triangles.empty());
  const double v_ours = mesh_volume(ours), v_theirs = mesh_volume(theirs);
  EXPECT_NEAR(v_ours / v_theirs, 1, 1e-4) << "ours " << v_ours << " openscad " << v_theirs;
  const double tol = 1e-5 * size_of(theirs);
  EXPECT_EQ(unmatched(ours, theirs, tol), 0u) << "of our " << ours.vertices.size() << " vertices";
  EXPECT_EQ(unmatched(theirs, ours, tol), 0u) << "of openscad's " << theirs.vertices.size() << " vertices";
  // Closer still: each coordinate as openscad's 6 significant digits round it.
  EXPECT_EQ(unmatched_rounded(ours, theirs), 0u) << "of our " << ours.vertices.size() << " vertices";
}

TEST(OpenscadFacetsVsOpenscad, Cylinders) {
  if (!have_openscad()) GTEST_SKIP() << "openscad is not installed";
  expect_same_as_openscad("hex", "cylinder(r = 5, h = 3, $fn = 6);",
                          openscad_cylinder_mesh(5, 5, 3, false, 6));
  expect_same_as_openscad("cyl_default", "cylinder(r = 5, h = 3);",
                          openscad_cylinder_mesh(5, 5, 3, false, openscad_fragments(5, 0, 2, 12)));
  expect_same_as_openscad("cyl_fafs", "cylinder(r = 3, h = 2, center = true, $fa = 5, $fs = 0.4);",
                          openscad_cylinder_mesh(3, 3, 2, true, openscad_fragments(3, 0, 0.4, 5)));
  expect_same_as_openscad("frustum", "cylinder(r1 = 4, r2 = 2, h = 5, center = true, $fn = 7);",
                          openscad_cylinder_mesh(4, 2, 5, true, 7));
  expect_same_as_openscad("cone", "cylinder(r1 = 3, r2 = 0, h = 4, $fn = 5);",
                          openscad_cylinder_mesh(3, 0, 4, false, 5));
  expect_same_as_openscad("cone_up", "cylinder(r1 = 0, r2 = 3, h = 4);",
                          openscad_cylinder_mesh(0, 3, 4, false, openscad_fragments(3, 0, 2, 12)));
  expect_same_as_openscad("cyl64", "cylinder(r = 10, h = 2, $fn = 64);",
                          openscad_cylinder_mesh(10, 10, 2, false, 64));
}

TEST(OpenscadFacetsVsOpenscad, Spheres) {
  if (!have_openscad()) GTEST_SKIP() << "openscad is not installed";
  for (int n : {3, 4, 5, 6, 7, 16, 64}) {
    expect_same_as_openscad("sphere" + std::to_string(n), "sphere(r = 5, $fn = " + std::to_string(n) + ");",
                            openscad_sphere_mesh(5, n));
  }
  expect_same_as_openscad("sphere_default", "sphere(r = 10);",
                          openscad_sphere_mesh(10, openscad_fragments(10, 0, 2, 12)));
  expect_same_as_openscad("sphere_fafs", "sphere(r = 2, $fa = 5, $fs = 0.1);",
                          openscad_sphere_mesh(2, openscad_fragments(2, 0, 0.1, 5)));
}

TEST(OpenscadFacetsVsOpenscad, RotateExtrude) {
  if (!have_openscad()) GTEST_SKIP() << "openscad is not installed";
  const Loops sq = {rect(3, 0, 4, 2)};
  for (double angle : {360.0, 90.0}) {
    const std::string a = std::to_string(int(angle));
    expect_same_as_openscad(
        "re_square_" + a, "rotate_extrude(angle = " + a + ") translate([3, 0]) square([1, 2]);",
        openscad_rotate_extrude_mesh(sq, angle, openscad_rotate_extrude_fragments(4, angle, 0, 2, 12)));
    expect_same_as_openscad(
        "re_square_fn_" + a, "rotate_extrude(angle = " + a + ", $fn = 12) translate([3, 0]) square([1, 2]);",
        openscad_rotate_extrude_mesh(sq, angle, openscad_rotate_extrude_fragments(4, angle, 12, 2, 12)));
    // A circle: its own fragments from its radius, the sweep's from the largest x.
    const Loops circle = {translated(openscad_circle(1, openscad_fragments(1, 0, 2, 12)), 3, 0)};
    expect_same_as_openscad(
        "re_circle_" + a, "rotate_extrude(angle = " + a + ") translate([3, 0]) circle(r = 1);",
        openscad_rotate_extrude_mesh(circle, angle, openscad_rotate_extrude_fragments(4, angle, 0, 2, 12)));
    const Loops circle24 = {translated(openscad_circle(1, 24), 3, 0)};
    expect_same_as_openscad("re_circle24_" + a,
                            "rotate_extrude(angle = " + a + ", $fn = 24) translate([3, 0]) circle(r = 1);",
                            openscad_rotate_extrude_mesh(circle24, angle, 24 * int(angle) / 360));
    // On the axis.
    expect_same_as_openscad("re_axis_" + a, "rotate_extrude(angle = " + a + ", $fn = 9) square([2, 1]);",
                            openscad_rotate_extrude_mesh({rect(0, 0, 2, 1)}, angle, 9 * int(angle) / 360));
  }
  expect_same_as_openscad("re_back",
                          "rotate_extrude(angle = -120, $fn = 12) translate([3, 0]) square([1, 2]);",
                          openscad_rotate_extrude_mesh(sq, -120, 4));
  // From Debian's examples/Basics/rotate_extrude.scad: a concave polygon on
  // the axis, and a clockwise half turn.
  const Loops vase = {{{0, 0}, {8, 4}, {4, 8}, {4, 12}, {12, 16}, {0, 20}}};
  expect_same_as_openscad(
      "re_vase",
      "rotate_extrude($fn = 80) polygon(points = [[0, 0], [8, 4], [4, 8], [4, 12], [12, 16], "
      "[0, 20]]);",
      openscad_rotate_extrude_mesh(vase, 360, openscad_rotate_extrude_fragments(12, 360, 80, 2, 12)));
  expect_same_as_openscad(
      "re_half_back", "rotate_extrude(angle = -180) translate([5, 0]) square(5);",
      openscad_rotate_extrude_mesh({rect(5, 0, 10, 5)}, -180,
                                   openscad_rotate_extrude_fragments(10, -180, 0, 2, 12)));
  // A polygon with a hole.
  const Loops holed = {rect(2, 0, 6, 4), rect(3, 1, 5, 3)};
  expect_same_as_openscad("re_holed",
                          "rotate_extrude($fn = 10) polygon([[2, 0], [6, 0], [6, 4], [2, 4], [3, 1], [5, 1], "
                          "[5, 3], [3, 3]], paths = [[0, 1, 2, 3], [4, 5, 6, 7]]);",
                          openscad_rotate_extrude_mesh(holed, 360, 10));
}

TEST(OpenscadFacetsVsOpenscad, LinearExtrude) {
  if (!have_openscad()) GTEST_SKIP() << "openscad is not installed";
  const Loops sq = {rect(0, 0, 5, 3)};
  expect_same_as_openscad(
      "le_nonuniform", "linear_extrude(height = 10, scale = [2, 0.5]) square([5, 3]);",
      openscad_linear_extrude_mesh(sq, 10, false, {2, 0.5},
                                   openscad_linear_extrude_slices(sq, 10, {2, 0.5}, 0, 2)));
  expect_same_as_openscad(
      "le_nonuniform_fn",
      "linear_extrude(height = 4, center = true, scale = [0.3, 1.5], $fn = 3) square([5, 3], "
      "center = true);",
      openscad_linear_extrude_mesh({rect(-2.5, -1.5, 2.5, 1.5)}, 4, true, {0.3, 1.5},
                                   openscad_linear_extrude_slices(sq, 4, {0.3, 1.5}, 3, 2)));
  // Slanted edges under a strongly non-uniform scale: warped side quads,
  // whose diagonal decides the volume (the other diagonal gives 64.97, not
  // openscad's 51.60), for an outline and for a hole.
  const Loops hept7 = {openscad_circle(3, 7)};
  expect_same_as_openscad("le_warped",
                          "linear_extrude(height = 2, scale = [3, 0.3], slices = 1) circle(r = 3, $fn = 7);",
                          openscad_linear_extrude_mesh(hept7, 2, false, {3, 0.3}, 1));
  expect_same_as_openscad(
      "le_warped_hole",
      "linear_extrude(height = 2, scale = [3, 0.3], slices = 2) difference() { circle(r = 3, $fn = "
      "7); circle(r = 1, $fn = 5); }",
      openscad_linear_extrude_mesh(openscad_clipper_snap({openscad_circle(3, 7), openscad_circle(1, 5)}), 2,
                                   false, {3, 0.3}, 2));
  // polygon() goes through Clipper: its points are truncated to 2^-16.
  expect_same_as_openscad(
      "le_snapped", "linear_extrude(height = 1) polygon([[0, 0], [2/3, 0], [-2/3, 1/3]]);",
      openscad_linear_extrude_mesh(openscad_clipper_snap({{{0, 0}, {2.0 / 3, 0}, {-2.0 / 3, 1.0 / 3}}}), 1,
                                   false, {1, 1}));
  const Loops hept = {openscad_circle(3, 7)};
  expect_same_as_openscad("le_taper",
                          "linear_extrude(height = 4, center = true, scale = 0.5) circle(r = 3, $fn = 7);",
                          openscad_linear_extrude_mesh(hept, 4, true, {0.5, 0.5}));
  const Loops hex = {openscad_circle(2, 6)};
  expect_same_as_openscad("le_apex", "linear_extrude(height = 5, scale = 0) circle(r = 2, $fn = 6);",
                          openscad_linear_extrude_mesh(hex, 5, false, {0, 0}));
  // A concave outline with a collinear point and a hole; openscad sanitises both.
  const Loops poly = {{{0, 0}, {4, 0}, {8, 0}, {8, 6}, {4, 3}, {0, 6}}, rect(1, 1, 3, 2)};
  expect_same_as_openscad(
      "le_polygon",
      "linear_extrude(height = 2, scale = [1.5, 1.2], slices = 3) polygon([[0, 0], [4, 0], [8, 0], "
      "[8, 6], [4, 3], [0, 6], [1, 1], [3, 1], [3, 2], [1, 2]], "
      "paths = [[0, 1, 2, 3, 4, 5], [6, 7, 8, 9]]);",
      openscad_linear_extrude_mesh(poly, 2, false, {1.5, 1.2}, 3));
  const Loops circ = {openscad_circle(4, openscad_fragments(4, 0, 2, 12))};
  expect_same_as_openscad("le_circle", "linear_extrude(height = 3) circle(r = 4);",
                          openscad_linear_extrude_mesh(circ, 3, false, {1, 1}));
}

}  // namespace
}  // namespace raycast
