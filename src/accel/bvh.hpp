// Bounding volume hierarchies over boxes: a binned surface-area-heuristic
// builder (Wald 2007, "On fast construction of SAH-based bounding volume
// hierarchies"; MacDonald & Booth 1990 for the cost model), built in
// parallel at the top, and its collapse into 4-wide nodes whose four child
// boxes are tested together (the layout of Embree's BVH4, Wald et al. 2014).
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <limits>
#if defined(__SSE2__)
#include <xmmintrin.h>
#endif
#include <cstdint>
#include <span>
#include <vector>

#include "math/box.hpp"

namespace raycast {

/// A binary node, depth-first: an inner node's left child is the next node
/// and its right child is `first`; a leaf holds the items
/// Bvh::order[first .. first + count).
struct BvhNode {
  Box box;
  uint32_t first = 0;
  uint32_t count = 0;  // 0 for an inner node
};

struct Bvh {
  std::vector<BvhNode> nodes;   // nodes[0] is the root; empty when there are no items
  std::vector<uint32_t> order;  // item indices, leaf by leaf
};

struct BvhBuildOptions {
  uint32_t max_leaf = 4;         // a leaf never holds more
  double traversal_cost = 1;     // SAH cost of visiting a node, in units of one item test
  uint32_t parallel_min = 4096;  // subtrees at least this large are built in parallel
};

/// Builds a BVH over the items' boxes (each must be bounded). The tree, and
/// so every ray's result, does not depend on the thread count. It is at
/// most kMaxBvhDepth nodes deep, so traversal stacks can be fixed arrays.
inline constexpr uint32_t kMaxBvhDepth = 64;
Bvh build_bvh(std::span<const Box> boxes, const BvhBuildOptions& options = {});

/// Rounding a double to a float towards -inf (float_down) or +inf
/// (float_up): the float box of a double box always contains it. Doubles
/// beyond the float range go to -inf or FLT_MAX (float_down), -FLT_MAX or
/// +inf (float_up); infinities stay infinite and NaN stays NaN.
inline float float_down(double x) {
  constexpr double kMax = std::numeric_limits<float>::max();
  if (x < -kMax) return -std::numeric_limits<float>::infinity();
  if (x > kMax) return x == kInf ? std::numeric_limits<float>::infinity() : std::numeric_limits<float>::max();
  float f = static_cast<float>(x);
  if (static_cast<double>(f) > x) {  // one float lower
    const auto bits = std::bit_cast<uint32_t>(f);
    f = f > 0 ? std::bit_cast<float>(bits - 1)
              : (f < 0 ? std::bit_cast<float>(bits + 1) : -std::numeric_limits<float>::denorm_min());
  }
  return f;
}
inline float float_up(double x) { return -float_down(-x); }
/// A float no less than x, at most an ulp or two above float_up(x), without
/// a branch on x (the distance limits of a traversal, which change with
/// every hit: float_up's test would be a coin toss for the predictor).
/// x + |x| 2^-23 + 2^-140 rounds to a float still above x.
inline float float_above(double x) {
  constexpr double kMax = std::numeric_limits<float>::max();
  const double y = x + (std::fabs(x) * 0x1p-23 + 0x1p-140);
  const auto f = static_cast<float>(std::clamp(y, -kMax, kMax));
  return y > kMax ? std::numeric_limits<float>::infinity() : f;
}

/// Four children per node, their boxes stored axis by axis so that one
/// SSE instruction tests a plane of all four (Embree's BVH4 layout). The
/// boxes are single precision, rounded outward from the double boxes they
/// were built from, so a lane's box always contains its children; two
/// nodes fill 256 bytes where double boxes took 448. Empty lanes have an
/// empty box (lo = +inf, hi = -inf), are leaves with no items, and are
/// never hit.
struct alignas(64) WideNode {
  static constexpr uint32_t kLeaf = 0x80000000u;  // child[] flag: a run of items, not a node
  float lo[3][4];
  float hi[3][4];
  uint32_t child[4];  // node index, or kLeaf | first item (in the Bvh's order)
  uint32_t count[4];  // leaf lanes: how many items
};
static_assert(sizeof(WideNode) == 128);

/// Stores a double box in a lane, rounded outward.
inline void set_lane_box(WideNode& node, int lane, const Box& box) {
  for (int a = 0; a < 3; ++a) {
    node.lo[a][lane] = float_down(box.lo[a]);
    node.hi[a][lane] = float_up(box.hi[a]);
  }
}

/// The binary tree collapsed into 4-wide nodes: each node takes the children
/// of its largest-area inner grandchildren until it has four (leaves stay
/// as they are). wide[0] is the root; a tree that is a single leaf becomes
/// one node with one leaf lane.
std::vector<WideNode> collapse_to_wide(const Bvh& bvh);

namespace detail {
inline constexpr float kLaneDown = 1.0f - 0x1p-20f, kLaneUp = 1.0f + 0x1p-20f, kLaneTiny = 0x1p-125f,
                       kLaneBig = 0x1p127f;
// The widening constants four times over (down, up, tiny, big, -big), in
// bvh.cpp: out of the compiler's sight, they stay memory operands instead
// of being rebuilt from a scalar at every node.
alignas(16) extern const float kLaneConstants[5][4];
}  // namespace detail

/// A ray prepared for the float lane test. Per axis: where in a node its
/// near and far planes are (the far plane is `lo` when the direction is
/// negative), the reciprocal direction in float, widened both ways by a
/// relative 2^-20 (see intersect_lanes), and the origin rounded to
/// float twice, towards the side that makes the near plane's distance come
/// out no larger and the far plane's no smaller than with the exact origin;
/// each value four times, as the lane test loads them. A ray whose numbers
/// leave float's range (|o| > 1e30, or a reciprocal beyond [1e-30, 1e30]
/// that is not the infinity of a zero component) is not `in_range`: its
/// reciprocals are NaN, so that no plane constrains it and every lane
/// counts as hit, which is slow and safe.
struct WideRay {
  alignas(16) float o_near[3][4];
  alignas(16) float o_far[3][4];
  // The reciprocals times 1 - 2^-20 and 1 + 2^-20: a distance widened in
  // the multiplication that computes it.
  alignas(16) float inv_down[3][4];
  alignas(16) float inv_up[3][4];
  uint32_t near_offset[3], far_offset[3];  // byte offsets of the planes in a WideNode
  bool in_range;
  // cppcheck-suppress uninitMemberVar ; the delegated constructor fills every array
  WideRay(const Vec3& origin, const Vec3& dir)
      : WideRay(origin, dir, {1.0 / dir.x, 1.0 / dir.y, 1.0 / dir.z}) {}
  // With the reciprocal already at hand (RaySlabs::inv). The arrays are
  // filled below (fill() per axis), not zeroed first: that is per ray.
  // cppcheck-suppress uninitMemberVar
  WideRay(const Vec3& origin, const Vec3& dir, const Vec3& reciprocal) {
    bool ok = true;
    for (int a = 0; a < 3; ++a) {
      const bool neg = std::signbit(dir[a]);
      const double o = std::clamp(origin[a], -1e30, 1e30), ai = std::fabs(reciprocal[a]);
      // One float ulp (and a little) either side of o, then rounded to the
      // nearest float: still on that side of o (|o| > 1e-30 or not).
      const double pad = std::fabs(o) * 0x1p-23 + 0x1p-140;
      const float up = static_cast<float>(o + pad), down = static_cast<float>(o - pad);
      fill(o_near[a], neg ? down : up);
      fill(o_far[a], neg ? up : down);
      ok &= std::fabs(origin[a]) <= 1e30 && (ai <= 1e30 ? ai >= 1e-30 : ai == kInf);
      const auto lo = static_cast<uint32_t>(offsetof(WideNode, lo) + 16 * a);
      const auto hi = static_cast<uint32_t>(offsetof(WideNode, hi) + 16 * a);
      near_offset[a] = neg ? hi : lo;
      far_offset[a] = neg ? lo : hi;
    }
    in_range = ok;
    for (int a = 0; a < 3; ++a) {
      const float i = ok ? static_cast<float>(reciprocal[a]) : std::numeric_limits<float>::quiet_NaN();
      fill(inv_down[a], i * detail::kLaneDown);
      fill(inv_up[a], i * detail::kLaneUp);
    }
  }
  static void fill(float* v, float x) {
#if defined(__SSE2__)
    _mm_store_ps(v, _mm_set1_ps(x));
#else
    for (int k = 0; k < 4; ++k) v[k] = x;
#endif
  }
  // The offsets are those of float arrays inside WideNode (offsetof above),
  // so the cast lands on floats.
  const float* near_plane(const WideNode& node, int a) const {
    // cppcheck-suppress invalidPointerCast
    return reinterpret_cast<const float*>(reinterpret_cast<const char*>(&node) + near_offset[a]);
  }
  const float* far_plane(const WideNode& node, int a) const {
    // cppcheck-suppress invalidPointerCast
    return reinterpret_cast<const float*>(reinterpret_cast<const char*>(&node) + far_offset[a]);
  }
};

/// The lanes of `node` that the ray meets within [t0, t1] (floats rounded
/// outward by the caller: float_down(t0), float_up(t1)): bit i set when
/// lane i may be hit; tnear[i] is no later than where the ray enters it.
/// Conservative: every lane that the double-precision slab test on the
/// double box hits is hit here, and tnear is never later than that test's
/// entry. The float error is bounded (Higham, "Accuracy and Stability of
/// Numerical Algorithms", 2.2): the origins are rounded to the safe side,
/// the difference, the reciprocal and the product each carry a relative
/// error below 2^-24 and keep their sign, so the result is within a
/// relative 2^-22 of a distance no later (near) or no earlier (far) than
/// the exact one; the bounds are then widened by a relative 2^-20 and by
/// 2^-125 (for products that underflow), and the entry kept below 2^127
/// (for products that overflow). With t0 >= 0 the entry is never negative
/// and an exit below zero cannot meet it, so one side of the widening is
/// enough (Ize, "Robust BVH Ray Traversal", JCGT 2(2), 2013, does the
/// same for t >= 0). A zero direction component gives NaN in a slab's
/// plane, which maxps/minps turn into "no constraint" (they return their
/// second operand for a NaN), and +-inf elsewhere, as in the double test.

inline unsigned intersect_lanes(const WideNode& node, const WideRay& r, float t0, float t1, float tnear[4]) {
#if defined(__SSE2__)
  const auto& kConst = detail::kLaneConstants;
  if (t0 >= 0) {
    // The common case, shortest in latency (which is the traversal's: the
    // next node depends on this mask): the widening is in the reciprocals
    // (the product's relative error stays below 2^-22, so a distance no
    // later than the exact one times 1 - 2^-20 is still no later), the
    // reductions are trees, and the absolute 2^-125 (for products that
    // underflow) goes on the exit and, off the mask's path, on tnear. A
    // NaN operand of maxps/minps drops the other: conservative.
    __m128 n[3], f[3];
    for (int a = 0; a < 3; ++a) {
      n[a] = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(r.near_plane(node, a)), _mm_load_ps(r.o_near[a])),
                        _mm_load_ps(r.inv_down[a]));
      f[a] = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(r.far_plane(node, a)), _mm_load_ps(r.o_far[a])),
                        _mm_load_ps(r.inv_up[a]));
    }
    const __m128 tiny = _mm_load_ps(kConst[2]);
    const __m128 tn = _mm_max_ps(_mm_max_ps(n[0], n[1]), _mm_max_ps(n[2], _mm_set1_ps(t0)));
    const __m128 tf = _mm_min_ps(_mm_min_ps(f[0], f[1]), _mm_min_ps(f[2], _mm_set1_ps(t1)));
    const unsigned mask = static_cast<unsigned>(_mm_movemask_ps(_mm_cmple_ps(tn, _mm_add_ps(tf, tiny))));
    _mm_storeu_ps(tnear, _mm_min_ps(_mm_sub_ps(tn, tiny), _mm_load_ps(kConst[3])));
    return mask;
  }
  // t0 < 0 (a mesh's parity over the whole line): either reciprocal may
  // give the nearer entry and the farther exit, by the distance's sign.
  __m128 tn = _mm_set1_ps(t0), tf = _mm_set1_ps(t1);
  for (int a = 0; a < 3; ++a) {
    const __m128 down = _mm_load_ps(r.inv_down[a]), up = _mm_load_ps(r.inv_up[a]);
    const __m128 n = _mm_sub_ps(_mm_load_ps(r.near_plane(node, a)), _mm_load_ps(r.o_near[a]));
    const __m128 f = _mm_sub_ps(_mm_load_ps(r.far_plane(node, a)), _mm_load_ps(r.o_far[a]));
    tn = _mm_max_ps(_mm_min_ps(_mm_mul_ps(n, down), _mm_mul_ps(n, up)), tn);
    tf = _mm_min_ps(_mm_max_ps(_mm_mul_ps(f, down), _mm_mul_ps(f, up)), tf);
  }
  const __m128 tiny = _mm_load_ps(kConst[2]);
  tn = _mm_min_ps(_mm_sub_ps(tn, tiny), _mm_load_ps(kConst[3]));
  tf = _mm_max_ps(_mm_add_ps(tf, tiny), _mm_load_ps(kConst[4]));
  _mm_storeu_ps(tnear, tn);
  return static_cast<unsigned>(_mm_movemask_ps(_mm_cmple_ps(tn, tf)));
#else
  constexpr float kTiny = detail::kLaneTiny, kBig = detail::kLaneBig;
  float tn[4], tf[4];
  for (int i = 0; i < 4; ++i) {
    tn[i] = t0;
    tf[i] = t1;
  }
  for (int a = 0; a < 3; ++a) {
    const float* near_plane = r.near_plane(node, a);
    const float* far_plane = r.far_plane(node, a);
    for (int i = 0; i < 4; ++i) {
      const float n = near_plane[i] - r.o_near[a][i], f = far_plane[i] - r.o_far[a][i];
      const float n0 = n * r.inv_down[a][i], n1 = n * r.inv_up[a][i];
      const float f0 = f * r.inv_down[a][i], f1 = f * r.inv_up[a][i];
      const float lo = n1 < n0 ? n1 : n0, hi = f1 > f0 ? f1 : f0;  // NaN: both NaN
      tn[i] = lo > tn[i] ? lo : tn[i];                             // a NaN leaves the bound as it was
      tf[i] = hi < tf[i] ? hi : tf[i];
    }
  }
  unsigned mask = 0;
  for (int i = 0; i < 4; ++i) {
    const float n = std::min(tn[i] - kTiny, kBig);
    const float f = std::max(tf[i] + kTiny, -kBig);
    tnear[i] = n;
    mask |= static_cast<unsigned>(n <= f) << i;
  }
  return mask;
#endif
}

/// An entry of a nearest-first traversal stack: a node, or a leaf's run of
/// items (first | WideNode::kLeaf, count), and no later than where the ray
/// enters its box.
struct WideStackEntry {
  uint32_t child, count;
  float tnear;
};

/// Of the lanes in `mask` (not empty), returns the nearest and pushes the
/// others farthest first, so that the next nearest comes off the stack
/// next. (No branch on the number of lanes hit, which the predictor
/// cannot guess: the loops run over however many there are.)
inline WideStackEntry nearest_and_push_rest(const WideNode& node, unsigned mask, const float tnear[4],
                                            WideStackEntry* stack, int& top) {
  int lanes[4] = {}, n = 0;
  for (int lane = 0; lane < 4; ++lane) {
    if (!(mask & (1u << lane))) continue;
    int k = n++;
    for (; k > 0 && tnear[lanes[k - 1]] < tnear[lane]; --k) lanes[k] = lanes[k - 1];
    lanes[k] = lane;
  }
  for (int k = 0; k < n - 1; ++k)
    stack[top++] = {node.child[lanes[k]], node.count[lanes[k]], tnear[lanes[k]]};
  const int nearest = lanes[n - 1];
  return {node.child[nearest], node.count[nearest], tnear[nearest]};
}

}  // namespace raycast
