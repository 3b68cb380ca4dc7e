// Kernel micro benchmarks (issue 2): the cost of one ray query per primitive
// and for a few CSG scenes, through the internal allocation-free evaluator
// (CsgEvaluator on the scene's CsgTree) and through the public Scene API.
//
// Every case is one scene, built from scene-language text on first use, with
// a fixed, seeded set of rays aimed around the object so that roughly half of
// them hit. One benchmark iteration is one ray, so the reported time is the
// time per ray and items_per_second is rays per second.
//
// Extra flag (taken out before Google Benchmark sees the arguments):
//   --fixed_iterations=N  run every benchmark for exactly N iterations (rays),
//                         which makes instruction counts under callgrind
//                         repeatable.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "csg/csg_tree.hpp"
#include "raycast/scene.hpp"
#include "scene/scene_impl.hpp"

namespace {

using raycast::CsgEvaluator;
using raycast::Ray;
using raycast::RayD;
using raycast::Scene;
using raycast::Span;
using raycast::SpanList;
using raycast::Vec3;

constexpr size_t kRayCount = 4096;  // a power of two: the ray index wraps with a mask
constexpr uint64_t kSeed = 0x5eed'2024'0002ULL;

// The transform every single-primitive case sits under: rotate, non-uniform
// scale and translate, so that the ray really goes through the local frame.
constexpr const char* kTransform = "translate([0.7, -1.3, 2.1]) rotate([25, -40, 65]) scale([1.3, 0.8, 1.1])";
const Vec3 kTranslation{0.7, -1.3, 2.1};

// A small deterministic generator (splitmix64), so the ray set is the same
// with every standard library.
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  uint64_t next() {
    uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  // Uniform in [-1, 1).
  double symmetric() { return 2 * uniform() - 1; }
  Vec3 unit_vector() {
    for (;;) {
      const Vec3 v{symmetric(), symmetric(), symmetric()};
      const double len2 = dot(v, v);
      if (len2 > 1e-6 && len2 <= 1) return v / std::sqrt(len2);
    }
  }

 private:
  uint64_t state_;
};

// ---------------------------------------------------------------------------
// Scene texts.

std::string fmt_vec(const Vec3& v) {
  std::ostringstream s;
  s.precision(17);
  s << '[' << v.x << ", " << v.y << ", " << v.z << ']';
  return s.str();
}

// A closed mesh as a polyhedron(...) node.
std::string polyhedron_text(const std::vector<Vec3>& points,
                            const std::vector<std::array<uint32_t, 3>>& faces) {
  std::ostringstream s;
  s << "polyhedron(points = [";
  for (size_t i = 0; i < points.size(); ++i) s << (i ? ", " : "") << fmt_vec(points[i]);
  s << "], faces = [";
  for (size_t i = 0; i < faces.size(); ++i)
    s << (i ? ", " : "") << '[' << faces[i][0] << ", " << faces[i][1] << ", " << faces[i][2] << ']';
  s << "]);";
  return s.str();
}

// The icosahedron, written out: 12 vertices (0, ±1, ±φ) and cyclic
// permutations, 20 faces.
constexpr double kPhi = 1.6180339887498949;
const std::vector<Vec3> kIcosahedronPoints = {
    {-1, kPhi, 0},  {1, kPhi, 0},  {-1, -kPhi, 0}, {1, -kPhi, 0}, {0, -1, kPhi},  {0, 1, kPhi},
    {0, -1, -kPhi}, {0, 1, -kPhi}, {kPhi, 0, -1},  {kPhi, 0, 1},  {-kPhi, 0, -1}, {-kPhi, 0, 1},
};
const std::vector<std::array<uint32_t, 3>> kIcosahedronFaces = {
    {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
    {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
    {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1},
};

// A tessellated unit sphere: the icosahedron subdivided `levels` times
// (20·4^levels triangles), vertices pushed out to radius 1.
std::string icosphere_text(int levels) {
  std::vector<Vec3> points;
  for (const Vec3& p : kIcosahedronPoints) points.push_back(normalize(p));
  std::vector<std::array<uint32_t, 3>> faces = kIcosahedronFaces;
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> midpoints;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      const auto key = std::minmax(a, b);
      auto [it, inserted] = midpoints.try_emplace(key, static_cast<uint32_t>(points.size()));
      if (inserted) points.push_back(normalize(points[a] + points[b]));
      return it->second;
    };
    std::vector<std::array<uint32_t, 3>> next;
    next.reserve(faces.size() * 4);
    for (const auto& f : faces) {
      const uint32_t ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]), ca = midpoint(f[2], f[0]);
      next.push_back({f[0], ab, ca});
      next.push_back({f[1], bc, ab});
      next.push_back({f[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    faces = std::move(next);
  }
  return polyhedron_text(points, faces);
}

// 100 spheres of radius 0.5..1 at seeded positions in a 10-unit cube.
std::string sphere_union_text() {
  Rng rng(kSeed ^ 100);
  std::ostringstream s;
  s.precision(17);
  s << "union() {\n";
  for (int i = 0; i < 100; ++i) {
    const Vec3 c{5 * rng.symmetric(), 5 * rng.symmetric(), 5 * rng.symmetric()};
    s << "  translate(" << fmt_vec(c) << ") sphere(r = " << 0.5 + 0.5 * rng.uniform() << ");\n";
  }
  s << "}\n";
  return s.str();
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "primitives_bench: cannot open %s\n", path.c_str());
    std::exit(1);
  }
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct CaseSpec {
  const char* name;
  std::function<std::string()> text;
};

std::string transformed(const std::string& primitive) { return std::string(kTransform) + " " + primitive; }

const std::vector<CaseSpec>& case_specs() {
  static const std::vector<CaseSpec> specs = {
      {"cube", [] { return transformed("cube([2, 1.5, 1], center = true);"); }},
      {"sphere", [] { return transformed("sphere(r = 1);"); }},
      {"cylinder", [] { return transformed("cylinder(h = 2, r = 0.8, center = true);"); }},
      {"cone", [] { return transformed("cylinder(h = 2, r1 = 1, r2 = 0, center = true);"); }},
      {"torus", [] { return transformed("torus(R = 1.5, r = 0.5);"); }},
      {"halfspace", [] { return transformed("halfspace(normal = [0, 0, 1], offset = 0);"); }},
      {"quadric",
       [] {
         return transformed(
             "quadric(coefficients = [1, 1, 0, 0, 0, 0, 0, 0, -1, 0], bounds = [[-1.5, -1.5, 0], [1.5, 1.5, "
             "2]]);");
       }},
      {"icosahedron", [] { return transformed(polyhedron_text(kIcosahedronPoints, kIcosahedronFaces)); }},
      {"sphere_mesh_5k", [] { return transformed(icosphere_text(4)); }},
      {"csg_drilled_cube",
       [] {
         return transformed(
             "difference() { cube(2, center = true); cylinder(h = 3, r = 0.6, center = true); }");
       }},
      {"csg_ujoint", [] { return read_file(std::string(RAYCAST_SOURCE_DIR) + "/examples/ujoint.csg"); }},
      {"csg_union_100_spheres", [] { return sphere_union_text(); }},
  };
  return specs;
}

// ---------------------------------------------------------------------------
// Fixtures: a scene and its ray set, built on first use (so that a filtered
// run, e.g. under callgrind, builds only what it measures).

struct Fixture {
  explicit Fixture(Scene s) : scene(std::move(s)) {}
  Scene scene;
  std::vector<Ray> rays;
  std::vector<RayD> rays_internal;
  double hit_fraction = 0;
  double spans_per_ray = 0;
  double spread = 0;  // target spread the calibration chose
};

// Rays from a sphere of radius 3·r around `center` towards targets uniform
// in a cube of half-size spread·r around `center`. Origins inside the solid
// (only a half-space has any) are drawn again.
void make_rays(const raycast::CsgTree& tree, const Vec3& center, double r, double spread,
               std::vector<Ray>& rays) {
  Rng rng(kSeed);
  CsgEvaluator eval;
  Span span;
  rays.clear();
  while (rays.size() < kRayCount) {
    Ray ray;
    ray.origin = center + 3 * r * rng.unit_vector();
    const Vec3 target = center + spread * r * Vec3{rng.symmetric(), rng.symmetric(), rng.symmetric()};
    ray.dir = normalize(target - ray.origin);
    // Starting inside: a hit at t_min that is no surface crossing.
    const RayD probe{ray.origin, ray.dir, 0, raycast::kInf};
    if (eval.first_hit(tree, probe, span) && !span.in.is_surface()) continue;
    rays.push_back(ray);
  }
}

double hit_fraction(const raycast::CsgTree& tree, const std::vector<Ray>& rays) {
  CsgEvaluator eval;
  Span span;
  size_t hits = 0;
  for (const Ray& r : rays) hits += eval.first_hit(tree, RayD{r.origin, r.dir, r.t_min, r.t_max}, span);
  return static_cast<double>(hits) / static_cast<double>(rays.size());
}

std::unique_ptr<Fixture> build_fixture(const CaseSpec& spec) {
  auto fx = std::make_unique<Fixture>(Scene::from_string(spec.text(), spec.name));
  const raycast::CsgTree& tree = fx->scene.impl().tree;
  const raycast::Bounds b = fx->scene.bounds();
  Vec3 center = kTranslation;
  double r = 1.5;
  if (!b.empty && b.bounded) {
    center = 0.5 * (b.lo + b.hi);
    r = 0.5 * length(b.hi - b.lo);
  }
  // Bisect the target spread (log scale) for a hit fraction near one half.
  double lo = std::log(0.02), hi = std::log(100.0);
  for (int step = 0; step < 14; ++step) {
    const double mid = 0.5 * (lo + hi);
    make_rays(tree, center, r, std::exp(mid), fx->rays);
    (hit_fraction(tree, fx->rays) > 0.5 ? lo : hi) = mid;
  }
  fx->spread = std::exp(0.5 * (lo + hi));
  make_rays(tree, center, r, fx->spread, fx->rays);
  fx->hit_fraction = hit_fraction(tree, fx->rays);
  CsgEvaluator eval;
  SpanList spans;
  size_t total_spans = 0;
  for (const Ray& ray : fx->rays) {
    fx->rays_internal.push_back(RayD{ray.origin, ray.dir, ray.t_min, ray.t_max});
    eval.all_spans(tree, fx->rays_internal.back(), spans);
    total_spans += spans.size();
  }
  fx->spans_per_ray = static_cast<double>(total_spans) / static_cast<double>(kRayCount);
  return fx;
}

const Fixture& fixture(size_t index) {
  static std::map<size_t, std::unique_ptr<Fixture>> cache;
  std::unique_ptr<Fixture>& slot = cache[index];
  if (!slot) slot = build_fixture(case_specs()[index]);
  return *slot;
}

void set_counters(benchmark::State& state, const Fixture& fx, bool spans) {
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
  state.counters["hit_frac"] = fx.hit_fraction;
  if (spans) state.counters["spans/ray"] = fx.spans_per_ray;
}

// ---------------------------------------------------------------------------
// The benchmarks. One iteration = one ray, cycling through the ray set.

void BM_FirstHit(benchmark::State& state, size_t index) {
  const Fixture& fx = fixture(index);
  const raycast::CsgTree& tree = fx.scene.impl().tree;
  CsgEvaluator eval;
  Span span{};
  size_t i = 0;
  for (auto _ : state) {
    bool hit = eval.first_hit(tree, fx.rays_internal[i], span);
    benchmark::DoNotOptimize(hit);
    benchmark::DoNotOptimize(span);
    i = (i + 1) & (kRayCount - 1);
  }
  set_counters(state, fx, false);
}

void BM_AllSpans(benchmark::State& state, size_t index) {
  const Fixture& fx = fixture(index);
  const raycast::CsgTree& tree = fx.scene.impl().tree;
  CsgEvaluator eval;
  SpanList spans;
  size_t i = 0;
  for (auto _ : state) {
    eval.all_spans(tree, fx.rays_internal[i], spans);
    benchmark::DoNotOptimize(spans.begin());
    benchmark::ClobberMemory();
    i = (i + 1) & (kRayCount - 1);
  }
  set_counters(state, fx, true);
}

void BM_ApiFirstHit(benchmark::State& state, size_t index) {
  const Fixture& fx = fixture(index);
  size_t i = 0;
  for (auto _ : state) {
    raycast::Hit hit = fx.scene.first_hit(fx.rays[i]);
    benchmark::DoNotOptimize(hit);
    i = (i + 1) & (kRayCount - 1);
  }
  set_counters(state, fx, false);
}

void BM_ApiSegments(benchmark::State& state, size_t index) {
  const Fixture& fx = fixture(index);
  size_t i = 0;
  for (auto _ : state) {
    std::vector<raycast::Segment> segments = fx.scene.segments(fx.rays[i]);
    benchmark::DoNotOptimize(segments.data());
    benchmark::ClobberMemory();
    i = (i + 1) & (kRayCount - 1);
  }
  set_counters(state, fx, true);
}

}  // namespace

int main(int argc, char** argv) {
  // Take out our own flag before Google Benchmark parses the rest.
  int64_t fixed_iterations = 0;
  int kept = 1;
  for (int a = 1; a < argc; ++a) {
    constexpr const char* kFlag = "--fixed_iterations=";
    if (std::strncmp(argv[a], kFlag, std::strlen(kFlag)) == 0) {
      fixed_iterations = std::atoll(argv[a] + std::strlen(kFlag));
      continue;
    }
    argv[kept++] = argv[a];
  }
  argc = kept;

  std::vector<benchmark::internal::Benchmark*> registered;
  const std::pair<const char*, void (*)(benchmark::State&, size_t)> kinds[] = {
      {"FirstHit", BM_FirstHit},
      {"AllSpans", BM_AllSpans},
      {"ApiFirstHit", BM_ApiFirstHit},
      {"ApiSegments", BM_ApiSegments},
  };
  for (const auto& [kind, fn] : kinds) {
    for (size_t c = 0; c < case_specs().size(); ++c) {
      const std::string name = std::string(kind) + "/" + case_specs()[c].name;
      registered.push_back(benchmark::RegisterBenchmark(name.c_str(), fn, c));
    }
  }
  if (fixed_iterations > 0)
    for (auto* b : registered) b->Iterations(fixed_iterations);

  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
