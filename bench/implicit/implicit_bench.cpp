// Time per ray of implicit solids (issue 22): for fields of growing tape
// length, the spans of a fixed, seeded set of rays aimed at the solid
// (about half of them hit), through the public Scene API, one thread.
// Prints one line per case: name, tape length, rays, ns per ray, M rays/s.
//
//   build/raycast_implicit_bench [--rays N] [--only NAME]
//
// Two families: an expression sphere sqrt(x²+y²+z²) - 1 with k no-op terms
// "+ 0*sin(x*j)" (a longer tape, the same solid; the cells' interval bounds
// stay those of the sphere since 0·anything has no gradient), and a smooth
// union of k spheres in a row (field nodes: a proven bound 1, sphere
// tracing). Measured with std::chrono (steady_clock), best of 3 passes.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "raycast/scene.hpp"
#include "scene/scene_impl.hpp"

namespace {

using raycast::Ray;
using raycast::Scene;
using raycast::Vec3;

struct Case {
  std::string name, text;
  double reach;  // the rays start this far from the origin and aim within `aim` of it
  double aim;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  out.push_back({"sphere (analytic)", "sphere(1);", 4, 1.2});
  for (int k : {0, 4, 16, 64, 256}) {
    std::string f = "sqrt(x^2 + y^2 + z^2) - 1";
    for (int j = 1; j <= k; ++j) f += " + 0*sin(x*" + std::to_string(j) + ")";
    out.push_back({"expression sphere +" + std::to_string(k) + " terms",
                   "implicit(f = \"" + f + "\", bounds = [[-1.5,-1.5,-1.5],[1.5,1.5,1.5]]);", 4, 1.2});
  }
  out.push_back({"expression torus", R"(implicit(f = "(sqrt(x^2 + y^2) - 1)^2 + z^2 - 0.4^2", bounds = [[-1.5,-1.5,-0.5],[1.5,1.5,0.5]]);)", 4, 1.4});
  out.push_back({"field torus (round(0) torus)", "round(0) torus(R = 1, r = 0.4);", 4, 1.4});
  for (int k : {1, 2, 4, 8, 16, 32}) {
    std::string s = "smooth_union(r = 0.3) {";
    for (int j = 0; j < k; ++j) s += " translate([" + std::to_string(j * 1.5 - (k - 1) * 0.75) + ", 0, 0]) sphere(1);";
    s += " }";
    out.push_back({"smooth union of " + std::to_string(k) + " spheres", s, 4 + k * 0.75, 1.2 + k * 0.4});
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int rays = 20000;
  std::string only;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--rays") && i + 1 < argc) {
      rays = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--only") && i + 1 < argc) {
      only = argv[++i];
    } else {
      std::fprintf(stderr, "usage: raycast_implicit_bench [--rays N] [--only NAME]\n");
      return 64;
    }
  }
  std::printf("| case | tape length | rays | ns per ray | M rays/s |\n|---|---:|---:|---:|---:|\n");
  for (const Case& c : cases()) {
    if (!only.empty() && c.name.find(only) == std::string::npos) continue;
    const auto impl = raycast::build_scene(c.text, "bench.csg");
    const Scene scene = Scene::from_string(c.text, "bench.csg");
    size_t tape = 0;
    for (const auto& t : impl->tree.fields) tape += t.size();
    std::mt19937 rng(22);
    std::normal_distribution<double> g(0, 1);
    std::uniform_real_distribution<double> u(-1, 1);
    std::vector<Ray> batch;
    for (int i = 0; i < rays; ++i) {
      Vec3 o{g(rng), g(rng), g(rng)};
      o = o * (c.reach / length(o));
      const Vec3 target{c.aim * u(rng), c.aim * u(rng), 0.5 * c.aim * u(rng)};
      batch.push_back(Ray{o, target - o});
    }
    double best = 1e300;
    size_t spans = 0;
    for (int pass = 0; pass < 3; ++pass) {
      spans = 0;
      const auto t0 = std::chrono::steady_clock::now();
      for (const Ray& r : batch) spans += scene.segments(r).size();
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      best = std::min(best, s);
    }
    std::printf("| %s | %zu | %d | %.0f | %.3f |\n", c.name.c_str(), tape, rays, best / rays * 1e9,
                rays / best * 1e-6);
    std::fflush(stdout);
    (void)spans;
  }
  return 0;
}
