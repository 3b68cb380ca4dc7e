// raycast info: what a scene holds.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "cli.hpp"

namespace raycast::cli {

namespace {

struct InfoOptions {
  std::string scene;
  bool json = false;
};

// Named materials, each once (color() makes unnamed variants).
std::vector<std::string> material_names(const Scene& scene) {
  std::vector<std::string> names;
  for (const Material& m : scene.materials())
    if (!m.name.empty() && std::find(names.begin(), names.end(), m.name) == names.end())
      names.push_back(m.name);
  return names;
}

void run_info(const InfoOptions& opt) {
  const Scene scene = load_scene(opt.scene);
  const SceneStats stats = scene.stats();
  const Bounds bounds = scene.bounds();
  if (opt.json) {
    nlohmann::json out;
    out["nodes"] = stats.nodes;
    out["primitives"] = stats.primitives;
    out["primitive_count"] = scene.primitive_count();
    out["depth"] = stats.depth;
    out["csg_nodes"] = stats.csg_nodes;
    out["csg_depth"] = stats.csg_depth;
    out["open_edges"] = stats.open_edges;
    auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
    if (bounds.empty)
      out["bounds"] = nullptr;
    else
      out["bounds"] = {{num(bounds.lo.x), num(bounds.lo.y), num(bounds.lo.z)},
                       {num(bounds.hi.x), num(bounds.hi.y), num(bounds.hi.z)}};
    out["bounded"] = bounds.bounded;
    out["regions"] = scene.regions();
    out["materials"] = material_names(scene);
    out["lights"] = scene.lights().size();
    out["camera"] = scene.camera().present;
    fmt::print("{}\n", out.dump(2));
    return;
  }
  fmt::print("scene {}\n", opt.scene);
  fmt::print("  nodes:");
  for (const auto& [name, n] : stats.nodes) fmt::print(" {} {}", name, n);
  fmt::print("\n  primitives: {} (", scene.primitive_count());
  bool first = true;
  for (const auto& [name, n] : stats.primitives) {
    fmt::print("{}{} {}", first ? "" : ", ", name, n);
    first = false;
  }
  fmt::print(")\n  tree depth: {} (simplified CSG tree: {} nodes, depth {})\n", stats.depth, stats.csg_nodes,
             stats.csg_depth);
  if (bounds.empty)
    fmt::print("  bounds: empty\n");
  else
    fmt::print("  bounds: [{:.6g}, {:.6g}, {:.6g}] .. [{:.6g}, {:.6g}, {:.6g}]{}\n", bounds.lo.x, bounds.lo.y,
               bounds.lo.z, bounds.hi.x, bounds.hi.y, bounds.hi.z, bounds.bounded ? "" : " (unbounded)");
  if (stats.open_edges > 0)
    fmt::print("  open meshes: {} edges are not closed (inside and outside are ambiguous)\n",
               stats.open_edges);
  const std::vector<std::string> materials = material_names(scene);
  fmt::print("  regions: {}\n  materials: {}{}\n  lights: {}  camera: {}\n", scene.regions().size(),
             materials.empty() ? "none named" : "", fmt::join(materials, ", "), scene.lights().size(),
             scene.camera().present ? "yes" : "no");
}

}  // namespace

void add_info_command(CLI::App& app) {
  auto opt = std::make_shared<InfoOptions>();
  CLI::App* cmd =
      app.add_subcommand("info", "Count a scene's nodes and primitives, give its depth and bounds");
  cmd->add_option("scene", opt->scene, "Scene file (- for standard input)")->required();
  cmd->add_flag("--json", opt->json, "Print JSON");
  cmd->callback([opt] { run_info(*opt); });
}

}  // namespace raycast::cli
