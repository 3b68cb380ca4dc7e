// The surfaces' accelerators (csg/surface_bvh.hpp).
#include "csg/surface_bvh.hpp"

#include <algorithm>
#include <array>

#include "csg/tree.hpp"

namespace raycast {

void build_surface_bvh(CsgTree& tree) {
  tree.surface_wide.clear();
  tree.surface_items.clear();
  tree.world_surfaces.reset();
  tree.world_surface_triangles.clear();
  tree.world_surface = CsgTree::kNoSurface;
  if (tree.surfaces.size() == 1 && tree.primitives[tree.surfaces[0]].world_frame)
    tree.world_surface = tree.surfaces[0];
  if (tree.surfaces.size() < 2) return;  // one is tested on its own
  const bool all_in_world = std::all_of(tree.surfaces.begin(), tree.surfaces.end(),
                                        [&](uint32_t id) { return tree.primitives[id].world_frame; });
  if (all_in_world) {
    std::vector<uint32_t> ids = tree.surfaces;
    std::sort(ids.begin(), ids.end());
    std::vector<Vec3> vertices;
    std::vector<std::array<uint32_t, 3>> triangles;
    std::vector<uint32_t> codes;
    for (uint32_t id : ids) {
      const Mesh& mesh = tree.meshes[tree.primitives[id].mesh];
      const auto base = static_cast<uint32_t>(vertices.size());
      vertices.insert(vertices.end(), mesh.vertices().begin(), mesh.vertices().end());
      for (uint32_t k = 0; k < mesh.triangles().size(); ++k) {
        const auto& t = mesh.triangles()[k];
        triangles.push_back({base + t[0], base + t[1], base + t[2]});
        codes.push_back(static_cast<uint32_t>(tree.world_surface_triangles.size()));
        tree.world_surface_triangles.push_back({id, k});
      }
    }
    tree.world_surfaces.emplace(std::move(vertices), std::move(triangles), std::move(codes));
    tree.world_surfaces->order_ties_by_face();
  }
  std::vector<Box> boxes;
  for (uint32_t id : tree.surfaces) boxes.push_back(tree.primitives[id].world_box);
  BvhBuildOptions options;
  options.max_leaf = 1;
  const Bvh bvh = build_bvh(boxes, options);
  tree.surface_wide = collapse_to_wide(bvh);
  for (uint32_t i : bvh.order) tree.surface_items.push_back(tree.surfaces[i]);
}

}  // namespace raycast
