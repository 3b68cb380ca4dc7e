#include "math/box.hpp"

#include <algorithm>
#include <cmath>

#include "core/tolerances.hpp"

namespace raycast {

Box padded(Box b) {
  // Rounding in the transformed corners can move a face of the box inside
  // the surface it bounds by an ulp or so; a ray clipped there would lose the
  // surface it enters by. Grow the box by a relative kEnclosurePad — of its largest
  // extent too, so that a flat box (a polygon in z = 0) gets a thickness.
  const Vec3 e = b.hi - b.lo;
  const double extent = std::max({e.x, e.y, e.z, 0.0});
  for (int a = 0; a < 3; ++a) {
    const double pad = tolerance::kEnclosurePad * (std::fabs(b.lo[a]) + std::fabs(b.hi[a]) + extent);
    if (std::isfinite(pad)) {
      b.lo[a] -= pad;
      b.hi[a] += pad;
    }
  }
  return b;
}

Box transform_box(const Mat4& world_from_local, const Box& local) {
  if (local.empty()) return {};
  if (!local.bounded()) return Box::everything();
  Box out;
  for (int i = 0; i < 8; ++i) {
    const Vec3 corner{(i & 1) ? local.hi.x : local.lo.x, (i & 2) ? local.hi.y : local.lo.y,
                      (i & 4) ? local.hi.z : local.lo.z};
    out.extend(world_from_local.point(corner));
  }
  return padded(out);
}

}  // namespace raycast
