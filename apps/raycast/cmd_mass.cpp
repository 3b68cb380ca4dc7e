// raycast mass: volume, mass, centre of mass and inertia (like BRL-CAD's gqa).
#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <raycast/mass.hpp>

#include "cli.hpp"
#include "progress.hpp"

namespace raycast::cli {

namespace {

struct MassCliOptions {
  std::string scene;
  int resolution = 0;
  double tolerance = 0;
  int threads = 0;
  double max_seconds = 0;
  int64_t max_rays = 0;
  bool json = false, quiet = false, strict = false;
};

void print_mass(const MassProperties& m, bool json);

MassProperties empty_mass(const MassOptions& mo) {
  MassProperties m;
  m.principal_axes = {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}};
  m.adaptive = mo.resolution == 0;
  m.converged = true;
  m.tolerance = mo.tolerance;
  return m;
}

nlohmann::json matrix_json(const Matrix3& m) {
  return {{m[0][0], m[0][1], m[0][2]}, {m[1][0], m[1][1], m[1][2]}, {m[2][0], m[2][1], m[2][2]}};
}

void run_mass(const MassCliOptions& opt) {
  if (opt.resolution != 0 && opt.tolerance != 0)
    throw UsageError("mass: give --resolution or --tolerance, not both");
  if (opt.resolution < 0 || opt.resolution > 100000)
    throw UsageError("mass: --resolution: expected 1 to 100000");
  if (opt.tolerance != 0 && !(opt.tolerance >= 1e-12 && opt.tolerance < 1))
    throw UsageError("mass: --tolerance: expected a relative error between 1e-12 and 1");
  if (opt.threads < 0) throw UsageError("mass: --threads: expected a positive count");
  if (!(opt.max_seconds >= 0 && std::isfinite(opt.max_seconds)))
    throw UsageError("mass: --max-seconds: expected a positive number of seconds");
  if (opt.max_rays < 0) throw UsageError("mass: --max-rays: expected a positive count");
  if (opt.resolution != 0 && (opt.max_seconds > 0 || opt.max_rays > 0))
    throw UsageError("mass: --max-seconds and --max-rays budget the adaptive integral, not --resolution");
  MassOptions mo;
  mo.resolution = opt.resolution;
  if (opt.tolerance != 0) mo.tolerance = opt.tolerance;
  mo.threads = opt.threads;
  mo.max_seconds = opt.max_seconds;
  mo.max_rays = static_cast<uint64_t>(opt.max_rays);
  mo.cancel = &g_interrupted;
  const Scene scene = load_scene(opt.scene);
  std::optional<ProgressBar> bar;
  bar.emplace("mass", ProgressBar::wanted(opt.quiet || opt.json));
  mo.progress = bar->callback();
  // An empty model (OpenSCAD exports nothing of it; load_scene warned)
  // weighs 0 (issue 23).
  const MassProperties m = scene.bounds().empty ? empty_mass(mo) : mass_properties(scene, mo);
  bar.reset();
  print_mass(m, opt.json);
  if (m.adaptive && !m.converged) {
    const std::string what = fmt::format(
        "mass: the tolerance {:g} was not reached: the largest error is {:.2g} of its figure ({})",
        m.tolerance, m.tolerance_reached,
        m.reason == "ray_budget"    ? "ray_budget: --max-rays ran out"
        : m.reason == "time_budget" ? "time_budget: --max-seconds ran out"
                                    : "precision_floor: rounding at this model's size and distance from the "
                                      "origin, or an integrand no finer sampling resolves");
    if (opt.strict) throw Error(what);
    fmt::print(stderr, "raycast: warning: {}\n", what);
  }
}

void print_mass(const MassProperties& m, bool json) {
  if (json) {
    nlohmann::json j;
    j["volume"] = {{"value", m.volume.value}, {"error", m.volume.error}};
    j["mass"] = {{"value", m.mass.value}, {"error", m.mass.error}};
    j["centroid"] = {{"value", {m.centroid[0].value, m.centroid[1].value, m.centroid[2].value}},
                     {"error", {m.centroid[0].error, m.centroid[1].error, m.centroid[2].error}}};
    j["inertia_centroid"] = {{"value", matrix_json(m.inertia_centroid)}};
    j["inertia_origin"] = {{"value", matrix_json(m.inertia_origin)}};
    nlohmann::json axes = nlohmann::json::array();
    for (const Vec3& a : m.principal_axes) axes.push_back({a.x, a.y, a.z});
    j["principal"] = {{"moments", m.principal_moments}, {"axes", axes}};
    j["regions"] = nlohmann::json::array();
    for (const RegionMass& r : m.regions)
      j["regions"].push_back({{"name", r.name}, {"volume", r.volume.value}, {"mass", r.mass.value}});
    j["overlaps"] = nlohmann::json::array();
    for (const Overlap& o : m.overlaps)
      j["overlaps"].push_back({{"a", o.a}, {"b", o.b}, {"volume", o.volume}});
    if (m.adaptive) {
      j["converged"] = m.converged;
      j["tolerance"] = m.tolerance;
      j["tolerance_reached"] = m.tolerance_reached;
      if (!m.converged) j["reason"] = m.reason;
    }
    j["rays"] = m.rays;
    j["seconds"] = m.seconds;
    fmt::print("{}\n", j.dump(2));
    return;
  }
  auto est = [](const Estimate& e) { return fmt::format("{:.10g} ± {:.2g}", e.value, e.error); };
  fmt::print("volume    {}\n", est(m.volume));
  fmt::print("mass      {}\n", est(m.mass));
  fmt::print("centroid  [{}, {}, {}]\n", est(m.centroid[0]), est(m.centroid[1]), est(m.centroid[2]));
  auto mat = [](const char* title, const Matrix3& t) {
    fmt::print("{}\n", title);
    for (const auto& row : t) fmt::print("  [{:14.8g} {:14.8g} {:14.8g}]\n", row[0], row[1], row[2]);
  };
  mat("inertia about the centroid", m.inertia_centroid);
  mat("inertia about the origin", m.inertia_origin);
  fmt::print("principal moments and axes\n");
  for (int i = 0; i < 3; ++i)
    fmt::print("  {:14.8g}  ({:.6f}, {:.6f}, {:.6f})\n", m.principal_moments[i], m.principal_axes[i].x,
               m.principal_axes[i].y, m.principal_axes[i].z);
  if (m.regions.size() > 1) {
    fmt::print("regions\n");
    for (const RegionMass& r : m.regions)
      fmt::print("  {:<24} volume {:.10g}  mass {:.10g}\n", r.name, r.volume.value, r.mass.value);
  }
  for (const Overlap& o : m.overlaps)
    fmt::print("overlap   {} and {}: volume {:.6g} (counted in both regions' mass)\n", o.a, o.b, o.volume);
  if (m.adaptive) {
    fmt::print("converged {}\n", m.converged ? "true" : "false");
    fmt::print("tolerance {:g}\n", m.tolerance);
    fmt::print("tolerance_reached {:.2g}\n", m.tolerance_reached);
    if (!m.converged) fmt::print("reason    {}\n", m.reason);
  }
  fmt::print("{} rays in {:.3f} s\n", m.rays, m.seconds);
}

}  // namespace

void add_mass_command(CLI::App& app) {
  auto opt = std::make_shared<MassCliOptions>();
  CLI::App* cmd = app.add_subcommand("mass", "Volume, mass, centre of mass and inertia by parallel rays");
  cmd->add_option("scene", opt->scene, "Scene file (- for standard input)")->required();
  cmd->add_option("--resolution", opt->resolution, "A fixed N x N grid of 15x15-point cells");
  cmd->add_option("--tolerance", opt->tolerance,
                  "Refine until every figure's relative error is below this (default 1e-6)");
  cmd->add_option("--threads", opt->threads, "Threads (default: all cores)");
  cmd->add_option(
      "--max-seconds", opt->max_seconds,
      "Stop refining after this many seconds and report the best estimate so far, with its error");
  cmd->add_option("--max-rays", opt->max_rays,
                  "Stop refining after this many rays and report the best estimate so far, with its error");
  cmd->add_flag("--strict,--hardwarnings", opt->strict,
                "A tolerance not reached is an error (exit 1, the figures still printed)");
  cmd->add_flag("--json", opt->json, "Print JSON");
  cmd->add_flag("--quiet", opt->quiet, "No progress indicator");
  cmd->callback([opt] { run_mass(*opt); });
}

}  // namespace raycast::cli
