// raycast — line drawings (Roth's first application): the visible edges of
// a solid, found where the visible surface at a point of the image differs
// from its neighbour's, followed into curves and fitted to lines and
// elliptic arcs; optionally the hidden edges too.
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "raycast/scene.hpp"

namespace raycast {

/// A point of the image in pixels: (0, 0) is the top-left corner of the
/// top-left pixel, x to the right, y down; pixel (i, j) has its centre at
/// (i + 0.5, j + 0.5).
struct ImagePoint {
  double x = 0, y = 0;
};

enum class EdgeMethod {
  /// Roth's coherence: rays on a sparse grid, a binary search between grid
  /// neighbours that see different surfaces, then the edges followed pixel
  /// by pixel. Rays grow with the length of the edges, not the image area.
  kCoherent,
  /// One ray per pixel, every pair of neighbours compared (the reference).
  kPerPixel,
};

struct EdgeOptions {
  int width = 800, height = 600;
  /// The view. Unset: the scene's camera(...), or else automatic_camera().
  std::optional<Camera> camera;
  EdgeMethod method = EdgeMethod::kCoherent;
  /// Coherent: the spacing of the sparse grid, in pixels; 0 chooses
  /// max(8, max(width, height) / 128), so that the grid has a bounded
  /// number of rays and only the edges' rays grow with the resolution.
  /// Features that fit between grid samples without touching an edge that
  /// does cross the grid can be missed, so keep it below the smallest
  /// feature of interest.
  int step = 0;
  /// Follow the edges to sub-pixel accuracy and fit lines and arcs (for
  /// SVG). false: only the raster (no extra rays across the edges).
  bool vector = true;
  /// Also find edges hidden behind the visible surface (every surface along
  /// each ray, not only the first). Vector output only; the raster stays
  /// the visible edges.
  bool hidden = false;
  /// Polygons of one polyhedron whose normals differ by less than this
  /// (degrees) are facets of a tessellated smooth surface: no edge between
  /// them. Faces of other primitives always make an edge where they meet,
  /// unless they are coplanar (flush blocks of a union).
  double crease_degrees = 20;
  /// On one smooth face, neighbours whose depths differ by more than this
  /// fraction of the distance (perspective) or of the view height
  /// (orthographic), beyond what the face's slope explains, see the face
  /// hide a part of itself (a torus's inner outline).
  double depth_jump = 0.01;
  /// Fitted lines and arcs stay this close to the followed edge (pixels).
  double tolerance = 0.5;
  /// Binary-search steps across each edge crossing: accuracy 2^-(steps+1) px.
  int refine_steps = 6;
  int threads = 0;  // 0: all cores
  /// When set and it becomes true, the work stops at the next batch of rays
  /// and throws raycast::Error("interrupted").
  const std::atomic<bool>* cancel = nullptr;
  /// The largest width or height accepted.
  int max_side = 16384;
};

/// A fitted piece of edge: a straight segment or an elliptic arc.
struct EdgeElement {
  enum class Kind { kLine, kArc };
  Kind kind = Kind::kLine;
  bool hidden = false;
  ImagePoint a, b;  // the ends (for a closed ellipse, a == b)
  // Arc: the ellipse c + R(rotation)·(rx cos θ, ry sin θ), for θ from theta0
  // to theta0 + sweep (radians; sweep ±2π for a whole ellipse). rotation
  // turns the x axis towards the y axis (clockwise on screen, as in SVG).
  ImagePoint center;
  double rx = 0, ry = 0, rotation = 0, theta0 = 0, sweep = 0;

  ImagePoint at(double theta) const;
  bool closed() const;
};

/// A followed edge: sub-pixel points on the edge, in order.
struct EdgePolyline {
  std::vector<ImagePoint> points;
  bool closed = false;
  bool hidden = false;
};

struct EdgeStats {
  uint64_t rays = 0;         // every ray cast
  uint64_t pixels = 0;       // width × height: what one ray per pixel would cost
  uint64_t grid_rays = 0;    // coherent: the sparse grid and the searches between its samples
  uint64_t follow_rays = 0;  // coherent: following the edges pixel by pixel
  uint64_t refine_rays = 0;  // the binary searches across the edges (vector output)
  uint64_t edge_pixels = 0;  // pixels set in the raster
  uint64_t crossings = 0;    // neighbour pairs that see different surfaces (all layers)
  int step = 0;              // coherent: the sparse grid's spacing used
  double seconds = 0;
};

struct EdgeDrawing {
  int width = 0, height = 0;
  Camera camera;                // the view used
  std::vector<uint8_t> raster;  // width × height, row 0 at the top: 1 on a visible edge, else 0
  std::vector<EdgePolyline> polylines;
  std::vector<EdgeElement> elements;
  EdgeStats stats;
};

/// Finds the edges of the scene's solid in the view. Throws raycast::Error
/// for impossible options. The result does not depend on the thread count.
EdgeDrawing draw_edges(const Scene& scene, const EdgeOptions& options);

/// The raster as an 8-bit gray PNG: black edges on white ("-": standard output).
void write_edges_png(const std::string& path, const EdgeDrawing& drawing);
/// The fitted lines and arcs as SVG, black on white; hidden edges dashed.
/// Written whole or not at all ("-": standard output).
void write_edges_svg(const std::string& path, const EdgeDrawing& drawing);

}  // namespace raycast
