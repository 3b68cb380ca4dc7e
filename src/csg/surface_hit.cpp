// The nearest crossing of the open surfaces (CsgTree::surfaces), through
// the accelerators of csg/surface_bvh.hpp.
#include <bit>
#include <new>

#include "accel/wide_traversal.hpp"
#include "csg/evaluator.hpp"

namespace raycast {

bool CsgEvaluator::surface_hit(const HitQuery& q, Span& hit) {
  const CsgTree& tree = q.tree;
  const RayD& ray = q.ray;
  const RaySlabs& slabs = q.slabs;
  LazyWideRay& lazy_wray = q.wide;
  const bool any_only = q.any_only;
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

}  // namespace raycast
