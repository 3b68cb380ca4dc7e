// Line drawings, Roth's first application of ray casting (Roth 1982, §3:
// "the edges are where the surface seen changes between neighbouring
// rays"), with his coherence and his sub-pixel edge location:
//
//  1. Rays on a sparse grid (every `step` pixels). Between two grid
//     neighbours that see different surfaces, a binary search along the
//     pixel row or column finds neighbouring pixels that differ: seeds.
//  2. From the seeds the edges are followed cell by cell (a cell is a square
//     of four pixel centres; an edge enters and leaves it through sides whose
//     two pixels differ), casting rays only at the corners of the cells the
//     edge runs through — the marching-squares walk of contour tracing. So
//     the rays grow with the length of the edges, not with the image area.
//  3. Vector output: each differing pair is located to sub-pixel accuracy by
//     a binary search along the segment between the two pixel centres, the
//     points are chained through the cells into polylines (junctions where
//     three or more edges meet), the chains are fitted with lines and
//     elliptic arcs (render/edges_fit), and pieces that continue each other
//     through a junction (a line running on behind a corner, the two halves
//     of a rim) are joined.
//
// "Differ" compares the surfaces along the two rays layer by layer (the
// first hit only, or with hidden edges every crossing of the solid's
// surface): another primitive or face is an edge, except coplanar faces of
// different primitives (flush blocks of a union) and polygons of one
// polyhedron meeting at less than the crease angle (a tessellated curved
// surface). A smooth face has no creases, so on one face an edge is a jump
// in depth (the face hiding a part of itself).
//
// Every sample depends only on its pixel, and each phase casts its rays as
// a sorted batch spread over threads, so the result (rays counted included)
// does not depend on the thread count.
#include "raycast/edges.hpp"

#include <fmt/format.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <unordered_map>

#include "raycast/render.hpp"
#include "render/camera_rays.hpp"
#include "render/edges_fit.hpp"
#include "scene/scene_impl.hpp"

namespace raycast {

namespace {

constexpr uint32_t kInside = 0xfffffffeu;  // the ray starts inside the solid
constexpr size_t kMaxLayers = 64;          // hidden edges: deeper crossings are ignored
constexpr uint32_t kUnset = 0xffffffffu;
constexpr int kGapReach = 2;       // cells searched around the end of a followed edge
constexpr int kJunctionReach = 2;  // junction cells this close (in cells) are one junction
// Pixels: element ends this close to a junction may be joined through it.
// A line meeting an arc tangentially leaves the junction's cells spread
// along the tangent, a few pixels from where the curves really meet.
constexpr double kJoinReach = 6;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One crossing of the solid's surface along a sample ray.
struct Layer {
  uint32_t primitive = 0;
  uint32_t face = 0;  // for a mesh the polygon, not the triangle: a quad is one face
  float t = 0;
  float n[3] = {0, 0, 0};  // unit; against the ray at an entry, along it at an exit
  float slope = 0;         // tan of the angle between the ray and the normal: depth change per unit across
  double plane = kNaN;     // n·p on a planar face, NaN on a curved one
};

using Layers = std::span<const Layer>;

// Per-thread ray casting state: the evaluator's stacks, reused.
struct Caster {
  CsgEvaluator eval;
  SpanList spans;
  std::vector<Layer> layers;
  uint64_t rays = 0;
};

Box bounded_part(const Scene::Impl& s) {
  Box b;
  for (const Primitive& p : s.tree.primitives)
    if (p.world_box.bounded()) b.extend(p.world_box);
  if (b.empty()) b = Box{{-1, -1, -1}, {1, 1, 1}};
  return b;
}

// A pair of neighbouring pixels that see different surfaces.
struct Crossing {
  uint32_t pair;       // index of the pair's first pixel (left or top)
  bool vertical;       // false: (x, y)-(x+1, y); true: (x, y)-(x, y+1)
  uint8_t layer;       // the first layer where they differ (1: visible)
  bool third = false;  // a third surface lies between the two pixels (near a junction)
  ImagePoint pos;
  uint64_t surfaces = 0;  // the two faces it separates (at that layer), in either order
};

// A followed edge between junctions (or image borders, or dead ends).
struct Chain {
  std::vector<ImagePoint> points;
  bool closed = false, hidden = false, live = true;
  int j0 = -1, j1 = -1;  // junctions at the start and the end
};

// Where three or more edges meet (or a visible edge goes behind a surface).
struct Junction {
  ImagePoint pos;
};

class EdgeFinder {
 public:
  EdgeFinder(const Scene& scene, const EdgeOptions& options)
      : scene_(scene.impl()),
        o_(options),
        camera_(pick_camera(scene, options)),
        rays_(camera_, options.width, options.height),
        w_(options.width),
        h_(options.height),
        arena_(options.threads > 0 ? options.threads : tbb::info::default_concurrency()),
        step_(options.step > 0 ? options.step : std::max(8, std::max(w_, h_) / 128)) {
    cos_crease_ = std::cos(o_.crease_degrees * std::numbers::pi / 180);
    for (const Primitive& p : scene_.tree.primitives) mesh_.push_back(tessellated(p.type));
    // The width of a pixel at unit distance (perspective) or in world units (orthographic).
    pixel_size_ =
        camera_.orthographic ? camera_.height / h_ : 2 * std::tan(camera_.fov * std::numbers::pi / 360) / h_;
    const Box b = bounded_part(scene_);
    plane_tol_ = 1e-7 * (length(b.size()) + length(b.center())) + 1e-300;
  }

  EdgeDrawing run() {
    const auto start = std::chrono::steady_clock::now();
    EdgeDrawing d;
    d.width = w_;
    d.height = h_;
    d.camera = camera_;
    const size_t pixels = static_cast<size_t>(w_) * h_;
    sample_of_.assign(pixels, kUnset);
    hdiff_.assign(pixels, 0);
    vdiff_.assign(pixels, 0);
    cell_seen_.assign(has_cells() ? static_cast<size_t>(w_ - 1) * (h_ - 1) : 0, 0);
    if (o_.method == EdgeMethod::kPerPixel) {
      per_pixel();
      d.stats.grid_rays = samples_.size();
    } else {
      seed();
      d.stats.grid_rays = samples_.size();
      follow();
      d.stats.follow_rays = samples_.size() - d.stats.grid_rays;
    }
    d.raster = raster(d.stats.edge_pixels);
    std::vector<Crossing> crossings = collect_crossings();
    d.stats.crossings = crossings.size();
    if (o_.vector) {
      refine(crossings);
      d.stats.refine_rays = static_cast<uint64_t>(crossings.size()) * o_.refine_steps;
      build_chains(crossings);
      fit_and_join();
      emit(d);
    }
    for (const Caster& c : casters_) d.stats.rays += c.rays;
    d.stats.pixels = pixels;
    d.stats.step = o_.method == EdgeMethod::kCoherent ? step_ : 1;
    d.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return d;
  }

 private:
  // The centre of pixel p (row-major index) in image coordinates.
  double pixel_x(size_t p) const { return static_cast<double>(p % static_cast<size_t>(w_)) + 0.5; }
  double pixel_y(size_t p) const {
    const size_t row = p / static_cast<size_t>(w_);
    return static_cast<double>(row) + 0.5;
  }
  static Camera pick_camera(const Scene& scene, const EdgeOptions& o) {
    if (o.width <= 0 || o.height <= 0 || o.width > o.max_side || o.height > o.max_side)
      throw Error(fmt::format("image size {}x{} is outside 1x1 .. {}x{} (raise the limit with --max-size)",
                              o.width, o.height, o.max_side, o.max_side));
    // About 8 bytes a pixel for the coherent method's maps, and 50 more
    // (a stored sample) per pixel for the per-pixel method: refuse what
    // cannot fit rather than fail half-way.
    const double bytes = (o.method == EdgeMethod::kPerPixel ? 60.0 : 8.0) * o.width * o.height;
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
    if (pages > 0 && page > 0 && bytes > 0.8 * static_cast<double>(pages) * page)
      throw Error(fmt::format("image size {}x{} needs about {:.1f} GiB, more than this machine's memory",
                              o.width, o.height, bytes / (1u << 30)));
    if (o.step < 0 || o.step > 4096)
      throw Error(fmt::format("edge grid step must be 0 (automatic) to 4096, not {}", o.step));
    if (o.refine_steps < 0 || o.refine_steps > 40) throw Error("edge refinement steps must be 0 to 40");
    if (!(o.tolerance > 0) || !(o.crease_degrees > 0 && o.crease_degrees <= 180) || !(o.depth_jump > 0))
      throw Error("edge tolerance, crease angle and depth jump must be positive");
    if (o.camera) return *o.camera;
    if (scene.camera().present) return scene.camera();
    return automatic_camera(scene, static_cast<double>(o.width) / o.height, false);
  }

  // ---- Samples ----------------------------------------------------------

  void add_layer(std::vector<Layer>& out, const SurfaceRef& ref, double t, const Vec3& o, const Vec3& d,
                 bool entry) const {
    if (out.size() >= kMaxLayers) return;
    Layer l;
    l.t = static_cast<float>(t);
    if (!ref.is_surface()) {
      if (!entry) return;  // an end at infinity or the range's end: no surface
      l.primitive = kInside;
      out.push_back(l);
      return;
    }
    const Primitive& prim = scene_.tree.primitives[ref.primitive];
    const Vec3 p = o + t * d;
    Vec3 n = normalize(primitive_normal(prim, scene_.tree.shapes(), ref.face, p));
    if ((dot(n, d) > 0) == entry) n = -n;
    l.primitive = ref.primitive;
    l.face = visible_face(prim, scene_.tree.shapes(), ref.face);
    l.n[0] = static_cast<float>(n.x);
    l.n[1] = static_cast<float>(n.y);
    l.n[2] = static_cast<float>(n.z);
    const double c = std::fabs(dot(n, d));
    l.slope = static_cast<float>(std::min(1e6, std::sqrt(std::max(0.0, 1 - c * c)) / std::max(c, 1e-6)));
    if (planar_face(prim, scene_.tree.shapes(), ref.face)) l.plane = dot(n, p);
    out.push_back(l);
  }

  // The surfaces seen along the ray through image point (px, py).
  void cast(Caster& c, double px, double py, std::vector<Layer>& out) const {
    Vec3 o, d;
    rays_.ray(px, py, o, d);
    ++c.rays;
    out.clear();
    const RayD ray{o, d, 0, kInf};
    if (!o_.hidden) {
      Span span;
      if (c.eval.first_hit(scene_.tree, ray, span)) add_layer(out, span.in, span.t_in, o, d, true);
      return;
    }
    c.eval.all_spans(scene_.tree, ray, c.spans);
    for (const Span& s : c.spans) {
      add_layer(out, s.in, s.t_in, o, d, true);
      add_layer(out, s.out, s.t_out, o, d, false);
    }
  }

  Layers layers(size_t pixel) const {
    const auto [first, count] = samples_[sample_of_[pixel]];
    return {layers_.data() + first, count};
  }

  // Casts the pixels of the list that have no sample yet, as one batch over
  // the threads; stored in the list's sorted order.
  void ensure(std::vector<size_t>& pixels) {
    std::sort(pixels.begin(), pixels.end());
    pixels.erase(std::unique(pixels.begin(), pixels.end()), pixels.end());
    std::erase_if(pixels, [&](size_t p) { return sample_of_[p] != kUnset; });
    cast_batch(pixels);
  }

  void check_cancel() const {
    if (o_.cancel && o_.cancel->load(std::memory_order_relaxed)) throw Error("interrupted");
  }

  void cast_batch(const std::vector<size_t>& pixels) {
    check_cancel();
    const size_t n = pixels.size();
    if (n == 0) return;
    constexpr size_t kChunk = 256;
    const size_t chunks = (n + kChunk - 1) / kChunk;
    std::vector<std::vector<Layer>> chunk_layers(chunks);
    std::vector<uint32_t> counts(n);
    arena_.execute([&] {
      tbb::parallel_for(size_t{0}, chunks, [&](size_t c) {
        if (o_.cancel && o_.cancel->load(std::memory_order_relaxed)) return;
        Caster& caster = casters_.local();
        for (size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) {
          const size_t p = pixels[i];
          cast(caster, pixel_x(p), pixel_y(p), caster.layers);
          counts[i] = static_cast<uint32_t>(caster.layers.size());
          chunk_layers[c].insert(chunk_layers[c].end(), caster.layers.begin(), caster.layers.end());
        }
      });
    });
    check_cancel();
    samples_.reserve(samples_.size() + n);
    for (size_t c = 0, i = 0; c < chunks; ++c) {
      size_t offset = layers_.size();
      layers_.insert(layers_.end(), chunk_layers[c].begin(), chunk_layers[c].end());
      for (; i < std::min(n, (c + 1) * kChunk); ++i) {
        sample_of_[pixels[i]] = static_cast<uint32_t>(samples_.size());
        samples_.push_back({static_cast<uint32_t>(offset), counts[i]});
        offset += counts[i];
      }
    }
  }

  // ---- The test between neighbours ----------------------------------------

  // A smooth face has no creases, so on one face an edge is a jump in
  // depth (the face hiding a part of itself: a torus's inner outline)
  // beyond what the face's slope explains. Near an outline the depth grows
  // like the square root of the distance, so a secant between neighbours is
  // up to twice the slope at the flatter of the two points; three leaves a
  // margin.
  bool depth_jump(const Layer& a, const Layer& b) const {
    const double near = std::min(a.t, b.t);
    const double scale = camera_.orthographic ? camera_.height : near;
    const double across = camera_.orthographic ? pixel_size_ : pixel_size_ * near;
    const double expected = 3 * across * std::min(a.slope, b.slope);
    return std::fabs(a.t - b.t) > o_.depth_jump * scale + expected;
  }

  bool layers_differ(const Layer& a, const Layer& b) const {
    if (a.primitive == kInside || b.primitive == kInside) return a.primitive != b.primitive;
    if (a.primitive == b.primitive && a.face == b.face) return depth_jump(a, b);
    const double c = static_cast<double>(a.n[0]) * b.n[0] + static_cast<double>(a.n[1]) * b.n[1] +
                     static_cast<double>(a.n[2]) * b.n[2];
    // Polygons of one polyhedron meeting at less than the crease angle are
    // facets of a tessellated smooth surface, not edges.
    if (a.primitive == b.primitive && mesh_[a.primitive] && c >= cos_crease_) return depth_jump(a, b);
    // Flush faces of different primitives are one face of the solid.
    const bool coplanar = !std::isnan(a.plane) && !std::isnan(b.plane) && c > 1 - 1e-6 &&
                          std::fabs(a.plane - b.plane) <= plane_tol_;
    return !coplanar;
  }

  // The first layer (1-based) where the rays' surfaces differ; 0: none.
  int first_difference(Layers a, Layers b) const {
    const size_t n = std::min(a.size(), b.size());
    for (size_t k = 0; k < n; ++k)
      if (layers_differ(a[k], b[k])) return static_cast<int>(k) + 1;
    return a.size() != b.size() ? static_cast<int>(n) + 1 : 0;
  }

  int pixel_difference(size_t p, size_t q) const { return first_difference(layers(p), layers(q)); }

  size_t pix(int x, int y) const { return static_cast<size_t>(y) * w_ + x; }

  // ---- Phase 1: the sparse grid and the searches between its samples ------

  struct Interval {
    int fixed, lo, hi;  // row y = fixed (x from lo to hi), or column x = fixed
    bool row;
  };

  size_t interval_pixel(const Interval& iv, int at) const {
    return iv.row ? pix(at, iv.fixed) : pix(iv.fixed, at);
  }

  static std::vector<int> grid_coordinates(int size, int step) {
    std::vector<int> v;
    for (int i = 0; i < size; i += step) v.push_back(i);
    if (v.back() != size - 1) v.push_back(size - 1);
    return v;
  }

  void seed() {
    const std::vector<int> xs = grid_coordinates(w_, step_), ys = grid_coordinates(h_, step_);
    std::vector<size_t> need;
    for (int y : ys)
      for (int x : xs) need.push_back(pix(x, y));
    ensure(need);
    std::vector<Interval> active, next;
    auto consider = [&](const Interval& iv) {
      if (pixel_difference(interval_pixel(iv, iv.lo), interval_pixel(iv, iv.hi)) > 0) next.push_back(iv);
    };
    for (int y : ys)
      for (size_t i = 0; i + 1 < xs.size(); ++i) consider({y, xs[i], xs[i + 1], true});
    for (int x : xs)
      for (size_t i = 0; i + 1 < ys.size(); ++i) consider({x, ys[i], ys[i + 1], false});
    // Level by level, so that each level's rays are one batch.
    while (!next.empty()) {
      active.swap(next);
      next.clear();
      need.clear();
      for (const Interval& iv : active)
        if (iv.hi - iv.lo > 1) need.push_back(interval_pixel(iv, (iv.lo + iv.hi) / 2));
      ensure(need);
      for (const Interval& iv : active) {
        if (iv.hi - iv.lo == 1) {
          const int layer = pixel_difference(interval_pixel(iv, iv.lo), interval_pixel(iv, iv.hi));
          if (iv.row)
            mark_pair(false, pix(iv.lo, iv.fixed), layer);
          else
            mark_pair(true, pix(iv.fixed, iv.lo), layer);
          continue;
        }
        const int mid = (iv.lo + iv.hi) / 2;
        consider({iv.fixed, iv.lo, mid, iv.row});
        consider({iv.fixed, mid, iv.hi, iv.row});
      }
    }
  }

  // ---- Phase 2: following the edges cell by cell --------------------------

  // Cell (cx, cy) has the pixel centres (cx, cy) .. (cx + 1, cy + 1) as
  // corners; cells exist for 0 <= cx < w - 1, 0 <= cy < h - 1.
  bool has_cells() const { return w_ > 1 && h_ > 1; }
  size_t cell(int cx, int cy) const { return static_cast<size_t>(cy) * (w_ - 1) + cx; }

  void push_cell(int cx, int cy) {
    if (cx < 0 || cy < 0 || cx >= w_ - 1 || cy >= h_ - 1) return;
    const size_t c = cell(cx, cy);
    if (cell_seen_[c]) return;
    cell_seen_[c] = 1;
    frontier_.push_back(c);
  }

  // Records a pair's difference and, when they differ, queues the cells on
  // both sides of it.
  void mark_pair(bool vertical, size_t pair, int layer) {
    (vertical ? vdiff_ : hdiff_)[pair] = static_cast<uint8_t>(layer);
    if (layer == 0 || !has_cells()) return;
    const int x = static_cast<int>(pair % w_), y = static_cast<int>(pair / w_);
    if (vertical) {
      push_cell(x - 1, y);
      push_cell(x, y);
    } else {
      push_cell(x, y - 1);
      push_cell(x, y);
    }
  }

  void follow() {
    if (!has_cells()) return;
    std::vector<size_t> current, need;
    while (!frontier_.empty()) {
      current.swap(frontier_);
      frontier_.clear();
      need.clear();
      for (size_t c : current) {
        const int cx = static_cast<int>(c % (w_ - 1)), cy = static_cast<int>(c / (w_ - 1));
        for (int k = 0; k < 4; ++k) need.push_back(pix(cx + (k & 1), cy + (k >> 1)));
      }
      ensure(need);
      for (size_t c : current) {
        const int cx = static_cast<int>(c % (w_ - 1)), cy = static_cast<int>(c / (w_ - 1));
        const size_t p00 = pix(cx, cy), p10 = p00 + 1, p01 = p00 + w_, p11 = p01 + 1;
        const int sides[4] = {pixel_difference(p00, p10), pixel_difference(p01, p11),
                              pixel_difference(p00, p01), pixel_difference(p10, p11)};
        mark_pair(false, p00, sides[0]);
        mark_pair(false, p01, sides[1]);
        mark_pair(true, p00, sides[2]);
        mark_pair(true, p10, sides[3]);
        // An edge that ends inside a cell is a depth jump fading out (where
        // a face's outline in front of itself ends) or an edge that slips
        // between pixel centres: look around it, where the edge may go on
        // after a gap.
        if ((sides[0] > 0) + (sides[1] > 0) + (sides[2] > 0) + (sides[3] > 0) == 1)
          for (int dy = -kGapReach; dy <= kGapReach; ++dy)
            for (int dx = -kGapReach; dx <= kGapReach; ++dx) push_cell(cx + dx, cy + dy);
      }
    }
  }

  void per_pixel() {
    std::vector<size_t> all(static_cast<size_t>(w_) * h_);
    for (size_t i = 0; i < all.size(); ++i) all[i] = i;
    cast_batch(all);
    arena_.execute([&] {
      tbb::parallel_for(0, h_, [&](int y) {
        for (int x = 0; x < w_; ++x) {
          const size_t p = pix(x, y);
          if (x + 1 < w_) hdiff_[p] = static_cast<uint8_t>(pixel_difference(p, p + 1));
          if (y + 1 < h_) vdiff_[p] = static_cast<uint8_t>(pixel_difference(p, p + w_));
        }
      });
    });
  }

  // ---- The raster -----------------------------------------------------------

  double near_depth(size_t p) const {
    const Layers l = layers(p);
    return l.empty() ? kInf : l[0].t;
  }

  // One pixel per differing pair of the visible surface: the nearer of the
  // two (the occluding side of a silhouette; the left/upper one on a tie).
  std::vector<uint8_t> raster(uint64_t& count) const {
    std::vector<uint8_t> r(static_cast<size_t>(w_) * h_, 0);
    auto mark = [&](size_t p, size_t q) { r[near_depth(p) <= near_depth(q) ? p : q] = 1; };
    for (size_t p = 0; p < r.size(); ++p) {
      if (hdiff_[p] == 1) mark(p, p + 1);
      if (vdiff_[p] == 1) mark(p, p + w_);
    }
    count = static_cast<uint64_t>(std::count(r.begin(), r.end(), 1));
    return r;
  }

  // ---- Phase 3: sub-pixel crossings, chains, fitting ----------------------

  std::vector<Crossing> collect_crossings() const {
    std::vector<Crossing> out;
    for (int vertical = 0; vertical < 2; ++vertical) {
      const std::vector<uint8_t>& diff = vertical ? vdiff_ : hdiff_;
      for (size_t p = 0; p < diff.size(); ++p)
        if (diff[p] != 0) {
          const double x = pixel_x(p), y = pixel_y(p);
          const size_t q = p + (vertical ? w_ : 1);
          out.push_back({static_cast<uint32_t>(p), vertical != 0, diff[p], false,
                         vertical ? ImagePoint{x, y + 0.5} : ImagePoint{x + 0.5, y},
                         surface_pair(layers(p), layers(q), diff[p])});
        }
    }
    return out;
  }

  // Which two faces a crossing separates at its layer: an edge between
  // other faces begins where this changes (a junction).
  static uint64_t surface_pair(Layers a, Layers b, int layer) {
    auto key = [&](Layers l) {
      if (static_cast<size_t>(layer) > l.size()) return uint64_t{0xffffffffu};
      const Layer& x = l[layer - 1];
      return (static_cast<uint64_t>(x.primitive) << 20) ^ x.face;
    };
    const uint64_t ka = key(a), kb = key(b);
    const uint64_t lo = std::min(ka, kb), hi = std::max(ka, kb);
    return lo * 0x9E3779B97F4A7C15ull ^ (hi + 0x632BE59BD9B4E019ull);
  }

  // Roth's binary search across the edge: along the segment between the two
  // pixel centres, keep the half whose ends still differ at the same layer.
  void refine(std::vector<Crossing>& crossings) {
    check_cancel();
    if (o_.refine_steps == 0) return;
    arena_.execute([&] {
      tbb::parallel_for(size_t{0}, crossings.size(), [&](size_t i) {
        Caster& caster = casters_.local();
        Crossing& c = crossings[i];
        const size_t p = c.pair;
        const Layers lp = layers(p), lq = layers(p + (c.vertical ? w_ : 1));
        const double x0 = pixel_x(p), y0 = pixel_y(p);
        const double dx = c.vertical ? 0 : 1, dy = c.vertical ? 1 : 0;
        double lo = 0, hi = 1;
        std::vector<Layer>& m = caster.layers;
        for (int s = 0; s < o_.refine_steps; ++s) {
          const double mid = 0.5 * (lo + hi);
          cast(caster, x0 + mid * dx, y0 + mid * dy, m);
          const int f = first_difference(lp, m);
          if (f == 0 || f > c.layer) {
            lo = mid;
          } else {
            hi = mid;
            const int g = first_difference(lq, m);
            if (g != 0 && g <= c.layer) c.third = true;
          }
        }
        const double at = 0.5 * (lo + hi);
        c.pos = {x0 + at * dx, y0 + at * dy};
      });
    });
  }

  int find_crossing(bool vertical, size_t pair) const {
    const std::vector<uint32_t>& ids = vertical ? v_ids_ : h_ids_;
    const auto it = std::lower_bound(ids.begin(), ids.end(), static_cast<uint32_t>(pair));
    if (it == ids.end() || *it != pair) return -1;
    return static_cast<int>(it - ids.begin()) + (vertical ? static_cast<int>(h_ids_.size()) : 0);
  }

  // Links the crossings through the cells: a cell with two differing sides
  // joins their crossings; one with three or four (or a visible and a hidden
  // edge) is a junction. Then walks the links into chains.
  void build_chains(const std::vector<Crossing>& crossings) {
    const int n = static_cast<int>(crossings.size());
    for (const Crossing& c : crossings) (c.vertical ? v_ids_ : h_ids_).push_back(c.pair);
    if (n == 0 || !has_cells()) {
      for (const Crossing& c : crossings) {  // a one-pixel-high image: loose points
        Chain ch;
        ch.points = {c.pos};
        ch.hidden = c.layer > 1;
        chains_.push_back(std::move(ch));
      }
      return;
    }
    std::vector<size_t> cells;
    for (const Crossing& c : crossings) {
      const int x = static_cast<int>(c.pair % w_), y = static_cast<int>(c.pair / w_);
      const int cx0 = c.vertical ? x - 1 : x, cy0 = c.vertical ? y : y - 1;
      if (cx0 >= 0 && cy0 >= 0) cells.push_back(cell(cx0, cy0));
      if (x < w_ - 1 && y < h_ - 1) cells.push_back(cell(x, y));
    }
    std::sort(cells.begin(), cells.end());
    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    // Links: >= 0 another crossing, -1 none, <= -2 junction cell (-2 - k).
    std::vector<std::array<int, 2>> links(n, {-1, -1});
    auto add_link = [&](int c, int to) { (links[c][0] == -1 ? links[c][0] : links[c][1]) = to; };
    std::vector<size_t> junction_cells;
    std::vector<std::vector<int>> junction_crossings;
    for (size_t c : cells) {
      const int cx = static_cast<int>(c % (w_ - 1)), cy = static_cast<int>(c / (w_ - 1));
      const size_t p00 = pix(cx, cy);
      int sides[4], count = 0;
      for (const int s : {find_crossing(false, p00), find_crossing(true, p00 + 1),
                          find_crossing(false, p00 + w_), find_crossing(true, p00)})
        if (s >= 0) sides[count++] = s;
      if (count < 2) continue;  // an edge ends inside this cell
      if (count == 2 && (crossings[sides[0]].layer > 1) == (crossings[sides[1]].layer > 1) &&
          crossings[sides[0]].surfaces == crossings[sides[1]].surfaces) {
        add_link(sides[0], sides[1]);
        add_link(sides[1], sides[0]);
        continue;
      }
      const int k = static_cast<int>(junction_cells.size());
      junction_cells.push_back(c);
      junction_crossings.emplace_back(sides, sides + count);
      for (int i = 0; i < count; ++i) add_link(sides[i], -2 - k);
    }
    // Junction cells within kJunctionReach are one junction: three
    // surfaces meeting rarely leave a single cell with all three.
    const int jn = static_cast<int>(junction_cells.size());
    std::vector<int> parent(jn);
    for (int i = 0; i < jn; ++i) parent[i] = i;
    auto root = [&](int i) {
      while (parent[i] != i) i = parent[i] = parent[parent[i]];
      return i;
    };
    for (int i = 0; i < jn; ++i) {
      const int cx = static_cast<int>(junction_cells[i] % (w_ - 1)),
                cy = static_cast<int>(junction_cells[i] / (w_ - 1));
      for (int dy = -kJunctionReach; dy <= kJunctionReach; ++dy)
        for (int dx = -kJunctionReach; dx <= kJunctionReach; ++dx) {
          const int nx = cx + dx, ny = cy + dy;
          if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= w_ - 1 || ny >= h_ - 1) continue;
          const auto it = std::lower_bound(junction_cells.begin(), junction_cells.end(), cell(nx, ny));
          if (it != junction_cells.end() && *it == cell(nx, ny)) {
            const int a = root(i), b = root(static_cast<int>(it - junction_cells.begin()));
            if (a != b) parent[std::max(a, b)] = std::min(a, b);
          }
        }
    }
    std::vector<int> junction_of(jn, -1);
    std::vector<int> cells_in;
    for (int i = 0; i < jn; ++i) {
      const int r = root(i);
      if (junction_of[r] < 0) {
        junction_of[r] = static_cast<int>(junctions_.size());
        junctions_.push_back({});
        cells_in.push_back(0);
      }
      const int j = junction_of[r];
      junction_of[i] = j;
      const int cx = static_cast<int>(junction_cells[i] % (w_ - 1)),
                cy = static_cast<int>(junction_cells[i] / (w_ - 1));
      junctions_[j].pos.x += cx + 1;  // the cell's centre, in image coordinates
      junctions_[j].pos.y += cy + 1;
      ++cells_in[j];
    }
    for (size_t j = 0; j < junctions_.size(); ++j) {
      junctions_[j].pos.x /= cells_in[j];
      junctions_[j].pos.y /= cells_in[j];
    }
    auto junction_link = [&](int link) { return link <= -2 ? junction_of[-2 - link] : -1; };
    // Walk the chains.
    std::vector<uint8_t> visited(n, 0);
    auto crossing_links = [&](int c) { return (links[c][0] >= 0) + (links[c][1] >= 0); };
    for (int c = 0; c < n; ++c) {
      // A crossing inside a junction (both sides the same junction) is part of it.
      const int ja = junction_link(links[c][0]), jb = junction_link(links[c][1]);
      if (ja >= 0 && ja == jb) visited[c] = 1;
    }
    auto walk = [&](int start, bool closed) {
      Chain ch;
      ch.closed = closed;
      ch.hidden = crossings[start].layer > 1;
      int prev = -1, cur = start;
      // The start's junction (an open chain starts at an end).
      for (int k = 0; k < 2 && !closed; ++k)
        if (links[start][k] < -1) {
          ch.j0 = junction_link(links[start][k]);
          break;
        }
      std::vector<uint8_t> third;
      while (true) {
        visited[cur] = 1;
        ch.points.push_back(crossings[cur].pos);
        third.push_back(crossings[cur].third);
        int next = -1;
        for (int k = 0; k < 2; ++k) {
          const int l = links[cur][k];
          if (l >= 0 && l != prev && !visited[l]) {
            next = l;
            break;
          }
        }
        if (next < 0) break;
        prev = cur;
        cur = next;
      }
      if (!closed) {
        // The end's junction: for a one-point chain, the other junction link.
        bool skipped = false;
        for (int k = 0; k < 2; ++k)
          if (links[cur][k] < -1) {
            const int j = junction_link(links[cur][k]);
            if (cur == start && j == ch.j0 && !skipped) {
              skipped = true;
              continue;
            }
            ch.j1 = j;
          }
      }
      // A point found between two surfaces with a third one in between may
      // lie on another edge (the binary search kept to the third surface);
      // near junctions such points would bend the fitted ends. Leave them
      // out unless nothing else is left (a sliver thinner than a pixel).
      const size_t clean = static_cast<size_t>(std::count(third.begin(), third.end(), 0));
      if (clean >= 2 && clean < third.size()) {
        size_t k = 0;
        for (size_t i = 0; i < third.size(); ++i)
          if (!third[i]) ch.points[k++] = ch.points[i];
        ch.points.resize(k);
      }
      chains_.push_back(std::move(ch));
    };
    for (int c = 0; c < n; ++c)
      if (!visited[c] && crossing_links(c) < 2) walk(c, false);
    for (int c = 0; c < n; ++c)
      if (!visited[c]) walk(c, true);
    contract_short_chains(cells_in);
  }

  // A chain of a few points between two junctions is one junction seen
  // through the pixel grid (a corner where three faces meet seldom falls in
  // a single cell): the junctions become one and the chain goes. So does a
  // stub from a junction back into itself.
  void contract_short_chains(const std::vector<int>& cells_in) {
    const int jn = static_cast<int>(junctions_.size());
    std::vector<int> parent(jn);
    for (int i = 0; i < jn; ++i) parent[i] = i;
    auto root = [&](int i) {
      while (parent[i] != i) i = parent[i] = parent[parent[i]];
      return i;
    };
    auto is_short = [](const Chain& ch) {
      return !ch.closed && ch.j0 >= 0 && ch.j1 >= 0 && ch.points.size() <= 3;
    };
    for (const Chain& ch : chains_)
      if (is_short(ch)) {
        const int a = root(ch.j0), b = root(ch.j1);
        const ImagePoint pa = junctions_[a].pos, pb = junctions_[b].pos;
        if (a != b && std::hypot(pa.x - pb.x, pa.y - pb.y) <= 3.5) parent[std::max(a, b)] = std::min(a, b);
      }
    // Positions: the mean of all the cells of the merged junction.
    std::vector<ImagePoint> sum(jn);
    std::vector<int> count(jn, 0);
    for (int i = 0; i < jn; ++i) {
      const int r = root(i);
      sum[r].x += junctions_[i].pos.x * cells_in[i];
      sum[r].y += junctions_[i].pos.y * cells_in[i];
      count[r] += cells_in[i];
    }
    for (int i = 0; i < jn; ++i)
      if (root(i) == i) junctions_[i].pos = {sum[i].x / count[i], sum[i].y / count[i]};
    for (Chain& ch : chains_) {
      if (ch.j0 >= 0) ch.j0 = root(ch.j0);
      if (ch.j1 >= 0) ch.j1 = root(ch.j1);
      if (is_short(ch) && ch.j0 == ch.j1) ch.live = false;
    }
  }

  edges::FitLimits limits() const {
    edges::FitLimits l;
    l.tolerance = o_.tolerance;
    l.max_radius = 8.0 * std::max(w_, h_);
    return l;
  }

  // A fitted piece with the points it was fitted to, for joining pieces
  // across junctions.
  struct Element {
    edges::Piece piece;
    std::vector<ImagePoint> points;
    bool hidden = false, live = true;
  };

  void fit_and_join() {
    // Fit each chain; a piece's points are the chain's (a closed chain's
    // pieces may wrap around its start).
    std::vector<std::array<int, 2>> chain_ends;  // per element: the junction at its start / end, or -1
    for (const Chain& ch : chains_) {
      if (!ch.live) continue;
      const std::vector<edges::Piece> pieces = edges::fit_chain(ch.points, ch.closed, limits());
      const int n = static_cast<int>(ch.points.size());
      for (size_t k = 0; k < pieces.size(); ++k) {
        Element e;
        e.piece = pieces[k];
        e.hidden = ch.hidden;
        const int first = e.piece.first, last = e.piece.last;
        if (ch.closed && pieces.size() == 1 && e.piece.element.closed()) {
          e.points = ch.points;
        } else {
          for (int i = first;; i = (i + 1) % n) {
            e.points.push_back(ch.points[i]);
            if (i == last % n && (i != first || e.points.size() > 1)) break;
          }
        }
        elements_.push_back(std::move(e));
        chain_ends.push_back(
            {!ch.closed && k == 0 ? ch.j0 : -1, !ch.closed && k + 1 == pieces.size() ? ch.j1 : -1});
      }
    }
    snap_to_junctions(chain_ends);
    join_at_junctions();
  }

  // Junction points: the point nearest (in least squares) to the tangent
  // lines of the pieces that end there, held near the junction's cells by a
  // weak pull so that lines meeting tangentially stay determined. The ends
  // are then moved onto it.
  void snap_to_junctions(const std::vector<std::array<int, 2>>& chain_ends) {
    std::vector<std::vector<std::pair<int, int>>> incident(junctions_.size());
    for (size_t e = 0; e < elements_.size(); ++e)
      for (int end = 0; end < 2; ++end)
        if (chain_ends[e][end] >= 0) incident[chain_ends[e][end]].push_back({static_cast<int>(e), end});
    for (size_t j = 0; j < junctions_.size(); ++j) {
      if (incident[j].empty()) continue;
      Junction& jn = junctions_[j];
      const double mu = 0.01;
      double a11 = mu, a12 = 0, a22 = mu, b1 = mu * jn.pos.x, b2 = mu * jn.pos.y;
      for (const auto& [e, end] : incident[j]) {
        const edges::Piece& p = elements_[e].piece;
        const ImagePoint at = end == 0 ? p.element.a : p.element.b;
        const ImagePoint d = edges::piece_end_direction(p, end == 1);
        const double nx = -d.y, ny = d.x, c = nx * at.x + ny * at.y;
        a11 += nx * nx;
        a12 += nx * ny;
        a22 += ny * ny;
        b1 += nx * c;
        b2 += ny * c;
      }
      const double det = a11 * a22 - a12 * a12;
      ImagePoint x{(a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det};
      if (!(std::hypot(x.x - jn.pos.x, x.y - jn.pos.y) <= 2.5)) x = jn.pos;
      jn.pos = x;
      for (const auto& [e, end] : incident[j]) edges::move_piece_end(elements_[e].piece, end == 1, x);
    }
  }

  // The junction within reach of an image point, or -1: a look-up in
  // buckets of the reach's size.
  int64_t bucket_key(int64_t bx, int64_t by) const {
    return by * (w_ / static_cast<int>(kJoinReach) + 3) + bx;
  }

  void bucket_junctions() {
    for (size_t j = 0; j < junctions_.size(); ++j) {
      const ImagePoint p = junctions_[j].pos;
      buckets_[bucket_key(static_cast<int64_t>(std::floor(p.x / kJoinReach)),
                          static_cast<int64_t>(std::floor(p.y / kJoinReach)))]
          .push_back(static_cast<int>(j));
    }
  }

  int junction_near(ImagePoint p) const {
    int best = -1;
    double best_d = kJoinReach;
    const auto bx = static_cast<int64_t>(std::floor(p.x / kJoinReach));
    const auto by = static_cast<int64_t>(std::floor(p.y / kJoinReach));
    for (int64_t y = by - 1; y <= by + 1; ++y)
      for (int64_t x = bx - 1; x <= bx + 1; ++x) {
        const auto it = buckets_.find(bucket_key(x, y));
        if (it == buckets_.end()) continue;
        for (const int j : it->second) {
          const double d = std::hypot(p.x - junctions_[j].pos.x, p.y - junctions_[j].pos.y);
          if (d < best_d || (d == best_d && best >= 0 && j < best)) {
            best_d = d;
            best = j;
          }
        }
      }
    return best;
  }

  // Tries to make elements a and b (a's end `ea`, b's end `eb` near one
  // junction) one element: a line running on behind a corner of another
  // surface, a rim split where a silhouette meets it. The joined points
  // must fit one line or one ellipse at the strict tolerance: true lines
  // and conics fit far closer than that, unrelated pieces do not.
  bool try_join(int a, int ea, int b, int eb, int far_a, int far_b) {
    Element& A = elements_[a];
    const EdgeElement::Kind kind = A.piece.element.kind;
    edges::FitLimits strict = limits();
    strict.tolerance = std::min(strict.tolerance, 0.15);
    edges::Piece merged;
    if (a == b) {  // both ends of one arc near one junction: a whole ellipse
      if (kind != EdgeElement::Kind::kArc || A.piece.element.closed()) return false;
      if (!edges::fit_arc(A.points, true, strict, merged)) return false;
      A.piece = merged;
      return true;
    }
    Element& B = elements_[b];
    if (A.hidden != B.hidden || B.piece.element.kind != kind || A.piece.element.closed() ||
        B.piece.element.closed())
      return false;
    // a runs into the junction, b runs out of it.
    std::vector<ImagePoint> pts = A.points;
    if (ea == 0) std::reverse(pts.begin(), pts.end());
    const size_t na = pts.size();
    pts.insert(pts.end(), B.points.begin(), B.points.end());
    if (eb == 1) std::reverse(pts.begin() + static_cast<std::ptrdiff_t>(na), pts.end());
    const ImagePoint start = ea == 0 ? A.piece.element.b : A.piece.element.a;
    const ImagePoint end = eb == 0 ? B.piece.element.b : B.piece.element.a;
    const bool closes = kind == EdgeElement::Kind::kArc && far_a >= 0 && far_a == far_b;
    bool ok;
    if (kind == EdgeElement::Kind::kLine)
      ok = edges::fit_segment(pts, strict, merged);
    else
      ok =
          (closes && edges::fit_arc(pts, true, strict, merged)) || edges::fit_arc(pts, false, strict, merged);
    if (!ok) return false;
    // The joined element keeps the outer ends (already at their junctions).
    if (!merged.element.closed()) {
      edges::move_piece_end(merged, false, start);
      edges::move_piece_end(merged, true, end);
    }
    A.piece = merged;
    A.points = std::move(pts);
    B.live = false;
    return true;
  }

  void join_at_junctions() {
    bucket_junctions();
    // Every open element end near a junction, listed by junction; entries
    // go stale when their element is joined (checked through `at`).
    std::vector<std::vector<std::pair<int, int>>> near(junctions_.size());
    std::vector<std::array<int, 2>> at(elements_.size(), {-1, -1});
    auto locate = [&](int e) {
      const Element& el = elements_[e];
      for (int end = 0; end < 2; ++end) {
        at[e][end] = el.piece.element.closed()
                         ? -1
                         : junction_near(end == 0 ? el.piece.element.a : el.piece.element.b);
        if (at[e][end] >= 0) near[at[e][end]].push_back({e, end});
      }
    };
    for (size_t e = 0; e < elements_.size(); ++e) locate(static_cast<int>(e));
    auto valid = [&](int j, const std::pair<int, int>& v) {
      return elements_[v.first].live && at[v.first][v.second] == j;
    };
    for (bool any = true; any;) {
      any = false;
      for (size_t j = 0; j < near.size(); ++j) {
        for (bool joined = true; joined;) {
          joined = false;
          std::erase_if(near[j], [&](const auto& v) { return !valid(static_cast<int>(j), v); });
          const auto& list = near[j];
          for (size_t x = 0; x < list.size() && !joined; ++x)
            for (size_t y = x + 1; y < list.size() && !joined; ++y) {
              const auto [a, ea] = list[x];
              const auto [b, eb] = list[y];
              if (a == b && ea == eb) continue;
              joined = try_join(a, ea, b, eb, at[a][1 - ea], at[b][1 - eb]);
              if (joined) locate(a);
            }
          any = any || joined;
        }
      }
    }
  }

  void emit(EdgeDrawing& d) const {
    for (const Chain& ch : chains_)
      if (ch.live) d.polylines.push_back({ch.points, ch.closed, ch.hidden});
    for (const Element& el : elements_) {
      if (!el.live) continue;
      EdgeElement e = el.piece.element;
      if (e.kind == EdgeElement::Kind::kLine && e.a.x == e.b.x && e.a.y == e.b.y) continue;  // a dot
      e.hidden = el.hidden;
      d.elements.push_back(e);
    }
  }

  const Scene::Impl& scene_;
  const EdgeOptions& o_;
  Camera camera_;
  CameraRays rays_;
  int w_, h_;
  double cos_crease_ = 0, plane_tol_ = 0, pixel_size_ = 0;
  std::vector<uint8_t> mesh_;  // per primitive: its faces tessellate a surface (a polyhedron)
  tbb::task_arena arena_;
  int step_;  // the sparse grid's spacing
  tbb::enumerable_thread_specific<Caster> casters_;

  std::vector<uint32_t> sample_of_;                     // per pixel: its sample, or kUnset
  std::vector<std::pair<uint32_t, uint32_t>> samples_;  // first layer, layer count
  std::vector<Layer> layers_;
  // Per pair, by its first pixel: the first layer where the pixels differ
  // (0: they do not, or were not compared).
  std::vector<uint8_t> hdiff_, vdiff_;
  std::vector<uint8_t> cell_seen_;  // cells queued for following
  std::vector<size_t> frontier_;

  std::vector<uint32_t> h_ids_, v_ids_;  // crossings' pairs, sorted (h first, then v)
  std::vector<Chain> chains_;
  std::vector<Junction> junctions_;
  std::vector<Element> elements_;
  std::unordered_map<int64_t, std::vector<int>> buckets_;  // junctions by kJoinReach-sized square
};

}  // namespace

EdgeDrawing draw_edges(const Scene& scene, const EdgeOptions& options) {
  EdgeFinder finder(scene, options);
  return finder.run();
}

}  // namespace raycast
