// raycast edges: line drawings of the visible (and hidden) edges, as a
// raster PNG or as lines and elliptic arcs in SVG.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <nlohmann/json.hpp>
#include <raycast/edges.hpp>

#include "cli.hpp"
#include "cli_errors.hpp"

namespace raycast::cli {

namespace {

struct EdgesCliOptions {
  std::string scene, output;
  std::string size = "800x600";
  CameraFlags camera;
  std::string hidden = "none", method = "coherent";
  int step = 0, threads = 0, max_size = 16384;
  double tolerance = 0.5, crease = 20;
  bool verbose = false, json = false;
};

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         std::equal(suffix.rbegin(), suffix.rend(), s.rbegin(),
                    [](char a, char b) { return std::tolower(static_cast<unsigned char>(a)) == b; });
}

void run_edges(const EdgesCliOptions& opt) {
  EdgeOptions eo;
  parse_size(opt.size, eo.width, eo.height);
  CameraFlags camera_flags = opt.camera;
  camera_flags.scene_path = opt.scene;
  check_camera_flags(camera_flags);
  const std::string output = opt.output.empty() ? default_output(opt.scene, ".svg", "edges.svg") : opt.output;
  // Standard output is SVG unless the name says otherwise.
  const bool png = ends_with(output, ".png");
  if (!png && !ends_with(output, ".svg") && output != "-")
    throw UsageError(fmt::format("-o: expected a .svg or .png file, found '{}'", output));
  if (opt.hidden != "none" && opt.hidden != "dashed") throw UsageError("--hidden: expected none or dashed");
  if (opt.hidden == "dashed" && png)
    throw UsageError("--hidden dashed draws hidden edges in SVG only; write a .svg file");
  if (opt.method == "coherent")
    eo.method = EdgeMethod::kCoherent;
  else if (opt.method == "per-pixel")
    eo.method = EdgeMethod::kPerPixel;
  else
    throw UsageError("--method: expected coherent or per-pixel");
  if (opt.step < 0 || opt.step > 4096)
    throw UsageError("--step: expected 1 to 4096 pixels, or 0 (automatic)");
  if (!(opt.tolerance > 0 && opt.tolerance <= 100)) throw UsageError("--tolerance: expected 0 to 100 pixels");
  if (!(opt.crease > 0 && opt.crease <= 180)) throw UsageError("--crease: expected an angle from 0 to 180");
  if (opt.threads < 0) throw UsageError("--threads: expected a positive count");
  if (opt.max_size < 1) throw UsageError("--max-size: expected a positive number of pixels");
  eo.step = opt.step;
  eo.tolerance = opt.tolerance;
  eo.crease_degrees = opt.crease;
  eo.threads = opt.threads;
  eo.max_side = opt.max_size;
  eo.cancel = &g_interrupted;
  eo.hidden = opt.hidden == "dashed";
  eo.vector = !png;  // the raster needs no rays across the edges

  const Scene scene = load_scene(opt.scene, camera_flags.colorscheme);
  eo.camera = choose_camera(scene, static_cast<double>(eo.width) / eo.height, camera_flags);
  const EdgeDrawing d = draw_edges(scene, eo);
  if (png)
    write_edges_png(output, d);
  else
    write_edges_svg(output, d);

  size_t lines = 0, arcs = 0, hidden = 0;
  for (const EdgeElement& e : d.elements) {
    (e.kind == EdgeElement::Kind::kLine ? lines : arcs) += 1;
    hidden += e.hidden ? 1 : 0;
  }
  const EdgeStats& s = d.stats;
  const double ratio = s.rays > 0 ? static_cast<double>(s.pixels) / static_cast<double>(s.rays) : 0;
  if (opt.json) {
    const nlohmann::json j{{"output", output},
                           {"size", {d.width, d.height}},
                           {"method", opt.method},
                           {"rays", s.rays},
                           {"pixels", s.pixels},
                           {"pixels_per_ray", ratio},
                           {"grid_rays", s.grid_rays},
                           {"follow_rays", s.follow_rays},
                           {"refine_rays", s.refine_rays},
                           {"edge_pixels", s.edge_pixels},
                           {"crossings", s.crossings},
                           {"step", s.step},
                           {"polylines", d.polylines.size()},
                           {"lines", lines},
                           {"arcs", arcs},
                           {"hidden", hidden},
                           {"seconds", s.seconds}};
    fmt::print(output == "-" ? stderr : stdout, "{}\n", j.dump());
  } else if (opt.verbose) {
    fmt::print(stderr,
               "raycast: edges {}x{} in {:.3f} s: {} rays for {} pixels ({:.1f} pixels per ray; grid {}, "
               "follow {}, refine {}), {} edge pixels, {} lines, {} arcs ({} hidden) -> {}\n",
               d.width, d.height, s.seconds, s.rays, s.pixels, ratio, s.grid_rays, s.follow_rays,
               s.refine_rays, s.edge_pixels, lines, arcs, hidden, output);
  }
}

}  // namespace

void add_edges_command(CLI::App& app) {
  auto opt = std::make_shared<EdgesCliOptions>();
  CLI::App* cmd =
      app.add_subcommand("edges", "Draw the edges of the solid: SVG lines and arcs, or a PNG raster");
  cmd->add_option("scene", opt->scene, "Scene file (- for standard input)")->required();
  cmd->add_option("-o,--output", opt->output,
                  "Output .svg or .png (- for SVG on standard output; default: SCENE.svg)");
  cmd->add_option("--size", opt->size, "Image size WIDTHxHEIGHT (default 800x600)");
  add_camera_options(cmd, opt->camera, opt->size);
  cmd->add_option("--hidden", opt->hidden, "Hidden edges: none or dashed (SVG; default none)");
  cmd->add_option("--method", opt->method, "coherent (sparse rays, edges followed) or per-pixel");
  cmd->add_option("--step", opt->step,
                  "Coherent: spacing of the sparse rays in pixels (default 0: max(8, size / 128))");
  cmd->add_option("--tolerance", opt->tolerance,
                  "Fitted lines and arcs stay this close to the edge (px, 0.5)");
  cmd->add_option("--crease", opt->crease,
                  "Polyhedron faces meeting at less than this are one smooth surface (degrees, 20)");
  cmd->add_option("--threads", opt->threads, "Threads (default: all cores)");
  cmd->add_option("--max-size", opt->max_size, "Largest width or height accepted (default 16384)");
  cmd->add_flag("--verbose", opt->verbose, "Print a summary on stderr");
  cmd->add_flag("--json", opt->json, "Print a JSON summary");
  // Choices: words in --help, checked before the command runs (cli_errors.hpp).
  choices(cmd->get_option("--projection"),
          {"perspective", "ortho", "p", "o", "orthogonal"});  // OpenSCAD spells them p, o
  choices(cmd->get_option("--hidden"), {"none", "dashed"});
  choices(cmd->get_option("--method"), {"coherent", "per-pixel"});
  cmd->callback([opt] { run_edges(*opt); });
}

}  // namespace raycast::cli
