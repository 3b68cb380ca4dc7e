// The unions' accelerators: a binary hierarchy over the children of each
// large union (walked by the span evaluator, csg/span_eval.cpp), and the
// root union's wide hierarchy with its children's compact spheres (walked
// by the first-hit search, csg/first_hit.cpp). The data lives in CsgTree
// (bvh, bvh_items, root_wide, root_items, root_spheres, root_unbounded).
#pragma once

#include <cstdint>

namespace raycast {

struct CsgTree;

/// Builds a binned-SAH BVH over the children of every union with at least
/// `min_children` bounded children (a sphereflake is one union of
/// thousands), and the root union's wide closest-hit hierarchy.
void build_union_bvhs(CsgTree& tree, uint32_t min_children = 8);

}  // namespace raycast
