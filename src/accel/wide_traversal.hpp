// Traversals of a 4-wide BVH (WideNode, built by collapse_to_wide), one
// template each, with the leaves left to the caller: a mesh's triangles,
// the root union's children, a scene's surfaces. The leaf callback is a
// template parameter, so that the whole walk inlines into its caller: no
// std::function, no virtual call, no allocation (the stacks are fixed
// arrays: a tree is at most kMaxBvhDepth deep).
#pragma once

#include <cstdint>

#include "accel/bvh.hpp"

namespace raycast {

/// Nearest-first traversal (the closest-hit walk of Wald et al. 2014's
/// BVH4): the node's lanes that the ray meets within [t0, limit] are
/// visited by increasing entry distance, the nearest at once and the others
/// from a stack, dropped when they come off it beyond `limit`.
///
/// `leaf(first, count)` is called with each leaf lane's run of items
/// [first, first + count), nearest box first. It returns true to end the
/// walk (an any-hit question answered: then so does this), and may lower
/// `limit`, the caller's variable, which it reads after every call (a
/// closest-hit question: boxes beyond the nearest crossing so far drop
/// out). `t0` and `limit` are float bounds rounded outward by the caller
/// (float_down, float_up or float_above). `nodes[0]` is the root; the tree
/// must not be empty.
template <class Leaf>
[[gnu::always_inline]] inline bool wide_nearest_first(const WideNode* nodes, const WideRay& ray, float t0,
                                                      const float& limit, Leaf&& leaf) {
  WideStackEntry stack[3 * kMaxBvhDepth + 1];
  int top = 0;
  WideStackEntry e{0, 0, t0};
  for (;;) {
    if (e.child & WideNode::kLeaf) {
      if (leaf(e.child & ~WideNode::kLeaf, e.count)) return true;
    } else {
      const WideNode& node = nodes[e.child];
      float tnear[4];
      const unsigned mask = intersect_lanes(node, ray, t0, limit, tnear);
      if (mask != 0) {
        e = nearest_and_push_rest(node, mask, tnear, stack, top);
        continue;
      }
    }
    do {
      if (top == 0) return false;
      e = stack[--top];
    } while (e.tnear > limit);
  }
}

/// Every leaf whose box the ray meets within [t0, t1], in no particular
/// order (a mesh's crossings for parity, which need them all): lanes in
/// order within a node, a leaf lane's run handed to `leaf(first, count)` at
/// once and an inner one pushed. `nodes[0]` is the root; the tree must not
/// be empty.
template <class Leaf>
[[gnu::always_inline]] inline void wide_every_leaf(const WideNode* nodes, const WideRay& ray, float t0,
                                                   float t1, Leaf&& leaf) {
  uint32_t stack[3 * kMaxBvhDepth + 1];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const WideNode& node = nodes[stack[--top]];
    float tnear[4];
    const unsigned mask = intersect_lanes(node, ray, t0, t1, tnear);
    for (int lane = 0; lane < 4; ++lane) {
      if (!(mask & (1u << lane))) continue;
      const uint32_t child = node.child[lane];
      if (!(child & WideNode::kLeaf)) {
        stack[top++] = child;
        continue;
      }
      leaf(child & ~WideNode::kLeaf, node.count[lane]);
    }
  }
}

}  // namespace raycast
