#include "csg/csg_tree.hpp"

#include <algorithm>

namespace raycast {

SpanTolerance tolerance_for_ray(const Vec3& origin, const Vec3& dir) {
  const double scale = std::max({std::fabs(origin.x), std::fabs(origin.y), std::fabs(origin.z)});
  SpanTolerance tol;
  tol.base = tol.rel * scale / length(dir);
  return tol;
}

namespace {
constexpr uint32_t kItemBit = 0x80000000u;  // a bvh_stack_ entry that names a CSG child, not a BVH node
}  // namespace

uint32_t CsgEvaluator::next_bvh_child(const CsgTree& tree, const RaySlabs& slabs, Frame& f) {
  while (f.bvh_top > f.bvh_base) {
    const uint32_t entry = bvh_stack_[--f.bvh_top];
    if (entry & kItemBit) return entry & ~kItemBit;
    const UnionBvhNode& b = tree.bvh[entry];
    double t0 = f.t0, t1 = f.t1;  // t1 shrinks as first hits are found: far boxes drop out
    if (!clip_to_box(b.box, slabs, t0, t1)) continue;
    if (bvh_stack_.size() < f.bvh_top + b.count + 2) bvh_stack_.resize(f.bvh_top + b.count + 2 + 64);
    if (b.count > 0) {
      for (uint32_t i = b.count; i-- > 0;) bvh_stack_[f.bvh_top++] = tree.bvh_items[b.first + i] | kItemBit;
      continue;
    }
    // Visit the nearer child first: push the farther one below it.
    const uint32_t left = entry + 1, right = b.first;
    double l0 = f.t0, l1 = f.t1, r0 = f.t0, r1 = f.t1;
    const bool hit_l = clip_to_box(tree.bvh[left].box, slabs, l0, l1);
    const bool hit_r = clip_to_box(tree.bvh[right].box, slabs, r0, r1);
    if (hit_l && hit_r) {
      bvh_stack_[f.bvh_top++] = l0 <= r0 ? right : left;
      bvh_stack_[f.bvh_top++] = l0 <= r0 ? left : right;
    } else if (hit_l || hit_r) {
      bvh_stack_[f.bvh_top++] = hit_l ? left : right;
    }
  }
  return kNoChild;
}

void CsgEvaluator::evaluate(const CsgTree& tree, const RayD& ray, bool first_only,
                            const std::vector<uint8_t>* enabled) {
  const SpanTolerance tol = tolerance_for_ray(ray.origin, ray.dir);
  const RaySlabs slabs(ray.origin, ray.dir);
  frames_.clear();
  // A frame at depth k owns list k; k + 1 receives its child's result and
  // k + 2 is scratch, so depth + 2 lists are enough for the whole tree.
  if (lists_.size() < tree.depth + 3) lists_.resize(tree.depth + 3);
  lists_[0].clear();
  if (tree.nodes.empty()) return;
  frames_.push_back({0, 0, 0, 0, 0, 0, ray.t_min, ray.t_max, first_only, false});
  while (!frames_.empty()) {
    Frame& f = frames_.back();
    const CsgNode& node = tree.nodes[f.node];
    bool finished = false;
    if (!f.started) {
      // Entering the node: Roth's enclosure test first.
      f.started = true;
      SpanList& acc = lists_[f.slot];
      acc.clear();
      double t0 = f.t0, t1 = f.t1;
      if (!clip_to_box(node.box, slabs, t0, t1) || node.kind == CsgKind::kEmpty) {
        finished = true;
      } else if (node.kind == CsgKind::kPrimitive) {
        if (!enabled || (*enabled)[node.primitive])
          intersect_primitive(tree.primitives[node.primitive], node.primitive, tree.meshes, ray.origin,
                              ray.dir, t0, t1, tol, acc);
        finished = true;
      } else {
        // Children see the range clipped to this node's box: clipping
        // commutes with the set operators.
        f.t0 = t0;
        f.t1 = t1;
        f.next_child = f.node + 1;
        if (node.bvh != CsgNode::kNoBvh) {
          if (bvh_stack_.size() < f.bvh_top + 1) bvh_stack_.resize(f.bvh_top + 64);
          bvh_stack_[f.bvh_top++] = node.bvh;
        }
      }
    } else {
      // A child has finished: its list sits just above ours. Fold it in.
      SpanList& acc = lists_[f.slot];
      SpanList& child = lists_[f.slot + 1];
      const SetOp op = node.kind == CsgKind::kUnion          ? SetOp::kUnion
                       : node.kind == CsgKind::kIntersection ? SetOp::kIntersection
                                                             : SetOp::kDifference;
      if (f.children_done++ == 0) {
        acc.swap(child);
      } else {
        SpanList& scratch = lists_[f.slot + 2];
        combine(op, acc, child, tol, scratch);
        acc.swap(scratch);
      }
      const SpanList& result = acc;
      if (node.bvh == CsgNode::kNoBvh) f.next_child = tree.nodes[f.next_child].end;
      if (node.bvh == CsgNode::kNoBvh && f.next_child >= node.end) {  // NOLINT(bugprone-branch-clone)
        finished = true;
      } else if (op == SetOp::kUnion) {
        // Dynamic bounding: only what starts before the current first entry
        // can change the first hit.
        if (f.first_only && !result.empty()) f.t1 = std::min(f.t1, result.front().t_in);
      } else if (result.empty()) {
        finished = true;  // A − B and A ∩ B: nothing of A left ends the node
      } else {
        // The remaining operands only matter where the result still is.
        f.t0 = std::max(f.t0, result.front().t_in);
        f.t1 = std::min(f.t1, result.back().t_out);
      }
    }
    uint32_t next = f.next_child;
    if (!finished && node.bvh != CsgNode::kNoBvh) {
      next = next_bvh_child(tree, slabs, f);
      finished = next == kNoChild;
    }
    if (finished) {
      frames_.pop_back();
      continue;
    }
    // Descend into the next child; its BVH stack (if any) starts above ours.
    const Frame child{next, 0,         f.slot + 1,
                      0,    f.bvh_top, f.bvh_top,
                      f.t0, f.t1,      f.first_only && node.kind == CsgKind::kUnion,
                      false};
    frames_.push_back(child);
  }
}

void build_union_bvhs(CsgTree& tree, uint32_t min_children) {
  tree.bvh.clear();
  tree.bvh_items.clear();
  for (uint32_t n = 0; n < tree.nodes.size(); ++n) {
    CsgNode& node = tree.nodes[n];
    if (node.kind != CsgKind::kUnion) continue;
    std::vector<uint32_t> kids;
    bool bounded = true;
    for (uint32_t c = n + 1; c < node.end; c = tree.nodes[c].end) {
      kids.push_back(c);
      bounded &= tree.nodes[c].box.bounded();
    }
    // An unbounded child (a half-space) has no centre to sort by; such
    // unions, and small ones, are scanned in order.
    if (kids.size() < min_children || !bounded) continue;
    node.bvh = static_cast<uint32_t>(tree.bvh.size());
    // Median split on the widest axis of the centres; depth-first layout
    // (left child next), leaves of up to two children. The SAH builder of
    // the acceleration issue replaces this.
    struct Task {
      uint32_t begin, end;
      int64_t parent_of_right;
    };
    std::vector<Task> tasks{{0, static_cast<uint32_t>(kids.size()), -1}};
    while (!tasks.empty()) {
      const Task task = tasks.back();
      tasks.pop_back();
      const auto index = static_cast<uint32_t>(tree.bvh.size());
      if (task.parent_of_right >= 0) tree.bvh[static_cast<size_t>(task.parent_of_right)].first = index;
      Box box, centres;
      for (uint32_t i = task.begin; i < task.end; ++i) {
        box.extend(tree.nodes[kids[i]].box);
        centres.extend(tree.nodes[kids[i]].box.center());
      }
      const Vec3 ext = centres.size();
      const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
      if (task.end - task.begin <= 2 || ext[axis] <= 0) {
        tree.bvh.push_back({box, static_cast<uint32_t>(tree.bvh_items.size()), task.end - task.begin});
        for (uint32_t i = task.begin; i < task.end; ++i) tree.bvh_items.push_back(kids[i]);
        continue;
      }
      tree.bvh.push_back({box, 0, 0});
      const uint32_t mid = task.begin + (task.end - task.begin) / 2;
      std::nth_element(kids.begin() + task.begin, kids.begin() + mid, kids.begin() + task.end,
                       [&](uint32_t a, uint32_t b) {
                         return tree.nodes[a].box.center()[axis] < tree.nodes[b].box.center()[axis];
                       });
      tasks.push_back({mid, task.end, index});
      tasks.push_back({task.begin, mid, -1});
    }
  }
}

void CsgEvaluator::all_spans(const CsgTree& tree, const RayD& ray, SpanList& out) {
  evaluate(tree, ray, false, nullptr);
  out.swap(lists_[0]);
}

void CsgEvaluator::all_spans(const CsgTree& tree, const RayD& ray, const std::vector<uint8_t>& enabled,
                             SpanList& out) {
  evaluate(tree, ray, false, &enabled);
  out.swap(lists_[0]);
}

bool CsgEvaluator::first_hit(const CsgTree& tree, const RayD& ray, Span& hit) {
  evaluate(tree, ray, true, nullptr);
  const SpanList& result = lists_[0];
  if (result.empty()) return false;
  hit = result.front();
  return true;
}

}  // namespace raycast
