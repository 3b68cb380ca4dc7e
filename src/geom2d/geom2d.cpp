// 2-D queries: point in polygon, first hit among segments, visibility polygon.
#include "raycast/geom2d.hpp"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "raycast/error.hpp"

namespace raycast::geom2d {

namespace {

double cross(Point2 a, Point2 b) { return a.x * b.y - a.y * b.x; }
Point2 sub(Point2 a, Point2 b) { return {a.x - b.x, a.y - b.y}; }

// Sign of the edge a->b relative to p: > 0 when p is left of the edge.
double side(Point2 a, Point2 b, Point2 p) { return cross(sub(b, a), sub(p, a)); }

thread_local int t_visits = 0;

}  // namespace

int winding_number(std::span<const std::vector<Point2>> contours, Point2 p) {
  // Hormann & Agathos (2001), the half-open crossing rule: an edge counts
  // when exactly one end is at or above p.y (a.y <= p.y < b.y upward,
  // b.y <= p.y < a.y downward) and p is left of (upward) / right of
  // (downward) the edge, i.e. the edge crosses the ray toward +x.
  int w = 0;
  for (const std::vector<Point2>& c : contours) {
    const size_t n = c.size();
    for (size_t i = 0; i < n; ++i) {
      const Point2 a = c[i], b = c[(i + 1) % n];
      if (a.y <= p.y) {
        if (b.y > p.y && side(a, b, p) > 0) ++w;
      } else if (b.y <= p.y && side(a, b, p) < 0) {
        --w;
      }
    }
  }
  return w;
}

int crossing_count(std::span<const std::vector<Point2>> contours, Point2 p) {
  int count = 0;
  for (const std::vector<Point2>& c : contours) {
    const size_t n = c.size();
    for (size_t i = 0; i < n; ++i) {
      const Point2 a = c[i], b = c[(i + 1) % n];
      if (a.y <= p.y) {
        if (b.y > p.y && side(a, b, p) > 0) ++count;
      } else if (b.y <= p.y && side(a, b, p) < 0) {
        ++count;
      }
    }
  }
  return count;
}

bool contains(std::span<const std::vector<Point2>> contours, Point2 p, FillRule rule) {
  return rule == FillRule::kEvenOdd ? (crossing_count(contours, p) & 1) != 0 : winding_number(contours, p) != 0;
}

bool on_boundary(std::span<const std::vector<Point2>> contours, Point2 p, double tolerance) {
  for (const std::vector<Point2>& c : contours) {
    const size_t n = c.size();
    for (size_t i = 0; i < n; ++i) {
      const Point2 a = c[i], b = c[(i + 1) % n];
      const Point2 ab = sub(b, a), ap = sub(p, a);
      const double len2 = ab.x * ab.x + ab.y * ab.y;
      const double u = len2 > 0 ? std::clamp((ap.x * ab.x + ap.y * ab.y) / len2, 0.0, 1.0) : 0.0;
      const double dx = ap.x - u * ab.x, dy = ap.y - u * ab.y;
      if (dx * dx + dy * dy <= tolerance * tolerance) return true;
    }
  }
  return false;
}

double ray_segment(Point2 o, Point2 d, const Segment2& s) {
  // o + t·d = a + u·(b − a): Cramer's rule on the 2 × 2 system.
  const Point2 e = sub(s.b, s.a);
  const double den = cross(d, e);
  if (den == 0) return std::numeric_limits<double>::infinity();
  const Point2 ao = sub(s.a, o);
  const double t = cross(ao, e) / den;
  const double u = cross(ao, d) / den;
  if (!(u >= 0 && u <= 1)) return std::numeric_limits<double>::infinity();
  return t;
}

SegmentBvh::SegmentBvh(std::vector<Segment2> segments) : segments_(std::move(segments)) {
  std::vector<Point2> centres(segments_.size());
  for (size_t i = 0; i < segments_.size(); ++i) {
    const Segment2& s = segments_[i];
    if (!std::isfinite(s.a.x) || !std::isfinite(s.a.y) || !std::isfinite(s.b.x) || !std::isfinite(s.b.y))
      throw Error(fmt::format("segment {}: a coordinate is not a finite number", i));
    centres[i] = {(s.a.x + s.b.x) / 2, (s.a.y + s.b.y) / 2};
  }
  order_.resize(segments_.size());
  for (size_t i = 0; i < order_.size(); ++i) order_[i] = static_cast<uint32_t>(i);
  if (segments_.empty()) return;
  nodes_.reserve(2 * segments_.size());
  build(0, static_cast<uint32_t>(order_.size()), centres);
}

uint32_t SegmentBvh::build(uint32_t begin, uint32_t end, std::vector<Point2>& centres) {
  const auto index = static_cast<uint32_t>(nodes_.size());
  nodes_.push_back({});
  Node node{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
            -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(), begin, 0, 0};
  double clo_x = node.lo_x, clo_y = node.lo_y, chi_x = node.hi_x, chi_y = node.hi_y;
  for (uint32_t i = begin; i < end; ++i) {
    const Segment2& s = segments_[order_[i]];
    node.lo_x = std::min({node.lo_x, s.a.x, s.b.x});
    node.lo_y = std::min({node.lo_y, s.a.y, s.b.y});
    node.hi_x = std::max({node.hi_x, s.a.x, s.b.x});
    node.hi_y = std::max({node.hi_y, s.a.y, s.b.y});
    const Point2 c = centres[order_[i]];
    clo_x = std::min(clo_x, c.x);
    clo_y = std::min(clo_y, c.y);
    chi_x = std::max(chi_x, c.x);
    chi_y = std::max(chi_y, c.y);
  }
  if (end - begin <= 4) {
    node.count = end - begin;
    nodes_[index] = node;
    return index;
  }
  const bool along_x = chi_x - clo_x >= chi_y - clo_y;
  const uint32_t mid = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](uint32_t a, uint32_t b) {
                     return along_x ? centres[a].x < centres[b].x : centres[a].y < centres[b].y;
                   });
  node.first = build(begin, mid, centres);
  node.right = build(mid, end, centres);
  nodes_[index] = node;
  return index;
}

int SegmentBvh::last_visits() { return t_visits; }

namespace {

// Slab test of the ray against a node's box: the entry distance, or +inf.
double box_entry(double lo_x, double lo_y, double hi_x, double hi_y, Point2 o, Point2 inv, double t0,
                 double t1) {
  const double tx1 = (lo_x - o.x) * inv.x, tx2 = (hi_x - o.x) * inv.x;
  const double ty1 = (lo_y - o.y) * inv.y, ty2 = (hi_y - o.y) * inv.y;
  // NaN (0 · inf when the origin is on a slab plane of a parallel ray) is
  // dropped by the min/max order, keeping the box (conservative).
  const double tn = std::max({t0, std::min(tx1, tx2), std::min(ty1, ty2)});
  const double tf = std::min({t1, std::max(tx1, tx2), std::max(ty1, ty2)});
  return tn <= tf ? tn : std::numeric_limits<double>::infinity();
}

}  // namespace

SegmentHit SegmentBvh::first_hit(Point2 o, Point2 d, double t_min, double t_max) const {
  SegmentHit best;
  t_visits = 0;
  if (nodes_.empty()) return best;
  const Point2 inv{1 / d.x, 1 / d.y};
  double t_best = t_max;
  uint32_t stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    ++t_visits;
    if (box_entry(n.lo_x, n.lo_y, n.hi_x, n.hi_y, o, inv, t_min, t_best) == std::numeric_limits<double>::infinity())
      continue;
    if (n.count > 0) {
      for (uint32_t i = n.first; i < n.first + n.count; ++i) {
        const uint32_t s = order_[i];
        const double t = ray_segment(o, d, segments_[s]);
        if (t >= t_min && (t < t_best || (t == t_best && static_cast<int>(s) < best.segment))) {
          t_best = t;
          best.t = t;
          best.segment = static_cast<int>(s);
        }
      }
      continue;
    }
    // Nearer child last, so it is popped first.
    const Node& l = nodes_[n.first];
    const Node& r = nodes_[n.right];
    const double tl = box_entry(l.lo_x, l.lo_y, l.hi_x, l.hi_y, o, inv, t_min, t_best);
    const double tr = box_entry(r.lo_x, r.lo_y, r.hi_x, r.hi_y, o, inv, t_min, t_best);
    const bool left_first = tl <= tr;
    const uint32_t near = left_first ? n.first : n.right, far = left_first ? n.right : n.first;
    const double t_far = left_first ? tr : tl, t_near = left_first ? tl : tr;
    if (t_far != std::numeric_limits<double>::infinity()) stack[top++] = far;
    if (t_near != std::numeric_limits<double>::infinity()) stack[top++] = near;
  }
  if (best.segment >= 0) best.point = {o.x + best.t * d.x, o.y + best.t * d.y};
  return best;
}

void SegmentBvh::first_hits(std::span<const Point2> origins, std::span<const Point2> dirs,
                            std::span<SegmentHit> hits, int threads) const {
  if (origins.size() != dirs.size() || hits.size() != origins.size())
    throw Error("first_hits: origins, directions and hits must have the same length");
  auto body = [&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, origins.size(), 1024), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t i = r.begin(); i < r.end(); ++i) hits[i] = first_hit(origins[i], dirs[i]);
    });
  };
  if (threads > 0) {
    tbb::task_arena arena(threads);
    arena.execute(body);
  } else {
    body();
  }
}

std::vector<Point2> visibility_polygon(std::span<const Segment2> segments, Point2 eye, double margin) {
  if (!std::isfinite(eye.x) || !std::isfinite(eye.y)) throw Error("visibility_polygon: the eye is not finite");
  if (!(margin > 0) || !std::isfinite(margin)) throw Error("visibility_polygon: the margin must be positive");
  // The walls, closed off by a box around them and the eye.
  double lo_x = eye.x, lo_y = eye.y, hi_x = eye.x, hi_y = eye.y;
  for (const Segment2& s : segments) {
    lo_x = std::min({lo_x, s.a.x, s.b.x});
    lo_y = std::min({lo_y, s.a.y, s.b.y});
    hi_x = std::max({hi_x, s.a.x, s.b.x});
    hi_y = std::max({hi_y, s.a.y, s.b.y});
  }
  lo_x -= margin;
  lo_y -= margin;
  hi_x += margin;
  hi_y += margin;
  std::vector<Segment2> walls(segments.begin(), segments.end());
  walls.push_back({{lo_x, lo_y}, {hi_x, lo_y}});
  walls.push_back({{hi_x, lo_y}, {hi_x, hi_y}});
  walls.push_back({{hi_x, hi_y}, {lo_x, hi_y}});
  walls.push_back({{lo_x, hi_y}, {lo_x, lo_y}});
  const SegmentBvh bvh(walls);  // checks the coordinates

  // Event angles: the direction of every segment end seen from the eye.
  std::vector<double> angles;
  angles.reserve(2 * walls.size());
  for (const Segment2& s : walls) {
    for (const Point2 q : {s.a, s.b}) {
      if (q.x == eye.x && q.y == eye.y) continue;
      angles.push_back(std::atan2(q.y - eye.y, q.x - eye.x));
    }
  }
  std::sort(angles.begin(), angles.end());
  angles.erase(std::unique(angles.begin(), angles.end()), angles.end());

  std::vector<Point2> polygon;
  polygon.reserve(2 * angles.size());
  auto push = [&](Point2 q) {
    if (!polygon.empty() && polygon.back().x == q.x && polygon.back().y == q.y) return;
    polygon.push_back(q);
  };
  const size_t n = angles.size();
  for (size_t i = 0; i < n; ++i) {
    const double a0 = angles[i];
    const double a1 = i + 1 < n ? angles[i + 1] : angles[0] + 2 * std::numbers::pi;
    if (a1 - a0 <= 0) continue;
    // Within (a0, a1) no segment begins or ends, so (for walls that do not
    // cross) one segment is nearest throughout: the one the middle ray meets.
    const double am = (a0 + a1) / 2;
    const SegmentHit mid = bvh.first_hit(eye, {std::cos(am), std::sin(am)});
    if (mid.segment < 0) continue;  // cannot happen inside the box; kept for safety
    const Segment2& w = walls[static_cast<size_t>(mid.segment)];
    // Cut the wall's line by the interval's bounding rays.
    for (const double a : {a0, a1}) {
      const Point2 d{std::cos(a), std::sin(a)};
      const Point2 e = sub(w.b, w.a);
      const double den = cross(d, e);
      if (den == 0) continue;
      const double t = cross(sub(w.a, eye), e) / den;
      push({eye.x + t * d.x, eye.y + t * d.y});
    }
  }
  if (polygon.size() > 1 && polygon.front().x == polygon.back().x && polygon.front().y == polygon.back().y)
    polygon.pop_back();
  return polygon;
}

}  // namespace raycast::geom2d
