// Span evaluation: the whole tree along a ray, without recursion (Roth:
// "recursion can be simulated using static arrays as stacks"), with the
// unions' binary hierarchies (csg/union_bvh.hpp) walked in line.
#include <algorithm>

#include "csg/evaluator.hpp"

namespace raycast {

namespace {
constexpr uint32_t kItemBit = 0x80000000u;  // a bvh_stack_ entry that names a CSG child, not a BVH node
}  // namespace

uint32_t CsgEvaluator::next_bvh_child(const CsgTree& tree, const RaySlabs& slabs, Frame& f) {
  while (f.bvh_top > f.bvh_base) {
    const uint32_t entry = bvh_stack_[--f.bvh_top];
    if (entry & kItemBit) return entry & ~kItemBit;
    const BvhNode& b = tree.bvh[entry];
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

void CsgEvaluator::evaluate(const CsgTree& tree, uint32_t root, const RayD& ray, double t_from, double t_to,
                            bool first_only, const std::vector<uint8_t>* enabled) {
  evaluate(tree, root, ray, RaySlabs(ray.origin, ray.dir), tolerance_for_ray(ray.origin, ray.dir), t_from,
           t_to, first_only, enabled);
}

void CsgEvaluator::evaluate(const CsgTree& tree, uint32_t root, const RayD& ray, const RaySlabs& slabs,
                            const SpanTolerance& tol, double t_from, double t_to, bool first_only,
                            const std::vector<uint8_t>* enabled) {
  frames_.clear();
  // A frame at depth k owns list k; k + 1 receives its child's result and
  // k + 2 is scratch, so depth + 2 lists are enough for the whole tree.
  if (lists_.size() < tree.depth + 3) lists_.resize(tree.depth + 3);
  lists_[0].clear();
  if (tree.nodes.empty()) return;
  frames_.push_back({root, 0, 0, 0, 0, 0, t_from, t_to, first_only, false});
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
      if (!f.clipped && (!clip_to_box(node.box, slabs, t0, t1) || node.kind == CsgKind::kEmpty)) {
        finished = true;
      } else if (node.kind == CsgKind::kPrimitive) {
        if (!enabled || (*enabled)[node.primitive])
          intersect_primitive(tree.primitives[node.primitive], node.primitive, tree.shapes(), ray.origin,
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
    // The next child's range clipped to its box, when the pass-over below
    // has done it (the same clip its frame would make).
    double next_t0 = f.t0, next_t1 = f.t1;
    bool next_clipped = false;
    if (!finished && node.bvh != CsgNode::kNoBvh) {
      next = next_bvh_child(tree, slabs, f);
      finished = next == kNoChild;
    } else if (!finished && pass_over_missed_) {
      // A child whose box the range misses (or an empty one) would give an
      // empty list, so it is passed over here instead of in a frame of its
      // own: A ∪ ∅ and A − ∅ are A (combine would append A's spans again,
      // unchanged: they already obey the tolerance), and A ∩ ∅ or an empty
      // first operand of a difference ends the node empty. (A drilled
      // plate's ray misses most of its holes' boxes.)
      while (next < node.end) {
        const CsgNode& c = tree.nodes[next];
        double c0 = f.t0, c1 = f.t1;
        if (c.kind != CsgKind::kEmpty && clip_to_box(c.box, slabs, c0, c1)) {
          next_t0 = c0;
          next_t1 = c1;
          next_clipped = true;
          break;
        }
        if (node.kind == CsgKind::kIntersection ||
            (node.kind == CsgKind::kDifference && f.children_done == 0)) {
          lists_[f.slot].clear();
          next = node.end;
          break;
        }
        next = c.end;
      }
      f.next_child = next;
      finished = next >= node.end;
    }
    if (finished) {
      frames_.pop_back();
      continue;
    }
    // Descend into the next child; its BVH stack (if any) starts above ours.
    const Frame child{next,    0,         f.slot + 1,
                      0,       f.bvh_top, f.bvh_top,
                      next_t0, next_t1,   f.first_only && node.kind == CsgKind::kUnion,
                      false,   next_clipped};
    frames_.push_back(child);
  }
}

void CsgEvaluator::all_spans(const CsgTree& tree, const RayD& ray, SpanList& out) {
  evaluate(tree, 0, ray, ray.t_min, ray.t_max, false, nullptr);
  out.swap(lists_[0]);
}

void CsgEvaluator::all_spans(const CsgTree& tree, const RayD& ray, const std::vector<uint8_t>& enabled,
                             SpanList& out) {
  evaluate(tree, 0, ray, ray.t_min, ray.t_max, false, &enabled);
  out.swap(lists_[0]);
}

}  // namespace raycast
