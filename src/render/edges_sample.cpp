// Edges, sampling: the layers (surfaces) each sample ray sees, cast in
// sorted batches over the threads; Roth's sparse grid with binary searches
// between grid neighbours that differ (phase 1); the edges followed cell by
// cell from those seeds (phase 2); the per-pixel method; the raster; and
// Roth's sub-pixel location of each differing pair (phase 3's rays).
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "render/edge_finder.hpp"

namespace raycast::edges {

void EdgeFinder::add_layer(std::vector<Layer>& out, const SurfaceRef& ref, double t, const Vec3& o,
                           const Vec3& d, bool entry) const {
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
  l.slope = static_cast<float>(
      std::min(kMaxSlope, std::sqrt(std::max(0.0, 1 - c * c)) / std::max(c, kGrazingCosine)));
  // A planar face carries its plane n·p, so that flush faces of different
  // primitives are not edges.
  if (planar_face(prim, scene_.tree.shapes(), ref.face)) l.plane = dot(n, p);
  out.push_back(l);
}

// The surfaces seen along the ray through image point (px, py).
// `inline`: called per sample ray, from this file only (cast_batch, refine).
inline void EdgeFinder::cast(Caster& c, double px, double py, std::vector<Layer>& out) const {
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

// Casts the pixels of the list that have no sample yet, as one batch over
// the threads; stored in the list's sorted order.
void EdgeFinder::ensure(std::vector<size_t>& pixels) {
  std::sort(pixels.begin(), pixels.end());
  pixels.erase(std::unique(pixels.begin(), pixels.end()), pixels.end());
  std::erase_if(pixels, [&](size_t p) { return sample_of_[p] != kUnset; });
  cast_batch(pixels);
}

void EdgeFinder::cast_batch(const std::vector<size_t>& pixels) {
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

std::vector<int> EdgeFinder::grid_coordinates(int size, int step) {
  std::vector<int> v;
  for (int i = 0; i < size; i += step) v.push_back(i);
  if (v.back() != size - 1) v.push_back(size - 1);
  return v;
}

void EdgeFinder::seed() {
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

void EdgeFinder::push_cell(int cx, int cy) {
  if (cx < 0 || cy < 0 || cx >= w_ - 1 || cy >= h_ - 1) return;
  const size_t c = cell(cx, cy);
  if (cell_seen_[c]) return;
  cell_seen_[c] = 1;
  frontier_.push_back(c);
}

// Records a pair's difference and, when they differ, queues the cells on
// both sides of it.
void EdgeFinder::mark_pair(bool vertical, size_t pair, int layer) {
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

void EdgeFinder::follow() {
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

void EdgeFinder::per_pixel() {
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

// One pixel per differing pair of the visible surface: the nearer of the
// two (the occluding side of a silhouette; the left/upper one on a tie).
std::vector<uint8_t> EdgeFinder::raster(uint64_t& count) const {
  std::vector<uint8_t> r(static_cast<size_t>(w_) * h_, 0);
  auto mark = [&](size_t p, size_t q) { r[near_depth(p) <= near_depth(q) ? p : q] = 1; };
  for (size_t p = 0; p < r.size(); ++p) {
    if (hdiff_[p] == 1) mark(p, p + 1);
    if (vdiff_[p] == 1) mark(p, p + w_);
  }
  count = static_cast<uint64_t>(std::count(r.begin(), r.end(), 1));
  return r;
}

// Roth's binary search across the edge: along the segment between the two
// pixel centres, keep the half whose ends still differ at the same layer.
void EdgeFinder::refine(std::vector<Crossing>& crossings) {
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

}  // namespace raycast::edges
