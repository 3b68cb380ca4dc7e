// raycast terrain as a user runs it: frames and depth maps written, the
// same bytes for any thread count, the benchmark, usage and input errors.
#include <fcntl.h>
#include <gdal.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "io/image.hpp"
#include "support/shell.hpp"

namespace {

using raycast::testing::shell;
using raycast::testing::slurp;
const std::string kBinary = raycast::testing::kRaycast;

std::string tmp(const std::string& name) { return ::testing::TempDir() + "terrain_cli_" + name; }

TEST(TerrainCli, GeneratedFrameDepthAndJson) {
  const std::string png = tmp("g.png"), pfm = tmp("g.pfm");
  const auto r = shell(kBinary + " terrain --generate 128 --seed 4 --size 96x64 --pitch -10 -o " + png +
                       " --depth " + pfm + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["size"][0], 96);
  EXPECT_EQ(j["method"], "voxel-space");
  EXPECT_EQ(j["map"]["samples"][0], 128);
  EXPECT_EQ(j["camera"]["facing"], 90.0);
  const raycast::ImageF img = raycast::read_png(png);
  EXPECT_EQ(img.width, 96);
  EXPECT_EQ(img.height, 64);
  const std::string p = slurp(pfm);
  EXPECT_EQ(p.rfind("Pf\n96 64\n-1", 0), 0u);
  EXPECT_GE(p.size(), 96u * 64u * 4u);
}

TEST(TerrainCli, SameBytesWithOneAndTwoThreads) {
  for (const std::string mode : {"", " --exact"}) {
    const std::string a = tmp("t1.png"), b = tmp("t2.png");
    const std::string cmd = kBinary + " terrain --generate 128 --size 80x60 --facing 60 --roll 4" + mode;
    ASSERT_EQ(shell(cmd + " --threads 1 -o " + a).status, 0);
    ASSERT_EQ(shell(cmd + " --threads 2 -o " + b).status, 0);
    EXPECT_GT(slurp(a).size(), 500u);
    EXPECT_EQ(slurp(a), slurp(b)) << mode;
  }
}

TEST(TerrainCli, BenchmarkMode) {
  const auto r = shell(kBinary + " terrain --generate 128 --size 64x48 --frames 4 --json --threads 2");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames"], 4);
  EXPECT_GT(j["fps"].get<double>(), 0);
  EXPECT_GT(j["memset_ms_per_frame"].get<double>(), 0);
  // --frames is the benchmark: without --json (or --play) it is a usage error.
  EXPECT_EQ(shell(kBinary + " terrain --generate 64 --frames 4 2>/dev/null").status, 2);
}

// The window: a scripted flight of a few frames under Xvfb (skipped where
// there is none). The lock is the one tests/view holds for its X servers,
// so the servers of tests run side by side do not start and stop together.
TEST(TerrainCli, PlayFliesInAWindow) {
  if (shell("command -v xvfb-run >/dev/null && command -v Xvfb >/dev/null").status != 0)
    GTEST_SKIP() << "no Xvfb";
  const int lock = open((::testing::TempDir() + "raycast_xvfb.lock").c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  if (lock >= 0) flock(lock, LOCK_EX);
  const auto r = shell("xvfb-run -a -s '-screen 0 640x480x24' " + kBinary +
                       " terrain --generate 64 --play --frames 5 --json --size 96x64 2>&1");
  if (lock >= 0) close(lock);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_EQ(j["frames"], 5);
  EXPECT_EQ(j["window"], true);
  EXPECT_GT(j["fps"].get<double>(), 0);
}

TEST(TerrainCli, UsageErrorsExitTwo) {
  const std::string base = kBinary + " terrain --generate 64 -o " + tmp("u.png");
  for (const std::string& bad :
       {std::string(" --outside mirror"), std::string(" --size 10"), std::string(" --fov 200"),
        std::string(" --at 1,2"), std::string(" --sun 10"), std::string(" --step 0"), std::string(" --fog maybe"),
        std::string(" --depth d.txt"), std::string(" --pitch 95")}) {
    const auto r = shell(base + bad + " 2>&1");
    EXPECT_EQ(r.status, 2) << bad << ": " << r.out;
    EXPECT_NE(r.out.find("raycast: error: terrain: --"), std::string::npos) << bad << ": " << r.out;
  }
  const auto both = shell(kBinary + " terrain map.png --generate 64 2>&1");
  EXPECT_EQ(both.status, 2) << both.out;
  const auto none = shell(kBinary + " terrain 2>&1");
  EXPECT_EQ(none.status, 2) << none.out;
}

TEST(TerrainCli, InputErrorsExitOneNamingTheFile) {
  const std::string bad = tmp("bad.png");
  std::ofstream(bad) << "not a png";
  const auto r = shell(kBinary + " terrain " + bad + " -o " + tmp("x.png") + " 2>&1");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("raycast: error: " + bad + ": cannot read height map"), std::string::npos) << r.out;
}

TEST(TerrainCli, StrictMakesWarningsErrors) {
  // A PNG map with --cell is fine; a georeferenced one would warn. The
  // generator warns about nothing: --strict passes.
  EXPECT_EQ(shell(kBinary + " terrain --generate 64 --strict -o " + tmp("s.png")).status, 0);
  std::vector<uint8_t> grey(16, 9);
  const std::string map = tmp("m.png");
  raycast::write_png8(map, 4, 4, 1, grey.data());
  const auto ok = shell(kBinary + " terrain " + map + " --cell 2 --strict --at 3,3,20 --pitch -45 -o " +
                        tmp("s2.png") + " --json");
  EXPECT_EQ(ok.status, 0) << ok.out;
  // A GeoTIFF with a nodata sample: filled with a warning, or refused under --strict.
  GDALAllRegister();
  const std::string tif = tmp("hole.tif");
  GDALDatasetH ds = GDALCreate(GDALGetDriverByName("GTiff"), tif.c_str(), 4, 4, 1, GDT_Float32, nullptr);
  ASSERT_NE(ds, nullptr);
  double gt[6] = {0, 10, 0, 40, 0, -10};
  GDALSetGeoTransform(ds, gt);
  GDALRasterBandH band = GDALGetRasterBand(ds, 1);
  GDALSetRasterNoDataValue(band, -5);
  std::vector<float> v(16, 3.0f);
  v[5] = -5;
  ASSERT_EQ(GDALRasterIO(band, GF_Write, 0, 0, 4, 4, v.data(), 4, 4, GDT_Float32, 0, 0), CE_None);
  GDALClose(ds);
  const std::string cmd = kBinary + " terrain " + tif + " --at 15,15,50 --pitch -60 -o " + tmp("h.png");
  const auto warned = shell(cmd + " 2>&1");
  EXPECT_EQ(warned.status, 0) << warned.out;
  EXPECT_NE(warned.out.find("raycast: warning: " + tif + ": 1 nodata sample filled"), std::string::npos)
      << warned.out;
  const auto strict = shell(cmd + " --strict 2>&1");
  EXPECT_EQ(strict.status, 1) << strict.out;
  EXPECT_NE(strict.out.find("raycast: error: " + tif + ": "), std::string::npos) << strict.out;
  EXPECT_NE(strict.out.find("(--strict)"), std::string::npos) << strict.out;
}

}  // namespace
