// Light buffers over the root union's children (csg/light_buffers.hpp).
#include "csg/light_buffers.hpp"

#include "csg/tree.hpp"

namespace raycast {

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

}  // namespace raycast
