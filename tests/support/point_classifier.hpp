// The brute-force reference for CSG classification: is a point inside the
// flattened tree? Each primitive's exact inside test, combined by the
// operators (recursion is fine: test trees are shallow).
#pragma once

#include "csg/csg_tree.hpp"

namespace raycast::testing {

inline bool classify_point(const CsgTree& tree, uint32_t node, const Vec3& p) {
  const CsgNode& n = tree.nodes[node];
  if (n.kind == CsgKind::kPrimitive) {
    const Primitive& prim = tree.primitives[n.primitive];
    return primitive_contains_local(prim, tree.shapes(), prim.xf.local_from_world.point(p));
  }
  if (n.kind == CsgKind::kEmpty) return false;
  bool first = true, acc = false;
  for (uint32_t c = node + 1; c < n.end; c = tree.nodes[c].end) {
    const bool v = classify_point(tree, c, p);
    if (first)
      acc = v;
    else if (n.kind == CsgKind::kUnion)
      acc = acc || v;
    else if (n.kind == CsgKind::kIntersection)
      acc = acc && v;
    else
      acc = acc && !v;
    first = false;
  }
  return acc;
}

inline bool classify_point(const CsgTree& tree, const Vec3& p) {
  return !tree.nodes.empty() && classify_point(tree, 0, p);
}

}  // namespace raycast::testing
