#include "math/transform.hpp"

#include <gtest/gtest.h>

#include <random>

namespace raycast {
namespace {

void expect_near(const Vec3& a, const Vec3& b, double tol = 1e-12) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(Transform, PointsMoveDirectionsDoNot) {
  const Mat4 t = Mat4::translate({1, 2, 3});
  expect_near(t.point({1, 1, 1}), {2, 3, 4});
  expect_near(t.direction({1, 1, 1}), {1, 1, 1});
}

TEST(Transform, RotationsAreRightHandedAndExactAtQuarterTurns) {
  const Mat4 rz = Mat4::rotate(90, {0, 0, 1});
  EXPECT_EQ(rz.point({1, 0, 0}), (Vec3{0, 1, 0}));  // exact, not 6e-17
  expect_near(Mat4::rotate(90, {1, 0, 0}).point({0, 1, 0}), {0, 0, 1});
  expect_near(Mat4::rotate(90, {0, 1, 0}).point({0, 0, 1}), {1, 0, 0});
  expect_near(Mat4::rotate(120, {1, 1, 1}).point({1, 0, 0}), {0, 1, 0});  // axis permutation
  expect_near(Mat4::rotate(30, {0, 0, 2}).point({1, 0, 0}), {std::sqrt(3.0) / 2, 0.5, 0});
}

TEST(Transform, RotateXyzIsXThenYThenZ) {
  // OpenSCAD's order: about x first (y goes to z), then about z (z stays).
  const Mat4 r = Mat4::rotate_xyz({90, 0, 90});
  expect_near(r.point({0, 1, 0}), {0, 0, 1});
  expect_near(r.point({1, 0, 0}), {0, 1, 0});
  const Mat4 manual = Mat4::rotate(90, {0, 0, 1}) * Mat4::rotate(90, {1, 0, 0});
  expect_near(r.point({0.3, -0.2, 0.7}), manual.point({0.3, -0.2, 0.7}));
}

TEST(Transform, MirrorReflectsThroughPlane) {
  const Mat4 m = Mat4::mirror({1, 1, 0});
  expect_near(m.point({1, 1, 5}), {-1, -1, 5});
  expect_near(m.point({1, -1, 0}), {1, -1, 0});
  EXPECT_NEAR(m.determinant3(), -1, 1e-15);
}

TEST(Transform, ShearAndScale) {
  expect_near(Mat4::shear(0.5, 0, 0, 0, 0, 0).point({0, 2, 0}), {1, 2, 0});
  expect_near(Mat4::scale({2, 3, 4}).point({1, 1, 1}), {2, 3, 4});
}

TEST(Transform, InverseOfRandomAffineMaps) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int i = 0; i < 200; ++i) {
    Mat4 m;
    for (auto& row : m.m)
      for (double& v : row) v = u(rng);
    const auto inv = m.inverse();
    ASSERT_TRUE(inv.has_value());
    const Vec3 p{u(rng), u(rng), u(rng)};
    expect_near(inv->point(m.point(p)), p, 1e-9);
  }
}

TEST(Transform, SingularAndTinyMatrices) {
  EXPECT_FALSE(Mat4::scale({1, 0, 1}).inverse().has_value());
  Mat4 flat = Mat4::identity();
  flat.m[2] = {1, 1, 0, 0};  // z' = x + y: rank 2
  flat.m[0] = {1, 1, 0, 0};
  EXPECT_FALSE(flat.inverse().has_value());
  // A uniformly tiny scale is not singular: the test is scale-free.
  EXPECT_TRUE(Mat4::scale({1e-6, 1e-6, 1e-6}).inverse().has_value());
}

TEST(Transform, NormalsTransformByInverseTranspose) {
  // A plane x + y = 0 under a non-uniform scale: its normal is not M·n.
  const Mat4 m = Mat4::scale({2, 1, 1});
  const Transform xf{m, *m.inverse()};
  const Vec3 n = xf.normal_to_world(normalize(Vec3{1, 1, 0}));
  // Tangent (1,-1,0) maps to (2,-1,0); the normal must stay perpendicular.
  EXPECT_NEAR(dot(n, m.direction({1, -1, 0})), 0, 1e-15);
  EXPECT_NEAR(length(n), 1, 1e-15);
}

}  // namespace
}  // namespace raycast
