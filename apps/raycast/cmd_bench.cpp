// raycast bench: how fast a scene loads, casts primary rays and renders.
#include <fmt/format.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <raycast/render.hpp>
#include <thread>

#include "cli.hpp"
#include "progress.hpp"

namespace raycast::cli {

namespace {

struct BenchOptions {
  std::string scene;
  std::string size = "1024x1024";
  int threads = 0, repeat = 3, max_depth = 5;
  bool json = false, quiet = false;
};

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The process's peak resident memory so far, in MiB: /proc/self/status's
// VmHWM (the kernel's high-water mark of the resident set: the heap, the
// program and the shared libraries it touched). -1 where there is none.
double peak_rss_mb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;  // "VmHWM:   1234 kB"
  return -1;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

void run_bench(const BenchOptions& opt) {
  int width = 0, height = 0;
  parse_size(opt.size, width, height);
  if (opt.threads < 0) throw UsageError("--threads: expected a positive count");
  if (opt.repeat < 1 || opt.repeat > 100) throw UsageError("--repeat: expected 1 to 100");
  if (opt.max_depth < 0 || opt.max_depth > 64) throw UsageError("--max-depth: expected 0 to 64");
  const int threads =
      opt.threads > 0 ? opt.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));

  const auto load_start = std::chrono::steady_clock::now();
  const Scene scene = load_scene(opt.scene);
  const double load_s = seconds_since(load_start);
  // The peak once the scene is loaded (before this command's own buffers of
  // a million camera rays and their hits), and at the end.
  const double load_peak_mb = peak_rss_mb();
  const Camera camera = choose_camera(scene, static_cast<double>(width) / height, CameraFlags{});

  // Primary rays, first hit only: the kernel's throughput, the figure Embree
  // and POV-Ray's +Q1 are compared on.
  const std::vector<Ray> rays = camera_rays(camera, width, height);
  std::vector<Hit> hits(rays.size());
  std::vector<double> cast_s;
  size_t hit_count = 0;
  tbb::task_arena arena(threads);
  // Casts and frames as the bar's two halves (a bar on a terminal only: its
  // thread wakes ten times a second, next to nothing against the timings).
  std::optional<ProgressBar> bar;
  bar.emplace("bench", ProgressBar::wanted(opt.quiet || opt.json));
  const double steps = 2.0 * opt.repeat;
  for (int i = 0; i < opt.repeat; ++i) {
    bar->set(i / steps);
    if (g_interrupted) throw Error("interrupted");
    const auto start = std::chrono::steady_clock::now();
    arena.execute([&] { scene.first_hits(rays, hits); });
    cast_s.push_back(seconds_since(start));
  }
  for (const Hit& h : hits) hit_count += h.hit;

  // A whole frame: shading, shadows, reflections and refractions.
  RenderOptions ro;
  ro.width = width;
  ro.height = height;
  ro.camera = camera;
  ro.threads = threads;
  ro.max_depth = opt.max_depth;
  ro.cancel = &g_interrupted;
  std::vector<double> frame_s;
  uint64_t frame_rays = 0;
  for (int i = 0; i < opt.repeat; ++i) {
    if (bar->enabled())
      ro.progress = [&bar, i, steps, repeat = opt.repeat](double f) { bar->set((repeat + i + f) / steps); };
    const RenderResult r = render(scene, ro);
    frame_s.push_back(r.seconds);
    frame_rays = r.rays;
  }

  bar.reset();
  const SceneStats stats = scene.stats();
  const double cast = median(cast_s), frame = median(frame_s);
  const double mrays = static_cast<double>(rays.size()) / cast / 1e6;
  if (opt.json) {
    const nlohmann::json out = {{"scene", opt.scene},
                                {"size", {width, height}},
                                {"threads", threads},
                                {"repeat", opt.repeat},
                                {"primitives", scene.primitive_count()},
                                {"load_ms", load_s * 1e3},
                                {"build_ms", stats.bvh_build_ms},
                                {"primary_seconds", cast},
                                {"primary_mrays_per_s", mrays},
                                {"primary_hit_fraction", static_cast<double>(hit_count) / rays.size()},
                                {"frame_seconds", frame},
                                {"frame_rays", frame_rays},
                                {"frame_mrays_per_s", static_cast<double>(frame_rays) / frame / 1e6},
                                {"max_depth", opt.max_depth},
                                {"load_peak_rss_mb", load_peak_mb},
                                {"peak_rss_mb", peak_rss_mb()}};
    fmt::print("{}\n", out.dump());
    return;
  }
  fmt::print("scene {}: {} primitives, {}x{}, {} threads, median of {}\n", opt.scene, scene.primitive_count(),
             width, height, threads, opt.repeat);
  fmt::print("  load {:.1f} ms (BVH build {:.1f} ms), peak resident memory {:.1f} MiB after it\n",
             load_s * 1e3, stats.bvh_build_ms, load_peak_mb);
  fmt::print("  primary rays (first hit): {:.3f} s, {:.2f} Mrays/s, {:.1f} % hit\n", cast, mrays,
             100.0 * static_cast<double>(hit_count) / static_cast<double>(rays.size()));
  fmt::print("  frame (shading, shadows, depth {}): {:.3f} s, {} rays, {:.2f} Mrays/s\n", opt.max_depth,
             frame, frame_rays, static_cast<double>(frame_rays) / frame / 1e6);
  fmt::print("  peak resident memory {:.1f} MiB\n", peak_rss_mb());
}

}  // namespace

void add_bench_command(CLI::App& app) {
  auto opt = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand("bench", "Time loading, primary rays and a full frame of a scene");
  cmd->add_option("scene", opt->scene, "Scene file (.csg, .nff; - for standard input)")->required();
  cmd->add_option("--size", opt->size, "Image size WIDTHxHEIGHT (default 1024x1024)");
  cmd->add_option("--threads", opt->threads, "Threads (default: all cores)");
  cmd->add_option("--repeat", opt->repeat, "Runs of each part; the median is reported (default 3)");
  cmd->add_option("--max-depth", opt->max_depth, "Reflection/refraction depth of the frame (default 5)");
  cmd->add_flag("--json", opt->json, "Print JSON");
  cmd->add_flag("--quiet", opt->quiet, "No progress bar");
  cmd->callback([opt] { run_bench(*opt); });
}

}  // namespace raycast::cli
