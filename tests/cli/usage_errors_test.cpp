// Usage errors of every subcommand (issue 28): an unknown option, a missing
// value and a malformed value each name the command, the flag and the
// value, exit 2, and a close misspelling gets the nearest flag.
#include <gtest/gtest.h>

#include <array>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "support/shell.hpp"

namespace {

using raycast::testing::shell;
using Result = raycast::testing::ShellResult;
const std::string kBinary = raycast::testing::kRaycast;
const std::string kScene = std::string(RAYCAST_SOURCE_DIR) + "/examples/ujoint.csg";

// stderr only (stdout dropped).
Result errors(const std::string& args) { return shell(kBinary + " " + args + " 2>&1 >/dev/null"); }

// The commands raycast --help lists.
std::vector<std::string> commands() {
  const Result r = shell(kBinary + " --help");
  std::vector<std::string> out;
  std::istringstream in(r.out.substr(r.out.find("Subcommands:")));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string name;
    if (words >> name) out.push_back(name);
  }
  return out;
}

// A number-valued flag of each command, for a malformed number.
const std::vector<std::array<std::string, 3>> kNumberFlags = {
    {"render", "--fov", "a number"},        {"edges", "--step", "a whole number"},
    {"mass", "--tolerance", "a number"},    {"bench", "--repeat", "a whole number"},
    {"view", "--frames", "a whole number"}, {"maze", "--hfov", "a number"},
    {"terrain", "--pitch", "a number"},     {"volume", "--iso", "a number"},
};

TEST(CliUsage, EveryCommandIsCovered) {
  const std::vector<std::string> listed = commands();
  const std::set<std::string> want = {"query", "info", "render", "edges",   "bench",
                                      "mass",  "view", "maze",   "terrain", "volume"};
  EXPECT_EQ(std::set<std::string>(listed.begin(), listed.end()), want);
}

TEST(CliUsage, UnknownOptionOfEveryCommand) {
  for (const std::string& cmd : commands()) {
    SCOPED_TRACE(cmd);
    Result r = errors(cmd + " " + kScene + " --frobnicate");
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(r.out, "raycast: error: " + cmd + ": unknown option '--frobnicate'\n");
    // One transposition from --json, which every command has.
    r = errors(cmd + " " + kScene + " --jsno");
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(r.out, "raycast: error: " + cmd + ": unknown option '--jsno' (did you mean --json?)\n");
  }
  Result r = errors("render " + kScene + " --fvo 30");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "raycast: error: render: unknown option '--fvo' (did you mean --fov?)\n");
  // Before the scene, with the scene missing: the unknown option is named first.
  r = errors("render --frobnicate=3");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "raycast: error: render: unknown option '--frobnicate'\n");
  // A one-letter name suggests nothing (every other letter is 1 away).
  r = errors("render " + kScene + " -x");
  EXPECT_EQ(r.out, "raycast: error: render: unknown option '-x'\n");
}

TEST(CliUsage, MissingValueOfEveryCommand) {
  for (const std::string& cmd : commands()) {
    SCOPED_TRACE(cmd);
    Result r = errors(cmd + " " + kScene + " --facets");
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(r.out, "raycast: error: " + cmd + ": --facets: missing its value (exact, openscad or auto)\n");
    r = errors(cmd + " " + kScene + " --define --json");
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(r.out, "raycast: error: " + cmd +
                         ": --define: missing its value (NAME=VALUE), found the option '--json'\n");
  }
  Result r = errors("render " + kScene + " --fov");
  EXPECT_EQ(r.out, "raycast: error: render: --fov: missing its value (a number)\n");
  r = errors("render " + kScene + " --facets=");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out,
            "raycast: error: render: --facets: missing its value (exact, openscad or auto) after '='\n");
}

TEST(CliUsage, MalformedValueOfEveryCommand) {
  for (const std::string& cmd : commands()) {
    SCOPED_TRACE(cmd);
    Result r = errors(cmd + " " + kScene + " --facets round");
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(r.out,
              "raycast: error: " + cmd + ": --facets: expected exact, openscad or auto, found 'round'\n");
    r = errors(cmd + " " + kScene + " --facets=exakt");
    EXPECT_EQ(r.out,
              "raycast: error: " + cmd +
                  ": --facets: expected exact, openscad or auto, found 'exakt' (did you mean exact?)\n");
  }
  for (const auto& [cmd, flag, kind] : kNumberFlags) {
    SCOPED_TRACE(cmd);
    const Result r = errors(cmd + " " + kScene + " " + flag + " abc");
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(r.out, "raycast: error: " + cmd + ": " + flag + ": expected " + kind + ", found 'abc'\n");
  }
  Result r = errors("render " + kScene + " --facets=exakt");
  EXPECT_EQ(r.out,
            "raycast: error: render: --facets: expected exact, openscad or auto, found 'exakt' (did you mean "
            "exact?)\n");
  r = errors("render " + kScene + " --threads 2.5");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "raycast: error: render: --threads: expected a whole number, found '2.5'\n");
  r = errors("render " + kScene + " --seed -3");
  EXPECT_EQ(r.out, "raycast: error: render: --seed: expected a whole number, 0 or more, found '-3'\n");
  r = errors("render " + kScene + " --aa fast");
  EXPECT_EQ(r.out, "raycast: error: render: --aa: expected none, grid, jitter or adaptive, found 'fast'\n");
  // The commands' own checks get the command's name in front too.
  r = errors("render " + kScene + " --size 10y10");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "raycast: error: render: --size: expected WIDTHxHEIGHT, found '10y10'\n");
  // A negative number is a value, not an option.
  r = errors("render " + kScene + " --fov -5");
  EXPECT_EQ(r.out, "raycast: error: render: --fov: expected an angle between 0 and 180\n");
}

TEST(CliUsage, CommandsAndArguments) {
  Result r = errors("rendr x.csg");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(
      r.out.rfind("raycast: error: unknown command 'rendr' (did you mean render?); the commands are query, ",
                  0),
      0u)
      << r.out;
  r = errors("--frobnicate");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "raycast: error: unknown option '--frobnicate'\n");
  r = errors("");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out.rfind("raycast: error: a command is required: query, info, render", 0), 0u) << r.out;
  r = errors("render");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "raycast: error: render: missing the SCENE argument (raycast render --help)\n");
  r = errors("render " + kScene + " " + kScene);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "raycast: error: render: unexpected argument '" + kScene + "'\n");
  r = errors("query " + kScene + " --dir 0,0,1");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "raycast: error: query: --origin is required\n");
}

TEST(CliUsage, HelpShowsChoicesAsWords) {
  for (const std::string& cmd : commands()) {
    SCOPED_TRACE(cmd);
    const Result r = shell(kBinary + " " + cmd + " --help");
    EXPECT_EQ(r.status, 0);
    EXPECT_NE(r.out.find("--facets exact|openscad|auto"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("ENUM"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("->"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find(" TEXT"), std::string::npos) << r.out;
  }
  const Result r = shell(kBinary + " render --help");
  EXPECT_NE(r.out.find("--aa none|grid|jitter|adaptive"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("-o,--output FILE"), std::string::npos) << r.out;
}

}  // namespace
