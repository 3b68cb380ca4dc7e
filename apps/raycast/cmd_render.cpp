// raycast render: shaded pictures, with depth, normal and id maps.
#include <fmt/format.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <raycast/render.hpp>

#include "cli.hpp"
#include "cli_errors.hpp"
#include "progress.hpp"

namespace raycast::cli {

namespace {

struct RenderCliOptions {
  std::string scene, output, depth, normals, ids, aovs;
  std::string size = "800x600";
  CameraFlags camera;
  std::string shadows = "on", aa = "none";
  int max_depth = 3, samples = 4, threads = 0, max_size = 16384;
  uint64_t seed = 0;
  bool verbose = false, json = false, quiet = false;
};

void run_render(const RenderCliOptions& opt) {
  RenderOptions ro;
  parse_size(opt.size, ro.width, ro.height);
  if (opt.shadows != "on" && opt.shadows != "off") throw UsageError("--shadows: expected on or off");
  ro.shadows = opt.shadows == "on";
  if (opt.aa == "none")
    ro.aa = AntiAliasing::kNone;
  else if (opt.aa == "grid")
    ro.aa = AntiAliasing::kGrid;
  else if (opt.aa == "jitter")
    ro.aa = AntiAliasing::kJitter;
  else if (opt.aa == "adaptive")
    ro.aa = AntiAliasing::kAdaptive;
  else
    throw UsageError("--aa: expected none, grid, jitter or adaptive");
  CameraFlags camera_flags = opt.camera;
  camera_flags.scene_path = opt.scene;
  check_camera_flags(camera_flags);
  if (opt.samples < 1 || opt.samples > 1024) throw UsageError("--samples: expected 1 to 1024");
  if (opt.max_depth < 0 || opt.max_depth > 64) throw UsageError("--max-depth: expected 0 to 64");
  if (opt.threads < 0) throw UsageError("--threads: expected a positive count");
  if (opt.max_size < 1) throw UsageError("--max-size: expected a positive number of pixels");
  ro.max_side = opt.max_size;
  ro.cancel = &g_interrupted;
  ro.max_depth = opt.max_depth;
  ro.samples = opt.samples;
  ro.threads = opt.threads;
  ro.seed = opt.seed;
  const std::string output = opt.output.empty() ? default_output(opt.scene, ".png", "out.png") : opt.output;
  const bool exr_color = is_exr_path(output);
  if (!opt.aovs.empty() && !is_exr_path(opt.aovs))
    throw UsageError(fmt::format("--aovs: expected an OpenEXR file name (.exr), found '{}'", opt.aovs));
  const bool aovs = !opt.aovs.empty();
  ro.want_depth = !opt.depth.empty() || aovs || exr_color;  // an EXR's alpha is the depth's coverage
  ro.want_normals = !opt.normals.empty() || aovs;
  ro.want_ids = !opt.ids.empty() || aovs;
  ro.srgb8 = !exr_color && !aovs;  // 8-bit sRGB codes are enough for a PNG

  // --threads holds for the whole command: loading (the BVH builds) and
  // writing (the PNG's compression) as well as the render.
  std::optional<tbb::global_control> limit;
  if (opt.threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, opt.threads);
  using Clock = std::chrono::steady_clock;
  const auto load_start = Clock::now();
  const Scene scene = load_scene(opt.scene, camera_flags.colorscheme);
  const double load_s = std::chrono::duration<double>(Clock::now() - load_start).count();
  ro.camera = choose_camera(scene, static_cast<double>(ro.width) / ro.height, camera_flags);

  std::optional<ProgressBar> bar;
  bar.emplace("render", ProgressBar::wanted(opt.quiet || opt.json));
  ro.progress = bar->callback();
  const RenderResult result = render(scene, ro);
  bar.reset();

  const auto write_start = Clock::now();
  if (exr_color)
    write_color_exr(output, result);
  else
    write_color_png(output, result);
  if (aovs) write_aovs(opt.aovs, result);
  const double write_s = std::chrono::duration<double>(Clock::now() - write_start).count();
  double depth_scale = 0;
  if (!opt.depth.empty()) depth_scale = write_depth(opt.depth, result);
  if (!opt.normals.empty()) write_normals(opt.normals, result);
  if (!opt.ids.empty()) write_ids(opt.ids, result);

  const double rate = result.seconds > 0 ? result.rays / result.seconds : 0;
  if (opt.json) {
    nlohmann::json j{{"output", output},        {"size", {result.width, result.height}},
                     {"rays", result.rays},     {"primary_rays", result.primary_rays},
                     {"rays_per_second", rate}, {"seconds", result.seconds},
                     {"threads", ro.threads}};
    if (!opt.depth.empty()) j["depth_scale"] = depth_scale;
    fmt::print(output == "-" ? stderr : stdout, "{}\n", j.dump());
  } else if (opt.verbose) {
    fmt::print(stderr, "raycast: {}x{} in {:.3f} s: {} rays ({} primary), {:.2f} Mrays/s -> {}\n",
               result.width, result.height, result.seconds, result.rays, result.primary_rays, rate / 1e6,
               output);
    fmt::print(stderr, "raycast: scene loaded in {:.3f} s, picture written in {:.3f} s\n", load_s, write_s);
    if (!opt.depth.empty() && depth_scale != 1)
      fmt::print(stderr, "raycast: depth PNG: distance = code x {:.9g} (0 = no hit)\n", depth_scale);
  }
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto opt = std::make_shared<RenderCliOptions>();
  CLI::App* cmd =
      app.add_subcommand("render", "Render a shaded picture (PNG), optionally depth/normal/id maps");
  cmd->add_option("scene", opt->scene, "Scene file (- for standard input)")->required();
  cmd->add_option("-o,--output", opt->output,
                  "Output picture: .png (- for standard output; default: SCENE.png) or .exr (linear RGBA)");
  cmd->add_option("--size", opt->size, "Image size WIDTHxHEIGHT (default 800x600)");
  add_camera_options(cmd, opt->camera, opt->size);
  cmd->add_option("--shadows", opt->shadows, "on or off (default on)");
  cmd->add_option("--max-depth", opt->max_depth, "Reflection/refraction bounces (default 3)");
  cmd->add_option("--aa", opt->aa, "Anti-aliasing: none, grid, jitter or adaptive");
  cmd->add_option("--samples", opt->samples, "Rays per pixel for anti-aliasing (default 4)");
  cmd->add_option("--depth", opt->depth, "Write a depth map (.pfm or .exr float, or .png 16-bit)");
  cmd->add_option("--normals", opt->normals, "Write a normal map (.png, .pfm or .exr)");
  cmd->add_option("--ids", opt->ids, "Write the visible surfaces' ids (.png colours, or .exr uint32)");
  cmd->add_option("--aovs", opt->aovs, "Write colour, depth, normals and ids as parts of one OpenEXR file");
  cmd->add_option("--threads", opt->threads, "Threads (default: all cores)");
  cmd->add_option("--max-size", opt->max_size, "Largest width or height accepted (default 16384)");
  cmd->add_option("--seed", opt->seed, "Seed for jittered sampling");
  cmd->add_flag("--verbose", opt->verbose, "Print a summary on stderr");
  cmd->add_flag("--json", opt->json, "Print a JSON summary");
  cmd->add_flag("--quiet", opt->quiet, "No progress bar");
  // Choices: words in --help, checked before the command runs (cli_errors.hpp).
  choices(cmd->get_option("--projection"),
          {"perspective", "ortho", "p", "o", "orthogonal"});  // OpenSCAD spells them p, o
  choices(cmd->get_option("--shadows"), {"on", "off"});
  choices(cmd->get_option("--aa"), {"none", "grid", "jitter", "adaptive"});
  cmd->callback([opt] { run_render(*opt); });
}

}  // namespace raycast::cli
