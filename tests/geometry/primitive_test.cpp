// Every primitive against analytic hits, spans and normals, through the
// public API (so transforms and the CSG evaluator are on the path too).
#include "geometry/primitive.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <random>

#include "geometry/mesh.hpp"
#include "support/scene_helpers.hpp"

namespace raycast {
namespace {

using testing::cast;
using testing::expect_vec_near;

TEST(Cube, RayThroughCentreEntersAtDistanceMinusHalfSize) {
  const auto segs = cast("cube(4, center = true);", {-10, 0, 0}, {1, 0, 0});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_DOUBLE_EQ(segs[0].in.t, 8);
  EXPECT_DOUBLE_EQ(segs[0].out.t, 12);
  expect_vec_near(segs[0].in.normal, {-1, 0, 0}, 0);
  expect_vec_near(segs[0].out.normal, {1, 0, 0}, 0);
}

TEST(Cube, NotCentredAndVectorSize) {
  const auto segs = cast("cube([1, 2, 3]);", {0.5, 1, 10}, {0, 0, -1});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_DOUBLE_EQ(segs[0].in.t, 7);
  EXPECT_DOUBLE_EQ(segs[0].out.t, 10);
}

TEST(Cube, TInUnitsOfDirectionLength) {
  const auto segs = cast("cube(4, center = true);", {-10, 0, 0}, {2, 0, 0});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_DOUBLE_EQ(segs[0].in.t, 4);
  expect_vec_near(segs[0].in.point, {-2, 0, 0}, 1e-15);
}

TEST(Sphere, EntersAtDMinusR) {
  const auto segs = cast("translate([1, 2, 3]) sphere(r = 2);", {1, 2, 3 + 50}, {0, 0, -1});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_DOUBLE_EQ(segs[0].in.t, 48);
  EXPECT_DOUBLE_EQ(segs[0].out.t, 52);
  expect_vec_near(segs[0].in.normal, {0, 0, 1}, 1e-15);
}

// sphere_span refuses a line that passes well clear before its division
// and square root: the answer must be what the full computation gives,
// for lines near tangent (where the refusal's margin is all that decides),
// through the centre, from far away and at every scale.
TEST(Sphere, EarlyRefusalChangesNoAnswer) {
  auto full = [](double r, const Vec3& o, const Vec3& d, double t0, double t1, Span& out) {
    // sphere_span's arithmetic (one reciprocal of a) without the refusal.
    const double inv_a = 1 / dot(d, d);
    const double tc = -dot(o, d) * inv_a;
    const Vec3 nearest = o + tc * d;
    const double h2 = r * r - dot(nearest, nearest);
    if (!(h2 > 0)) return false;
    const double half = std::sqrt(h2 * inv_a);
    out = {tc - half, tc + half, {7, 0}, {7, 0}};
    clip_span(out, t0, t1);
    return out.t_in < out.t_out;
  };
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1), e(-12, 12);
  int near_tangent = 0;
  for (int i = 0; i < 200000; ++i) {
    const double scale = std::pow(10.0, e(rng));
    const double r = scale * (0.1 + std::fabs(u(rng)));
    const Vec3 dir = normalize(Vec3{u(rng), u(rng), u(rng)}) * std::pow(2.0, 4 * u(rng));
    // A line whose distance from the centre is r times 1 + a tiny or small
    // relative amount, either side.
    Vec3 side = cross(dir, Vec3{u(rng), u(rng), u(rng)});
    side = side / length(side);
    const double rel = i % 2 ? std::pow(10.0, -16 * std::fabs(u(rng))) : 2 * std::fabs(u(rng));
    const double miss = r * (1 + (i % 4 < 2 ? rel : -rel));
    const Vec3 o = side * miss - dir * (scale * 100 * std::fabs(u(rng)));
    near_tangent += rel < 1e-9;
    Span a, b;
    const bool ha = sphere_span(r, 7, o, dir, 0, kInf, a), hb = full(r, o, dir, 0, kInf, b);
    ASSERT_EQ(ha, hb) << i;
    if (!ha) continue;
    EXPECT_EQ(a.t_in, b.t_in) << i;
    EXPECT_EQ(a.t_out, b.t_out) << i;
  }
  EXPECT_GT(near_tangent, 10000);
}

TEST(Sphere, DiameterArgument) {
  const auto segs = cast("sphere(d = 6);", {-10, 0, 0}, {1, 0, 0});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_DOUBLE_EQ(segs[0].in.t, 7);
}

TEST(Sphere, GrazingRays) {
  // Exactly tangent: a zero-length contact is not a span.
  EXPECT_TRUE(cast("sphere(r = 1);", {-5, 1, 0}, {1, 0, 0}).empty());
  // Just inside the tangent: a short chord of length 2·sqrt(1 − y²).
  const double y = 1 - 1e-8;
  const auto segs = cast("sphere(r = 1);", {-5, y, 0}, {1, 0, 0});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_NEAR(segs[0].out.t - segs[0].in.t, 2 * std::sqrt(1 - y * y), 1e-10);
  EXPECT_TRUE(cast("sphere(r = 1);", {-5, 1 + 1e-12, 0}, {1, 0, 0}).empty());
}

TEST(Sphere, FarAwayEyeKeepsPrecision) {
  const auto segs = cast("sphere(r = 1);", {-1e7, 0.5, 0}, {1, 0, 0});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_NEAR(segs[0].in.point.x, -std::sqrt(0.75), 1e-8);
}

TEST(Sphere, RayStartingInside) {
  const auto segs = cast("sphere(r = 2);", {0, 0, 0}, {0, 1, 0});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_EQ(segs[0].in.primitive, -1);  // starts inside: no surface entered
  EXPECT_EQ(segs[0].in.t, 0);
  EXPECT_DOUBLE_EQ(segs[0].out.t, 2);
  EXPECT_EQ(segs[0].out.primitive, 0);
}

TEST(Sphere, NonUniformScaleGivesAnEllipsoid) {
  const Scene scene = Scene::from_string("scale([2, 1, 0.5]) sphere(1);");
  auto segs = cast(scene, {-10, 0, 0}, {1, 0, 0});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_DOUBLE_EQ(segs[0].in.t, 8);
  // At (x, y, 0) on x²/4 + y² = 1 the normal is ∝ (x/4, y, 0).
  const double x = std::sqrt(2.0), yv = std::sqrt(0.5);
  segs = cast(scene, {x, 10, 0}, {0, -1, 0});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_NEAR(segs[0].in.point.y, yv, 1e-12);
  expect_vec_near(segs[0].in.normal, normalize(Vec3{x / 4, yv, 0}), 1e-12);
  // Bounds are exact for a scaled sphere.
  const Bounds b = scene.bounds();
  EXPECT_NEAR(b.hi.x, 2, 1e-8);
  EXPECT_NEAR(b.hi.z, 0.5, 1e-8);
}

TEST(Cylinder, SideAndCaps) {
  const std::string s = "cylinder(h = 4, r = 1);";
  auto segs = cast(s, {-5, 0, 2}, {1, 0, 0});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_DOUBLE_EQ(segs[0].in.t, 4);
  EXPECT_DOUBLE_EQ(segs[0].out.t, 6);
  expect_vec_near(segs[0].in.normal, {-1, 0, 0}, 1e-15);
  segs = cast(s, {0.5, 0, 10}, {0, 0, -1});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_DOUBLE_EQ(segs[0].in.t, 6);
  EXPECT_DOUBLE_EQ(segs[0].out.t, 10);
  expect_vec_near(segs[0].in.normal, {0, 0, 1}, 0);
  expect_vec_near(segs[0].out.normal, {0, 0, -1}, 0);
  // Centred: z in [-2, 2].
  segs = cast("cylinder(h = 4, r = 1, center = true);", {0, 0, 10}, {0, 0, -1});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_DOUBLE_EQ(segs[0].in.point.z, 2);
}

TEST(Cylinder, ConeAndFrustum) {
  // Cone r1 = 2 at z = 0 to a point at z = 4: radius at z is 2 − z/2.
  auto segs = cast("cylinder(h = 4, r1 = 2, r2 = 0);", {-5, 0, 1}, {1, 0, 0});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_NEAR(segs[0].in.point.x, -1.5, 1e-14);
  EXPECT_NEAR(segs[0].out.point.x, 1.5, 1e-14);
  // Slant normal ∝ (1, 0, 1/2) on a cone of slope 1/2.
  expect_vec_near(segs[0].out.normal, normalize(Vec3{1, 0, 0.5}), 1e-14);
  // The other nappe of the double cone, above the apex, is not part of it.
  EXPECT_TRUE(cast("cylinder(h = 4, r1 = 2, r2 = 0);", {-5, 0, 6}, {1, 0, 0}).empty());
  // A ray down the axis enters at the apex and leaves by the base.
  segs = cast("cylinder(h = 4, r1 = 2, r2 = 0);", {0, 0, 10}, {0, 0, -1});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_NEAR(segs[0].in.point.z, 4, 1e-14);
  EXPECT_NEAR(segs[0].out.point.z, 0, 1e-14);
  // Frustum with diameters.
  segs = cast("cylinder(h = 2, d1 = 4, d2 = 2);", {-5, 0, 1}, {1, 0, 0});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_NEAR(segs[0].in.point.x, -1.5, 1e-14);
}

TEST(Cylinder, GrazingTheSideAndTheRim) {
  EXPECT_TRUE(cast("cylinder(h = 4, r = 1);", {-5, 1, 2}, {1, 0, 0}).empty());
  // Along the side surface line x = 1: a zero-thickness contact.
  EXPECT_TRUE(cast("cylinder(h = 4, r = 1);", {1, 0, 10}, {0, 0, -1}).empty());
  // Through the rim circle diagonally: enters exactly at the rim.
  const auto segs = cast("cylinder(h = 4, r = 1);", {-2, 0, 5}, {1, 0, -1});
  ASSERT_EQ(segs.size(), 1u);
  expect_vec_near(segs[0].in.point, {-1, 0, 4}, 1e-14);
}

TEST(Torus, RayAlongXCrossesFourTimes) {
  const auto segs = cast("torus(R = 3, r = 1);", {-10, 0, 0}, {1, 0, 0});
  ASSERT_EQ(segs.size(), 2u);
  EXPECT_NEAR(segs[0].in.point.x, -4, 1e-12);
  EXPECT_NEAR(segs[0].out.point.x, -2, 1e-12);
  EXPECT_NEAR(segs[1].in.point.x, 2, 1e-12);
  EXPECT_NEAR(segs[1].out.point.x, 4, 1e-12);
  expect_vec_near(segs[0].out.normal, {1, 0, 0}, 1e-12);  // inner wall faces the axis
}

TEST(Torus, GrazingTheTopAndRotated) {
  EXPECT_TRUE(cast("torus(R = 3, r = 1);", {-10, 0, 1}, {1, 0, 0}).empty());
  // Standing up (rotated about x, so its axis is y): a ray along y through
  // the tube centre crosses the tube's diameter...
  const std::string standing = "rotate([90, 0, 0]) torus(R = 3, r = 1);";
  auto segs = cast(standing, {3, 10, 0}, {0, -1, 0});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_NEAR(segs[0].in.point.y, 1, 1e-12);
  EXPECT_NEAR(segs[0].out.point.y, -1, 1e-12);
  // ...and a ray along z at x = 3 runs inside the ring's plane: inside
  // while 2 <= sqrt(9 + z²) <= 4, i.e. |z| <= sqrt(7).
  segs = cast(standing, {3, 0, 10}, {0, 0, -1});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_NEAR(segs[0].in.point.z, std::sqrt(7.0), 1e-12);
}

TEST(Halfspace, CrossingAndParallel) {
  auto segs = cast("halfspace(normal = [0, 0, 1], offset = 2);", {0, 0, 10}, {0, 0, -1});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_DOUBLE_EQ(segs[0].in.t, 8);
  EXPECT_TRUE(std::isinf(segs[0].out.t));
  EXPECT_EQ(segs[0].out.primitive, -1);
  expect_vec_near(segs[0].in.normal, {0, 0, 1}, 0);
  segs = cast("halfspace(normal = [0, 0, 1], offset = 2);", {0, 0, 0}, {1, 0, 0});
  ASSERT_EQ(segs.size(), 1u);  // parallel, inside: the whole ray
  EXPECT_TRUE(cast("halfspace(normal = [0, 0, 1], offset = 2);", {0, 0, 3}, {1, 0, 0}).empty());
  // A non-unit normal: offset is along the normal's direction in its units.
  segs = cast("halfspace(normal = [0, 0, 2], offset = 4);", {0, 0, 10}, {0, 0, -1});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_DOUBLE_EQ(segs[0].in.point.z, 2);
}

TEST(Quadric, ClippedParaboloid) {
  // x² + y² − z < 0: the inside of the bowl z > x² + y², clipped to z <= 3.
  const std::string s =
      "quadric(coefficients = [1, 1, 0, 0, 0, 0, 0, 0, -1, 0], bounds = [[-2, -2, 0], [2, 2, 3]]);";
  auto segs = cast(s, {0, 0, 10}, {0, 0, -1});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_DOUBLE_EQ(segs[0].in.point.z, 3);
  EXPECT_NEAR(segs[0].out.point.z, 0, 1e-15);
  const Scene scene = Scene::from_string(s);
  EXPECT_EQ(scene.face_name(segs[0].in.primitive, segs[0].in.face), "bounds +z");
  EXPECT_EQ(scene.face_name(segs[0].out.primitive, segs[0].out.face), "surface");
  // Horizontally at z = 1: inside for |x| < 1; normal ∝ (2x, 0, −1).
  segs = cast(s, {-5, 0, 1}, {1, 0, 0});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_NEAR(segs[0].in.point.x, -1, 1e-14);
  expect_vec_near(segs[0].in.normal, normalize(Vec3{-2, 0, -1}), 1e-14);
}

TEST(Quadric, SphereAsQuadricMatchesSphere) {
  const std::string q =
      "quadric(coefficients = [1, 1, 1, 0, 0, 0, 0, 0, 0, -4], bounds = [[-3, -3, -3], [3, 3, 3]]);";
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  const Scene a = Scene::from_string(q), b = Scene::from_string("sphere(2);");
  for (int i = 0; i < 500; ++i) {
    const Vec3 o{10 * u(rng), 10 * u(rng), 10 * u(rng)};
    const Vec3 d = Vec3{u(rng), u(rng), u(rng)} * 0.1 - o * 0.1;
    const auto sa = cast(a, o, d), sb = cast(b, o, d);
    ASSERT_EQ(sa.size(), sb.size());
    for (size_t k = 0; k < sa.size(); ++k) {
      EXPECT_NEAR(sa[k].in.t, sb[k].in.t, 1e-9);
      EXPECT_NEAR(sa[k].out.t, sb[k].out.t, 1e-9);
    }
  }
}

const char* kTetra =
    "polyhedron(points = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], "
    "faces = [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]]);";

TEST(Polyhedron, TetrahedronSpans) {
  auto segs = cast(kTetra, {0.2, 0.2, 5}, {0, 0, -1});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_NEAR(segs[0].in.point.z, 0.6, 1e-15);
  EXPECT_NEAR(segs[0].out.point.z, 0, 1e-15);
  expect_vec_near(segs[0].in.normal, normalize(Vec3{1, 1, 1}), 1e-15);
  expect_vec_near(segs[0].out.normal, {0, 0, -1}, 1e-15);
}

TEST(Polyhedron, RaysThroughEdgesAndVerticesKeepParity) {
  // Through the edge shared by faces (0,1,2) and (0,2,3)... straight down the
  // x = 0 plane edge, and through vertex 3 from above.
  auto segs = cast(kTetra, {0, 0.3, 5}, {0, 0, -1});  // on face x = 0: a boundary contact
  for (const Segment& s : segs) EXPECT_LT(s.in.t, s.out.t);
  segs = cast(kTetra, {0.25, 0.25, 5}, {0, 0, -1});
  ASSERT_EQ(segs.size(), 1u);
  // Diagonal ray through the edge between faces (0,1,2) (z = 0) and
  // (1,3,2) at the point (0.5, 0.5, 0): parity must stay exact.
  segs = cast(kTetra, {0.5 - 1, 0.5 - 1, -1}, {1, 1, 1});
  for (const Segment& s : segs) EXPECT_LT(s.in.t, s.out.t);
  // Through vertex 3 and on to the base's interior.
  segs = cast(kTetra, {-0.1, -0.1, 1.5}, {0.3, 0.3, -1.5});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_NEAR(segs[0].in.point.z, 1, 1e-12);
  EXPECT_NEAR(segs[0].out.point.z, 0, 1e-12);
}

// The watertight test on corners stored as x, y, z arrays (the mesh's leaf
// layout) gives the very same answers as on Vec3 corners: hit or miss and
// t to the bit, on a grid where rays often pass through edges and vertices.
TEST(Polyhedron, WatertightTestSameOnArraysAndVectors) {
  std::mt19937 rng(21);
  std::uniform_int_distribution<int> q(-4, 4);
  std::uniform_real_distribution<double> u(-1, 1);
  int hits = 0;
  for (int i = 0; i < 20000; ++i) {
    auto grid = [&] { return Vec3{q(rng) / 4.0, q(rng) / 4.0, q(rng) / 4.0}; };
    const Vec3 a = grid(), b = grid(), c = grid();
    const Vec3 o = i % 2 ? grid() * 3 : Vec3{3 * u(rng), 3 * u(rng), 3 * u(rng)};
    Vec3 d = i % 3 ? grid() - o : Vec3{u(rng), u(rng), u(rng)};
    if (dot(d, d) == 0) d = {0, 0, 1};
    const detail::WatertightRay ray(o, d);
    const double av[3] = {a.x, a.y, a.z}, bv[3] = {b.x, b.y, b.z}, cv[3] = {c.x, c.y, c.z};
    double t1 = -1, t2 = -2;
    const bool h1 = ray.intersect(a, b, c, t1), h2 = ray.intersect(av, bv, cv, t2);
    ASSERT_EQ(h1, h2) << "triangle " << i;
    if (!h1) continue;
    ++hits;
    EXPECT_EQ(std::bit_cast<uint64_t>(t1), std::bit_cast<uint64_t>(t2)) << "triangle " << i;
  }
  EXPECT_GT(hits, 1000);
}

TEST(Polyhedron, CubeMeshMatchesCubeOnRandomRaysThroughEdges) {
  // A unit cube as 6 quads (fanned into 12 triangles), faces clockwise from
  // outside as OpenSCAD writes them.
  const char* mesh =
      "polyhedron(points = [[0,0,0],[1,0,0],[1,1,0],[0,1,0],[0,0,1],[1,0,1],[1,1,1],[0,1,1]], "
      "faces = [[0,1,2,3],[4,5,1,0],[7,6,5,4],[5,6,2,1],[6,7,3,2],[7,4,0,3]]);";
  const Scene a = Scene::from_string(mesh), b = Scene::from_string("cube(1);");
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> q(0, 8);  // points on a 1/8 grid: many exact edge and diagonal hits
  int non_empty = 0;
  for (int i = 0; i < 4000; ++i) {
    const Vec3 p{q(rng) / 8.0, q(rng) / 8.0, q(rng) / 8.0};
    const Vec3 d{double(q(rng) - 4), double(q(rng) - 4), double(q(rng) - 4)};
    if (dot(d, d) == 0) continue;
    // A ray lying in a face's plane touches the boundary only: the box
    // counts it in, the mesh (by symbolic perturbation) may not. Skip those.
    bool in_face_plane = false;
    for (int k = 0; k < 3; ++k) in_face_plane |= d[k] == 0 && (p[k] == 0 || p[k] == 1);
    if (in_face_plane) continue;
    const Vec3 o = p - d * 3;
    const auto sa = cast(a, o, d), sb = cast(b, o, d);
    ASSERT_EQ(sa.size(), sb.size()) << "ray " << i;
    for (size_t k = 0; k < sa.size(); ++k) {
      EXPECT_NEAR(sa[k].in.t, sb[k].in.t, 1e-12);
      EXPECT_NEAR(sa[k].out.t, sb[k].out.t, 1e-12);
    }
    non_empty += !sa.empty();
  }
  EXPECT_GT(non_empty, 1000);
}

TEST(Transforms, SkewedCube) {
  // x' = x + z: a unit cube sheared into a parallelepiped.
  const std::string s = "multmatrix([[1, 0, 1, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]) cube(1);";
  // At height z = 0.5 the slab spans x in [0.5, 1.5].
  const auto segs = cast(s, {-5, 0.5, 0.5}, {1, 0, 0});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_NEAR(segs[0].in.point.x, 0.5, 1e-14);
  EXPECT_NEAR(segs[0].out.point.x, 1.5, 1e-14);
  // The sheared -x face has normal ∝ (-1, 0, 1).
  expect_vec_near(segs[0].in.normal, normalize(Vec3{-1, 0, 1}), 1e-14);
}

TEST(Transforms, RotateAboutAnAxisAndMirror) {
  auto segs = cast("rotate(a = 90, v = [0, 1, 0]) cylinder(h = 2, r = 0.5);", {-5, 0, 0}, {1, 0, 0});
  ASSERT_EQ(segs.size(), 1u);  // the cylinder now runs along +x from 0 to 2
  EXPECT_NEAR(segs[0].in.point.x, 0, 1e-15);
  EXPECT_NEAR(segs[0].out.point.x, 2, 1e-15);
  segs = cast("mirror([1, 0, 0]) cube([2, 1, 1]);", {-5, 0.5, 0.5}, {1, 0, 0});
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_NEAR(segs[0].in.point.x, -2, 1e-15);
  expect_vec_near(segs[0].in.normal, {-1, 0, 0}, 1e-15);  // mirrored frames keep normals outward
}

}  // namespace
}  // namespace raycast

namespace raycast {
namespace {

// Regression: a cap or clipping plane that lies exactly on the primitive's
// box used to lose its name when rounding put the cap's crossing a hair
// before the box's entry (the span then began "inside", with no surface).
TEST(Primitives, RaysFromOutsideAlwaysEnterAndLeaveBySurfaces) {
  const char* shapes[] = {
      "rotate([10, 20, 30]) cylinder(h = 3, r = 1);",
      "translate([0.3, 0, 0]) rotate([40, 0, 10]) cylinder(h = 2, r1 = 1.5, r2 = 0.5, center = true);",
      "scale([1, 2, 0.5]) quadric(coefficients = [1, 1, 0, 0, 0, 0, 0, 0, -1, 0], bounds = [[-2, -2, 0], [2, "
      "2, 3]]);",
      "rotate([33, 44, 55]) cube([1, 2, 3], center = true);",
      "rotate([70, 0, 20]) torus(R = 2, r = 0.5);",
  };
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const char* text : shapes) {
    const Scene scene = Scene::from_string(text);
    int hits = 0;
    for (int i = 0; i < 20000; ++i) {
      const Vec3 o = normalize(Vec3{u(rng), u(rng), u(rng)}) * 20;
      const Vec3 target{2 * u(rng), 2 * u(rng), 2 * u(rng)};
      for (const Segment& s : cast(scene, o, target - o)) {
        ASSERT_GE(s.in.primitive, 0) << text << " ray " << i;
        ASSERT_GE(s.out.primitive, 0) << text << " ray " << i;
        ++hits;
      }
    }
    EXPECT_GT(hits, 2000) << text;
  }
}

}  // namespace
}  // namespace raycast
