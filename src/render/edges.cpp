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
//
// The phases live in edges_sample.cpp, edges_chain.cpp and edges_join.cpp
// (render/edge_finder.hpp lists them); this file holds the set-up and the
// order they run in.
#include "raycast/edges.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "core/tolerances.hpp"
#include "render/bounded_part.hpp"
#include "render/edge_finder.hpp"

namespace raycast {

namespace edges {

EdgeFinder::EdgeFinder(const Scene& scene, const EdgeOptions& options)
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
  // Plane values n·p grow with the distance from the origin as well as the size.
  const Box b = bounded_part(scene_, BoundedPart::kAllPrimitives);
  plane_tol_ = tolerance::kSceneRelative * (length(b.size()) + length(b.center())) + tolerance::kTinyScale;
}

EdgeDrawing EdgeFinder::run() {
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

Camera EdgeFinder::pick_camera(const Scene& scene, const EdgeOptions& o) {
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

}  // namespace edges

EdgeDrawing draw_edges(const Scene& scene, const EdgeOptions& options) {
  edges::EdgeFinder finder(scene, options);
  return finder.run();
}

}  // namespace raycast
