// The raycast binary as a user runs it: exit codes, messages, outputs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "support/shell.hpp"

namespace {

using Result = raycast::testing::ShellResult;
using raycast::testing::shell;
const std::string kBinary = raycast::testing::kRaycast;

// stdout and stderr together
Result run(const std::string& args) { return shell(kBinary + " " + args + " 2>&1"); }
// stdout only
Result run_stdout(const std::string& args) { return shell(kBinary + " " + args + " 2>/dev/null"); }

const std::string kExamples = std::string(RAYCAST_SOURCE_DIR) + "/examples/";

std::string temp_scene(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(Cli, QueryUjointJson) {
  // Up through the lower yoke's arm at x = 3.5: the arm (-3 .. -0.6), the
  // pin of the cross in the hole (-0.5 .. 0.5), the arm again (0.6 .. 1.5).
  const Result r = run_stdout("query " + kExamples + "ujoint.csg --origin 3.5,0,-20 --dir 0,0,1 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  const auto& segs = j["segments"];
  ASSERT_EQ(segs.size(), 3u);
  const double want[3][2] = {{-3, -0.6}, {-0.5, 0.5}, {0.6, 1.5}};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(segs[i]["in"]["point"][2].get<double>(), want[i][0], 1e-12);
    EXPECT_NEAR(segs[i]["out"]["point"][2].get<double>(), want[i][1], 1e-12);
    EXPECT_NEAR(segs[i]["t_in"].get<double>(), want[i][0] + 20, 1e-12);
    EXPECT_NEAR(segs[i]["thickness"].get<double>(), want[i][1] - want[i][0], 1e-12);
  }
  EXPECT_EQ(segs[0]["material"], "steel");
  EXPECT_EQ(segs[1]["material"], "bronze");
  EXPECT_EQ(segs[0]["in"]["type"], "cube");
  EXPECT_EQ(segs[0]["in"]["face"], "-z");
  EXPECT_NEAR(segs[0]["in"]["normal"][2].get<double>(), -1, 1e-15);
  EXPECT_EQ(segs[1]["in"]["type"], "cylinder");
  EXPECT_EQ(j["ray"]["dir"][2], 1.0);
}

TEST(Cli, QueryAlongThePinAndTextOutput) {
  const Result r = run_stdout("query " + kExamples + "ujoint.csg --origin -20,0,0 --dir 2,0,0");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("1 segment"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("t 8 .. 12"), std::string::npos) << r.out;    // t in units of |dir| = 2
  EXPECT_NE(r.out.find("thickness 8"), std::string::npos) << r.out;  // distance
  EXPECT_NE(r.out.find("material bronze"), std::string::npos);
}

TEST(Cli, QueryAcrossEveryPrimitive) {
  // examples/primitives.csg along x at y = 0.2, z = 0: each primitive's chord.
  const Result r = run_stdout("query " + kExamples + "primitives.csg --origin -10,0.2,0 --dir 1,0,0 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto segs = nlohmann::json::parse(r.out)["segments"];
  const double sphere = std::sqrt(1.8 * 1.8 - 0.04), cone = std::sqrt(1 - 0.04);
  const double torus_in = std::sqrt(1 - 0.04), torus_out = std::sqrt(4 - 0.04), bowl = std::sqrt(1.5 - 0.04);
  const double want[7][2] = {{-1.5, 1.5},
                             {5 - sphere, 5 + sphere},
                             {10 - cone, 10 + cone},
                             {15 - torus_out, 15 - torus_in},
                             {15 + torus_in, 15 + torus_out},
                             {20 - bowl, 20 + bowl},
                             {25, 25.8}};
  ASSERT_EQ(segs.size(), 7u) << r.out;
  for (int i = 0; i < 7; ++i) {
    EXPECT_NEAR(segs[i]["in"]["point"][0].get<double>(), want[i][0], 1e-12) << i;
    EXPECT_NEAR(segs[i]["out"]["point"][0].get<double>(), want[i][1], 1e-12) << i;
  }
  EXPECT_EQ(segs[3]["in"]["type"], "torus");
  EXPECT_EQ(segs[6]["in"]["type"], "polyhedron");
}

TEST(Cli, InfoUjoint) {
  const Result r = run_stdout("info " + kExamples + "ujoint.csg --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["primitives"]["cube"], 7);
  EXPECT_EQ(j["primitives"]["cylinder"], 10);
  EXPECT_EQ(j["primitive_count"], 17);
  EXPECT_EQ(j["nodes"]["difference"], 2);
  EXPECT_EQ(j["depth"], 8);
  const double want[2][3] = {{-4, -4, -12}, {4, 4, 12}};
  for (int k = 0; k < 2; ++k)
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(j["bounds"][k][a].get<double>(), want[k][a], 1e-7);
  EXPECT_EQ(j["regions"].size(), 2u);
}

TEST(Cli, InfoOnEveryExample) {
  for (const char* name : {"ujoint.csg", "primitives.csg", "drilled_plate.csg"}) {
    const Result r = run_stdout(std::string("info ") + kExamples + name + " --json");
    ASSERT_EQ(r.status, 0) << name << r.out;
    EXPECT_TRUE(nlohmann::json::accept(r.out)) << name;
  }
  // The plate: 40 x 30 x 6.
  const auto j = nlohmann::json::parse(run_stdout("info " + kExamples + "drilled_plate.csg --json").out);
  EXPECT_NEAR(j["bounds"][1][0].get<double>(), 40, 1e-7);
}

TEST(Cli, InfoCountsOpenMeshEdges) {
  // A tetrahedron missing one face: its three edges are open.
  const std::string path = temp_scene(
      "open.csg",
      "polyhedron(points = [[0,0,0],[1,0,0],[0,1,0],[0,0,1]], faces = [[0,1,2],[0,3,1],[0,2,3]]);");
  const auto j = nlohmann::json::parse(run_stdout("info " + path + " --json").out);
  EXPECT_EQ(j["open_edges"], 3);
  const auto closed = nlohmann::json::parse(run_stdout("info " + kExamples + "primitives.csg --json").out);
  EXPECT_EQ(closed["open_edges"], 0);
}

TEST(Cli, EveryExampleInTheSceneLanguageDocLoads) {
  // docs/scene-language.md shows these files verbatim.
  const std::filesystem::path dir = std::string(RAYCAST_SOURCE_DIR) + "/tests/data/doc_examples";
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".csg") continue;
    const Result r = run("info " + entry.path().string());
    EXPECT_EQ(r.status, 0) << entry.path() << "\n" << r.out;
    ++count;
  }
  EXPECT_GE(count, 20);
  // The doc's error examples give exactly the message it shows.
  int errors = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir / "errors")) {
    if (entry.path().extension() != ".csg") continue;
    std::ifstream in(std::filesystem::path(entry.path()).replace_extension(".err"));
    std::stringstream want;
    want << in.rdbuf();
    const Result r = shell("cd " + (dir / "errors").string() + " && " + kBinary + " info " +
                           entry.path().filename().string() + " 2>&1");
    EXPECT_EQ(r.status, 1);
    EXPECT_EQ(r.out, want.str());
    ++errors;
  }
  EXPECT_GE(errors, 3);
}

TEST(Cli, UnboundedSceneBounds) {
  const std::string path = temp_scene("half.csg", "halfspace(normal = [0, 0, 1]);");
  const auto j = nlohmann::json::parse(run_stdout("info " + path + " --json").out);
  EXPECT_EQ(j["bounded"], false);
  EXPECT_TRUE(j["bounds"][0][0].is_null());
}

TEST(Cli, BadSceneExitsOneWithLocation) {
  const std::string path = temp_scene("bad.csg", "union() {\n  cube(1);\n  spher(2);\n}\n");
  const Result r = run("info " + path);
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.out, "raycast: error: " + path + ":3:3: unknown node 'spher'\n");
}

TEST(Cli, MissingFileExitsOne) {
  const Result r = run("info /nonexistent.csg");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.out.rfind("raycast: error: /nonexistent.csg: cannot open file", 0), 0u) << r.out;
}

// A directory is refused by name (its "size" is no file's), and a pipe,
// which has no size, is read to its end.
TEST(Cli, DirectoryIsRefusedAndAPipeIsRead) {
  const std::string dir = ::testing::TempDir() + "/a_directory.csg";
  std::filesystem::create_directories(dir);
  const Result r = run("info " + dir);
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.out, "raycast: error: " + dir + ": cannot read file: it is a directory\n");
  // The same report but for its first line, which names the file.
  auto after_first_line = [](const std::string& s) { return s.substr(s.find('\n')); };
  const Result piped = shell("cat " + kExamples + "ujoint.csg | " + kBinary + " info /dev/stdin 2>&1");
  EXPECT_EQ(piped.status, 0) << piped.out;
  EXPECT_EQ(after_first_line(piped.out), after_first_line(run("info " + kExamples + "ujoint.csg").out));
}

TEST(Cli, BadUsageExitsTwo) {
  EXPECT_EQ(run("").status, 2);
  EXPECT_EQ(run("frobnicate").status, 2);
  EXPECT_EQ(run("query " + kExamples + "ujoint.csg --origin 0,0,0").status, 2);  // --dir missing
  const Result bad_vec = run("query " + kExamples + "ujoint.csg --origin 0,0 --dir 1,0,0");
  EXPECT_EQ(bad_vec.status, 2);
  EXPECT_NE(bad_vec.out.find("--origin: expected three finite numbers"), std::string::npos) << bad_vec.out;
  EXPECT_EQ(run("query " + kExamples + "ujoint.csg --origin 0,0,nan --dir 1,0,0").status, 2);
  EXPECT_EQ(run("query " + kExamples + "ujoint.csg --origin 0,0,0 --dir 0,0,0").status, 2);
  EXPECT_EQ(run("info --no-such-flag x.csg").status, 2);
}

TEST(Cli, HelpAndVersionExitZero) {
  EXPECT_EQ(run("--help").status, 0);
  EXPECT_EQ(run("--version").status, 0);
  EXPECT_EQ(run("query --help").status, 0);
}

TEST(Cli, SceneFromStandardInput) {
  const Result r = shell("echo 'sphere(1);' | " + kBinary + " query - --origin -5,0,0 --dir 1,0,0 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(nlohmann::json::parse(r.out)["segments"].size(), 1u);
}

}  // namespace
