// The bounded part of a scene: the box that sets an automatic view and the
// scale of the render's and the edge finder's tolerances.
#pragma once

#include <cstdint>

#include "math/box.hpp"
#include "raycast/scene.hpp"

namespace raycast {

/// Which box bounded_part gives. The two callers had their own copies that
/// differed, and each keeps what it had (their pictures and drawings stay
/// byte-identical):
///  - kSolid: the union of every bounded primitive's world box, clipped to
///    the solid's bounds (Scene::Impl::bounds, the CSG root's box). What the
///    solid can show: what an automatic view frames (automatic_camera) and
///    what sets the scale of the render's secondary-ray offset. A large
///    subtracted or intersected primitive does not zoom the view out.
///  - kAllPrimitives: the same union, not clipped. The edge finder scales
///    its coplanarity tolerance (plane values n·p of the faces seen) by it:
///    a face of a subtracted primitive, seen where it cuts the solid, has a
///    plane anywhere within that primitive's box, so the scale covers every
///    primitive whose faces can be seen, not only the solid's bounds.
/// With no bounded primitive (or an empty clip) both are the box [-1, 1]³.
enum class BoundedPart : uint8_t { kSolid, kAllPrimitives };

Box bounded_part(const Scene::Impl& s, BoundedPart part);

}  // namespace raycast
