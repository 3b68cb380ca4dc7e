#include "csg/csg_tree.hpp"

#include <algorithm>

namespace raycast {

SpanTolerance tolerance_for_ray(const Vec3& origin, const Vec3& dir) {
  const double scale = std::max({std::fabs(origin.x), std::fabs(origin.y), std::fabs(origin.z)});
  SpanTolerance tol;
  tol.base = tol.rel * scale / length(dir);
  return tol;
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
  frames_.push_back({0, 0, 0, ray.t_min, ray.t_max, first_only});
  while (!frames_.empty()) {
    Frame& f = frames_.back();
    const CsgNode& node = tree.nodes[f.node];
    bool finished = false;
    if (f.next_child == 0) {
      // Entering the node: Roth's enclosure test first.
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
      }
    } else {
      // A child has finished: its list sits just above ours. Fold it in.
      SpanList& acc = lists_[f.slot];
      SpanList& child = lists_[f.slot + 1];
      const SetOp op = node.kind == CsgKind::kUnion          ? SetOp::kUnion
                       : node.kind == CsgKind::kIntersection ? SetOp::kIntersection
                                                             : SetOp::kDifference;
      if (f.next_child == f.node + 1) {
        acc.swap(child);
      } else {
        SpanList& scratch = lists_[f.slot + 2];
        combine(op, acc, child, tol, scratch);
        acc.swap(scratch);
      }
      const SpanList& result = acc;
      f.next_child = tree.nodes[f.next_child].end;
      if (f.next_child >= node.end) {  // NOLINT(bugprone-branch-clone): two reasons to finish, kept apart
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
    if (finished) {
      frames_.pop_back();
      continue;
    }
    // Descend into the next child.
    const Frame child{f.next_child, 0, f.slot + 1, f.t0, f.t1, f.first_only && node.kind == CsgKind::kUnion};
    frames_.push_back(child);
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
