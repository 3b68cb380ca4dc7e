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

// The adaptive result's keys (../shared/CONVENTIONS.md): converged, tolerance,
// tolerance_reached; reason only when not converged.
TEST(MassCli, ConvergenceKeysInJsonAndText) {
  Result r =
      shell("echo 'torus(R = 3, r = 1);' | " + kBinary + " mass - --json --tolerance 1e-10 --threads 2");
  ASSERT_EQ(r.status, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["converged"], true);
  EXPECT_EQ(j["tolerance"].get<double>(), 1e-10);
  EXPECT_LE(j["tolerance_reached"].get<double>(), 1e-10);
  EXPECT_GT(j["tolerance_reached"].get<double>(), 0);
  EXPECT_FALSE(j.contains("reason"));
  const double v = 2 * std::numbers::pi * std::numbers::pi * 3;
  EXPECT_LE(std::fabs(j["volume"]["value"].get<double>() - v), j["volume"]["error"].get<double>());
  r = shell("echo 'sphere(1);' | " + kBinary + " mass - --tolerance 1e-8 2>&1");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("converged true"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tolerance_reached"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("warning"), std::string::npos) << r.out;
  // A fixed grid has no tolerance: no such keys.
  r = shell("echo 'sphere(1);' | " + kBinary + " mass - --json --resolution 4");
  ASSERT_EQ(r.status, 0) << r.out;
  j = nlohmann::json::parse(r.out);
  for (const char* key : {"converged", "tolerance", "tolerance_reached", "reason"})
    EXPECT_FALSE(j.contains(key)) << key;
}

TEST(MassCli, UnreachableToleranceWarnsAndStrictFails) {
  const std::string far =
      "echo 'translate([1e6, 1e6, 1e6]) sphere(1);' | " + kBinary + " mass - --tolerance 1e-12";
  Result r = shell(far + " --json 2>/dev/null");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["converged"], false);
  EXPECT_EQ(j["reason"], "precision_floor");
  EXPECT_GT(j["tolerance_reached"].get<double>(), 1e-12);
  r = shell(far + " 2>&1 >/dev/null");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("raycast: warning: mass: the tolerance 1e-12 was not reached"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("precision_floor"), std::string::npos) << r.out;
  // --strict: exit 1, the figures still printed on stdout.
  r = shell(far + " --strict 2>/dev/null");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("volume"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("converged false"), std::string::npos) << r.out;
  r = shell(far + " --hardwarnings 2>&1 >/dev/null");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("raycast: error: mass:"), std::string::npos) << r.out;
}

TEST(MassCli, BudgetsAndTheirUsage) {
  Result r = shell("echo 'rotate([20, 30, 40]) torus(R = 2.5, r = 0.8);' | " + kBinary +
                   " mass - --json --tolerance 1e-10 --max-rays 20000 2>/dev/null");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["converged"], false);
  EXPECT_EQ(j["reason"], "ray_budget");
  const double v = 2 * std::numbers::pi * std::numbers::pi * 2.5 * 0.64;
  EXPECT_LE(std::fabs(j["volume"]["value"].get<double>() - v), j["volume"]["error"].get<double>());
  for (const char* bad :
       {"--max-seconds -1", "--max-rays -5", "--resolution 4 --max-rays 100", "--max-seconds x"}) {
    r = shell("echo 'cube(1);' | " + kBinary + " mass - " + bad + " 2>&1");
    EXPECT_EQ(r.status, 2) << bad << ": " << r.out;
  }
  r = shell("echo 'cube(1);' | " + kBinary + " mass - --max-rays -5 2>&1");
  EXPECT_NE(r.out.find("raycast: error: mass: --max-rays"), std::string::npos) << r.out;
}

}  // namespace
