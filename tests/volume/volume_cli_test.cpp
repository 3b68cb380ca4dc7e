// raycast volume as a user runs it: outputs, the JSON contract, usage and
// input errors with their exit codes.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "support/shell.hpp"

namespace {

using raycast::testing::shell;
using raycast::testing::slurp;
const std::string kBinary = raycast::testing::kRaycast;

std::string dir() {
  static const std::string d = [] {
    auto p = std::filesystem::temp_directory_path() / ("raycast_volume_cli_" + std::to_string(getpid()));
    std::filesystem::create_directories(p);
    return p.string();
  }();
  return d;
}

TEST(VolumeCli, PhantomPictureValuesAndJson) {
  const std::string png = dir() + "/p.png", pfm = dir() + "/p.pfm";
  const auto r = shell(kBinary + " volume --phantom 32 --size 40x30 --tf ct-soft -o " + png + " --values " + pfm +
                       " --json --threads 2");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["width"], 40);
  EXPECT_EQ(j["height"], 30);
  EXPECT_GT(j["samples"].get<uint64_t>(), 0u);
  EXPECT_EQ(slurp(png).substr(1, 3), "PNG");
  const std::string values = slurp(pfm);
  EXPECT_EQ(values.rfind("Pf\n40 30\n-1", 0), 0u) << values.substr(0, 20);
  size_t header = 0;
  for (int lines = 0; lines < 3 && header != std::string::npos; ++lines) header = values.find('\n', header) + 1;
  EXPECT_EQ(values.size(), header + 40 * 30 * 4);
}

TEST(VolumeCli, AxisViewSliceAndSaveRoundTrip) {
  const std::string nii = dir() + "/ph.nii.gz";
  ASSERT_EQ(shell(kBinary + " volume --phantom 24 --save-volume " + nii + " --save-type int16").status, 0);
  auto r = shell(kBinary + " volume " + nii + " --mode mip --view y -o " + dir() + "/mip.png --json");
  ASSERT_EQ(r.status, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["width"], 24);  // along j: columns follow k, rows i
  EXPECT_EQ(j["height"], 24);
  r = shell(kBinary + " volume " + nii + " --slice z=0mm --window 100 --level 40 -o " + dir() + "/s.png --json");
  ASSERT_EQ(r.status, 0) << r.out;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["window"], 100.0);
  r = shell(kBinary + " volume " + nii + " --slice k=30 -o " + dir() + "/s.png 2>&1");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("outside the volume"), std::string::npos) << r.out;
}

TEST(VolumeCli, MeasureReportsConvergence) {
  // Inside a box around a lesion of the phantom (ellipsoid 7, at (0, -10, 25) mm).
  std::ofstream(dir() + "/box.csg") << "translate([0, -10, 25]) cube([14, 14, 14], center = true);";
  const auto r = shell(kBinary + " volume --phantom 64 --measure --iso 60 --density 1.9 --json --tolerance 1e-2 --clip " +
                       dir() + "/box.csg");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["converged"].is_boolean());
  EXPECT_EQ(j["tolerance"], 1e-2);
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_GT(j["volume"]["value"].get<double>(), 0);
  EXPECT_GT(j["volume"]["error"].get<double>(), 0);
  EXPECT_NEAR(j["mass"]["value"].get<double>(), 1.9 * j["volume"]["value"].get<double>() / 1000, 1e-9);
}

TEST(VolumeCli, UsageErrorsExitTwo) {
  for (const std::string args : {"--phantom 16 --mode fancy", "--phantom 16 --view w", "--phantom 16 --size 0x4",
                                 "--phantom 16 --slice q=3", "--phantom 16 --mode iso", "--phantom 16 --frames 3",
                                 "", "--phantom 16 --window 10", "--phantom 16 --measure",
                                 "--phantom 16 --camera 1,2,3", "--phantom 16 --camera 1,2,3,1,2,3",
                                 "--phantom 16 --play --slice k=3"}) {
    const auto r = shell(kBinary + " volume " + args + " -o " + dir() + "/u.png 2>&1");
    EXPECT_EQ(r.status, 2) << args << ": " << r.out;
    EXPECT_NE(r.out.find("raycast: error: volume: "), std::string::npos) << args << ": " << r.out;
  }
}

TEST(VolumeCli, InputErrorsExitOne) {
  auto r = shell(kBinary + " volume " + dir() + "/none.nii 2>&1");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("raycast: error: " + dir() + "/none.nii: cannot open"), std::string::npos) << r.out;
  std::ofstream(dir() + "/bad.nrrd") << "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2\n";
  r = shell(kBinary + " volume " + dir() + "/bad.nrrd 2>&1");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("bad.nrrd:4:1: sizes: expected 3 numbers"), std::string::npos) << r.out;
  std::ofstream(dir() + "/bad.json") << "{\"points\": [[0, 1, 0, 0, 5]]}";
  r = shell(kBinary + " volume --phantom 8 --tf " + dir() + "/bad.json -o " + dir() + "/x.png 2>&1");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("/points/0/4"), std::string::npos) << r.out;
  // A warning (a step far coarser than the voxels) is an error under --strict.
  r = shell(kBinary + " volume --phantom 8 --step 100 --strict -o " + dir() + "/x.png 2>&1");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("--strict"), std::string::npos) << r.out;
}

// The shared --camera parser (apps/raycast's parse_camera) names the flag under the command.
TEST(VolumeCli, CameraErrorsNameTheFlag) {
  const auto r = shell(kBinary + " volume --phantom 8 --camera 1,2,x,4,5,6 -o " + dir() + "/c.png 2>&1");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("raycast: error: volume: --camera: expected six numbers"), std::string::npos) << r.out;
  const auto ok = shell(kBinary + " volume --phantom 16 --size 24x24 --camera 0,-400,0,0,0,0 -o " + dir() +
                        "/c.png --json");
  EXPECT_EQ(ok.status, 0) << ok.out;
}

// The window: a few frames of the orbit under Xvfb (skipped where there is
// none), under the lock tests/view holds for its X servers.
TEST(VolumeCli, PlayOrbitsInAWindow) {
  if (shell("command -v xvfb-run >/dev/null && command -v Xvfb >/dev/null").status != 0)
    GTEST_SKIP() << "no Xvfb";
  const int lock = open((::testing::TempDir() + "raycast_xvfb.lock").c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  if (lock >= 0) flock(lock, LOCK_EX);
  const auto r = shell("xvfb-run -a -s '-screen 0 640x480x24' " + kBinary +
                       " volume --phantom 24 --play --frames 4 --json --size 64x48 --threads 2 2>&1");
  if (lock >= 0) close(lock);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_EQ(j["frames"], 4);
  EXPECT_EQ(j["window"], true);
  EXPECT_GT(j["samples"].get<uint64_t>(), 0u);
  EXPECT_GT(j["fps"].get<double>(), 0);
}

}  // namespace
