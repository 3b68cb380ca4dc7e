// The C++ side of bench/python/bench_python.py: the same rays through the
// library's batch API (Scene::first_hits, Scene::segments), timed here, so
// the Python module's overhead is the difference.
//   raycast_batch_cast SCENE RAYS.f64 REPEAT   (RAYS.f64: N x 6 float64, native order)
// Prints JSON: rays, best seconds of first_hits and of segments, and a
// checksum of the hits (the count and the sum of t over hits).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <raycast/scene.hpp>
#include <vector>

int main(int argc, char** argv) {
  if (argc != 4) {
    fmt::print(stderr, "usage: raycast_batch_cast SCENE RAYS.f64 REPEAT\n");
    return 2;
  }
  try {
    const raycast::Scene scene = raycast::Scene::load_file(argv[1]);
    std::ifstream in(argv[2], std::ios::binary | std::ios::ate);
    const auto bytes = static_cast<size_t>(in.tellg());
    std::vector<double> raw(bytes / sizeof(double));
    in.seekg(0);
    in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size() * sizeof(double)));
    std::vector<raycast::Ray> rays(raw.size() / 6);
    for (size_t i = 0; i < rays.size(); ++i) {
      rays[i].origin = {raw[6 * i], raw[6 * i + 1], raw[6 * i + 2]};
      rays[i].dir = {raw[6 * i + 3], raw[6 * i + 4], raw[6 * i + 5]};
    }
    const int repeat = std::max(1, std::atoi(argv[3]));
    using Clock = std::chrono::steady_clock;
    std::vector<raycast::Hit> hits(rays.size());
    double best_hits = 1e300, best_segments = 1e300;
    std::vector<raycast::Segment> segs;
    std::vector<size_t> offsets;
    for (int r = 0; r < repeat; ++r) {
      auto t0 = Clock::now();
      scene.first_hits(rays, hits);
      best_hits = std::min(best_hits, std::chrono::duration<double>(Clock::now() - t0).count());
      t0 = Clock::now();
      scene.segments(rays, segs, offsets);
      best_segments = std::min(best_segments, std::chrono::duration<double>(Clock::now() - t0).count());
    }
    size_t count = 0;
    double sum = 0;
    for (const raycast::Hit& h : hits)
      if (h.hit && h.surface.primitive >= 0) ++count, sum += h.surface.t;
    fmt::print("{{\"rays\": {}, \"first_hits_s\": {}, \"segments_s\": {}, \"hits\": {}, \"t_sum\": {}}}\n",
               rays.size(), best_hits, best_segments, count, sum);
  } catch (const std::exception& e) {
    fmt::print(stderr, "raycast_batch_cast: {}\n", e.what());
    return 1;
  }
  return 0;
}
