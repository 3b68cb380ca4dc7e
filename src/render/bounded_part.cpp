#include "render/bounded_part.hpp"

#include "scene/scene_impl.hpp"

namespace raycast {

Box bounded_part(const Scene::Impl& s, BoundedPart part) {
  Box b;
  for (const Primitive& p : s.tree.primitives)
    if (p.world_box.bounded()) b.extend(p.world_box);
  if (part == BoundedPart::kSolid && s.bounds.bounded && !s.bounds.empty)
    b = intersect(b, Box{s.bounds.lo, s.bounds.hi});
  if (b.empty()) b = Box{{-1, -1, -1}, {1, 1, 1}};
  return b;
}

}  // namespace raycast
