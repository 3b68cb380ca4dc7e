#include "csg/csg_tree.hpp"

#include <algorithm>
#include <bit>
#include <limits>
#include <new>

#include "accel/wide_traversal.hpp"

namespace raycast {

namespace {
// A root sphere's first span: first_span's sphere case (the same inline
// sphere_span) on the compact copy, so the result is the same to the bit
// (RootUnionBvh tests compare it with the span evaluator's).
// A sphere that is not only moved (an ellipsoid, a rotated one: rare) is
// taken through its primitive's own frame.
// `a` and `inv_a` are dot(wd, wd) and its reciprocal, the same for every
// sphere that is only moved.
bool root_sphere_span(const CsgTree::RootSphere& s, const std::vector<Primitive>& primitives, const Vec3& wo,
                      const Vec3& wd, double a, double inv_a, double t0, double t1, const SpanTolerance& tol,
                      Span& out) {
  if (s.translation_only) {
    // 1·x + 0·y + 0·z + t is x + t (up to the sign of a zero, which no
    // result depends on), and 1·dx + 0·dy + 0·dz is dx.
    const Vec3 o{wo.x + s.translation.x, wo.y + s.translation.y, wo.z + s.translation.z};
    return sphere_span(s.radius, s.primitive, o, wd, a, inv_a, t0, t1, out) &&
           SpanList::long_enough(out, tol);
  }
  const Mat4& local_from_world = primitives[s.primitive].xf.local_from_world;
  const Vec3 o = local_from_world.point(wo);
  const Vec3 d = local_from_world.direction(wd);
  return sphere_span(s.radius, s.primitive, o, d, t0, t1, out) && SpanList::long_enough(out, tol);
}

constexpr uint32_t kItemBit = 0x80000000u;  // a bvh_stack_ entry that names a CSG child, not a BVH node

// A parameter past t by at least `gap`, and surely greater than t even when
// gap is 0 (cheaper than nextafter, which is a library call).
double just_past(double t, double gap) {
  return t + std::max({gap, 1e-15 * std::fabs(t), std::numeric_limits<double>::min()});
}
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
      if (!clip_to_box(node.box, slabs, t0, t1) || node.kind == CsgKind::kEmpty) {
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
        if (c.kind != CsgKind::kEmpty && clip_to_box(c.box, slabs, c0, c1)) break;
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
    const Frame child{next, 0,         f.slot + 1,
                      0,    f.bvh_top, f.bvh_top,
                      f.t0, f.t1,      f.first_only && node.kind == CsgKind::kUnion,
                      false};
    frames_.push_back(child);
  }
}

void build_surface_bvh(CsgTree& tree) {
  tree.surface_wide.clear();
  tree.surface_items.clear();
  tree.world_surfaces.reset();
  tree.world_surface_triangles.clear();
  tree.world_surface = CsgTree::kNoSurface;
  if (tree.surfaces.size() == 1 && tree.primitives[tree.surfaces[0]].world_frame)
    tree.world_surface = tree.surfaces[0];
  if (tree.surfaces.size() < 2) return;  // one is tested on its own
  const bool all_in_world = std::all_of(tree.surfaces.begin(), tree.surfaces.end(),
                                        [&](uint32_t id) { return tree.primitives[id].world_frame; });
  if (all_in_world) {
    std::vector<uint32_t> ids = tree.surfaces;
    std::sort(ids.begin(), ids.end());
    std::vector<Vec3> vertices;
    std::vector<std::array<uint32_t, 3>> triangles;
    std::vector<uint32_t> codes;
    for (uint32_t id : ids) {
      const Mesh& mesh = tree.meshes[tree.primitives[id].mesh];
      const auto base = static_cast<uint32_t>(vertices.size());
      vertices.insert(vertices.end(), mesh.vertices().begin(), mesh.vertices().end());
      for (uint32_t k = 0; k < mesh.triangles().size(); ++k) {
        const auto& t = mesh.triangles()[k];
        triangles.push_back({base + t[0], base + t[1], base + t[2]});
        codes.push_back(static_cast<uint32_t>(tree.world_surface_triangles.size()));
        tree.world_surface_triangles.push_back({id, k});
      }
    }
    tree.world_surfaces.emplace(std::move(vertices), std::move(triangles), std::move(codes));
    tree.world_surfaces->order_ties_by_face();
  }
  std::vector<Box> boxes;
  for (uint32_t id : tree.surfaces) boxes.push_back(tree.primitives[id].world_box);
  BvhBuildOptions options;
  options.max_leaf = 1;
  const Bvh bvh = build_bvh(boxes, options);
  tree.surface_wide = collapse_to_wide(bvh);
  for (uint32_t i : bvh.order) tree.surface_items.push_back(tree.surfaces[i]);
}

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
        tree.root_spheres[i].radius = prim.p[0];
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

std::optional<LightBuffer> light_buffer_for(const CsgTree& tree, const Vec3& light, double slack,
                                            LightBuffer::Rays rays) {
  if (tree.root_items.size() < LightBuffer::kMinItems) return std::nullopt;
  std::vector<Box> boxes;
  std::vector<LightBuffer::Sphere> spheres(tree.root_items.size());
  boxes.reserve(tree.root_items.size());
  for (size_t i = 0; i < tree.root_items.size(); ++i) {
    boxes.push_back(tree.nodes[tree.root_items[i]].box);
    // A sphere only moved is tested about the centre -translation (its
    // compact copy, root_sphere_span).
    const CsgTree::RootSphere& s = tree.root_spheres[i];
    if (s.primitive != CsgTree::RootSphere::kNotSphere && s.translation_only)
      spheres[i] = {-s.translation, s.radius};
  }
  return LightBuffer(boxes, spheres, light, slack, rays);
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

bool CsgEvaluator::solid_first_hit(const CsgTree& tree, const RayD& ray, const RaySlabs& slabs,
                                   LazyWideRay& wray, Span& hit, bool any_only, uint32_t* occluder,
                                   const SpanTolerance* tol, const LightBuffer* light,
                                   const Range* in_root_box) {
  if (!tree.root_wide.empty())
    return root_union_hit(tree, ray, slabs, wray, any_only, hit, occluder, tol, light, in_root_box);
  if (tree.nodes.empty()) return false;
  evaluate(tree, 0, ray, ray.t_min, ray.t_max, true, nullptr);
  const SpanList& result = lists_[0];
  if (result.empty()) return false;
  hit = result.front();
  return true;
}

bool CsgEvaluator::surface_hit(const CsgTree& tree, const RayD& ray, const RaySlabs& slabs,
                               LazyWideRay& lazy_wray, bool any_only, Span& hit) {
  if (tree.world_surfaces || tree.world_surface != CsgTree::kNoSurface) {
    // The same triangles and tests as one surface at a time, in one search.
    // A flat box (a ground polygon) is first tested on its own: most shadow
    // and reflected rays leave it, and so skip the watertight set-up.
    if (tree.surface_flat_axis >= 0) {
      double b0 = ray.t_min, b1 = ray.t_max;
      if (!clip_to_box(tree.surface_box, slabs, b0, b1)) return false;
    }
    const bool merged = tree.world_surfaces.has_value();
    const Mesh& all = merged ? *tree.world_surfaces : tree.meshes[tree.primitives[tree.world_surface].mesh];
    const detail::WatertightRay wt(ray.origin, ray.dir, slabs.inv);
    double t;
    uint32_t triangle;
    if (all.small()) {  // a ground polygon: its few triangles, no boxes
      if (any_only) return all.small_any_crossing(wt, ray.t_min, ray.t_max);
      if (!all.small_closest_crossing(wt, ray.t_min, ray.t_max, t, triangle)) return false;
    } else {
      if (!lazy_wray) lazy_wray.emplace(slabs.o, slabs.d, slabs.inv);
      if (any_only) return all.any_crossing(wt, *lazy_wray, ray.t_min, ray.t_max);
      if (!all.closest_crossing(wt, *lazy_wray, ray.t_min, ray.t_max, t, triangle)) return false;
    }
    const CsgTree::SurfaceTriangle s = merged ? tree.world_surface_triangles[all.face_of(triangle)]
                                              : CsgTree::SurfaceTriangle{tree.world_surface, triangle};
    hit = Span{t, t, {s.primitive, s.triangle}, {s.primitive, s.triangle}};
    return true;
  }
  if (!lazy_wray) lazy_wray.emplace(slabs.o, slabs.d, slabs.inv);
  const WideRay& wray = *lazy_wray;
  bool nearer = false;
  // The watertight test's set-up for meshes in the world frame, made at
  // the first one.
  // (A union, not std::optional: GCC zero-fills an optional's 96 bytes.)
  union LazyRay {
    char none;
    detail::WatertightRay ray;
    LazyRay() : none(0) {}
  } world;
  const detail::WatertightRay* world_ray = nullptr;
  // Whether surface `id` is crossed before the nearest so far (any_only:
  // at all); true only then.
  auto test = [&](uint32_t id) {
    const Primitive& prim = tree.primitives[id];
    const double t_end = nearer ? hit.t_in : ray.t_max;
    const Mesh& mesh = tree.meshes[prim.mesh];
    double t;
    uint32_t triangle;
    if (prim.world_frame) {
      if (!world_ray) world_ray = new (&world.ray) detail::WatertightRay(ray.origin, ray.dir, slabs.inv);
      if (any_only) return mesh.any_crossing(*world_ray, wray, ray.t_min, t_end);
      if (!mesh.closest_crossing(*world_ray, wray, ray.t_min, t_end, t, triangle)) return false;
    } else {
      const Vec3 o = prim.xf.local_from_world.point(ray.origin);
      const Vec3 d = prim.xf.local_from_world.direction(ray.dir);
      if (!mesh.closest_crossing(o, d, ray.t_min, t_end, t, triangle)) return false;
      if (any_only) return true;
    }
    // On a tie the lower primitive wins, whatever the order of the search.
    if (nearer && !(t < hit.t_in || (t == hit.t_in && id < hit.in.primitive))) return false;
    hit = Span{t, t, {id, triangle}, {id, triangle}};
    nearer = true;
    return true;
  };
  if (tree.surface_wide.empty()) {
    for (uint32_t id : tree.surfaces) {
      // The box only decides whether to look: a range clipped to a thin box
      // could cut off the crossing it holds by an ulp.
      double t0 = ray.t_min, t1 = nearer ? hit.t_in : ray.t_max;
      if (clip_to_box(tree.primitives[id].world_box, slabs, t0, t1) && test(id) && any_only) return true;
    }
    return nearer;
  }
  const float t0f = float_down(ray.t_min);
  float limit = float_up(ray.t_max);  // never below the nearest crossing so far
  if (tree.surface_wide.size() == 1) {
    // Up to four surfaces (an NFF scene has one per material): one node
    // whose lanes are the surfaces, nearest first.
    const WideNode& node = tree.surface_wide[0];
    float tnear[4];
    unsigned mask = intersect_lanes(node, wray, t0f, limit, tnear);
    while (mask != 0) {
      int lane = std::countr_zero(mask);
      for (unsigned m = mask & (mask - 1); m != 0; m &= m - 1) {
        const int other = std::countr_zero(m);
        if (tnear[other] < tnear[lane]) lane = other;
      }
      mask &= ~(1u << lane);
      if (tnear[lane] > limit) break;  // and so are the rest
      if (test(tree.surface_items[node.child[lane] & ~WideNode::kLeaf])) {
        if (any_only) return true;
        limit = float_above(hit.t_in);
      }
    }
    return nearer;
  }
  // Nearest boxes first; a leaf is one surface, whose box its lane has
  // just been tested against.
  const bool stopped = wide_nearest_first(
      tree.surface_wide.data(), wray, t0f,
      limit, [&](uint32_t first, uint32_t count) __attribute__((always_inline)) {
        for (uint32_t k = first; k < first + count; ++k)
          if (test(tree.surface_items[k])) {
            if (any_only) return true;
            limit = float_above(hit.t_in);
          }
        return false;
      });
  return stopped || nearer;
}

bool CsgEvaluator::first_hit(const CsgTree& tree, const RayD& ray, Span& hit, const LightBuffer* eye) {
  // One set-up of the ray for every traversal below (the wide ray's when
  // one first needs it).
  const RaySlabs slabs(ray.origin, ray.dir);
  LazyWideRay wray;
  Span surface;
  if (tree.surfaces.empty())
    return solid_first_hit(tree, ray, slabs, wray, hit, false, nullptr, nullptr, eye);
  if (!tree.nodes.empty()) {
    // The solids first when the ray meets their box before the surfaces'
    // (a ray onto a sphereflake over its ground polygon): then the surfaces
    // only up to the solid, whose box test usually ends that search. The
    // answer is the same either way: a surface wins only when strictly
    // nearer, and the nearest entry does not depend on the range searched.
    double s0 = ray.t_min, s1 = ray.t_max, f0 = ray.t_min, f1 = ray.t_max;
    const bool solid_box = clip_to_box(tree.nodes[0].box, slabs, s0, s1);
    // (The root's box bounds the solid: a ray that misses it meets only
    // the surfaces.)
    if (!solid_box) return surface_hit(tree, ray, slabs, wray, false, hit);
    if (!clip_to_box(tree.surface_box, slabs, f0, f1) || s0 < f0) {
      const Range in_root_box{s0, s1};
      if (!solid_first_hit(tree, ray, slabs, wray, hit, false, nullptr, nullptr, eye, &in_root_box))
        return surface_hit(tree, ray, slabs, wray, false, hit);
      RayD before = ray;
      before.t_max = hit.t_in;
      if (surface_hit(tree, before, slabs, wray, false, surface) && surface.t_in < hit.t_in) hit = surface;
      return true;
    }
  }
  if (!surface_hit(tree, ray, slabs, wray, false, surface))
    return solid_first_hit(tree, ray, slabs, wray, hit, false, nullptr, nullptr, eye);
  if (tree.nodes.empty()) {
    hit = surface;
    return true;
  }
  // The surfaces first (a ground polygon is cheap and often near): the
  // solid then only matters up to it. A solid's face at the same t wins, so
  // the search goes a little past the surface.
  const double t = surface.t_in;
  const SpanTolerance tol = tolerance_for_ray(ray.origin, ray.dir);
  RayD before = ray;
  before.t_max = std::min(ray.t_max, just_past(t, std::max(2 * tol.at(t), 1e-9 * std::fabs(t))));
  if (solid_first_hit(tree, before, slabs, wray, hit, false, nullptr, &tol, eye) && hit.t_in <= t)
    return true;
  hit = surface;
  return true;
}

bool CsgEvaluator::any_hit(const CsgTree& tree, const RayD& ray, uint32_t* occluder,
                           const LightBuffer* light) {
  const RaySlabs slabs(ray.origin, ray.dir);
  // Made only when a traversal needs it: not when the shadow cache answers.
  LazyWideRay wray;
  Span hit;
  // The solid first, for its shadow cache; then the surfaces (either order
  // gives the same answer).
  if (!tree.nodes.empty() && solid_first_hit(tree, ray, slabs, wray, hit, true, occluder, nullptr, light))
    return true;
  // Nothing blocks it: the next ray is no likelier to meet the cached solid
  // than any other, so it is not tested first.
  if (occluder) *occluder = kNoOccluder;
  if (tree.surfaces.empty()) return false;
  if (tree.surface_flat_axis >= 0 && std::isfinite(ray.t_max)) {
    // A segment wholly on one side of a flat box's slab (a shadow ray above
    // the ground polygon) meets none of its surfaces: the test of the two
    // ends, with a margin far above their rounding, instead of the box's.
    const int a = tree.surface_flat_axis;
    const double z0 = ray.origin[a] + ray.t_min * ray.dir[a], z1 = ray.origin[a] + ray.t_max * ray.dir[a];
    const double lo = tree.surface_box.lo[a], hi = tree.surface_box.hi[a];
    const double margin = 1e-9 * (std::fabs(z0) + std::fabs(z1) + std::fabs(lo) + std::fabs(hi)) + 1e-300;
    if ((z0 > hi + margin && z1 > hi + margin) || (z0 < lo - margin && z1 < lo - margin)) return false;
  }
  return surface_hit(tree, ray, slabs, wray, true, hit);
}

bool CsgEvaluator::child_first_span(const CsgTree& tree, uint32_t node, const RayD& ray,
                                    const RaySlabs& slabs, double t0, double t1, const SpanTolerance& tol,
                                    Span& out) {
  const CsgNode& n = tree.nodes[node];
  if (n.kind != CsgKind::kPrimitive) {
    evaluate(tree, node, ray, slabs, tol, t0, t1, true, nullptr);
    if (lists_[0].empty()) return false;
    out = lists_[0].front();
    return true;
  }
  // (No box test here: the leaf's lane box was just tested, and a
  // primitive's crossings do not depend on the range it is given.)
  scratch_.clear();
  return first_span(tree.primitives[n.primitive], n.primitive, tree.shapes(), ray.origin, ray.dir, t0, t1,
                    tol, scratch_, out);
}

bool CsgEvaluator::root_union_hit(const CsgTree& tree, const RayD& ray, const RaySlabs& slabs,
                                  LazyWideRay& wray, bool any_only, Span& hit, uint32_t* occluder,
                                  const SpanTolerance* known_tol, const LightBuffer* light,
                                  const Range* in_root_box) {
  double t0 = ray.t_min, t1 = ray.t_max;
  if (in_root_box) {
    t0 = in_root_box->t0;
    t1 = in_root_box->t1;
  } else if (!clip_to_box(tree.nodes[0].box, slabs, t0, t1)) {
    return false;
  }
  const SpanTolerance tol = known_tol ? *known_tol : tolerance_for_ray(ray.origin, ray.dir);
  // The union's first entry is its children's earliest; a tie goes as the
  // span merge has it (union_tie). A child is searched up to
  // a little past the best entry so that a tie is seen at all (a span
  // clipped to zero length would be dropped).
  bool found = false;
  // The window past the best entry is at least 1e-9 of the ray's range in
  // the root's box: a tolerance of 0 (a ray from the origin) would leave a
  // range too short to classify a piece in (its points underflow).
  const double window = std::isfinite(t1 - t0) ? 1e-9 * (t1 - t0) : 0;
  const double dir_a = dot(ray.dir, ray.dir), inv_dir_a = 1 / dir_a;  // for the spheres' tests
  double limit = t1;                                                  // how far a child is searched
  float limit_f = float_up(limit);  // and no nearer, for the float box tests
  // Root item `item` (an index into root_items), or any child when item
  // is kNoChild.
  auto consider = [&](uint32_t child, uint32_t item = kNoChild) {
    Span s;
    if (item != kNoChild && tree.root_spheres[item].primitive != CsgTree::RootSphere::kNotSphere) {
      if (!root_sphere_span(tree.root_spheres[item], tree.primitives, ray.origin, ray.dir, dir_a, inv_dir_a,
                            t0, limit, tol, s))
        return;
    } else if (!child_first_span(tree, child, ray, slabs, t0, limit, tol, s)) {
      return;
    }
    if (!found || s.t_in < hit.t_in || (s.t_in == hit.t_in && union_tie(s.in, hit.in) == s.in)) {
      hit = s;
      found = true;
      limit = std::min(t1, just_past(hit.t_in, std::max(2 * tol.at(hit.t_in), window)));
      limit_f = float_above(limit);
    }
  };
  // The shadow cache holds a root item (kOccluderItem | index into
  // root_items, so that a sphere is tested from its compact copy) or an
  // unbounded child's node index.
  constexpr uint32_t kOccluderItem = 0x80000000u;
  if (occluder && *occluder != kNoOccluder) {
    const uint32_t item = *occluder & ~kOccluderItem;
    if ((*occluder & kOccluderItem) && item < tree.root_items.size())
      consider(tree.root_items[item], item);
    else if (!(*occluder & kOccluderItem) && *occluder < tree.nodes.size())
      consider(*occluder);
    if (found) return true;
  }
  auto stop = [&](uint32_t cache) {
    if (!found || !any_only) return false;
    if (occluder) *occluder = cache;
    return true;
  };
  for (uint32_t child : tree.root_unbounded) {
    consider(child);
    if (stop(child)) return true;
  }
  LightBuffer::Cell cell;
  if (light && light->lookup(ray.origin, ray.dir, t0, t1, cell)) {
    // The items that can lie on the ray, by the same tests as below, up to
    // where the search goes (a first hit's limit shrinks as it is found).
    for (uint32_t i : cell.around) {
      consider(tree.root_items[i], i);
      if (stop(kOccluderItem | i)) return true;
    }
    for (const LightBuffer::Entry& entry : cell.entries) {
      if (entry.near > cell.reach(limit)) break;  // and so are the rest
      consider(tree.root_items[entry.item], entry.item);
      if (stop(kOccluderItem | entry.item)) return true;
    }
    return found;
  }
  // Nearest first from a fixed stack; an entry is a node, or a leaf's run of
  // items (first | kLeaf, count), with the distance at which its box starts.
  if (!wray) wray.emplace(slabs.o, slabs.d, slabs.inv);
  const bool stopped = wide_nearest_first(
      tree.root_wide.data(), *wray, float_down(t0),
      limit_f, [&](uint32_t first, uint32_t count) __attribute__((always_inline)) {
        for (uint32_t i = first; i < first + count; ++i) {
          consider(tree.root_items[i], i);
          if (stop(kOccluderItem | i)) return true;
        }
        return false;
      });
  return stopped || found;
}

}  // namespace raycast
