// The unions' hierarchies and the root union's accelerator (csg/union_bvh.hpp).
#include "csg/union_bvh.hpp"

#include "csg/tree.hpp"

namespace raycast {

void build_union_bvhs(CsgTree& tree, uint32_t min_children) {
  tree.bvh.clear();
  tree.bvh_items.clear();
  tree.root_wide.clear();
  tree.root_items.clear();
  tree.root_spheres.clear();
  tree.root_unbounded.clear();
  std::vector<uint32_t> kids;
  std::vector<Box> boxes;
  for (uint32_t n = 0; n < tree.nodes.size(); ++n) {
    CsgNode& node = tree.nodes[n];
    if (node.kind != CsgKind::kUnion) continue;
    kids.clear();
    boxes.clear();
    bool bounded = true;
    for (uint32_t c = n + 1; c < node.end; c = tree.nodes[c].end) {
      if (tree.nodes[c].box.bounded()) {
        kids.push_back(c);
        boxes.push_back(tree.nodes[c].box);
      } else {
        bounded = false;
        if (n == 0) tree.root_unbounded.push_back(c);
      }
    }
    // An unbounded child (a half-space) has no centre to sort by; such
    // unions, and small ones, are scanned in order by the span evaluator.
    const bool scan = kids.size() < min_children || !bounded;
    if (kids.empty() || (n != 0 && scan)) continue;
    const Bvh bvh = build_bvh(boxes);
    if (n == 0) {
      tree.root_wide = collapse_to_wide(bvh);
      for (uint32_t i : bvh.order) tree.root_items.push_back(kids[i]);
      tree.root_spheres.resize(tree.root_items.size());
      for (size_t i = 0; i < tree.root_items.size(); ++i) {
        const CsgNode& child = tree.nodes[tree.root_items[i]];
        if (child.kind != CsgKind::kPrimitive) continue;
        const Primitive& prim = tree.primitives[child.primitive];
        if (prim.type != PrimitiveType::kSphere) continue;
        const auto& m = prim.xf.local_from_world.m;
        tree.root_spheres[i].translation = {m[0][3], m[1][3], m[2][3]};
        tree.root_spheres[i].translation_only = m[0][0] == 1 && m[0][1] == 0 && m[0][2] == 0 &&
                                                m[1][0] == 0 && m[1][1] == 1 && m[1][2] == 0 &&
                                                m[2][0] == 0 && m[2][1] == 0 && m[2][2] == 1;
        tree.root_spheres[i].radius = prim.params.sphere.radius;
        tree.root_spheres[i].primitive = child.primitive;
      }
    }
    if (scan) continue;
    node.bvh = static_cast<uint32_t>(tree.bvh.size());
    const auto base = static_cast<uint32_t>(tree.bvh.size());
    const auto item_base = static_cast<uint32_t>(tree.bvh_items.size());
    for (BvhNode b : bvh.nodes) {
      b.first += b.count == 0 ? base : item_base;
      tree.bvh.push_back(b);
    }
    for (uint32_t i : bvh.order) tree.bvh_items.push_back(kids[i]);
  }
}

}  // namespace raycast
