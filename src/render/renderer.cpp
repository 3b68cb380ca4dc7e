// Shaded pictures: camera rays, Whitted shading with hard shadows,
// anti-aliasing, and the depth/normal/id maps. Tiles are rendered in
// parallel; every pixel depends only on its own index and the seed, so the
// picture is the same whatever the thread count.
#include <fmt/format.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <numbers>

#include "core/tolerances.hpp"
#include "io/image.hpp"
#include "raycast/render.hpp"
#include "render/bounded_part.hpp"
#include "render/camera_rays.hpp"
#include "render/texture.hpp"
#include "scene/scene_impl.hpp"

namespace raycast {

namespace {

constexpr int kMaxSamples = 1024;
constexpr int kTile = 16;
// Secondary rays start this far off the surface, beyond tolerance::kSceneRelative
// of the scene's size: the least distance that is off the surface at any
// scale a scene has (a scene of zero size included).
constexpr double kMinRayOffset = 1e-12;

// Splitmix64 (Steele, Lea, Flood 2014): a per-pixel stream from the pixel
// index and the seed, never a shared generator.
struct PixelRng {
  uint64_t state;
  PixelRng(uint64_t seed, uint64_t pixel)
      : state(seed * 0x9E3779B97F4A7C15ull ^ (pixel + 0x632BE59BD9B4E019ull)) {}
  uint64_t next() {
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
};

Vec3 rgb(const Color& c) { return {c.r, c.g, c.b}; }

struct Lighting {
  std::vector<Light> lights;
  Vec3 background;
  // Per light, its light buffer for the shadow rays (point lights over a
  // root union of many children; otherwise none), and the same about a
  // pinhole camera's eye for the camera rays.
  std::vector<std::optional<LightBuffer>> buffers;
  std::optional<LightBuffer> eye;

  const LightBuffer* light_buffer(size_t light) const { return buffers[light] ? &*buffers[light] : nullptr; }
  const LightBuffer* eye_buffer() const { return eye ? &*eye : nullptr; }
};

// A default rig when the scene has none: a key light from the viewer's upper
// left and a weaker fill from the right, both fixed to the view.
std::vector<Light> default_lights(const CameraRays& cam) {
  Light key, fill;
  key.directional = fill.directional = true;
  key.direction = -normalize(-cam.forward() + 0.6 * cam.up() - 0.45 * cam.right());
  key.intensity = 0.75;
  fill.direction = -normalize(-cam.forward() - 0.2 * cam.up() + 0.8 * cam.right());
  fill.intensity = 0.3;
  return {key, fill};
}

/// What the central sample of a pixel saw, for the maps and for adaptive AA.
struct SampleInfo {
  uint32_t id = 0;  // primitive + 1, 0 for a miss
  double depth = kInf;
  Vec3 normal;
};

// Per-thread tracing state: the evaluator's stacks and a ray counter.
struct Tracer {
  const Scene::Impl* scene = nullptr;
  const Lighting* lighting = nullptr;
  const RenderOptions* options = nullptr;
  double offset = 0;  // secondary rays start this far off the surface (relative to the scene size)
  CsgEvaluator eval;
  SpanList spans;
  uint64_t rays = 0;
  uint64_t primary_rays = 0;  // camera rays (per thread: a shared counter would bounce between cores)

  // Per light, the solid that blocked the last shadow ray: neighbouring
  // points are usually shadowed by the same one.
  std::vector<uint32_t> occluder;

  bool occluded(size_t light, const Vec3& o, const Vec3& d, double t_max) {
    ++rays;
    if (occluder.size() <= light) occluder.resize(light + 1, CsgEvaluator::kNoOccluder);
    return eval.any_hit(scene->tree, RayD{o, d, 0, t_max}, &occluder[light], lighting->light_buffer(light));
  }

  Vec3 surface_color(const Primitive& prim, const Material& m, uint32_t face, const Vec3& p) {
    const Texture& tex = scene->textures[prim.material];
    const Color base = m.color;
    if (tex.kind == Texture::Kind::kNone) return rgb(base);
    const Uv uv = primitive_uv(prim, scene->tree.shapes(), face, prim.xf.local_from_world.point(p));
    return rgb(sample_texture(tex, scene->images, uv, base));
  }

  // Schlick's approximation of the Fresnel reflectance (Schlick 1994).
  static double fresnel(double cos_i, double n1, double n2) {
    const double r0 = (n1 - n2) / (n1 + n2);
    const double f0 = r0 * r0;
    const double x = 1 - std::clamp(cos_i, 0.0, 1.0);
    return f0 + (1 - f0) * x * x * x * x * x;
  }

  // Follows a refracted ray through the solid it entered: to where it leaves
  // (refracting out) or, on total internal reflection, bouncing inside up to
  // the depth limit. Returns the light arriving from beyond.
  Vec3 through_solid(Vec3 p, Vec3 d, double ior, int depth) {
    for (; depth <= options->max_depth; ++depth) {
      ++rays;
      eval.all_spans(scene->tree, RayD{p, d, 0, kInf}, spans);
      if (spans.empty()) return lighting->background;  // numerically outside already
      const Span& s = spans[0];
      if (!s.out.is_surface()) return {0, 0, 0};  // an unbounded solid: no light comes through
      const Vec3 q = p + s.t_out * d;
      const Primitive& prim = scene->tree.primitives[s.out.primitive];
      Vec3 n = primitive_normal(prim, scene->tree.shapes(), s.out.face, q);
      if (dot(n, d) < 0) n = -n;  // outward at an exit
      const double cos_i = dot(d, n);
      const double k = 1 - ior * ior * (1 - cos_i * cos_i);
      if (k >= 0) {
        const Vec3 t = normalize(ior * d + (std::sqrt(k) - ior * cos_i) * n);
        return trace(q + n * offset, t, depth + 1, nullptr);
      }
      d = d - 2 * cos_i * n;  // total internal reflection
      p = q - n * offset;
    }
    return {0, 0, 0};
  }

  Vec3 trace(const Vec3& o, const Vec3& d, int depth, SampleInfo* info) {
    ++rays;
    Span span;
    // Camera rays (depth 0) start at the eye: its buffer answers for them.
    const LightBuffer* eye = depth == 0 ? lighting->eye_buffer() : nullptr;
    if (!eval.first_hit(scene->tree, RayD{o, d, 0, kInf}, span, eye)) return lighting->background;
    if (!span.in.is_surface()) return {0, 0, 0};  // the eye is inside a solid
    const Vec3 p = o + span.t_in * d;
    const Primitive& prim = scene->tree.primitives[span.in.primitive];
    Vec3 n = primitive_normal(prim, scene->tree.shapes(), span.in.face, p);
    if (dot(n, d) > 0) n = -n;  // outward at an entry: facing the viewer
    if (info) {
      info->id = span.in.primitive + 1;
      info->depth = span.t_in;
      info->normal = n;
    }
    const Material& m = scene->materials[prim.material];
    const Vec3 base = surface_color(prim, m, span.in.face, p);
    const Vec3 lifted = p + n * offset;
    Vec3 local = m.ambient * base;
    for (size_t li = 0; li < lighting->lights.size(); ++li) {
      const Light& light = lighting->lights[li];
      Vec3 l;
      double dist = kInf;
      if (light.directional) {
        l = -light.direction;
      } else {
        l = light.position - p;
        dist = length(l);
        l = l * (1 / dist);  // one division, not three
      }
      const double ndl = dot(n, l);
      if (ndl <= 0) continue;
      if (options->shadows && occluded(li, lifted, l, dist - offset)) continue;
      const Vec3 lc = rgb(light.color) * light.intensity;
      local += mul(m.diffuse * ndl * base, lc);
      // Blinn-Phong highlight (Blinn 1977): the half vector between the
      // light and the viewer.
      if (m.specular > 0) {
        const Vec3 h = l - d;
        const double ndh = dot(n, h) / length(h);
        if (ndh > 0) local += m.specular * std::pow(ndh, m.shininess) * lc;
      }
    }
    if (depth >= options->max_depth || (m.reflect <= 0 && m.transmit <= 0)) return local;
    const double cos_i = -dot(d, n);
    const double f = m.transmit > 0 ? fresnel(cos_i, 1.0, m.ior) : 0;
    const double kr = m.reflect + m.transmit * f;
    const double kt = m.transmit * (1 - f);
    Vec3 color = local * (1 - m.transmit);
    if (kr > 0) color += kr * trace(lifted, d + 2 * cos_i * n, depth + 1, nullptr);
    if (kt > 0 && prim.surface) {
      // A surface is a thin sheet: the ray bends in and out again, so it
      // goes on straight.
      color += kt * mul(trace(p - n * offset, d, depth + 1, nullptr), base);
    } else if (kt > 0) {
      const double eta = 1 / m.ior;
      const double k = 1 - eta * eta * (1 - cos_i * cos_i);
      if (k >= 0) {
        const Vec3 t = normalize(eta * d + (eta * cos_i - std::sqrt(k)) * n);
        color += kt * mul(through_solid(p - n * offset, t, m.ior, depth + 1), base);
      }
    }
    return color;
  }
};

// Largest sRGB-ish channel difference, for "the colour changes here".
double color_distance(const Vec3& a, const Vec3& b) {
  auto enc = [](double x) { return std::sqrt(std::clamp(x, 0.0, 1.0)); };  // close enough to sRGB for a test
  return std::max(
      {std::fabs(enc(a.x) - enc(b.x)), std::fabs(enc(a.y) - enc(b.y)), std::fabs(enc(a.z) - enc(b.z))});
}

class Renderer {
 public:
  Renderer(const Scene& scene, const RenderOptions& options)
      : scene_(scene.impl()),
        options_(options),
        camera_(pick_camera(scene, options)),
        rays_(camera_, options.width, options.height) {
    lighting_.lights = scene_.lights.empty() ? default_lights(rays_) : scene_.lights;
    lighting_.background = rgb(scene_.background);
    const Box b = bounded_part(scene_, BoundedPart::kSolid);
    offset_ = tolerance::kSceneRelative * length(b.size()) + kMinRayOffset;
  }

  RenderResult run() {
    const auto start = std::chrono::steady_clock::now();
    const int w = options_.width, h = options_.height;
    RenderResult r;
    r.width = w;
    r.height = h;
    r.camera = camera_;
    if (options_.srgb8)
      r.srgb8.assign(static_cast<size_t>(w) * h * 3, 0);
    else
      r.color.assign(static_cast<size_t>(w) * h * 3, 0.0f);
    // What the centre samples saw is kept only for adaptive AA and the maps
    // (64 bytes a pixel, filled on one thread: 64 MB at 1024x1024).
    keep_centers_ = options_.aa == AntiAliasing::kAdaptive || options_.want_depth || options_.want_normals ||
                    options_.want_ids;
    if (keep_centers_) {
      center_.assign(static_cast<size_t>(w) * h, SampleInfo{});
      center_color_.assign(static_cast<size_t>(w) * h, Vec3{});
    }
    const int threads = options_.threads > 0 ? options_.threads : tbb::info::default_concurrency();
    tbb::task_arena arena(threads);
    tbb::enumerable_thread_specific<Tracer> tracers([&] {
      Tracer t;
      t.scene = &scene_;
      t.lighting = &lighting_;
      t.options = &options_;
      t.offset = offset_;
      return t;
    });
    // Shadow rays start `offset_` off the surface and aim from the surface
    // point, so their lines pass the light within that.
    const size_t lights = lighting_.lights.size();
    lighting_.buffers.assign(lights, std::nullopt);
    lighting_.eye.reset();
    if (options_.light_buffers)
      arena.execute([&] {
        // One task per light and one for the eye (its rays start exactly there).
        tbb::parallel_for(size_t{0}, lights + 1, [&](size_t i) {
          if (i == lights) {
            if (!rays_.orthographic())
              lighting_.eye = light_buffer_for(scene_.tree, rays_.eye(), offset_, LightBuffer::Rays::kFrom);
          } else if (options_.shadows && !lighting_.lights[i].directional) {
            lighting_.buffers[i] = light_buffer_for(scene_.tree, lighting_.lights[i].position, offset_);
          }
        });
      });
    const bool adaptive = options_.aa == AntiAliasing::kAdaptive;
    total_tiles_ = tiles_x() * tiles_y() * (adaptive ? 2 : 1);
    arena.execute([&] {
      for_each_tile([&](int x0, int y0, int x1, int y1) {
        Tracer& tracer = tracers.local();
        for (int y = y0; y < y1; ++y)
          for (int x = x0; x < x1; ++x) first_pass(tracer, x, y, r);
      });
      if (adaptive) {
        for_each_tile([&](int x0, int y0, int x1, int y1) {
          Tracer& tracer = tracers.local();
          for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x)
              if (is_edge(x, y)) refine(tracer, x, y, r);
        });
      }
    });
    if (cancelled()) throw Error("interrupted");
    for (const Tracer& t : tracers) {
      r.rays += t.rays;
      r.primary_rays += t.primary_rays;
    }
    fill_maps(r);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return r;
  }

 private:
  static Camera pick_camera(const Scene& scene, const RenderOptions& o) {
    if (o.width <= 0 || o.height <= 0 || o.width > o.max_side || o.height > o.max_side)
      throw Error(fmt::format("image size {}x{} is outside 1x1 .. {}x{} (raise the limit with --max-size)",
                              o.width, o.height, o.max_side, o.max_side));
    // About 80 bytes a pixel (colour, the centre sample, the maps): refuse
    // what cannot fit rather than fail half-way.
    const double bytes = 80.0 * o.width * o.height;
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
    if (pages > 0 && page > 0 && bytes > 0.8 * static_cast<double>(pages) * page)
      throw Error(fmt::format("image size {}x{} needs about {:.1f} GiB, more than this machine's memory",
                              o.width, o.height, bytes / (1u << 30)));
    if (o.samples < 1 || o.samples > kMaxSamples)
      throw Error(fmt::format("samples must be between 1 and {}, not {}", kMaxSamples, o.samples));
    if (o.max_depth < 0 || o.max_depth > 64) throw Error("max depth must be between 0 and 64");
    if (o.camera) return *o.camera;
    if (scene.camera().present) return scene.camera();
    return automatic_camera(scene, static_cast<double>(o.width) / o.height, false);
  }

  int tiles_x() const { return (options_.width + kTile - 1) / kTile; }
  int tiles_y() const { return (options_.height + kTile - 1) / kTile; }

  template <class F>
  void for_each_tile(F&& body) {
    const int tx = tiles_x(), count = tx * tiles_y();
    tbb::parallel_for(0, count, [&](int tile) {
      if (cancelled()) return;
      const int x0 = (tile % tx) * kTile, y0 = (tile / tx) * kTile;
      body(x0, y0, std::min(x0 + kTile, options_.width), std::min(y0 + kTile, options_.height));
      report_progress();
    });
  }

  bool cancelled() const { return options_.cancel && options_.cancel->load(std::memory_order_relaxed); }

  void report_progress() {
    const int done = ++tiles_done_;
    if (!options_.progress) return;
    // Skip rather than wait: progress is cosmetic and must not serialise tiles.
    std::unique_lock lock(progress_mutex_, std::try_to_lock);
    if (lock.owns_lock()) options_.progress(static_cast<double>(done) / total_tiles_);
  }

  Vec3 sample(Tracer& t, double px, double py, SampleInfo* info) {
    Vec3 o, d;
    rays_.ray(px, py, o, d);
    return t.trace(o, d, 0, info);
  }

  void first_pass(Tracer& t, int x, int y, RenderResult& r) {
    const size_t i = static_cast<size_t>(y) * options_.width + x;
    SampleInfo unkept;
    SampleInfo& info = keep_centers_ ? center_[i] : unkept;
    Vec3 c = sample(t, x + 0.5, y + 0.5, &info);
    if (keep_centers_) center_color_[i] = c;
    uint64_t n = 1;
    switch (options_.aa) {
      case AntiAliasing::kNone:
      case AntiAliasing::kAdaptive:
        break;
      case AntiAliasing::kGrid: {
        const int k = std::max(1, static_cast<int>(std::lround(std::sqrt(options_.samples))));
        if (k == 1) break;
        c = {0, 0, 0};
        for (int j = 0; j < k; ++j)
          for (int q = 0; q < k; ++q) c += sample(t, x + (q + 0.5) / k, y + (j + 0.5) / k, nullptr);
        c = c / (k * k);
        n = 1 + static_cast<uint64_t>(k) * k;
        break;
      }
      case AntiAliasing::kJitter: {
        if (options_.samples == 1) break;
        PixelRng rng(options_.seed, i);
        // Stratified when the count is a square, otherwise uniform.
        const int k = static_cast<int>(std::lround(std::sqrt(options_.samples)));
        const bool strata = k * k == options_.samples;
        c = {0, 0, 0};
        for (int s = 0; s < options_.samples; ++s) {
          const double jx = rng.uniform(), jy = rng.uniform();
          const double sx = strata ? ((s % k) + jx) / k : jx;
          const int row = s / k;  // the stratum's row
          const double sy = strata ? (row + jy) / k : jy;
          c += sample(t, x + sx, y + sy, nullptr);
        }
        c = c / options_.samples;
        n = 1 + static_cast<uint64_t>(options_.samples);
        break;
      }
    }
    t.primary_rays += n;
    store(r, i, c);
  }

  static void store(RenderResult& r, size_t i, const Vec3& c) {
    const float f[3] = {static_cast<float>(c.x), static_cast<float>(c.y), static_cast<float>(c.z)};
    if (!r.srgb8.empty()) {
      for (int k = 0; k < 3; ++k) r.srgb8[3 * i + k] = linear_to_srgb8(f[k]);
      return;
    }
    for (int k = 0; k < 3; ++k) r.color[3 * i + k] = f[k];
  }

  // Adaptive AA refines a pixel whose centre sample sees another surface
  // than a neighbour's, or a colour beyond the threshold (Roth's coherence:
  // elsewhere one ray per pixel is the answer).
  bool is_edge(int x, int y) const {
    const int w = options_.width, h = options_.height;
    const size_t i = static_cast<size_t>(y) * w + x;
    static constexpr int kDx[4] = {1, -1, 0, 0}, kDy[4] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int nx = x + kDx[k], ny = y + kDy[k];
      if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
      const size_t j = static_cast<size_t>(ny) * w + nx;
      if (center_[i].id != center_[j].id) return true;
      if (color_distance(center_color_[i], center_color_[j]) > options_.adaptive_threshold) return true;
    }
    return false;
  }

  // Recursive subdivision of the pixel square: corners that agree end the
  // search, corners that differ split the square in four, down to the level
  // that `samples` allows — a binary search towards the edge in 2-D.
  struct Corner {
    Vec3 c;
    uint32_t id;
  };
  Corner corner(Tracer& t, double px, double py, uint64_t& n) {
    SampleInfo info;
    const Vec3 c = sample(t, px, py, &info);
    ++n;
    return {c, info.id};
  }
  Vec3 subdivide(Tracer& t, double x0, double y0, double size, const Corner& a, const Corner& b,
                 const Corner& c, const Corner& d, int level, uint64_t& n) {
    const bool same = a.id == b.id && a.id == c.id && a.id == d.id;
    const double spread =
        std::max({color_distance(a.c, b.c), color_distance(a.c, c.c), color_distance(a.c, d.c)});
    if (level == 0 || (same && spread <= options_.adaptive_threshold)) return (a.c + b.c + c.c + d.c) * 0.25;
    const double hs = size / 2;
    const Corner top = corner(t, x0 + hs, y0, n), left = corner(t, x0, y0 + hs, n);
    const Corner mid = corner(t, x0 + hs, y0 + hs, n), right = corner(t, x0 + size, y0 + hs, n);
    const Corner bottom = corner(t, x0 + hs, y0 + size, n);
    return (subdivide(t, x0, y0, hs, a, top, left, mid, level - 1, n) +
            subdivide(t, x0 + hs, y0, hs, top, b, mid, right, level - 1, n) +
            subdivide(t, x0, y0 + hs, hs, left, mid, c, bottom, level - 1, n) +
            subdivide(t, x0 + hs, y0 + hs, hs, mid, right, bottom, d, level - 1, n)) *
           0.25;
  }
  void refine(Tracer& t, int x, int y, RenderResult& r) {
    // Levels: 4 samples → 1 split (a 3x3 lattice), 16 → 2, 64 → 3, ...
    const int levels = std::max(1, static_cast<int>(std::lround(std::log(options_.samples) / std::log(4.0))));
    uint64_t n = 0;
    const Corner a = corner(t, x, y, n), b = corner(t, x + 1, y, n), c = corner(t, x, y + 1, n),
                 d = corner(t, x + 1, y + 1, n);
    const Vec3 v = subdivide(t, x, y, 1, a, b, c, d, levels, n);
    const size_t i = static_cast<size_t>(y) * options_.width + x;
    // The centre sample keeps a share: it is a ray already paid for.
    store(r, i, (v * 4 + center_color_[i]) / 5);
    t.primary_rays += n;
  }

  void fill_maps(RenderResult& r) const {
    const size_t n = center_.size();
    if (options_.want_depth) {
      r.depth.resize(n);
      for (size_t i = 0; i < n; ++i) r.depth[i] = static_cast<float>(center_[i].depth);
    }
    if (options_.want_normals) {
      r.normals.resize(3 * n);
      for (size_t i = 0; i < n; ++i) {
        r.normals[3 * i] = static_cast<float>(center_[i].normal.x);
        r.normals[3 * i + 1] = static_cast<float>(center_[i].normal.y);
        r.normals[3 * i + 2] = static_cast<float>(center_[i].normal.z);
      }
    }
    if (options_.want_ids) {
      r.ids.resize(n);
      for (size_t i = 0; i < n; ++i) r.ids[i] = center_[i].id;
    }
  }

  const Scene::Impl& scene_;
  const RenderOptions& options_;
  Camera camera_;
  CameraRays rays_;
  Lighting lighting_;
  double offset_ = 0;
  bool keep_centers_ = false;
  std::vector<SampleInfo> center_;  // when keep_centers_
  std::vector<Vec3> center_color_;
  std::atomic<int> tiles_done_{0};
  int total_tiles_ = 1;
  std::mutex progress_mutex_;
};

}  // namespace

Camera automatic_camera(const Scene& scene, double aspect, bool orthographic, double fov) {
  const Box b = bounded_part(scene.impl(), BoundedPart::kSolid);
  const Vec3 center = b.center();
  const double radius = std::max(0.5 * length(b.size()), tolerance::kTinyScale);
  // OpenSCAD's default view: rotated 55° about x and 25° about z, so the
  // eye is above, in front (−y) and to the right (+x).
  const double tilt = 55 * std::numbers::pi / 180, turn = 25 * std::numbers::pi / 180;
  const Vec3 towards_eye{std::sin(turn) * std::sin(tilt), -std::cos(turn) * std::sin(tilt), std::cos(tilt)};
  Camera c;
  c.present = true;
  c.orthographic = orthographic;
  c.fov = fov;
  c.center = center;
  c.up = {0, 0, 1};
  const double margin = 1.08;
  // The bounding sphere must fit the narrower of the two fields of view.
  const double half_v = fov * std::numbers::pi / 360;
  const double half_h = std::atan(std::tan(half_v) * aspect);
  const double distance = margin * radius / std::sin(std::min(half_v, half_h));
  c.eye = center + towards_eye * distance;
  c.height = 2 * margin * radius * std::max(1.0, 1.0 / aspect);
  return c;
}

std::vector<Ray> camera_rays(const Camera& camera, int width, int height) {
  if (width < 1 || height < 1) throw Error("camera_rays: the size must be positive");
  const CameraRays rays(camera, width, height);
  std::vector<Ray> out(static_cast<size_t>(width) * static_cast<size_t>(height));
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      Ray& r = out[static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)];
      rays.ray(x + 0.5, y + 0.5, r.origin, r.dir);
    }
  return out;
}

RenderResult render(const Scene& scene, const RenderOptions& options) {
  Renderer renderer(scene, options);
  return renderer.run();
}

}  // namespace raycast
