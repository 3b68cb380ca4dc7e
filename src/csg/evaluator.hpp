// Evaluation of the CSG tree along rays: every span (Roth's classification,
// csg/span_eval.cpp), the first hit and shadow rays (csg/first_hit.cpp, with
// the surfaces' search in csg/surface_hit.cpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <new>
#include <vector>

#include "accel/bvh.hpp"
#include "accel/light_buffer.hpp"
#include "spans/span_list.hpp"
#include "csg/tree.hpp"

namespace raycast {

/// The tolerance for one ray (see SpanTolerance): relative to the ray
/// origin's magnitude, in units of t.
inline SpanTolerance tolerance_for_ray(const Vec3& origin, const Vec3& dir) {
  const double scale = std::max({std::fabs(origin.x), std::fabs(origin.y), std::fabs(origin.z)});
  SpanTolerance tol;
  tol.base = tol.rel * scale / length(dir);
  return tol;
}

/// A WideRay made on first use, like std::optional<WideRay> but without
/// the zero fill of its 200 bytes that GCC gives an optional on every ray.
class LazyWideRay {
 public:
  LazyWideRay() : none_(0) {}
  explicit operator bool() const { return made_; }
  const WideRay& operator*() const { return ray_; }
  const WideRay* operator->() const { return &ray_; }
  void emplace(const Vec3& origin, const Vec3& dir, const Vec3& reciprocal) {
    new (&ray_) WideRay(origin, dir, reciprocal);
    made_ = true;
  }

 private:
  union {
    char none_;
    WideRay ray_;  // trivially destructible
  };
  bool made_ = false;
};

/// Per-thread working memory for evaluating rays: the explicit stacks of
/// frames and span lists. Reused across rays so that, once warm, evaluation
/// allocates nothing.
class CsgEvaluator {
 public:
  /// Whether children whose box the range misses are passed over without a
  /// frame of their own (the default; off only for tests that check that it
  /// changes nothing).
  void set_pass_over_missed_children(bool on) { pass_over_missed_ = on; }

  /// Every span of the ray inside the solid, t within [ray.t_min, ray.t_max].
  void all_spans(const CsgTree& tree, const RayD& ray, SpanList& out);
  /// The same with only the primitives p where enabled[p] != 0 (the others
  /// count as empty): the solid of one region of an assembly.
  void all_spans(const CsgTree& tree, const RayD& ray, const std::vector<uint8_t>& enabled, SpanList& out);
  /// The first span's entry only, or the nearest surface crossing if that
  /// comes first. Returns false on a miss. hit.t_in may equal ray.t_min with
  /// hit.in = kNone when the ray starts inside the solid; hit.t_out is not
  /// meaningful.
  /// `eye` (may be null): a light buffer of rays leaving the ray's origin
  /// (LightBuffer::Rays::kFrom), whose cell's items are tested instead of
  /// the hierarchy when it can answer for the ray.
  bool first_hit(const CsgTree& tree, const RayD& ray, Span& hit, const LightBuffer* eye = nullptr);
  /// Whether the ray meets the solid at all within [t_min, t_max] (a shadow
  /// ray's question): stops at the first child of a root union that does.
  /// `occluder` (may be null) is a shadow cache (Haines & Greenberg 1986,
  /// "The Light Buffer"): the root union's child that blocked the last ray
  /// towards the same light is tried first, and the one that blocks this
  /// ray is written back, or kNoOccluder when no solid blocks it (an opaque
  /// value: start from kNoOccluder).
  /// `light` (may be null) is the light buffer of the light the ray heads
  /// for, over the root union's items (light_buffer_for): its cell's items
  /// are tested instead of the hierarchy, when it can answer for the ray.
  static constexpr uint32_t kNoOccluder = 0xffffffffu;
  bool any_hit(const CsgTree& tree, const RayD& ray, uint32_t* occluder = nullptr,
               const LightBuffer* light = nullptr);

 private:
  struct Frame {
    uint32_t node;
    uint32_t next_child;  // without a BVH: the child to visit next
    uint32_t slot;        // index of this node's result list in lists_
    uint32_t children_done;
    uint32_t bvh_base, bvh_top;  // this frame's part of bvh_stack_ (unions with a BVH)
    double t0, t1;
    bool first_only;
    bool started;
    // [t0, t1] is already clipped to the node's box, which the ray meets
    // (the parent's pass-over test clipped it): not clipped again.
    bool clipped = false;
  };
  // The subtree at `root` over [t0, t1] into lists_[0].
  void evaluate(const CsgTree& tree, uint32_t root, const RayD& ray, double t0, double t1, bool first_only,
                const std::vector<uint8_t>* enabled);
  // The same with the ray's slabs and tolerance already at hand.
  void evaluate(const CsgTree& tree, uint32_t root, const RayD& ray, const RaySlabs& slabs,
                const SpanTolerance& tol, double t0, double t1, bool first_only,
                const std::vector<uint8_t>* enabled);
  // The parameters of one first-hit (or any-hit) search, passed down its
  // steps (the solid's, the root union's, the surfaces').
  struct Range {
    double t0, t1;
  };
  struct HitQuery {
    const CsgTree& tree;
    const RayD& ray;                     // the range searched is [ray.t_min, ray.t_max]
    const RaySlabs& slabs;               // the ray set up for the double box tests
    LazyWideRay& wide;                   // and for the float lane tests, made when a traversal needs it
    bool any_only = false;               // whether there is a hit at all (then `hit` is not filled in)
    uint32_t* occluder = nullptr;        // the shadow cache of any_hit (may be null)
    const LightBuffer* light = nullptr;  // a light buffer that may answer for the ray (may be null)
    // tolerance_for_ray of this ray, when already known (else null).
    const SpanTolerance* tol = nullptr;
    // The ray's range clipped to the root's box (clip_to_box of [t_min,
    // t_max]), known to meet it; null when not yet known.
    const Range* in_root_box = nullptr;
  };
  // The nearest crossing of any surface (CsgTree::surfaces); any_only:
  // whether there is one at all. (Reads tree, ray, slabs, wide, any_only.)
  static bool surface_hit(const HitQuery& q, Span& hit);
  // The solid's first hit (any_only: whether there is one).
  bool solid_first_hit(const HitQuery& q, Span& hit);
  // Closest-hit (any_only: any-hit) traversal of the root union's wide BVH
  // (with a light buffer that answers for the ray: its cell's items instead).
  bool root_union_hit(const HitQuery& q, Span& hit);
  // The first span of the CSG node (a child of the root union) within
  // [t0, t1]; false when there is none.
  bool child_first_span(const CsgTree& tree, uint32_t node, const RayD& ray, const RaySlabs& slabs, double t0,
                        double t1, const SpanTolerance& tol, Span& out);
  // The next child of a BVH union whose box the ray meets within [t0, t1],
  // nearest boxes first; kNoChild when there is none left.
  static constexpr uint32_t kNoChild = 0xffffffffu;
  uint32_t next_bvh_child(const CsgTree& tree, const RaySlabs& slabs, Frame& f);

  bool pass_over_missed_ = true;
  std::vector<Frame> frames_;
  std::vector<SpanList> lists_;
  SpanList scratch_;                 // one primitive's spans in root_union_hit
  std::vector<uint32_t> bvh_stack_;  // BVH node indices, or child node indices | kItemBit
};

}  // namespace raycast
