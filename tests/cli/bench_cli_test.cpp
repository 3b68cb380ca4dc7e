// raycast bench --json: the memory figures (issue 24), checked against the
// kernel's own account of the process (wait4's ru_maxrss) and against the
// memory a scene must take.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "support/shell.hpp"

namespace {

struct BenchRun {
  int status = -1;
  std::string out;
  double maxrss_mb = 0;  // the kernel's peak resident set of the process
};

// Runs raycast with `args` (no shell in between), collecting stdout and
// the process's resource usage.
BenchRun run_bench(const std::vector<std::string>& args) {
  int fds[2];
  if (pipe(fds) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(fds[1], 1);
    close(fds[0]);
    close(fds[1]);
    std::vector<char*> argv;
    std::string binary = raycast::testing::kRaycast;
    argv.push_back(binary.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(binary.c_str(), argv.data());
    _exit(127);
  }
  close(fds[1]);
  BenchRun r;
  std::array<char, 4096> buf;
  ssize_t n;
  while ((n = read(fds[0], buf.data(), buf.size())) > 0) r.out.append(buf.data(), static_cast<size_t>(n));
  close(fds[0]);
  int st = 0;
  rusage usage{};
  wait4(pid, &st, 0, &usage);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.maxrss_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;  // KiB on Linux
  return r;
}

std::string spheres_scene(const std::string& name, int count) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream out(path);
  std::mt19937 rng(24);
  std::uniform_real_distribution<double> u(-50, 50);
  out << "union() {\n";
  for (int i = 0; i < count; ++i) out << "translate([" << u(rng) << ", " << u(rng) << ", " << u(rng) << "]) sphere(0.5);\n";
  out << "}\n";
  return path;
}

nlohmann::json bench_json(const std::string& scene, BenchRun& run) {
  run = run_bench({"bench", scene, "--size", "32x32", "--repeat", "1", "--max-depth", "0", "--threads", "1", "--json"});
  EXPECT_EQ(run.status, 0) << run.out;
  return nlohmann::json::parse(run.out);
}

TEST(BenchCli, PeakRssIsTheKernelsHighWaterMark) {
  BenchRun run;
  const nlohmann::json j = bench_json(spheres_scene("bench_rss_small.csg", 10), run);
  ASSERT_TRUE(j.contains("peak_rss_mb")) << run.out;
  ASSERT_TRUE(j.contains("load_peak_rss_mb")) << run.out;
  const double peak = j["peak_rss_mb"].get<double>(), load_peak = j["load_peak_rss_mb"].get<double>();
  EXPECT_GT(load_peak, 0);
  EXPECT_LE(load_peak, peak);
  // Read just before the JSON is printed: the process can only grow a
  // little after it (printing), so the kernel's figure at exit is at least
  // this and not much more.
  EXPECT_LE(peak, run.maxrss_mb + 1e-9);
  EXPECT_GE(peak, 0.9 * run.maxrss_mb - 1.0);
}

TEST(BenchCli, LoadPeakGrowsWithTheScene) {
  // 40,000 spheres take at least their primitives' memory (well over 100
  // bytes each): the load's peak must show it.
  BenchRun small_run, big_run;
  const nlohmann::json small = bench_json(spheres_scene("bench_rss_10.csg", 10), small_run);
  const nlohmann::json big = bench_json(spheres_scene("bench_rss_40000.csg", 40000), big_run);
  EXPECT_EQ(big["primitives"].get<int>(), 40000);
  EXPECT_GT(big["load_peak_rss_mb"].get<double>() - small["load_peak_rss_mb"].get<double>(),
            40000 * 100.0 / (1024 * 1024));
}

}  // namespace
