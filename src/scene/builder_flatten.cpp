// Simplification and flattening of the built tree into the CsgTree, and the
// build_scene() entry points.
#include "scene/scene_builder.hpp"

namespace raycast {
namespace scene_building {

// Post-order simplification, then pre-order flattening:
//  - nested unions (and nested intersections) become one n-ary node;
//  - empty operands vanish from unions and from the subtracted operands of a
//    difference; an empty intersection operand or first difference operand
//    makes the node empty; non-geometric nodes (camera, light, '*', '%') are
//    ignored everywhere;
//  - one-operand nodes are replaced by their operand;
//  - every node gets its world box: union = merge, intersection = overlap,
//    difference = first operand's box.
// Open meshes have no inside, so they cannot take part in the CSG: where
// only unions (and groups, colours, transforms) lead to one, it is drawn as a
// surface beside the solid; under a difference or an intersection it is an
// error, since the result would have no meaning.
void SceneBuilder::lift_surfaces() {
  struct Item {
    uint32_t node;
    bool under_operator;
  };
  std::vector<Item> stack{{show_only_.value_or(0), false}};
  while (!stack.empty()) {
    const Item it = stack.back();
    stack.pop_back();
    BuildNode& node = build_nodes_[it.node];
    if (!node.geometric) continue;
    if (node.kind == CsgKind::kPrimitive) {
      const Primitive& prim = out_.tree.primitives[node.primitive];
      if (prim.type != PrimitiveType::kMesh) continue;
      const size_t open = out_.tree.meshes[prim.mesh].boundary_edges();
      const bool asked = surface_meshes_.count(prim.mesh) > 0;
      if (open == 0 && !asked) continue;
      const PrimitiveInfo& info = out_.primitive_info[node.primitive];
      if (it.under_operator && asked)
        throw Error(info.loc, fmt::format("{}(): a surface has no inside for difference() or intersection()",
                                          info.type));
      if (it.under_operator)
        throw Error(info.loc, fmt::format("{}(): the mesh is open ({} boundary edges), so it has no inside "
                                          "for difference() or intersection(); close it, or use it "
                                          "outside them as a surface",
                                          info.type, open));
      out_.tree.surfaces.push_back(node.primitive);
      out_.tree.primitives[node.primitive].surface = true;
      node.geometric = false;
      continue;
    }
    const bool op = node.kind == CsgKind::kIntersection || node.kind == CsgKind::kDifference;
    for (uint32_t c : node.children) stack.push_back({c, it.under_operator || op});
  }
  std::sort(out_.tree.surfaces.begin(), out_.tree.surfaces.end());
  out_.tree.surface_box = Box{};
  for (uint32_t id : out_.tree.surfaces) out_.tree.surface_box.extend(out_.tree.primitives[id].world_box);
  const Vec3 extent = out_.tree.surface_box.size();
  const int thinnest = extent.x <= extent.y && extent.x <= extent.z ? 0 : (extent.y <= extent.z ? 1 : 2);
  const bool flat =
      !out_.tree.surfaces.empty() && extent[thinnest] < 1e-3 * std::max({extent.x, extent.y, extent.z});
  out_.tree.surface_flat_axis = flat ? thinnest : -1;
}

void SceneBuilder::simplify_and_flatten() {
  lift_surfaces();
  const auto surface_start = std::chrono::steady_clock::now();
  if (options_.union_bvh) build_surface_bvh(out_.tree);
  out_.stats.bvh_build_ms +=
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - surface_start).count();
  for (const Mesh& m : out_.tree.meshes) out_.stats.bvh_build_ms += m.build_ms();
  constexpr int64_t kIgnored = -1, kEmptyGeometry = -2;
  const size_t count = build_nodes_.size();
  std::vector<int64_t> repr(count, kIgnored);  // what each node became
  std::vector<Box> box(count);
  // Children always have larger indices than their parent.
  for (size_t i = count; i-- > 0;) {
    BuildNode& node = build_nodes_[i];
    if (!node.geometric) continue;
    if (node.kind == CsgKind::kEmpty) {
      repr[i] = kEmptyGeometry;
      continue;
    }
    if (node.kind == CsgKind::kPrimitive) {
      repr[i] = static_cast<int64_t>(i);
      box[i] = out_.tree.primitives[node.primitive].world_box;
      continue;
    }
    std::vector<uint32_t> kids;
    bool empty = false;
    bool first = true;
    for (uint32_t c : node.children) {
      const int64_t r = repr[c];
      if (r == kIgnored) continue;
      const bool is_first = first;
      first = false;
      if (r == kEmptyGeometry) {
        if (node.kind == CsgKind::kIntersection || (node.kind == CsgKind::kDifference && is_first))
          empty = true;
        continue;
      }
      const auto ri = static_cast<uint32_t>(r);
      const bool splice = build_nodes_[ri].kind == node.kind &&
                          (node.kind == CsgKind::kUnion || node.kind == CsgKind::kIntersection);
      if (splice)
        kids.insert(kids.end(), build_nodes_[ri].children.begin(), build_nodes_[ri].children.end());
      else
        kids.push_back(ri);
    }
    if (first || empty || kids.empty()) {  // first: no geometric operand at all
      repr[i] = kEmptyGeometry;
      continue;
    }
    Box b = box[kids[0]];
    for (size_t k = 1; k < kids.size(); ++k) {
      if (node.kind == CsgKind::kUnion)
        b = merge(b, box[kids[k]]);
      else if (node.kind == CsgKind::kIntersection)
        b = intersect(b, box[kids[k]]);
    }
    if (b.empty()) {
      repr[i] = kEmptyGeometry;
      continue;
    }
    if (kids.size() == 1) {
      repr[i] = kids[0];
      continue;
    }
    node.children = std::move(kids);
    repr[i] = static_cast<int64_t>(i);
    box[i] = b;
  }

  int64_t root = repr[0];
  if (show_only_) root = repr[*show_only_];
  CsgTree& tree = out_.tree;
  tree.nodes.clear();
  Bounds& bounds = out_.bounds;
  // The bounds take in the surfaces too: a scene of polygons is framed by them.
  Box surface_box;
  for (uint32_t id : tree.surfaces) surface_box.extend(tree.primitives[id].world_box);
  auto set_bounds = [&](const Box& b) {
    bounds.empty = b.empty();
    bounds.bounded = b.bounded();
    bounds.lo = b.lo;
    bounds.hi = b.hi;
  };
  if (root < 0) {
    bounds = Bounds{};
    if (!surface_box.empty()) set_bounds(surface_box);
    return;
  }
  // Pre-order emission with an explicit stack; `end` is patched on the way out.
  struct Item {
    uint32_t build;
    bool exit;
    uint32_t emitted;
    uint32_t depth;
  };
  std::vector<Item> stack{{static_cast<uint32_t>(root), false, 0, 1}};
  uint32_t max_depth = 0;
  while (!stack.empty()) {
    Item it = stack.back();
    stack.pop_back();
    if (it.exit) {
      tree.nodes[it.emitted].end = static_cast<uint32_t>(tree.nodes.size());
      continue;
    }
    max_depth = std::max(max_depth, it.depth);
    const BuildNode& node = build_nodes_[it.build];
    const auto index = static_cast<uint32_t>(tree.nodes.size());
    tree.nodes.push_back(CsgNode{node.kind, 0, node.primitive, CsgNode::kNoBvh, box[it.build]});
    stack.push_back({it.build, true, index, it.depth});
    if (node.kind == CsgKind::kPrimitive) continue;
    for (auto c = node.children.rbegin(); c != node.children.rend(); ++c)
      stack.push_back({*c, false, 0, it.depth + 1});
  }
  tree.depth = max_depth;
  out_.stats.csg_nodes = static_cast<int>(tree.nodes.size());
  out_.stats.csg_depth = static_cast<int>(max_depth);
  set_bounds(merge(tree.nodes[0].box, surface_box));
}

}  // namespace scene_building

std::shared_ptr<Scene::Impl> build_scene(std::string_view text, const std::string& file_name,
                                         const BuildOptions& options) {
  return build_scene(scad::parse(text, file_name), options);
}

namespace {

using scene_building::SceneBuilder;

// The scene of `ast`, all but its unions' hierarchies (the builder's working
// memory is gone on return).
std::shared_ptr<Scene::Impl> build_without_bvhs(const scad::Ast& ast, const BuildOptions& options) {
  auto impl = std::make_shared<Scene::Impl>();
  SceneBuilder(ast, options, *impl).build();
  // Depth of the scene-language tree, without recursion.
  int depth = 0;
  std::vector<std::pair<int, int>> stack;
  for (int r : ast.roots) stack.push_back({r, 1});
  while (!stack.empty()) {
    auto [n, d] = stack.back();
    stack.pop_back();
    depth = std::max(depth, d);
    for (int c : ast.nodes[static_cast<size_t>(n)].children) stack.push_back({c, d + 1});
  }
  impl->stats.depth = depth;
  return impl;
}

void build_bvhs(Scene::Impl& impl, const BuildOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (options.union_bvh && !impl.tree.nodes.empty()) build_union_bvhs(impl.tree);
  impl.stats.bvh_build_ms +=
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

std::shared_ptr<Scene::Impl> build_scene(const scad::Ast& ast, const BuildOptions& options) {
  auto impl = build_without_bvhs(ast, options);
  build_bvhs(*impl, options);
  return impl;
}

std::shared_ptr<Scene::Impl> build_scene(scad::Ast&& ast, const BuildOptions& options) {
  auto impl = build_without_bvhs(ast, options);
  // The tree is freed before the hierarchies are built, which then reuse
  // its memory: fewer fresh pages touched (each costs a page fault).
  ast = scad::Ast{};
  build_bvhs(*impl, options);
  return impl;
}

}  // namespace raycast
