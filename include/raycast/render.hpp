// raycast — shaded pictures (Roth's second application), depth, normal and
// surface-id maps.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "raycast/scene.hpp"

namespace raycast {

enum class AntiAliasing { kNone, kGrid, kJitter, kAdaptive };

struct RenderOptions {
  int width = 800, height = 600;
  /// The view. Unset: the scene's camera(...), or else automatic_camera().
  std::optional<Camera> camera;
  bool shadows = true;
  /// Whitted recursion: how many reflection/refraction bounces (0: none).
  int max_depth = 3;
  AntiAliasing aa = AntiAliasing::kNone;
  /// Rays per pixel for grid and jitter (grid rounds to a square); for
  /// adaptive the most rays per pixel, spent only where the picture changes.
  int samples = 4;
  /// Adaptive: colour difference (0..1, largest channel, sRGB) that counts as an edge.
  double adaptive_threshold = 0.06;
  int threads = 0;  // 0: all cores
  uint64_t seed = 0;
  bool want_depth = false, want_normals = false, want_ids = false;
  /// Keep the colour only as 8-bit sRGB codes (RenderResult::srgb8), the
  /// PNG's, converted as pixels finish: a quarter of the memory of linear
  /// floats (RenderResult::color, then empty).
  bool srgb8 = false;
  /// Shadow rays toward point lights and a pinhole camera's rays answered
  /// through light buffers where the scene has many solids (the same
  /// picture either way: off only to compare).
  bool light_buffers = true;
  /// Called with the finished fraction (0..1) now and then, from one thread at a time.
  std::function<void(double)> progress;
  /// When set and it becomes true, the render stops within a tile and
  /// throws raycast::Error("interrupted"); nothing is returned or written.
  const std::atomic<bool>* cancel = nullptr;
  /// The largest width or height accepted (a request beyond it fails at
  /// once, before anything is allocated).
  int max_side = 16384;
};

struct RenderResult {
  int width = 0, height = 0;
  std::vector<float> color;    // linear RGB, 3 floats per pixel, row 0 at the top
  std::vector<uint8_t> srgb8;  // instead, with RenderOptions::srgb8: sRGB codes, 3 per pixel
  std::vector<float> depth;    // distance from the eye along the pixel's central ray; +inf: a miss
  std::vector<float> normals;  // world-space unit normal, 3 per pixel; 0,0,0 for a miss
  std::vector<uint32_t> ids;   // primitive index + 1 of the visible surface; 0 for a miss
  Camera camera;               // the view used
  uint64_t rays = 0;           // every ray cast: primary, shadow, reflected, refracted
  uint64_t primary_rays = 0;
  double seconds = 0;
};

/// Renders the scene. Throws raycast::Error for impossible options (size,
/// samples). The result's bytes do not depend on the thread count.
RenderResult render(const Scene& scene, const RenderOptions& options);

/// OpenSCAD's --viewall look: from above-front-right, framing the bounds of
/// the model (its bounded part) in a view of the given aspect (width/height).
Camera automatic_camera(const Scene& scene, double aspect, bool orthographic, double fov = 45);

/// The primary rays of a view: one through each pixel's centre, row by row
/// from the top, unit directions — the rays render() casts first. For
/// benchmarks and for other ray casters to cast exactly the same rays.
std::vector<Ray> camera_rays(const Camera& camera, int width, int height);

/// Writes the colour as an 8-bit sRGB PNG ("-": standard output). The file
/// is written whole or not at all.
void write_color_png(const std::string& path, const RenderResult& result);
/// Depth: ".pfm" float (misses +inf) or ".png" 16-bit gray, value =
/// round(depth / depth_scale) clamped to 1..65535 and 0 for a miss; depth_scale
/// is chosen as (far hit distance) / 65535 and returned.
double write_depth(const std::string& path, const RenderResult& result);
/// Normals: ".pfm" (3 floats) or ".png" (n·0.5 + 0.5 per channel, misses black).
void write_normals(const std::string& path, const RenderResult& result);
/// Surface ids as distinct colours (PNG), misses black; ".exr": the
/// primitive index as uint32 (channel "id"), 4294967295 for a miss.
void write_ids(const std::string& path, const RenderResult& result);

/// OpenEXR (".exr"; see docs/outputs.md): depth maps as channel "depth.Z"
/// (+inf for a miss), normals as "normal.X/Y/Z", ids as above. The colour
/// as "R G B A", linear float32, premultiplied by the centre ray's coverage
/// (a miss is transparent; opaque everywhere when the render kept no depth).
bool is_exr_path(const std::string& path);
void write_color_exr(const std::string& path, const RenderResult& result);
/// Every pass the render kept in one multi-part file: parts "rgba",
/// "depth", "normal", "id" (those present).
void write_aovs(const std::string& path, const RenderResult& result);

}  // namespace raycast
