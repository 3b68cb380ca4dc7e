// The volume ray caster: front-to-back compositing (Levoy 1988; the
// emission–absorption model, Max 1995), shading on the gradient, maximum /
// minimum / average intensity projection and a shaded isosurface.
//
// Rays are marched in voxel index space: the voxel-to-world map is affine,
// so a world ray is a straight line there too, and t stays in world mm.
// Samples sit at t = (m + jitter) · step from the eye for whole m, so where a
// sample falls does not depend on the box, the skipping or the thread that
// cast it: the picture is the same for any thread count, with or without
// empty-space skipping, and for a volume and its resampled (flipped,
// permuted) twin.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include "volume/volume_io.hpp"

namespace raycast::volume {

namespace {

constexpr int kCell = 8;          // macro-cell edge, voxels
constexpr int kTable = 4096;      // transfer-function table entries
constexpr int kTile = 16;         // pixels per tile edge
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Entry {
  float r, g, b, a;  // colour × alpha (premultiplied), alpha for one step
};

}  // namespace

struct Renderer::Impl {
  const Volume& vol;
  int cx = 0, cy = 0, cz = 0;     // macro cells per axis
  std::vector<float> cmin, cmax;  // per cell, over the voxels its samples can read
  double inv[3][4] = {};          // world → index
  float vmin = 0, vmax = 0;

  explicit Impl(const Volume& v) : vol(v) {
    cx = std::max(1, (v.nx - 1 + kCell - 1) / kCell);
    cy = std::max(1, (v.ny - 1 + kCell - 1) / kCell);
    cz = std::max(1, (v.nz - 1 + kCell - 1) / kCell);
    const size_t cells = static_cast<size_t>(cx) * static_cast<size_t>(cy) * static_cast<size_t>(cz);
    cmin.assign(cells, std::numeric_limits<float>::infinity());
    cmax.assign(cells, -std::numeric_limits<float>::infinity());
    // Cell c covers samples with floor(index) in [8c, 8c + 7]: voxels 8c to 8c + 8.
    tbb::parallel_for(0, cz, [&](int c3) {
      for (int c2 = 0; c2 < cy; ++c2)
        for (int c1 = 0; c1 < cx; ++c1) {
          float lo = std::numeric_limits<float>::infinity(), hi = -lo;
          for (int k = c3 * kCell; k <= std::min(v.nz - 1, c3 * kCell + kCell); ++k)
            for (int j = c2 * kCell; j <= std::min(v.ny - 1, c2 * kCell + kCell); ++j)
              for (int i = c1 * kCell; i <= std::min(v.nx - 1, c1 * kCell + kCell); ++i) {
                const float x = v.at(i, j, k);
                lo = std::min(lo, x);
                hi = std::max(hi, x);
              }
          const size_t at = (static_cast<size_t>(c3) * cy + static_cast<size_t>(c2)) * cx + static_cast<size_t>(c1);
          cmin[at] = lo;
          cmax[at] = hi;
        }
    });
    const auto [lo, hi] = v.range();
    vmin = lo;
    vmax = hi;
    const Affine m = inverse_affine(v);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) inv[r][c] = m[r][c];
  }

  Vec3 to_index(const Vec3& p) const {
    return {inv[0][0] * p.x + inv[0][1] * p.y + inv[0][2] * p.z + inv[0][3],
            inv[1][0] * p.x + inv[1][1] * p.y + inv[1][2] * p.z + inv[1][3],
            inv[2][0] * p.x + inv[2][1] * p.y + inv[2][2] * p.z + inv[2][3]};
  }
  Vec3 dir_to_index(const Vec3& d) const {
    return {inv[0][0] * d.x + inv[0][1] * d.y + inv[0][2] * d.z, inv[1][0] * d.x + inv[1][1] * d.y + inv[1][2] * d.z,
            inv[2][0] * d.x + inv[2][1] * d.y + inv[2][2] * d.z};
  }
  // An index-space gradient to a world-space one: g_world = A^-T g_index.
  Vec3 gradient_to_world(const Vec3& g) const {
    return {inv[0][0] * g.x + inv[1][0] * g.y + inv[2][0] * g.z, inv[0][1] * g.x + inv[1][1] * g.y + inv[2][1] * g.z,
            inv[0][2] * g.x + inv[1][2] * g.y + inv[2][2] * g.z};
  }

  float sample(const Vec3& p) const { return trilinear(vol, p); }

  // The gradient of the interpolated field by central differences (half a voxel each way), in world units.
  Vec3 gradient(const Vec3& p) const {
    const double h = 0.5;
    Vec3 g{sample({p.x + h, p.y, p.z}) - sample({p.x - h, p.y, p.z}),
           sample({p.x, p.y + h, p.z}) - sample({p.x, p.y - h, p.z}),
           sample({p.x, p.y, p.z + h}) - sample({p.x, p.y, p.z - h})};
    return gradient_to_world(g * (1 / (2 * h)));
  }

  size_t cell_of(const Vec3& p, int& c1, int& c2, int& c3) const {
    c1 = std::clamp(static_cast<int>(std::floor(p.x)) / kCell, 0, cx - 1);
    c2 = std::clamp(static_cast<int>(std::floor(p.y)) / kCell, 0, cy - 1);
    c3 = std::clamp(static_cast<int>(std::floor(p.z)) / kCell, 0, cz - 1);
    return (static_cast<size_t>(c3) * cy + static_cast<size_t>(c2)) * cx + static_cast<size_t>(c1);
  }
};

Renderer::Renderer(const Volume& volume) : impl_(std::make_unique<Impl>(volume)) {}
Renderer::~Renderer() = default;

namespace {

// A reproducible number in [0, 1) for a pixel (a 32-bit integer hash: Wang's).
double pixel_jitter(int x, int y) {
  uint32_t h = static_cast<uint32_t>(x) * 73856093u ^ static_cast<uint32_t>(y) * 19349663u;
  h = (h ^ 61u) ^ (h >> 16);
  h *= 9u;
  h ^= h >> 4;
  h *= 0x27d4eb2du;
  h ^= h >> 15;
  return (h >> 8) * (1.0 / 16777216.0);
}

struct Table {
  std::vector<Entry> entries;
  std::vector<int> opaque_prefix;  // opaque_prefix[e] = entries before e with alpha > 0
  double lo = 0, scale = 0;         // entry = round((value − lo) · scale)
  int index(float v) const {
    const double e = (v - lo) * scale + 0.5;
    return e <= 0 ? 0 : e >= kTable - 1 ? kTable - 1 : static_cast<int>(e);
  }
  bool any_opaque(float vlo, float vhi) const {
    const int a = index(vlo), b = index(vhi);
    return opaque_prefix[static_cast<size_t>(b) + 1] - opaque_prefix[static_cast<size_t>(a)] > 0;
  }
};

Table build_table(const TransferFunction& tf, double step, float vmin, float vmax) {
  Table t;
  std::vector<TransferFunction::Point> pts = tf.points;
  if (tf.relative)
    for (auto& p : pts) p.value = vmin + p.value * (static_cast<double>(vmax) - vmin);
  double lo = pts.front().value, hi = pts.back().value;
  if (!(hi > lo)) hi = lo + 1;
  t.lo = lo;
  t.scale = (kTable - 1) / (hi - lo);
  t.entries.resize(kTable);
  t.opaque_prefix.assign(kTable + 1, 0);
  size_t seg = 0;
  for (int e = 0; e < kTable; ++e) {
    const double v = lo + e / t.scale;
    while (seg + 1 < pts.size() && pts[seg + 1].value < v) ++seg;
    double r, g, b, op;
    if (pts.size() == 1 || v <= pts.front().value) {
      r = pts.front().r, g = pts.front().g, b = pts.front().b, op = pts.front().opacity;
    } else if (seg + 1 >= pts.size()) {
      r = pts.back().r, g = pts.back().g, b = pts.back().b, op = pts.back().opacity;
    } else {
      const auto& p = pts[seg];
      const auto& q = pts[seg + 1];
      const double f = std::clamp((v - p.value) / (q.value - p.value), 0.0, 1.0);
      r = p.r + f * (q.r - p.r), g = p.g + f * (q.g - p.g), b = p.b + f * (q.b - p.b);
      op = p.opacity + f * (q.opacity - p.opacity);
    }
    // Opacity per mm → extinction σ = −ln(1 − α₁); one step of Δ mm lets
    // exp(−σΔ) = (1 − α₁)^Δ through (Beer–Lambert), whatever Δ is.
    const double a = op <= 0 ? 0.0 : 1 - std::pow(1 - std::min(op, 0.999999), step);
    t.entries[static_cast<size_t>(e)] = {static_cast<float>(r * a), static_cast<float>(g * a),
                                         static_cast<float>(b * a), static_cast<float>(a)};
    t.opaque_prefix[static_cast<size_t>(e) + 1] = t.opaque_prefix[static_cast<size_t>(e)] + (a > 0 ? 1 : 0);
  }
  return t;
}

// Where the ray o + t d (index space) is inside [lo, hi] per axis: [t0, t1].
bool clip_box(const Vec3& o, const Vec3& d, const Vec3& lo, const Vec3& hi, double& t0, double& t1) {
  t0 = -kInf;
  t1 = kInf;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1;
}

struct Shade {
  double ambient = 0.25, diffuse = 0.65, specular = 0.3, shininess = 30;
};

// Phong with a headlight: the light comes from the eye, two-sided.
double phong(const Vec3& n, const Vec3& view_dir, const Shade& s, double& spec) {
  const double c = std::abs(dot(n, view_dir));
  spec = s.specular * std::pow(c, s.shininess);
  return s.ambient + s.diffuse * c;
}

struct Span {
  double t0, t1;
  Vec3 normal;  // the clip surface's normal at t0 (zero when t0 is not on a clip surface)
};

struct PixelOut {
  float r = 0, g = 0, b = 0, value = std::numeric_limits<float>::quiet_NaN();
  float depth = std::numeric_limits<float>::infinity();
  float alpha = 0;
};

struct Caster {
  const Renderer::Impl& im;
  const RenderOptions& opt;
  Table table;
  std::vector<uint8_t> cell_empty;  // composite/shaded: no opacity; iso: max below iso
  double step = 1;
  Shade shade;

  // March one ray (world origin and unit direction) over the spans [t0, t1]
  // (already inside the volume box); `jitter` in [0, 1).
  // `column` (axis views): the first voxel of the ray's voxel column and the
  // stride between its voxels; sample m is then exactly voxel m.
  PixelOut cast(const Vec3& origin, const Vec3& dir, const Span* spans, int nspans, double jitter,
                uint64_t& samples, const float* column = nullptr, size_t stride = 0) const {
    const Vec3 o = im.to_index(origin);
    const Vec3 d = im.dir_to_index(dir);
    PixelOut out;
    double C[3] = {0, 0, 0}, A = 0;
    double best = opt.mode == Mode::kMip ? -kInf : kInf;
    double sum = 0;
    int count = 0;
    bool hit = false;
    const bool skip = opt.skip_empty;
    const double term = opt.early_termination ? opt.termination_opacity : 2.0;
    for (int s = 0; s < nspans && !hit; ++s) {
      const double t0 = spans[s].t0, t1 = spans[s].t1;
      double m = std::ceil(t0 / step - jitter);
      bool first = true;
      double prev_t = t0;
      while (true) {
        const double t = (m + jitter) * step;
        if (t > t1) break;
        const Vec3 p = o + d * t;
        if (skip) {
          int c1, c2, c3;
          const size_t cell = im.cell_of(p, c1, c2, c3);
          bool empty = false;
          switch (opt.mode) {
            case Mode::kComposite:
            case Mode::kShaded:
            case Mode::kIso:
              empty = cell_empty[cell] != 0;
              break;
            case Mode::kMip:
              empty = im.cmax[cell] <= best;
              break;
            case Mode::kMinip:
              empty = im.cmin[cell] >= best;
              break;
            case Mode::kAverage:
              break;
          }
          if (empty && !(first && opt.mode == Mode::kIso)) {
            // To the first sample past the cell: the exit through the cell's box.
            double e0, e1;
            const Vec3 lo{double(c1 * kCell), double(c2 * kCell), double(c3 * kCell)};
            const Vec3 hi = lo + Vec3{kCell, kCell, kCell};
            clip_box(o, d, lo, hi, e0, e1);
            // (A hair early: a sample on the boundary belongs to the next cell,
            // and an extra sample in an empty cell changes nothing.)
            const double next = std::ceil(e1 / step - jitter - 1e-6);
            prev_t = std::max(t0, (std::max(next, m + 1) - 1 + jitter) * step);
            m = std::max(next, m + 1);
            first = false;
            continue;
          }
        }
        ++samples;
        const float v = column != nullptr ? column[static_cast<size_t>(m) * stride] : im.sample(p);
        switch (opt.mode) {
          case Mode::kComposite:
          case Mode::kShaded: {
            const Entry& e = table.entries[static_cast<size_t>(table.index(v))];
            if (e.a > 0) {
              double w = 1 - A;
              double r = e.r, g = e.g, b = e.b;
              if (opt.mode == Mode::kShaded) {
                Vec3 n = im.gradient(p);
                const double len = length(n);
                if (len > 0) {
                  double spec = 0;
                  const double k = phong(n / len, dir, shade, spec);
                  r = r * k + spec * e.a;
                  g = g * k + spec * e.a;
                  b = b * k + spec * e.a;
                }
              }
              C[0] += w * r;
              C[1] += w * g;
              C[2] += w * b;
              const double before = A;
              A += w * e.a;
              if (before < 0.5 && A >= 0.5) out.depth = static_cast<float>(t);
              if (A >= term) hit = true;
            }
            break;
          }
          case Mode::kMip:
            best = std::max(best, static_cast<double>(v));
            break;
          case Mode::kMinip:
            best = std::min(best, static_cast<double>(v));
            break;
          case Mode::kAverage:
            sum += v;
            ++count;
            break;
          case Mode::kIso:
            if (v >= opt.iso) {
              hit = true;
              Vec3 n;
              double th = t;
              if (first) {
                // Inside already where the span starts: the cut (or box) face.
                th = t0;
                n = spans[s].normal;
                if (dot(n, n) == 0) n = -dir;
              } else {
                // The crossing between prev_t (below) and t (above): regula
                // falsi on the trilinear field along the ray, bisection as a guard.
                double a = prev_t, b = t;
                double fa = im.sample(o + d * a) - opt.iso, fb = v - opt.iso;
                for (int it = 0; it < 12 && b - a > 1e-7 * step; ++it) {
                  double c = fb != fa ? a - fa * (b - a) / (fb - fa) : 0.5 * (a + b);
                  if (!(c > a && c < b) || it % 3 == 2) c = 0.5 * (a + b);
                  const double fc = im.sample(o + d * c) - opt.iso;
                  ++samples;
                  if (fc >= 0) {
                    b = c;
                    fb = fc;
                  } else {
                    a = c;
                    fa = fc;
                  }
                }
                th = fa != fb ? a - fa * (b - a) / (fb - fa) : b;
                n = im.gradient(o + d * th);
              }
              const double len = length(n);
              n = len > 0 ? n / len : -dir;
              double spec = 0;
              const double k = phong(n, dir, shade, spec);
              C[0] = opt.iso_color.r * k + spec;
              C[1] = opt.iso_color.g * k + spec;
              C[2] = opt.iso_color.b * k + spec;
              A = 1;
              out.depth = static_cast<float>(th);
              out.value = static_cast<float>(th);
            }
            break;
        }
        if (hit) break;
        prev_t = t;
        first = false;
        m += 1;
      }
    }
    switch (opt.mode) {
      case Mode::kComposite:
      case Mode::kShaded:
        out.value = static_cast<float>(A);
        break;
      case Mode::kMip:
      case Mode::kMinip:
        if (std::isfinite(best)) out.value = static_cast<float>(best);
        break;
      case Mode::kAverage:
        if (count > 0) out.value = static_cast<float>(sum / count);
        break;
      case Mode::kIso:
        break;
    }
    finish(out, C, A);
    return out;
  }

  // Colour: composite over the background; grey modes through the window.
  void finish(PixelOut& out, const double C[3], double A) const {
    const Color& bg = opt.background;
    if (opt.mode == Mode::kComposite || opt.mode == Mode::kShaded || opt.mode == Mode::kIso) {
      out.r = static_cast<float>(C[0] + (1 - A) * bg.r);
      out.g = static_cast<float>(C[1] + (1 - A) * bg.g);
      out.b = static_cast<float>(C[2] + (1 - A) * bg.b);
      out.alpha = static_cast<float>(A);
      return;
    }
    if (std::isnan(out.value)) {
      out.r = static_cast<float>(bg.r), out.g = static_cast<float>(bg.g), out.b = static_cast<float>(bg.b);
      return;
    }
    const float g = grey(out.value);
    out.r = out.g = out.b = g;
    out.alpha = 1;
  }

  float grey(float v) const {
    double w = opt.window, l = opt.level;
    if (!(w > 0)) {
      w = std::max(1e-30, static_cast<double>(im.vmax) - im.vmin);
      l = 0.5 * (static_cast<double>(im.vmax) + im.vmin);
    }
    return static_cast<float>(std::clamp((v - (l - 0.5 * w)) / w, 0.0, 1.0));
  }
};

// Sets up the caster for the options: step, table, empty cells.
Caster make_caster(const Renderer::Impl& im, const RenderOptions& opt, double step) {
  Caster c{im, opt, {}, {}, step, {}};
  if (opt.mode == Mode::kComposite || opt.mode == Mode::kShaded) {
    c.table = build_table(opt.tf, step, im.vmin, im.vmax);
    c.cell_empty.resize(im.cmin.size());
    for (size_t i = 0; i < im.cmin.size(); ++i) c.cell_empty[i] = c.table.any_opaque(im.cmin[i], im.cmax[i]) ? 0 : 1;
  } else if (opt.mode == Mode::kIso) {
    c.cell_empty.resize(im.cmin.size());
    for (size_t i = 0; i < im.cmin.size(); ++i) c.cell_empty[i] = im.cmax[i] < opt.iso ? 1 : 0;
  }
  return c;
}

void check_options(const Volume& vol, const RenderOptions& opt) {
  if (vol.data.size() != vol.voxel_count() || vol.data.empty()) throw Error("volume: no voxels");
  if ((opt.mode == Mode::kComposite || opt.mode == Mode::kShaded) && opt.tf.points.empty())
    throw Error("volume: the transfer function has no points");
  if (!(opt.step >= 0) || !std::isfinite(opt.step)) throw Error("volume: the step must be positive");
}

}  // namespace

RenderResult Renderer::render(const RenderOptions& opt) const {
  const Impl& im = *impl_;
  const Volume& vol = im.vol;
  check_options(vol, opt);
  const auto start = std::chrono::steady_clock::now();
  RenderResult res;
  const int axis = opt.view_axis;
  const int nb[3] = {vol.nx, vol.ny, vol.nz};
  if (axis >= 0) {
    res.width = nb[(axis + 1) % 3];
    res.height = nb[(axis + 2) % 3];
  } else {
    res.width = opt.width;
    res.height = opt.height;
  }
  const size_t npix = static_cast<size_t>(res.width) * static_cast<size_t>(res.height);
  res.rgb.assign(npix * 3, 0.0f);
  res.values.assign(npix, std::numeric_limits<float>::quiet_NaN());
  res.depth.assign(npix, std::numeric_limits<float>::infinity());
  double step = opt.step;
  if (axis >= 0) {
    step = vol.spacing(axis);  // one voxel: samples at the voxel centres
  } else if (step == 0) {
    step = std::min({vol.spacing(0), vol.spacing(1), vol.spacing(2)});
  }
  const Caster caster = make_caster(im, opt, step);
  // The camera's frame.
  const Camera& cam = opt.camera;
  const Vec3 fwd = normalize(cam.center - cam.eye);
  const Vec3 right = normalize(cross(fwd, cam.up));
  const Vec3 up = cross(right, fwd);
  const double focal = 0.5 * res.height / std::tan(cam.fov * std::numbers::pi / 360);
  const double ortho_px = cam.height / res.height;
  const Vec3 box_hi{double(vol.nx - 1), double(vol.ny - 1), double(vol.nz - 1)};
  const int tiles_x = (res.width + kTile - 1) / kTile, tiles_y = (res.height + kTile - 1) / kTile;
  // Axis views read the voxels of a column directly.
  const size_t strides[3] = {1, static_cast<size_t>(vol.nx), static_cast<size_t>(vol.nx) * static_cast<size_t>(vol.ny)};
  const size_t stride = axis >= 0 ? strides[axis] : 0;
  auto column_start = [&](int x, int y) {
    return vol.data.data() + static_cast<size_t>(x) * strides[(axis + 1) % 3] +
           static_cast<size_t>(y) * strides[(axis + 2) % 3];
  };
  std::atomic<uint64_t> total_samples{0};
  std::atomic<bool> cancelled{false};
  auto run_tile = [&](int tile) {
    if (opt.cancel != nullptr && opt.cancel->load(std::memory_order_relaxed)) {
      cancelled = true;
      return;
    }
    const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
    const int x1 = std::min(res.width, x0 + kTile), y1 = std::min(res.height, y0 + kTile);
    const int n = (x1 - x0) * (y1 - y0);
    std::vector<Ray> rays(static_cast<size_t>(n));
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        Ray& ray = rays[static_cast<size_t>((y - y0) * (x1 - x0) + (x - x0))];
        if (axis >= 0) {
          // Through the centres of voxel column (x, y) along the axis, from its first voxel.
          Vec3 ijk;
          ijk[(axis + 1) % 3] = x;
          ijk[(axis + 2) % 3] = y;
          ijk[axis] = 0;
          Vec3 dir;
          dir[axis] = 1;
          ray.origin = vol.to_world(ijk);
          ray.dir = normalize(vol.to_world(ijk + dir) - ray.origin);
        } else {
          const double px = x + 0.5 - 0.5 * res.width, py = 0.5 * res.height - (y + 0.5);
          if (cam.orthographic) {
            ray.origin = cam.eye + (right * px + up * py) * ortho_px;
            ray.dir = fwd;
          } else {
            ray.origin = cam.eye;
            ray.dir = normalize(fwd * focal + right * px + up * py);
          }
        }
      }
    std::vector<Segment> segs;
    std::vector<size_t> offsets;
    if (opt.clip != nullptr) opt.clip->segments(rays, segs, offsets);
    std::vector<Span> spans;
    uint64_t samples = 0;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        const size_t r = static_cast<size_t>((y - y0) * (x1 - x0) + (x - x0));
        const Ray& ray = rays[r];
        double t0, t1;
        const Vec3 o = im.to_index(ray.origin), d = im.dir_to_index(ray.dir);
        if (axis >= 0) {
          t0 = 0;
          t1 = (nb[axis] - 1) * step + 1e-9 * step;
        } else if (!clip_box(o, d, Vec3{0, 0, 0}, box_hi, t0, t1) || t1 < 0) {
          t0 = 1, t1 = 0;
        }
        t0 = std::max(t0, 0.0);
        spans.clear();
        if (t0 <= t1) {
          if (opt.clip == nullptr) {
            spans.push_back({t0, t1, Vec3{}});
          } else {
            for (size_t s = offsets[r]; s < offsets[r + 1]; ++s) {
              const Segment& sg = segs[s];
              const double a = std::max(t0, sg.in.t), b = std::min(t1, sg.out.t);
              if (a <= b) spans.push_back({a, b, a == sg.in.t ? sg.in.normal : Vec3{}});
            }
          }
        }
        const double jitter = axis >= 0 || !opt.jitter ? 0.0 : pixel_jitter(x, y);
        const PixelOut p = spans.empty() ? [&] {
          PixelOut q;
          if (opt.mode == Mode::kComposite || opt.mode == Mode::kShaded) q.value = 0;  // no opacity
          const double C[3] = {0, 0, 0};
          caster.finish(q, C, 0);
          return q;
        }()
                                         : caster.cast(ray.origin, ray.dir, spans.data(),
                                                       static_cast<int>(spans.size()), jitter, samples,
                                                       axis >= 0 ? column_start(x, y) : nullptr, stride);
        const size_t pix = static_cast<size_t>(y) * static_cast<size_t>(res.width) + static_cast<size_t>(x);
        res.rgb[3 * pix] = p.r;
        res.rgb[3 * pix + 1] = p.g;
        res.rgb[3 * pix + 2] = p.b;
        res.values[pix] = p.value;
        res.depth[pix] = p.depth;
      }
    total_samples += samples;
  };
  const int ntiles = tiles_x * tiles_y;
  auto body = [&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, ntiles, 1), [&](const tbb::blocked_range<int>& r) {
      for (int t = r.begin(); t != r.end(); ++t) run_tile(t);
    });
  };
  if (opt.threads > 0) {
    tbb::task_arena arena(opt.threads);
    arena.execute(body);
  } else {
    body();
  }
  if (cancelled) throw Error("interrupted");
  res.samples = total_samples;
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return res;
}

RenderResult render(const Volume& volume, const RenderOptions& options) {
  const Renderer r(volume);
  return r.render(options);
}

Camera frame_volume(const Volume& vol, double aspect, double heading, double pitch, double fov, bool ortho) {
  // The box's corners in world: its centre and the radius of its bounding sphere.
  Vec3 lo{kInf, kInf, kInf}, hi = -lo;
  for (int c = 0; c < 8; ++c) {
    const Vec3 ijk{(c & 1) ? vol.nx - 1.0 : 0.0, (c & 2) ? vol.ny - 1.0 : 0.0, (c & 4) ? vol.nz - 1.0 : 0.0};
    const Vec3 w = vol.to_world(ijk);
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], w[a]);
      hi[a] = std::max(hi[a], w[a]);
    }
  }
  const Vec3 center = (lo + hi) * 0.5;
  const double radius = 0.5 * length(hi - lo);
  const double h = heading * std::numbers::pi / 180, p = pitch * std::numbers::pi / 180;
  const Vec3 forward{std::cos(p) * std::cos(h), std::cos(p) * std::sin(h), std::sin(p)};
  Camera cam;
  cam.present = true;
  cam.fov = fov;
  cam.orthographic = ortho;
  const double half_v = fov * std::numbers::pi / 360;
  const double half = std::min(half_v, std::atan(std::tan(half_v) * aspect));
  const double dist = radius / std::sin(half) * 1.02;
  cam.eye = center - forward * dist;
  cam.center = center;
  cam.up = std::abs(forward.z) > 0.999 ? Vec3{0, 1, 0} : Vec3{0, 0, 1};
  cam.height = 2.04 * radius / std::min(1.0, aspect);
  return cam;
}

}  // namespace raycast::volume
