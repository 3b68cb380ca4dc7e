// raycast::Terrain: the map, its lazily built acceleration structures, and
// the two renderers behind one camera model.
#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>
#include <raycast/error.hpp>
#include <raycast/terrain.hpp>

#include "io/image.hpp"
#include "terrain/exact_caster.hpp"
#include "terrain/height_field.hpp"
#include "terrain/shading.hpp"
#include "terrain/voxel_space.hpp"

namespace raycast {

using terrain::CastHit;
using terrain::ExactCaster;
using terrain::HeightField;
using terrain::MaxMipmap;
using terrain::Rgb;
using terrain::VoxelSpace;

struct Terrain::Impl {
  HeightField field;
  TerrainInfo info;

  std::once_flag plain_once, wrap_once;
  std::optional<MaxMipmap> plain_mipmap, wrap_mipmap;  // void and clamp share one

  const MaxMipmap& mipmap(TerrainOutside outside) {
    if (outside == TerrainOutside::kWrap) {
      std::call_once(wrap_once, [&] { wrap_mipmap.emplace(field, true); });
      return *wrap_mipmap;
    }
    std::call_once(plain_once, [&] { plain_mipmap.emplace(field, false); });
    return *plain_mipmap;
  }
  ExactCaster caster(TerrainOutside outside) { return ExactCaster(field, mipmap(outside), outside); }

  // Voxel Space's colours have the light baked in, so they depend on the sun.
  struct VoxelKey {
    double azimuth = NAN, elevation = NAN;
    bool shadows = false;
    TerrainOutside outside = TerrainOutside::kVoid;
    bool operator==(const VoxelKey&) const = default;
  };
  std::mutex voxel_mutex;
  VoxelKey voxel_key;
  std::shared_ptr<const VoxelSpace> voxel;

  std::shared_ptr<const VoxelSpace> voxel_space(const TerrainRenderOptions& o);

  Rgb albedo(double x, double y, double z, double nz) const;
  Rgb lit(const ExactCaster& caster, double x, double y, double z, double nx, double ny, double nz,
          const Vec3& sun, bool shadows) const;
};

namespace {

// A bilinear look-up of the colour map at lattice (u, v), clamped to the map.
Rgb color_at(const HeightField& f, double u, double v) {
  u = std::clamp(u, 0.0, static_cast<double>(f.nx - 1));
  v = std::clamp(v, 0.0, static_cast<double>(f.ny - 1));
  const int i0 = std::min(static_cast<int>(u), f.nx - 1), k0 = std::min(static_cast<int>(v), f.ny - 1);
  const int i1 = std::min(i0 + 1, f.nx - 1), k1 = std::min(k0 + 1, f.ny - 1);
  const float a = static_cast<float>(u - i0), b = static_cast<float>(v - k0);
  auto lin = [&](int i, int k) {
    const uint32_t c = f.color[static_cast<size_t>(k) * f.nx + i];
    return Rgb{srgb_to_linear(static_cast<float>(c & 0xFF) / 255.0f),
               srgb_to_linear(static_cast<float>((c >> 8) & 0xFF) / 255.0f),
               srgb_to_linear(static_cast<float>((c >> 16) & 0xFF) / 255.0f)};
  };
  return terrain::mix(terrain::mix(lin(i0, k0), lin(i1, k0), a), terrain::mix(lin(i0, k1), lin(i1, k1), a), b);
}

double wrap_coord(double u, int n) { return u - n * std::floor(u / n); }

}  // namespace

Rgb Terrain::Impl::albedo(double x, double y, double z, double nz) const {
  if (field.color.empty())
    return terrain::band_albedo(static_cast<float>(z), field.min_h, field.max_h, static_cast<float>(nz));
  return color_at(field, x / field.cell_x, y / field.cell_y);
}

Rgb Terrain::Impl::lit(const ExactCaster& caster, double x, double y, double z, double nx, double ny, double nz,
                       const Vec3& sun, bool shadows) const {
  double u = x, v = y;
  if (caster.outside() == TerrainOutside::kWrap) {
    u = wrap_coord(x / field.cell_x, field.nx) * field.cell_x;
    v = wrap_coord(y / field.cell_y, field.ny) * field.cell_y;
  }
  const Rgb a = albedo(u, v, z, nz);
  float light = sun.z > 0 ? 1.0f : 0.0f;
  if (shadows && light > 0 && nx * sun.x + ny * sun.y + nz * sun.z > 0) {
    // Off the surface by a little more than the rounding of the hit point.
    const double eps = 1e-6 * (std::abs(x) + std::abs(y) + std::abs(z) + field.cell_x + field.cell_y);
    const Vec3 from{x + nx * eps, y + ny * eps, z + nz * eps};
    if (caster.cast(from, sun, std::numeric_limits<double>::infinity()).hit) light = 0;
  }
  return terrain::shade(a, nx, ny, nz, sun, light);
}

std::shared_ptr<const VoxelSpace> Terrain::Impl::voxel_space(const TerrainRenderOptions& o) {
  const VoxelKey key{o.sun_azimuth_deg, o.sun_elevation_deg, o.shadows, o.outside};
  const std::lock_guard<std::mutex> lock(voxel_mutex);
  if (voxel && voxel_key == key) return voxel;
  const Vec3 sun = terrain::sun_direction(o.sun_azimuth_deg, o.sun_elevation_deg);
  const ExactCaster c = caster(o.outside);
  const HeightField& f = field;
  std::vector<uint32_t> colors(f.h.size());
  tbb::parallel_for(0, f.ny, [&](int k) {
    for (int i = 0; i < f.nx; ++i) {
      // The sample's normal from central differences (one-sided at the edges, unless the map wraps).
      auto h = [&](int a, int b) {
        if (o.outside == TerrainOutside::kWrap)
          return static_cast<double>(f.at(static_cast<int>(terrain::wrap_index(a, f.nx)),
                                          static_cast<int>(terrain::wrap_index(b, f.ny))));
        return static_cast<double>(
            f.at(static_cast<int>(terrain::clamp_index(a, f.nx)), static_cast<int>(terrain::clamp_index(b, f.ny))));
      };
      const int ia = (o.outside == TerrainOutside::kWrap || i > 0) ? i - 1 : i;
      const int ib = (o.outside == TerrainOutside::kWrap || i < f.nx - 1) ? i + 1 : i;
      const int ka = (o.outside == TerrainOutside::kWrap || k > 0) ? k - 1 : k;
      const int kb = (o.outside == TerrainOutside::kWrap || k < f.ny - 1) ? k + 1 : k;
      const double gx = (h(ib, k) - h(ia, k)) / (std::max(ib - ia, 1) * f.cell_x);
      const double gy = (h(i, kb) - h(i, ka)) / (std::max(kb - ka, 1) * f.cell_y);
      const double inv = 1 / std::sqrt(gx * gx + gy * gy + 1);
      const Rgb l = lit(c, i * f.cell_x, k * f.cell_y, f.at(i, k), -gx * inv, -gy * inv, inv, sun, o.shadows);
      colors[static_cast<size_t>(k) * f.nx + i] = terrain::to_rgba8(l);
    }
  });
  voxel = std::make_shared<const VoxelSpace>(field, colors, o.outside);
  voxel_key = key;
  return voxel;
}

Terrain::Terrain(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}

Terrain Terrain::load(const std::string& path, const TerrainLoadOptions& options) {
  auto impl = std::make_shared<Impl>();
  impl->field = terrain::load_height_file(path, options, impl->info);
  if (!options.color.empty()) {
    terrain::load_color_map(options.color, impl->field, options.max_samples);
    impl->info.has_color = true;
  }
  impl->field.update_range();
  impl->info.min_height = impl->field.min_h;
  impl->info.max_height = impl->field.max_h;
  return Terrain(std::move(impl));
}

Terrain Terrain::generate(int size, uint64_t seed, double cell) {
  auto impl = std::make_shared<Impl>();
  impl->field = terrain::generate_diamond_square(size, seed, cell);
  TerrainInfo& info = impl->info;
  info.source = fmt::format("generated {} seed {}", size, seed);
  info.columns = info.rows = size;
  info.cell_x = info.cell_y = cell;
  info.min_height = impl->field.min_h;
  info.max_height = impl->field.max_h;
  return Terrain(std::move(impl));
}

Terrain Terrain::from_heights(int columns, int rows, std::vector<float> heights, double cell_x, double cell_y,
                              std::string source) {
  if (columns < 2 || rows < 2 || heights.size() != static_cast<size_t>(columns) * rows)
    throw Error(FileLoc{source}, "a height map needs at least 2x2 samples, columns x rows of them");
  if (!(cell_x > 0) || !(cell_y > 0) || !std::isfinite(cell_x) || !std::isfinite(cell_y))
    throw Error(FileLoc{source}, "the cell size must be a positive number of metres");
  auto impl = std::make_shared<Impl>();
  HeightField& f = impl->field;
  f.nx = columns;
  f.ny = rows;
  f.cell_x = cell_x;
  f.cell_y = cell_y;
  f.h.resize(heights.size());
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < columns; ++i) {
      const float v = heights[static_cast<size_t>(j) * columns + i];
      if (!std::isfinite(v)) throw Error(FileLoc{source}, fmt::format("sample ({}, {}) is not a number", i, j));
      f.h[static_cast<size_t>(rows - 1 - j) * columns + i] = v;
    }
  f.update_range();
  TerrainInfo& info = impl->info;
  info.source = std::move(source);
  info.columns = columns;
  info.rows = rows;
  info.cell_x = cell_x;
  info.cell_y = cell_y;
  info.min_height = f.min_h;
  info.max_height = f.max_h;
  return Terrain(std::move(impl));
}

const TerrainInfo& Terrain::info() const { return impl_->info; }

double Terrain::default_far() const {
  const HeightField& f = impl_->field;
  return 1.5 * std::hypot((f.nx - 1) * f.cell_x, (f.ny - 1) * f.cell_y);
}

double Terrain::height_at(double x, double y, TerrainOutside outside) const {
  const HeightField& f = impl_->field;
  return terrain::surface_height(f, outside, x / f.cell_x, y / f.cell_y);
}

TerrainHit Terrain::cast(const Vec3& origin, const Vec3& dir, double t_max, TerrainOutside outside) const {
  const CastHit h = impl_->caster(outside).cast(origin, dir, t_max);
  TerrainHit out;
  if (!h.hit) return out;
  out.hit = true;
  out.t = h.t;
  out.point = origin + h.t * dir;
  out.normal = {h.nx, h.ny, h.nz};
  return out;
}

namespace {

struct Basis {
  Vec3 forward, right, up;
  double f;
};

Basis camera_basis(const TerrainCamera& c, int height) {
  const double th = c.heading_deg * M_PI / 180, ph = c.pitch_deg * M_PI / 180, ro = c.roll_deg * M_PI / 180;
  const Vec3 forward{std::cos(ph) * std::cos(th), std::cos(ph) * std::sin(th), std::sin(ph)};
  const Vec3 right0{std::sin(th), -std::cos(th), 0};
  const Vec3 up0 = cross(right0, forward);
  // Roll clockwise as seen from behind: the right side goes down.
  const Vec3 right = right0 * std::cos(ro) - up0 * std::sin(ro);
  const Vec3 up = up0 * std::cos(ro) + right0 * std::sin(ro);
  return {forward, right, up, 0.5 * height / std::tan(c.fov_deg * M_PI / 360)};
}

void check_options(const TerrainCamera& c, const TerrainRenderOptions& o) {
  if (o.width < 1 || o.height < 1) throw Error("terrain: the frame needs a positive size");
  if (!(c.fov_deg > 0 && c.fov_deg < 180)) throw Error("terrain: the field of view must be between 0 and 180");
  if (!is_finite(c.position)) throw Error("terrain: the eye must be a finite point");
  if (!(o.step > 0) || !(o.lod >= 0) || !std::isfinite(o.step) || !std::isfinite(o.lod))
    throw Error("terrain: the step must be positive and its growth not negative");
}

}  // namespace

Vec3 terrain_pixel_dir(const TerrainCamera& camera, int width, int height, double column, double row) {
  const Basis b = camera_basis(camera, height);
  return b.forward * b.f + b.right * (column - 0.5 * width) - b.up * (row - 0.5 * height);
}

void Terrain::render(const TerrainCamera& camera, const TerrainRenderOptions& o, TerrainFrame& frame) const {
  check_options(camera, o);
  const size_t n = static_cast<size_t>(o.width) * o.height;
  frame.width = o.width;
  frame.height = o.height;
  frame.rgba.resize(n);
  if (o.want_depth)
    frame.depth.resize(n);
  else
    frame.depth.clear();
  const double far = o.far > 0 ? o.far : default_far();
  std::optional<tbb::task_arena> arena;
  if (o.threads > 0) arena.emplace(o.threads);
  auto in_arena = [&](auto&& fn) {
    if (arena)
      arena->execute(fn);
    else
      fn();
  };

  if (o.method == TerrainMethod::kVoxelSpace) {
    std::shared_ptr<const VoxelSpace> vs;
    in_arena([&] { vs = impl_->voxel_space(o); });  // built once for a sun and outside rule
    const auto start = std::chrono::steady_clock::now();
    in_arena([&] { vs->render(camera, o, far, frame.rgba.data(), o.want_depth ? frame.depth.data() : nullptr); });
    frame.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    frame.rays = static_cast<uint64_t>(o.width);
    frame.visits = 0;
    return;
  }

  const ExactCaster caster = impl_->caster(o.outside);  // builds the mipmap, outside the timing
  const Basis b = camera_basis(camera, o.height);
  const Vec3 sun = terrain::sun_direction(o.sun_azimuth_deg, o.sun_elevation_deg);
  std::atomic<uint64_t> shadow_rays{0}, visits{0};
  std::atomic<size_t> rows_done{0};
  const auto start = std::chrono::steady_clock::now();
  in_arena([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, o.height), [&](const tbb::blocked_range<int>& rows) {
      uint64_t shadows = 0, steps = 0;
      for (int r = rows.begin(); r != rows.end(); ++r) {
        const Vec3 row_dir = b.forward * b.f - b.up * (r + 0.5 - 0.5 * o.height);
        for (int c = 0; c < o.width; ++c) {
          const Vec3 d = normalize(row_dir + b.right * (c + 0.5 - 0.5 * o.width));
          // `far` is a horizontal distance, as in Voxel Space.
          const double horizontal = std::hypot(d.x, d.y);
          const CastHit h = caster.cast(camera.position, d,
                                        horizontal > 0 ? far / horizontal : std::numeric_limits<double>::infinity(),
                                        &steps);
          const size_t at = static_cast<size_t>(r) * o.width + c;
          if (!h.hit) {
            frame.rgba[at] = terrain::to_rgba8(terrain::sky(horizontal > 0 ? d.z / horizontal : 1e9 * d.z));
            if (o.want_depth) frame.depth[at] = std::numeric_limits<float>::infinity();
            continue;
          }
          const Vec3 p = camera.position + h.t * d;
          if (o.shadows) ++shadows;
          Rgb color = impl_->lit(caster, p.x, p.y, p.z, h.nx, h.ny, h.nz, sun, o.shadows);
          if (o.fog) color = terrain::mix(color, terrain::kHaze, terrain::fog_share(h.t * horizontal, far));
          frame.rgba[at] = terrain::to_rgba8(color);
          if (o.want_depth) frame.depth[at] = static_cast<float>(h.t);
        }
      }
      shadow_rays += shadows;
      visits += steps;
      if (o.progress)
        o.progress(static_cast<double>(rows_done.fetch_add(rows.size()) + rows.size()) / o.height);
    });
  });
  frame.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  frame.rays = n + shadow_rays.load();
  frame.visits = visits.load();
}

TerrainFrame Terrain::render(const TerrainCamera& camera, const TerrainRenderOptions& options) const {
  TerrainFrame frame;
  render(camera, options, frame);
  return frame;
}

}  // namespace raycast
