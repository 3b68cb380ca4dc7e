// Edges, fitting: each chain fitted with lines and elliptic arcs
// (render/edges_fit), the pieces' ends snapped to their junctions, pieces
// that continue each other through a junction joined, and the drawing's
// polylines and elements emitted.
#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include "render/edge_finder.hpp"

namespace raycast::edges {

void EdgeFinder::fit_and_join() {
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
void EdgeFinder::snap_to_junctions(const std::vector<std::array<int, 2>>& chain_ends) {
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

void EdgeFinder::bucket_junctions() {
  for (size_t j = 0; j < junctions_.size(); ++j) {
    const ImagePoint p = junctions_[j].pos;
    buckets_[bucket_key(static_cast<int64_t>(std::floor(p.x / kJoinReach)),
                        static_cast<int64_t>(std::floor(p.y / kJoinReach)))]
        .push_back(static_cast<int>(j));
  }
}

int EdgeFinder::junction_near(ImagePoint p) const {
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
bool EdgeFinder::try_join(int a, int ea, int b, int eb, int far_a, int far_b) {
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
    ok = (closes && edges::fit_arc(pts, true, strict, merged)) || edges::fit_arc(pts, false, strict, merged);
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

void EdgeFinder::join_at_junctions() {
  bucket_junctions();
  // Every open element end near a junction, listed by junction; entries
  // go stale when their element is joined (checked through `at`).
  std::vector<std::vector<std::pair<int, int>>> near(junctions_.size());
  std::vector<std::array<int, 2>> at(elements_.size(), {-1, -1});
  auto locate = [&](int e) {
    const Element& el = elements_[e];
    for (int end = 0; end < 2; ++end) {
      at[e][end] =
          el.piece.element.closed() ? -1 : junction_near(end == 0 ? el.piece.element.a : el.piece.element.b);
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

void EdgeFinder::emit(EdgeDrawing& d) const {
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
}  // namespace raycast::edges
