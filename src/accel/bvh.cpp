#include "accel/bvh.hpp"

#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <array>
#include <limits>
#include <numeric>
#include <utility>

namespace raycast {

namespace detail {
alignas(16) const float kLaneConstants[5][4] = {{kLaneDown, kLaneDown, kLaneDown, kLaneDown},
                                                {kLaneUp, kLaneUp, kLaneUp, kLaneUp},
                                                {kLaneTiny, kLaneTiny, kLaneTiny, kLaneTiny},
                                                {kLaneBig, kLaneBig, kLaneBig, kLaneBig},
                                                {-kLaneBig, -kLaneBig, -kLaneBig, -kLaneBig}};
}  // namespace detail

namespace {

constexpr int kBins = 16;  // per axis; Wald (2007) finds 16 close to the full sweep
// Beyond this depth splits take the object median, which halves the count:
// the whole tree stays under kMaxBvhDepth levels however the items lie
// (32 + log2 of 2^32 items).
constexpr uint32_t kSahDepth = 32;
static_assert(kSahDepth + 32 <= kMaxBvhDepth);

double half_area(const Box& b) {
  const Vec3 e = b.size();
  return e.x * e.y + e.y * e.z + e.z * e.x;
}

class Builder {
 public:
  Builder(std::span<const Box> boxes, const BvhBuildOptions& options, std::vector<uint32_t>& order)
      : boxes_(boxes), options_(options), order_(order), centres_(boxes.size()) {
    for (size_t i = 0; i < boxes.size(); ++i) {
      const Vec3 c = boxes[i].center();
      centres_[i] = {c.x, c.y, c.z};
    }
  }

  // Appends the subtree of order_[begin, end) to `out`, its root first;
  // inner nodes' right-child indices are indices into `out`.
  void build(std::vector<BvhNode>& out, uint32_t begin, uint32_t end, uint32_t depth) {
    Box box, cbox;
    for (uint32_t i = begin; i < end; ++i) {
      box.extend(boxes_[order_[i]]);
      const auto& c = centres_[order_[i]];
      cbox.extend(Vec3{c[0], c[1], c[2]});
    }
    const auto index = static_cast<uint32_t>(out.size());
    const uint32_t n = end - begin;
    const uint32_t mid = n <= 1 ? end : split(begin, end, depth, box, cbox);
    if (mid == end) {
      out.push_back({box, begin, n});
      return;
    }
    out.push_back({box, 0, 0});
    if (n >= options_.parallel_min) {
      // The right subtree is built beside the left one and appended after it.
      std::vector<BvhNode> right;
      tbb::parallel_invoke([&] { build(out, begin, mid, depth + 1); },
                           [&] { build(right, mid, end, depth + 1); });
      const auto offset = static_cast<uint32_t>(out.size());
      for (BvhNode& node : right)
        if (node.count == 0) node.first += offset;
      out[index].first = offset;
      out.insert(out.end(), right.begin(), right.end());
    } else {
      build(out, begin, mid, depth + 1);
      out[index].first = static_cast<uint32_t>(out.size());
      build(out, mid, end, depth + 1);
    }
  }

 private:
  // Reorders order_[begin, end) into two parts and returns where the second
  // starts, or `end` when the items should stay together in a leaf.
  uint32_t split(uint32_t begin, uint32_t end, uint32_t depth, const Box& box, const Box& cbox) {
    const uint32_t n = end - begin;
    const Vec3 ext = cbox.size();
    const int widest = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
    if (ext[widest] <= 0) return n <= options_.max_leaf ? end : begin + n / 2;  // all centres coincide
    if (depth >= kSahDepth) return median(begin, end, widest);

    // Bin the centres on each axis and sweep for the cheapest plane.
    double best_cost = kInf;
    int best_axis = -1, best_bin = 0;
    for (int a = 0; a < 3; ++a) {
      if (ext[a] <= 0) continue;
      Box bin_box[kBins];
      uint32_t bin_count[kBins] = {};
      const double scale = kBins / ext[a];
      for (uint32_t i = begin; i < end; ++i) {
        const uint32_t item = order_[i];
        const int b = bin_of(centres_[item][a], cbox.lo[a], scale);
        ++bin_count[b];
        bin_box[b].extend(boxes_[item]);
      }
      // (An empty bin changes neither the box nor the count, so the areas
      // are recomputed only after a bin that holds something.)
      double right_area[kBins];
      uint32_t right_count[kBins];
      Box acc;
      uint32_t count = 0;
      double area = 0;
      for (int b = kBins - 1; b > 0; --b) {
        if (bin_count[b] != 0) {
          acc.extend(bin_box[b]);
          count += bin_count[b];
          area = half_area(acc);
        }
        right_area[b] = area;
        right_count[b] = count;
      }
      acc = Box{};
      count = 0;
      area = 0;
      for (int b = 0; b < kBins - 1; ++b) {  // plane between bin b and b + 1
        if (bin_count[b] != 0) {
          acc.extend(bin_box[b]);
          count += bin_count[b];
          area = half_area(acc);
        }
        if (count == 0 || right_count[b + 1] == 0) continue;
        const double cost = area * count + right_area[b + 1] * right_count[b + 1];
        if (cost < best_cost) {
          best_cost = cost;
          best_axis = a;
          best_bin = b;
        }
      }
    }
    const double area = half_area(box);
    const double split_cost = options_.traversal_cost + (area > 0 ? best_cost / area : 0);
    if (n <= options_.max_leaf && (best_axis < 0 || n <= split_cost)) return end;
    if (best_axis < 0) return median(begin, end, widest);
    const double lo = cbox.lo[best_axis], scale = kBins / ext[best_axis];
    const auto it = std::partition(order_.begin() + begin, order_.begin() + end, [&](uint32_t item) {
      return bin_of(centres_[item][best_axis], lo, scale) <= best_bin;
    });
    return static_cast<uint32_t>(it - order_.begin());
  }

  // Clamped as a double: with a tiny extent, scale (and so x) can be huge,
  // infinite or NaN, which no int can hold.
  static int bin_of(double c, double lo, double scale) {
    const double x = (c - lo) * scale;
    if (!(x > 0)) return 0;
    return x >= kBins - 1 ? kBins - 1 : static_cast<int>(x);
  }

  uint32_t median(uint32_t begin, uint32_t end, int axis) {
    const uint32_t mid = begin + (end - begin) / 2;
    std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                     [&](uint32_t a, uint32_t b) {
                       return std::pair(centres_[a][axis], a) < std::pair(centres_[b][axis], b);
                     });
    return mid;
  }

  std::span<const Box> boxes_;
  const BvhBuildOptions& options_;
  std::vector<uint32_t>& order_;
  std::vector<std::array<double, 3>> centres_;  // indexed by axis without Vec3's branches
};

}  // namespace

Bvh build_bvh(std::span<const Box> boxes, const BvhBuildOptions& options) {
  Bvh bvh;
  if (boxes.empty()) return bvh;
  bvh.order.resize(boxes.size());
  std::iota(bvh.order.begin(), bvh.order.end(), 0u);
  Builder builder(boxes, options, bvh.order);
  bvh.nodes.reserve(2 * boxes.size() / std::max(1u, options.max_leaf) + 1);
  builder.build(bvh.nodes, 0, static_cast<uint32_t>(boxes.size()), 0);
  return bvh;
}

namespace {

uint32_t collapse(const Bvh& bvh, uint32_t root, std::vector<WideNode>& wide) {
  // Open the largest inner node among the children until there are four.
  uint32_t kids[4];
  int n = 0;
  const BvhNode& r = bvh.nodes[root];
  if (r.count > 0) {
    kids[n++] = root;
  } else {
    kids[n++] = root + 1;
    kids[n++] = r.first;
  }
  while (n < 4) {
    int open = -1;
    double area = -1;
    for (int i = 0; i < n; ++i) {
      const BvhNode& k = bvh.nodes[kids[i]];
      if (k.count == 0 && half_area(k.box) > area) {
        area = half_area(k.box);
        open = i;
      }
    }
    if (open < 0) break;
    const uint32_t node = kids[open];
    kids[open] = node + 1;
    kids[n++] = bvh.nodes[node].first;
  }
  const auto index = static_cast<uint32_t>(wide.size());
  wide.emplace_back();
  for (int a = 0; a < 3; ++a)
    for (int i = 0; i < 4; ++i) {
      wide[index].lo[a][i] = std::numeric_limits<float>::infinity();
      wide[index].hi[a][i] = -std::numeric_limits<float>::infinity();
    }
  for (int i = 0; i < 4; ++i) {
    wide[index].child[i] = WideNode::kLeaf;
    wide[index].count[i] = 0;
  }
  for (int i = 0; i < n; ++i) {
    const BvhNode& k = bvh.nodes[kids[i]];
    uint32_t child = 0, count = 0;
    if (k.count > 0) {
      child = WideNode::kLeaf | k.first;
      count = k.count;
    } else {
      child = collapse(bvh, kids[i], wide);
    }
    WideNode& w = wide[index];  // (collapse() may have moved the vector)
    set_lane_box(w, i, k.box);  // rounded outward: the float box contains the double one
    w.child[i] = child;
    w.count[i] = count;
  }
  return index;
}

}  // namespace

std::vector<WideNode> collapse_to_wide(const Bvh& bvh) {
  std::vector<WideNode> wide;
  if (bvh.nodes.empty()) return wide;
  wide.reserve(bvh.nodes.size() / 2 + 1);
  collapse(bvh, 0, wide);
  return wide;
}

}  // namespace raycast
