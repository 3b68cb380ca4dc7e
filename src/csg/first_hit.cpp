// First hits and shadow rays: the surfaces and the solid in the order that
// ends the search soonest, the root union's children through its wide
// hierarchy, a light buffer or the shadow cache.
#include <algorithm>
#include <limits>

#include "accel/wide_traversal.hpp"
#include "csg/evaluator.hpp"
#include "core/tolerances.hpp"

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

// A parameter past t by at least `gap`, and surely greater than t even when
// gap is 0 (cheaper than nextafter, which is a library call).
double just_past(double t, double gap) {
  return t + std::max({gap, tolerance::kJustPastRelative * std::fabs(t), std::numeric_limits<double>::min()});
}
}  // namespace

// (Inline: a dispatch, asked from four places on the per-ray path.)
inline bool CsgEvaluator::solid_first_hit(const HitQuery& q, Span& hit) {
  const CsgTree& tree = q.tree;
  if (!tree.root_wide.empty()) return root_union_hit(q, hit);
  if (tree.nodes.empty()) return false;
  evaluate(tree, 0, q.ray, q.ray.t_min, q.ray.t_max, true, nullptr);
  const SpanList& result = lists_[0];
  if (result.empty()) return false;
  hit = result.front();
  return true;
}

bool CsgEvaluator::first_hit(const CsgTree& tree, const RayD& ray, Span& hit, const LightBuffer* eye) {
  // One set-up of the ray for every traversal below (the wide ray's when
  // one first needs it).
  const RaySlabs slabs(ray.origin, ray.dir);
  LazyWideRay wray;
  // The questions below are made where they are asked (not all up front:
  // that is per ray). The solid's carries the eye's light buffer.
  Span surface;
  if (tree.surfaces.empty())
    return solid_first_hit({.tree = tree, .ray = ray, .slabs = slabs, .wide = wray, .light = eye}, hit);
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
    if (!solid_box) return surface_hit({.tree = tree, .ray = ray, .slabs = slabs, .wide = wray}, hit);
    if (!clip_to_box(tree.surface_box, slabs, f0, f1) || s0 < f0) {
      const Range in_root_box{s0, s1};
      const HitQuery solid{
          .tree = tree, .ray = ray, .slabs = slabs, .wide = wray, .light = eye, .in_root_box = &in_root_box};
      if (!solid_first_hit(solid, hit))
        return surface_hit({.tree = tree, .ray = ray, .slabs = slabs, .wide = wray}, hit);
      RayD before = ray;
      before.t_max = hit.t_in;
      const HitQuery surfaces_before{.tree = tree, .ray = before, .slabs = slabs, .wide = wray};
      if (surface_hit(surfaces_before, surface) && surface.t_in < hit.t_in) hit = surface;
      return true;
    }
  }
  if (!surface_hit({.tree = tree, .ray = ray, .slabs = slabs, .wide = wray}, surface))
    return solid_first_hit({.tree = tree, .ray = ray, .slabs = slabs, .wide = wray, .light = eye}, hit);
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
  before.t_max = std::min(
      ray.t_max, just_past(t, std::max(2 * tol.at(t), tolerance::kSurfaceTieRelative * std::fabs(t))));
  const HitQuery solid{.tree = tree, .ray = before, .slabs = slabs, .wide = wray, .light = eye, .tol = &tol};
  if (solid_first_hit(solid, hit) && hit.t_in <= t) return true;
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
  if (!tree.nodes.empty()) {
    const HitQuery solid{.tree = tree,
                         .ray = ray,
                         .slabs = slabs,
                         .wide = wray,
                         .any_only = true,
                         .occluder = occluder,
                         .light = light};
    if (solid_first_hit(solid, hit)) return true;
  }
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
    const double margin =
        tolerance::kSlabSideRelative * (std::fabs(z0) + std::fabs(z1) + std::fabs(lo) + std::fabs(hi)) +
        tolerance::kMarginFloor;
    if ((z0 > hi + margin && z1 > hi + margin) || (z0 < lo - margin && z1 < lo - margin)) return false;
  }
  const HitQuery surfaces{.tree = tree, .ray = ray, .slabs = slabs, .wide = wray, .any_only = true};
  return surface_hit(surfaces, hit);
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

bool CsgEvaluator::root_union_hit(const HitQuery& q, Span& hit) {
  const CsgTree& tree = q.tree;
  const RayD& ray = q.ray;
  const RaySlabs& slabs = q.slabs;
  LazyWideRay& wray = q.wide;
  const bool any_only = q.any_only;
  uint32_t* const occluder = q.occluder;
  const LightBuffer* const light = q.light;
  const Range* const in_root_box = q.in_root_box;
  double t0 = ray.t_min, t1 = ray.t_max;
  if (in_root_box) {
    t0 = in_root_box->t0;
    t1 = in_root_box->t1;
  } else if (!clip_to_box(tree.nodes[0].box, slabs, t0, t1)) {
    return false;
  }
  const SpanTolerance tol = q.tol ? *q.tol : tolerance_for_ray(ray.origin, ray.dir);
  // The union's first entry is its children's earliest; a tie goes as the
  // span merge has it (union_tie). A child is searched up to
  // a little past the best entry so that a tie is seen at all (a span
  // clipped to zero length would be dropped).
  bool found = false;
  // The window past the best entry is at least 1e-9 of the ray's range in
  // the root's box: a tolerance of 0 (a ray from the origin) would leave a
  // range too short to classify a piece in (its points underflow).
  const double window = std::isfinite(t1 - t0) ? tolerance::kRootTieWindowRelative * (t1 - t0) : 0;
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
