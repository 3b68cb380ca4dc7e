// raycast mass as a user runs it: the JSON contract, errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "support/shell.hpp"

namespace {

using Result = raycast::testing::ShellResult;
using raycast::testing::shell;
const std::string kBinary = raycast::testing::kRaycast;

TEST(MassCli, JsonHasEveryFigure) {
  const Result r = shell("echo 'material(name = \"steel\", density = 7.85) torus(R = 3, r = 1);' | " +
                         kBinary + " mass - --json --tolerance 1e-6");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  const double v = 2 * std::numbers::pi * std::numbers::pi * 3;
  EXPECT_NEAR(j["volume"]["value"].get<double>(), v, 1e-6 * v);
  EXPECT_GT(j["volume"]["error"].get<double>(), 0);
  EXPECT_NEAR(j["mass"]["value"].get<double>(), 7.85 * v, 1e-6 * 7.85 * v);
  EXPECT_EQ(j["centroid"]["value"].size(), 3u);
  EXPECT_EQ(j["centroid"]["error"].size(), 3u);
  const double izz = 7.85 * v * (9 + 0.75);
  EXPECT_NEAR(j["inertia_centroid"]["value"][2][2].get<double>(), izz, 1e-5 * izz);
  EXPECT_NEAR(j["inertia_origin"]["value"][2][2].get<double>(), izz, 1e-5 * izz);
  EXPECT_EQ(j["principal"]["moments"].size(), 3u);
  EXPECT_EQ(j["principal"]["axes"].size(), 3u);
  EXPECT_EQ(j["regions"][0]["name"], "steel");
  EXPECT_TRUE(j["overlaps"].is_array());
  EXPECT_GT(j["rays"].get<uint64_t>(), 1000u);
  EXPECT_GE(j["seconds"].get<double>(), 0);
}

TEST(MassCli, UjointRegionsAndText) {
  const Result r = shell(kBinary + " mass " + RAYCAST_SOURCE_DIR + "/examples/ujoint.csg --tolerance 1e-4");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("steel"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bronze"), std::string::npos);
  EXPECT_EQ(r.out.find("overlap"), std::string::npos);  // the pins have clearance in their holes
}

TEST(MassCli, UnboundedOrOpenIsAnErrorNotANumber) {
  Result r = shell("echo 'halfspace();' | " + kBinary + " mass - 2>&1");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("unbounded"), std::string::npos) << r.out;
  r = shell(
      "echo 'polyhedron(points = [[0,0,0],[1,0,0],[0,1,0],[0,0,1]], faces = [[0,1,2],[0,3,1],[0,2,3]]);' | " +
      kBinary + " mass - 2>&1");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("3 open edges"), std::string::npos) << r.out;
  EXPECT_EQ(shell("echo 'cube(1);' | " + kBinary + " mass - --tolerance 2 2>&1").status, 2);
  EXPECT_EQ(shell("echo 'cube(1);' | " + kBinary + " mass - --resolution 4 --tolerance 1e-3 2>&1").status, 2);
}

}  // namespace
