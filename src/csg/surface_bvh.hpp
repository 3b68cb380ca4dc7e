// The open surfaces' accelerators (CsgTree's surface_wide, surface_items,
// world_surfaces, world_surface_triangles, world_surface), searched by
// csg/surface_hit.cpp.
#pragma once

namespace raycast {

struct CsgTree;

/// Builds the wide hierarchy over the surfaces' world boxes when there are
/// several, one surface per leaf (a surface costs a whole mesh traversal;
/// a box, one lane).
void build_surface_bvh(CsgTree& tree);

}  // namespace raycast
