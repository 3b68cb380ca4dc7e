// The edge finder behind draw_edges (render/edges.cpp): its state, and its
// phases declared here and defined one concern a file:
//  - edges_sample.cpp: casting the sample rays (the layers a ray sees), the
//    sparse grid and its binary searches, following the edges cell by cell,
//    the per-pixel method, the raster, and the differing pairs located to
//    sub-pixel accuracy (refine);
//  - edges_chain.cpp: the differing pairs linked through the cells into
//    chains and junctions;
//  - edges_join.cpp: the chains fitted with lines and arcs (render/edges_fit)
//    and the pieces joined through junctions, then the drawing's elements.
// The test between neighbours (layers_differ) stays inline here: it runs for
// every compared pair. Internal to src/render (not a public header).
#pragma once

#include <tbb/enumerable_thread_specific.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <unordered_map>
#include <utility>
#include <vector>

#include "raycast/edges.hpp"
#include "raycast/render.hpp"
#include "render/camera_rays.hpp"
#include "render/edges_fit.hpp"
#include "scene/scene_impl.hpp"

namespace raycast::edges {

inline constexpr uint32_t kInside = 0xfffffffeu;  // the ray starts inside the solid
inline constexpr size_t kMaxLayers = 64;          // hidden edges: deeper crossings are ignored
inline constexpr uint32_t kUnset = 0xffffffffu;
inline constexpr int kGapReach = 2;       // cells searched around the end of a followed edge
inline constexpr int kJunctionReach = 2;  // junction cells this close (in cells) are one junction
// Pixels: element ends this close to a junction may be joined through it.
// A line meeting an arc tangentially leaves the junction's cells spread
// along the tangent, a few pixels from where the curves really meet.
inline constexpr double kJoinReach = 6;
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Two unit normals whose dot product is above 1 - kParallelCosine (an angle
// under about 0.08°, in float normals) are one orientation: flush faces.
inline constexpr double kParallelCosine = 1e-6;
// A layer's slope (depth change per unit across) is capped here, and its
// cosine floored at kGrazingCosine: a ray grazing the surface.
inline constexpr double kMaxSlope = 1e6;
inline constexpr double kGrazingCosine = 1e-6;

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
  EdgeFinder(const Scene& scene, const EdgeOptions& options);
  EdgeDrawing run();

 private:
  // The centre of pixel p (row-major index) in image coordinates.
  double pixel_x(size_t p) const { return static_cast<double>(p % static_cast<size_t>(w_)) + 0.5; }
  double pixel_y(size_t p) const {
    const size_t row = p / static_cast<size_t>(w_);
    return static_cast<double>(row) + 0.5;
  }
  static Camera pick_camera(const Scene& scene, const EdgeOptions& o);

  // ---- Samples ----------------------------------------------------------

  void add_layer(std::vector<Layer>& out, const SurfaceRef& ref, double t, const Vec3& o, const Vec3& d,
                 bool entry) const;

  void cast(Caster& c, double px, double py, std::vector<Layer>& out) const;

  Layers layers(size_t pixel) const {
    const auto [first, count] = samples_[sample_of_[pixel]];
    return {layers_.data() + first, count};
  }

  void ensure(std::vector<size_t>& pixels);

  void check_cancel() const {
    if (o_.cancel && o_.cancel->load(std::memory_order_relaxed)) throw Error("interrupted");
  }

  void cast_batch(const std::vector<size_t>& pixels);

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
    const bool coplanar = !std::isnan(a.plane) && !std::isnan(b.plane) && c > 1 - kParallelCosine &&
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

  static std::vector<int> grid_coordinates(int size, int step);
  void seed();

  // ---- Phase 2: following the edges cell by cell --------------------------

  // Cell (cx, cy) has the pixel centres (cx, cy) .. (cx + 1, cy + 1) as
  // corners; cells exist for 0 <= cx < w - 1, 0 <= cy < h - 1.
  bool has_cells() const { return w_ > 1 && h_ > 1; }
  size_t cell(int cx, int cy) const { return static_cast<size_t>(cy) * (w_ - 1) + cx; }

  void push_cell(int cx, int cy);
  void mark_pair(bool vertical, size_t pair, int layer);
  void follow();
  void per_pixel();

  // ---- The raster -----------------------------------------------------------

  double near_depth(size_t p) const {
    const Layers l = layers(p);
    return l.empty() ? kInf : l[0].t;
  }

  std::vector<uint8_t> raster(uint64_t& count) const;

  // ---- Phase 3: sub-pixel crossings, chains, fitting ----------------------

  std::vector<Crossing> collect_crossings() const;
  static uint64_t surface_pair(Layers a, Layers b, int layer);
  void refine(std::vector<Crossing>& crossings);
  int find_crossing(bool vertical, size_t pair) const;
  void build_chains(const std::vector<Crossing>& crossings);
  void contract_short_chains(const std::vector<int>& cells_in);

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

  void fit_and_join();
  void snap_to_junctions(const std::vector<std::array<int, 2>>& chain_ends);

  // The junction within reach of an image point, or -1: a look-up in
  // buckets of the reach's size.
  int64_t bucket_key(int64_t bx, int64_t by) const {
    return by * (w_ / static_cast<int>(kJoinReach) + 3) + bx;
  }

  void bucket_junctions();
  int junction_near(ImagePoint p) const;
  bool try_join(int a, int ea, int b, int eb, int far_a, int far_b);
  void join_at_junctions();
  void emit(EdgeDrawing& d) const;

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

}  // namespace raycast::edges
