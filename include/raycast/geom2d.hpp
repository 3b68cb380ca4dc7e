// raycast — 2-D geometry queries (the reference texts' computational-geometry
// section): point in polygon by the even-odd and non-zero winding rules, the
// first hit of rays among segments through a bounding-volume hierarchy, and
// the visibility polygon of a point among segments.
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace raycast::geom2d {

struct Point2 {
  double x = 0, y = 0;
};

struct Segment2 {
  Point2 a, b;
};

/// Which points a closed polygon (one or more contours, possibly
/// self-intersecting) contains.
enum class FillRule {
  kEvenOdd,  // an odd number of boundary crossings to infinity
  kNonZero,  // a winding number other than zero
};

/// The winding number of the closed contours around p: the signed number of
/// times the boundary turns around p (+1 per counter-clockwise turn). Each
/// contour is closed implicitly (last vertex back to the first). Points on
/// the boundary get the count of an infinitesimally higher point (y + 0).
/// The crossing rule is Hormann and Agathos (2001), "The point in polygon
/// problem for arbitrary polygons": an upward edge crossing the rightward
/// ray counts +1, a downward one -1; half-open in y, so a vertex on the ray
/// counts once.
int winding_number(std::span<const std::vector<Point2>> contours, Point2 p);
/// The number of edges the ray from p toward +x crosses (the even-odd count),
/// with the same half-open rule.
int crossing_count(std::span<const std::vector<Point2>> contours, Point2 p);
/// True when the polygon contains p under the rule.
bool contains(std::span<const std::vector<Point2>> contours, Point2 p, FillRule rule);
/// True when p lies within `tolerance` of an edge of the contours.
bool on_boundary(std::span<const std::vector<Point2>> contours, Point2 p, double tolerance);

/// The first segment a ray o + t·d (t in [t_min, t_max]) meets.
struct SegmentHit {
  double t = std::numeric_limits<double>::infinity();
  int segment = -1;  // -1: no hit
  Point2 point;
};

/// A bounding-volume hierarchy over N segments (median split on the longer
/// axis of the centres' box, leaves of up to 4): a ray visits O(log n) nodes
/// for well-spread segments. Immutable once built, safe for many threads.
class SegmentBvh {
 public:
  SegmentBvh() = default;
  /// Throws raycast::Error when a segment has a non-finite coordinate.
  explicit SegmentBvh(std::vector<Segment2> segments);

  /// The nearest segment along the ray; t in units of |d| (a unit d gives
  /// distances). A ray along a segment's line (parallel) does not hit it.
  SegmentHit first_hit(Point2 o, Point2 d, double t_min = 0,
                       double t_max = std::numeric_limits<double>::infinity()) const;
  /// The same for many rays (o, d pairs), spread over `threads` cores (0: all).
  void first_hits(std::span<const Point2> origins, std::span<const Point2> dirs, std::span<SegmentHit> hits,
                  int threads = 0) const;

  const std::vector<Segment2>& segments() const { return segments_; }
  /// Nodes visited by the last query on this thread (for the O(log n) test).
  static int last_visits();

 private:
  struct Node {
    double lo_x, lo_y, hi_x, hi_y;
    uint32_t first;  // leaf: first index into order_; inner: the left child
    uint32_t count;  // leaf: number of segments; 0 for an inner node
    uint32_t right;  // inner: the right child
  };
  uint32_t build(uint32_t begin, uint32_t end, std::vector<Point2>& centres);
  std::vector<Segment2> segments_;
  std::vector<uint32_t> order_;
  std::vector<Node> nodes_;
};

/// The ray parameter t where the line o + t·d meets segment s (ends
/// included; t may be negative), or +inf when they do not meet or are
/// parallel. Shared by the BVH and by brute-force checks.
double ray_segment(Point2 o, Point2 d, const Segment2& s);

/// The region visible from `eye` among the segments (opaque walls), as a
/// star-shaped polygon around eye, counter-clockwise. The segments are
/// closed off by a box `margin` beyond their bounds (and the eye), so the
/// polygon is always bounded. Exact up to rounding: for each angular interval
/// between the directions of two consecutive segment ends, the nearest
/// segment is found by one ray at the interval's middle angle and cut by
/// the interval's bounding rays. O(n log n) with the BVH.
std::vector<Point2> visibility_polygon(std::span<const Segment2> segments, Point2 eye, double margin = 1);

}  // namespace raycast::geom2d
