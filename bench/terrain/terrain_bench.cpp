// Terrain measurements (bench/terrain/run.sh runs them):
//   terrain_bench error   — the column method's depth error against exact mode
//                           at several step settings, pitch 0, with pictures
//   terrain_bench scaling — exact mode's rays per second on maps of 512² to
//                           8192² samples covering the same ground
// Uses the public API only (raycast/terrain.hpp).
#include <fmt/format.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <raycast/terrain.hpp>
#include <string>
#include <vector>

namespace {

using namespace raycast;

// Side by side: the exact frame, the column frame, and where their depths
// differ by more than 1 % (red: the column method nearer, blue: farther,
// yellow: terrain in one and sky in the other).
TerrainFrame side_by_side(const TerrainFrame& exact, const TerrainFrame& column) {
  TerrainFrame out;
  out.width = exact.width * 3;
  out.height = exact.height;
  out.rgba.resize(static_cast<size_t>(out.width) * out.height);
  for (int r = 0; r < exact.height; ++r)
    for (int c = 0; c < exact.width; ++c) {
      const size_t at = static_cast<size_t>(r) * exact.width + c;
      const size_t row = static_cast<size_t>(r) * out.width;
      out.rgba[row + c] = exact.rgba[at];
      out.rgba[row + exact.width + c] = column.rgba[at];
      const float a = exact.depth[at], b = column.depth[at];
      uint32_t diff = 0xFF202020u;
      if (std::isfinite(a) != std::isfinite(b))
        diff = 0xFF00E0FFu;  // yellow (R, G in the low bytes)
      else if (std::isfinite(a) && std::abs(b - a) > 0.01 * a)
        diff = b < a ? 0xFF2020FFu : 0xFFFF6020u;
      out.rgba[row + 2 * exact.width + c] = diff;
    }
  return out;
}

int error_table(const std::string& picture_prefix) {
  struct Setting {
    double step, lod;
  };
  const std::vector<Setting> settings{{0.25, 0.0005}, {0.5, 0.001}, {1, 0.002}, {1, 0.004}, {1, 0.008},
                                      {1, 0.012},     {1, 0.016},   {1, 0.03},  {2, 0.016}, {4, 0.03}};
  fmt::print(
      "| map | step (cells) | lod | mean depth error | 99th percentile | pixels differing (>1 % or hit/miss) "
      "| hit/miss only |\n");
  fmt::print("|---|---|---|---|---|---|---|\n");
  for (const uint64_t seed : {1u, 2u, 3u}) {
    const Terrain t = Terrain::generate(1024, seed, 1.0);
    TerrainCamera cam;
    const double ground = t.height_at(512, 40);
    cam.position = {512, 40, ground + 0.3 * (t.info().max_height - t.info().min_height)};
    cam.heading_deg = 90;
    cam.pitch_deg = 0;
    TerrainRenderOptions o;
    o.width = 480;
    o.height = 270;
    o.want_depth = true;
    o.fog = true;
    o.method = TerrainMethod::kExact;
    const TerrainFrame exact = t.render(cam, o);
    o.method = TerrainMethod::kVoxelSpace;
    for (const Setting& s : settings) {
      o.step = s.step;
      o.lod = s.lod;
      const TerrainFrame col = t.render(cam, o);
      std::vector<double> rel;
      size_t differ = 0, hit_miss = 0;
      for (size_t i = 0; i < exact.depth.size(); ++i) {
        const float a = exact.depth[i], b = col.depth[i];
        if (std::isfinite(a) != std::isfinite(b)) {
          ++differ, ++hit_miss;
          continue;
        }
        if (!std::isfinite(a)) continue;
        const double e = std::abs(static_cast<double>(b) - a) / a;
        rel.push_back(e);
        differ += e > 0.01;
      }
      std::sort(rel.begin(), rel.end());
      double mean = 0;
      for (double e : rel) mean += e;
      mean /= std::max<size_t>(1, rel.size());
      const double p99 = rel.empty() ? 0 : rel[std::min(rel.size() - 1, rel.size() * 99 / 100)];
      const double n = static_cast<double>(exact.depth.size());
      fmt::print("| seed {} | {} | {} | {:.2f} % | {:.2f} % | {:.2f} % | {:.2f} % |\n", seed, s.step, s.lod,
                 100 * mean, 100 * p99, 100 * differ / n, 100 * hit_miss / n);
      if (!picture_prefix.empty() && seed == 1)
        write_terrain_png(fmt::format("{}-step{}-lod{}.png", picture_prefix, s.step, s.lod),
                          side_by_side(exact, col));
    }
  }
  return 0;
}

int scaling(int frames) {
  // The same 8192 m square at every size (cell = 8192 m / side), the same eye.
  const double extent = 8192;
  fmt::print(
      "| map side | cell (m) | Mrays/s | ns per ray | ns per ray / log2(side) | blocks visited per ray | "
      "visits / log2(side) |\n"
      "|---|---|---|---|---|---|---|\n");
  for (int side : {512, 1024, 2048, 4096, 8192}) {
    const Terrain t = Terrain::generate(side, 11, extent / side);
    TerrainCamera cam;
    cam.position = {0.5 * extent, 0.1 * extent, 0.6 * t.info().max_height + 0.4 * t.info().min_height};
    cam.position.z = std::max(cam.position.z, t.height_at(cam.position.x, cam.position.y) + 50);
    cam.heading_deg = 80;
    cam.pitch_deg = -8;
    TerrainRenderOptions o;
    o.width = 640;
    o.height = 360;
    o.method = TerrainMethod::kExact;
    o.shadows = false;  // primary rays alone
    TerrainFrame f;
    t.render(cam, o, f);  // builds the max mipmap
    double seconds = 0;
    uint64_t rays = 0, visits = 0;
    for (int k = 0; k < frames; ++k) {
      t.render(cam, o, f);
      seconds += f.seconds;
      rays += f.rays;
      visits += f.visits;
    }
    const double ns = 1e9 * seconds / static_cast<double>(rays);
    const double per_ray = static_cast<double>(visits) / static_cast<double>(rays);
    fmt::print("| {} | {:.3f} | {:.2f} | {:.0f} | {:.1f} | {:.1f} | {:.2f} |\n", side, extent / side,
               rays / seconds / 1e6, ns, ns / std::log2(side), per_ray, per_ray / std::log2(side));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string what = argc > 1 ? argv[1] : "";
  const int threads = argc > 3 ? std::atoi(argv[3]) : 2;
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  if (what == "error") return error_table(argc > 2 ? argv[2] : "");
  if (what == "scaling") return scaling(argc > 2 ? std::atoi(argv[2]) : 3);
  fmt::print(stderr, "usage: terrain_bench error [PICTURE_PREFIX [THREADS]] | scaling [FRAMES [THREADS]]\n");
  return 2;
}
