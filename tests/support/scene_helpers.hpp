// Small helpers shared by the tests.
#pragma once

#include <gtest/gtest.h>

#include <raycast/scene.hpp>
#include <string>
#include <vector>

namespace raycast::testing {

inline std::vector<Segment> cast(const Scene& scene, Vec3 origin, Vec3 dir) {
  return scene.segments(Ray{origin, dir});
}

inline std::vector<Segment> cast(const std::string& text, Vec3 origin, Vec3 dir) {
  return cast(Scene::from_string(text, "test.csg"), origin, dir);
}

inline void expect_vec_near(const Vec3& a, const Vec3& b, double tol) {
  EXPECT_NEAR(a.x, b.x, tol) << "x";
  EXPECT_NEAR(a.y, b.y, tol) << "y";
  EXPECT_NEAR(a.z, b.z, tol) << "z";
}

/// The error message a bad scene gives, or "" when it loads.
inline std::string load_error(const std::string& text) {
  try {
    Scene::from_string(text, "bad.csg");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace raycast::testing
