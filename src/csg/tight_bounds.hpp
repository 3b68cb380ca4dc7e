// The bounding box of a solid as it is, not as its enclosures guess it: a
// difference can be smaller than its first operand, a rotated cylinder is
// smaller than its rotated local box. OpenSCAD's resize() scales by the
// child's real bounds, so raycast finds them by casting rays.
#pragma once

#include "csg/csg_tree.hpp"

namespace raycast {

/// The box of `tree`'s solid (and surfaces) within `loose` (which encloses
/// it): on each of the six sides, parallel rays on a 128 x 128 grid over the
/// face find the farthest point of the solid, then finer grids around the
/// best candidates refine it to about 1e-12 of the box. Flat faces and
/// smooth extremes come out exact to rounding; a spike thinner than 1/128
/// of the box between two grid rays can be missed. Empty when no ray hits.
Box tight_bounds(const CsgTree& tree, const Box& loose);

/// Whether any of tight_bounds' coarse rays (128 x 128 along each axis)
/// meets the solid, answered at the first that does: the same emptiness
/// test as tight_bounds(tree, loose).empty(), at the cost of one ray for
/// most solids (coarse subgrids are cast first, from the middle out).
bool has_solid(const CsgTree& tree, const Box& loose);

}  // namespace raycast
