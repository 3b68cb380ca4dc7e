// resize(newsize, auto): a scale from the child's real bounds.
#include "scene/scene_builder.hpp"

namespace raycast::scene_building {

void SceneBuilder::resize(const Pending& p, const scad::Node& n, State state) {
  const Args args(n, {"newsize", "auto", "convexity"});
  args.number("convexity", 1);
  Vec3 newsize{0, 0, 0};
  if (const Value* v = args.get("newsize")) {
    if (v->kind == Value::Kind::Number)
      newsize = {v->number, v->number, v->number};
    else
      newsize = Args::vec3_of(args, *v, "newsize", true, 0);
    for (int i = 0; i < 3; ++i)
      if (!(newsize[i] >= 0) || !std::isfinite(newsize[i])) {
        // OpenSCAD scales by it anyway, and CGAL makes nothing of the result.
        warn(v->loc, "resize(): a 'newsize' that is negative or not finite (it must be a finite size >= 0; "
                     "0 keeps that axis): its children are skipped, as OpenSCAD draws nothing of them");
        add_build_node(p, BuildNode{CsgKind::kEmpty, true, 0, {}});
        return;
      }
  }
  bool autosize[3] = {false, false, false};
  if (const Value* v = args.get("auto")) {
    if (v->kind == Value::Kind::Bool || v->kind == Value::Kind::Number) {
      autosize[0] = autosize[1] = autosize[2] = args.boolean("auto", false);
    } else if (v->kind == Value::Kind::Vector && (v->items.size() == 2 || v->items.size() == 3)) {
      for (size_t i = 0; i < v->items.size(); ++i) {
        const Value& item = v->items[i];
        if (item.kind == Value::Kind::Bool)
          autosize[i] = item.boolean;
        else if (item.kind == Value::Kind::Number)
          autosize[i] = item.number != 0;
        else
          args.fail(*v, "auto", "true, false or a vector of them");
      }
    } else {
      args.fail(*v, "auto", "true, false or a vector of them");
    }
  }
  if (newsize.x > 0 || newsize.y > 0 || newsize.z > 0) {
    const Box b = child_bounds(p.ast_node);
    if (!b.empty()) {
      if (!b.bounded()) throw Error(n.loc, "resize(): the child is unbounded (a half-space)");
      // OpenSCAD's rule: each given size sets its axis's scale; an axis
      // of size 0 keeps scale 1, or with auto takes the scale of the
      // largest size given.
      const Vec3 size = b.hi - b.lo;
      Vec3 scale{1, 1, 1};
      int largest = 0;
      for (int i = 0; i < 3; ++i) {
        if (newsize[i] > newsize[largest]) largest = i;
        if (newsize[i] > 0) {
          if (!(size[i] > 0))
            throw Error(n.loc, fmt::format("resize(): the child has no extent along {}, so it cannot be "
                                           "made {:g} long",
                                           "xyz"[i], newsize[i]));
          scale[i] = newsize[i] / size[i];
        }
      }
      for (int i = 0; i < 3; ++i)
        if (autosize[i] && newsize[i] == 0) scale[i] = scale[largest];
      const Mat4 product = state.world_from_local * Mat4::scale(scale);
      if (!usable(product, n)) {
        add_build_node(p, BuildNode{CsgKind::kEmpty, true, 0, {}});
        return;
      }
      state.world_from_local = product;
    }
  }
  const uint32_t self = add_build_node(p, BuildNode{CsgKind::kUnion, true, 0, {}});
  push_children(n.children, self, state);
}

Box SceneBuilder::child_bounds(int ast_node) const {
  scad::Ast sub;
  sub.file = ast_.file;
  std::vector<std::pair<int, int>> stack;  // (old node, new parent)
  const scad::Node& root = ast_.nodes[static_cast<size_t>(ast_node)];
  for (size_t i = root.children.size(); i-- > 0;) stack.push_back({root.children[i], -1});
  while (!stack.empty()) {
    const auto [old_index, parent] = stack.back();
    stack.pop_back();
    const int index = static_cast<int>(sub.nodes.size());
    scad::Node copy = ast_.nodes[static_cast<size_t>(old_index)];
    copy.parent = parent;
    const std::vector<int> children = std::move(copy.children);
    copy.children.clear();
    sub.nodes.push_back(std::move(copy));
    if (parent < 0)
      sub.roots.push_back(index);
    else
      sub.nodes[static_cast<size_t>(parent)].children.push_back(index);
    for (size_t i = children.size(); i-- > 0;) stack.push_back({children[i], index});
  }
  Scene::Impl part;
  SceneBuilder builder(sub, options_, part);
  builder.set_nested();
  builder.build();
  if (part.bounds.empty) return Box{};
  const Box loose{part.bounds.lo, part.bounds.hi};
  if (!part.bounds.bounded) return loose;
  return tight_bounds(part.tree, loose);
}

}  // namespace raycast::scene_building
