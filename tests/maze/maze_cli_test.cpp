// raycast maze as a user runs it: columns as JSON, depth maps, the
// benchmark mode, exit codes and messages.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "support/shell.hpp"

namespace {

using raycast::testing::shell;
using raycast::testing::slurp;
const std::string kBinary = raycast::testing::kRaycast;
const std::string kLevel = std::string(RAYCAST_SOURCE_DIR) + "/examples/maze/level.txt";
const std::string kTiled = std::string(RAYCAST_SOURCE_DIR) + "/examples/maze/level.tmj";

TEST(MazeCli, JsonColumnsNameTheFirstWallOfEveryColumn) {
  // From (5.5, 7.5) facing +x: the door of (9, 7), its panel on x = 9.5.
  const auto r = shell(kBinary + " maze " + kLevel + " --size 64x40 --at 5.5,7.5 --facing 0 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["columns"].size(), 64u);
  const auto& c = j["columns"][31];
  EXPECT_EQ(c["cell"], nlohmann::json::array({9, 7}));
  EXPECT_EQ(c["side"], "door");
  EXPECT_EQ(c["distance"].get<double>(), 4.0);
  // camera_x = 2 (31 + 0.5) / 64 - 1, plane = (0, tan 33°): u = 0.5 + 4 camera_x tan 33°.
  const double cx = 2 * 31.5 / 64 - 1;
  EXPECT_NEAR(c["u"].get<double>(), 0.5 + 4 * cx * std::tan(33 * std::numbers::pi / 180), 1e-12);
  EXPECT_TRUE(c["behind"].empty());
  for (const auto& col : j["columns"]) {
    ASSERT_TRUE(col["cell"].is_array());
    EXPECT_GT(col["distance"].get<double>(), 0);
  }
}

TEST(MazeCli, LowWallsListTheWallsBehind) {
  // From (11.5, 2.5) facing +y: the low stone walls (height 0.35) of row 4, the metal block behind.
  const auto r = shell(kBinary + " maze " + kLevel + " --size 32x24 --at 14.5,2.5 --facing 90 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  const auto& c = j["columns"][16];
  EXPECT_EQ(c["cell"], nlohmann::json::array({14, 4}));
  EXPECT_EQ(c["side"], "y");
  EXPECT_DOUBLE_EQ(c["distance"].get<double>(), 1.5);
  ASSERT_FALSE(c["behind"].empty());
  EXPECT_EQ(c["behind"][0]["cell"], nlohmann::json::array({14, 5}));  // the tall metal block L
}

TEST(MazeCli, DepthIsAlongThePixelsRay) {
  const std::string depth = ::testing::TempDir() + "maze_depth.pfm";
  const std::string png = ::testing::TempDir() + "maze_frame.png";
  const auto r = shell(kBinary + " maze " + kLevel + " --size 40x30 --at 5.5,7.5 --facing 0 -o " + png +
                       " --depth " + depth + " 2>&1");
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string pfm = slurp(depth);
  const std::string header = "Pf\n40 30\n-1.0\n";
  ASSERT_EQ(pfm.substr(0, header.size()), header);
  ASSERT_EQ(pfm.size(), header.size() + 40 * 30 * 4);
  // Row 0 of the file is the bottom row. Pixel (19, 14) (from the top): the door at t = 4.
  auto at = [&](int x, int y_top) {
    float v;
    std::memcpy(&v, pfm.data() + header.size() + 4 * ((29 - y_top) * 40 + x), 4);
    return v;
  };
  const double k = std::tan(33 * std::numbers::pi / 180), f = 20 / k;
  const double cx = 2 * 19.5 / 40 - 1, s = (15 - 14.5) / f;
  EXPECT_NEAR(at(19, 14), 4 * std::sqrt(1 + cx * cx * k * k + s * s), 1e-5);
  EXPECT_EQ(slurp(png).substr(1, 3), "PNG");
}

TEST(MazeCli, TiledAndTextLevelsGiveTheSamePicture) {
  const std::string a = ::testing::TempDir() + "maze_text.png", b = ::testing::TempDir() + "maze_tiled.png";
  ASSERT_EQ(shell(kBinary + " maze " + kLevel + " --size 96x64 --pitch 8 -o " + a).status, 0);
  ASSERT_EQ(shell(kBinary + " maze " + kTiled + " --size 96x64 --pitch 8 -o " + b).status, 0);
  EXPECT_EQ(slurp(a), slurp(b));
  EXPECT_GT(slurp(a).size(), 1000u);
}

TEST(MazeCli, StrictTurnsWarningsIntoErrors) {
  const std::string map = ::testing::TempDir() + "maze_unused.txt";
  std::ofstream(map) << "###\n#.#\n###\n---\nZ texture=wood\n";
  auto r = shell(kBinary + " maze " + map + " -o /dev/null 2>&1");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("raycast: warning: " + map + ":5:1: 'Z' is described but not used"), std::string::npos) << r.out;
  r = shell(kBinary + " maze " + map + " -o /dev/null --quiet 2>&1");
  EXPECT_EQ(r.out, "");
  r = shell(kBinary + " maze " + map + " -o /dev/null --strict 2>&1");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("raycast: error: " + map + ":5:1: 'Z' is described but not used in the map (--strict)"),
            std::string::npos)
      << r.out;
}

TEST(MazeCli, BenchmarkMode) {
  const auto r = shell(kBinary + " maze " + kLevel + " --size 64x48 --frames 4 --json --threads 2");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames"], 4);
  EXPECT_GT(j["fps"].get<double>(), 0);
  EXPECT_NEAR(j["ms_per_frame"].get<double>(), 1e3 * j["seconds"].get<double>() / 4, 1e-9);
  EXPECT_GT(j["fill_ms"].get<double>(), 0);
}

TEST(MazeCli, UsageAndInputErrors) {
  struct Case {
    std::string args;
    int status;
    std::string message;
  };
  const std::string bad = ::testing::TempDir() + "maze_bad.txt";
  std::ofstream(bad) << "###\n#.#\n###\n---\n# hieght=1\n";
  const Case cases[] = {
      {"maze " + kLevel + " --size 0x10", 2, "raycast: error: maze: --size"},
      {"maze " + kLevel + " --at 0.5,0.5", 2, "raycast: error: maze: --at: 0.5,0.5 is inside a wall"},
      {"maze " + kLevel + " --at 40,1", 2, "raycast: error: maze: --at: 40,1 is outside"},
      {"maze " + kLevel + " --at 1", 2, "raycast: error: maze: --at: expected two finite numbers"},
      {"maze " + kLevel + " --hfov 180", 2, "raycast: error: maze: --hfov"},
      {"maze " + kLevel + " --pitch 90", 2, "raycast: error: maze: --pitch"},
      {"maze", 2, "raycast: error: maze: a MAP file is required"},
      {"maze " + bad, 1, "raycast: error: " + bad + ":5:3: unknown key 'hieght'"},
      {"maze /nonexistent/map.txt", 1, "raycast: error: /nonexistent/map.txt: cannot read"},
  };
  for (const Case& c : cases) {
    const auto r = shell(kBinary + " " + c.args + " -o /dev/null 2>&1");
    EXPECT_EQ(r.status, c.status) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << c.args << "\n" << r.out;
  }
}

}  // namespace
