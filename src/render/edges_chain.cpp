// Edges, chain building (phase 3): the differing pairs of pixels listed as
// crossings (located to sub-pixel accuracy by refine, edges_sample.cpp),
// linked through the cells into chains, junctions where three or more edges
// meet, and short chains between junctions contracted.
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "render/edge_finder.hpp"

namespace raycast::edges {

std::vector<Crossing> EdgeFinder::collect_crossings() const {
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
uint64_t EdgeFinder::surface_pair(Layers a, Layers b, int layer) {
  auto key = [&](Layers l) {
    if (static_cast<size_t>(layer) > l.size()) return uint64_t{0xffffffffu};
    const Layer& x = l[layer - 1];
    return (static_cast<uint64_t>(x.primitive) << 20) ^ x.face;
  };
  const uint64_t ka = key(a), kb = key(b);
  const uint64_t lo = std::min(ka, kb), hi = std::max(ka, kb);
  return lo * 0x9E3779B97F4A7C15ull ^ (hi + 0x632BE59BD9B4E019ull);
}

int EdgeFinder::find_crossing(bool vertical, size_t pair) const {
  const std::vector<uint32_t>& ids = vertical ? v_ids_ : h_ids_;
  const auto it = std::lower_bound(ids.begin(), ids.end(), static_cast<uint32_t>(pair));
  if (it == ids.end() || *it != pair) return -1;
  return static_cast<int>(it - ids.begin()) + (vertical ? static_cast<int>(h_ids_.size()) : 0);
}

// Links the crossings through the cells: a cell with two differing sides
// joins their crossings; one with three or four (or a visible and a hidden
// edge) is a junction. Then walks the links into chains.
void EdgeFinder::build_chains(const std::vector<Crossing>& crossings) {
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
void EdgeFinder::contract_short_chains(const std::vector<int>& cells_in) {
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
}  // namespace raycast::edges
