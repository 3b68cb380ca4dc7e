// The scene builder's node visit: the walk over the scene-language tree with
// explicit stacks, transforms folded into the state, primitives emitted with
// their paths (scene/scene_builder.hpp).
#include "scene/scene_builder.hpp"

namespace raycast::scene_building {

void SceneBuilder::build() {
  // Primitives come from leaves, and from extrusions (a revolution's
  // wedge adds two half-spaces) and nodes OpenSCAD meshes: reserved so
  // that none is copied as they are added, and no more (half the nodes of
  // an NFF scene are the spheres' translations).
  size_t makers = 0;
  for (const scad::Node& n : ast_.nodes) {
    if (n.children.empty())
      ++makers;
    else if (is_extrusion(n.name) || is_meshed_by_openscad(n.name))
      makers += 2;
  }
  out_.tree.primitives.reserve(makers);
  out_.primitive_info.reserve(makers);
  out_.materials.push_back(Material{});
  out_.textures.push_back(Texture{});
  build_nodes_.push_back({});  // the root: an implicit union of the top-level statements
  // Regions: the top-level objects, looking through one enclosing group.
  const std::vector<int>& roots = ast_.roots;
  int geometric_roots = 0, last_geometric = -1;
  for (int r : roots)
    if (!is_setting(ast_.nodes[static_cast<size_t>(r)].name)) {
      ++geometric_roots;
      last_geometric = r;
    }
  if (geometric_roots == 1 && is_group(ast_.nodes[static_cast<size_t>(last_geometric)]))
    region_level_parent_ = last_geometric;
  push_children(roots, 0, State{Mat4::identity(), 0, -1, false, Extrusion{}});
  while (!pending_.empty()) {
    Pending p = pending_.back();
    pending_.pop_back();
    visit(p);
  }
  simplify_and_flatten();
  warn_if_empty();
}

uint32_t SceneBuilder::add_build_node(const Pending& p, BuildNode node) {
  const auto index = static_cast<uint32_t>(build_nodes_.size());
  build_nodes_.push_back(std::move(node));
  build_nodes_[p.parent].children[p.child_slot] = index;
  return index;
}

void SceneBuilder::push_children(const std::vector<int>& children, uint32_t self, const State& state) {
  build_nodes_[self].children.assign(children.size(), 0);
  const auto shared = std::make_shared<const State>(state);
  for (size_t i = children.size(); i-- > 0;) pending_.push_back({children[i], self, shared, i});
}

Mat4 SceneBuilder::checked(const Mat4& m, const scad::Node& n) const {
  if (!m.is_finite()) throw Error(n.loc, fmt::format("{}(): the transform is not finite", n.name));
  if (!m.inverse())
    throw Error(n.loc, fmt::format("{}(): the transform is singular (it flattens space)", n.name));
  return m;
}

void SceneBuilder::warn_if_empty() {
  if (nested_ || !out_.tree.surfaces.empty()) return;
  // Where to say it: the first geometric statement, or the first cut.
  const scad::Node* first = nullptr;
  for (int r : ast_.roots)
    if (!first && !is_setting(ast_.nodes[static_cast<size_t>(r)].name)) first = &ast_.nodes[static_cast<size_t>(r)];
  if (!first) return;  // nothing was asked for
  const CsgTree& tree = out_.tree;
  if (tree.nodes.empty()) {
    warn(first->loc, "the model is empty (nothing in it has a volume): it weighs 0, and OpenSCAD exports "
                     "nothing of it");
    return;
  }
  // Only a cut can empty what has primitives; rays find whether it did.
  const auto cut = std::find_if(tree.nodes.begin(), tree.nodes.end(), [](const CsgNode& c) {
    return c.kind == CsgKind::kIntersection || c.kind == CsgKind::kDifference;
  });
  if (cut == tree.nodes.end() || !tree.nodes[0].box.bounded() || !out_.bounds.bounded) return;
  if (has_solid(tree, tree.nodes[0].box)) return;
  for (const scad::Node& n : ast_.nodes)
    if (n.name == "intersection" || n.name == "difference") {
      first = &n;
      break;
    }
  warn(first->loc, fmt::format("the model is empty (its {}() leaves nothing, as an intersection of disjoint "
                               "parts does): it weighs 0, and OpenSCAD exports nothing of it",
                               first->name));
}

bool SceneBuilder::usable(const Mat4& m, const scad::Node& n) const {
  // OpenSCAD 2021.01 removes an object whose matrix holds inf or nan
  // ("Transformation matrix contains Not-a-Number and/or Infinity -
  // removing object", GeometryEvaluator.cc), and CGAL makes nothing of a
  // flattened one.
  if (!m.is_finite()) {
    warn(n.loc, fmt::format("{}(): the transform is not finite (inf or nan): its children are skipped, as "
                            "OpenSCAD skips them",
                            n.name));
    return false;
  }
  if (!m.inverse()) {
    warn(n.loc, fmt::format("{}(): the transform flattens space (a scale of 0): its children are skipped, "
                            "as OpenSCAD draws nothing of them",
                            n.name));
    return false;
  }
  return true;
}

void SceneBuilder::warn(const FileLoc& loc, const std::string& message) const {
  if (options_.strict) throw Error(loc, message + " (an error under --strict)");
  out_.warnings.emplace_back(Error(loc, message).what());
}

uint32_t SceneBuilder::add_node_at(uint32_t parent, size_t slot, BuildNode node) {
  const auto index = static_cast<uint32_t>(build_nodes_.size());
  build_nodes_.push_back(std::move(node));
  build_nodes_[parent].children[slot] = index;
  return index;
}

void SceneBuilder::visit(const Pending& p) {
  const scad::Node& n = ast_.nodes[static_cast<size_t>(p.ast_node)];
  ++out_.stats.nodes[n.name];
  State state = *p.state;
  const bool setting = is_setting(n.name);
  // A background object ('%') is no region: it is not part of the solid.
  const bool background = p.state->background || n.modifiers.find('%') != std::string::npos;
  if (p.state->region < 0 && !setting && !is_disabled(n) && !background &&
      (region_level_parent_ < 0 || n.parent == region_level_parent_)) {
    state.region = static_cast<int>(out_.regions.size());
    // A named material names its region ("steel"); otherwise node@line.
    const scad::Argument* named = n.name == "material" ? n.find_arg("name") : nullptr;
    out_.regions.push_back(named && named->value.kind == Value::Kind::String && !named->value.string.empty()
                               ? named->value.string
                               : fmt::format("{}@{}", n.name, n.loc.line));
  }
  if (is_disabled(n)) {
    add_build_node(p, BuildNode{CsgKind::kEmpty, false, 0, {}});
    return;
  }
  if (n.modifiers.find('!') != std::string::npos && !show_only_ && !setting)
    show_only_ = static_cast<uint32_t>(build_nodes_.size());

  const std::string_view name = n.name;
  if (n.modifiers.find('%') != std::string::npos && !state.background) {
    // OpenSCAD's background modifier: drawn as a grey ghost, weighed by
    // nothing (Scene's mass and queries leave it out).
    state.background = true;
    Material ghost;
    ghost.name = "background (%)";
    ghost.color = {0.75, 0.75, 0.75, 0.3};
    ghost.transmit = 0.6;
    state.material = add_material(std::move(ghost), Texture{});
  }
  const bool in_2d = state.ext.kind != Extrusion::Kind::kNone;
  // Operators and wrappers: a node with children, combined by its operator.
  CsgKind op = CsgKind::kUnion;
  bool wrapper = true;
  if (name == "group" || name == "union" || name == "render") {
    Args args(n, {"convexity"});
    args.number("convexity", 1);  // accepted (OpenSCAD's preview hint), but must be a number
  } else if (name == "difference") {
    Args args(n, {});
    op = CsgKind::kDifference;
  } else if (name == "intersection") {
    Args args(n, {});
    op = CsgKind::kIntersection;
  } else if (is_transform(name)) {
    const Mat4 m = transform_of(n);
    if (in_2d) {
      // A 2-D object takes a transform's x/y part, as in OpenSCAD.
      const Affine2 f = Affine2::from(m);
      if (!(std::fabs(f.det()) > 1e-300) || !std::isfinite(f.det()) || !std::isfinite(f.tx) ||
          !std::isfinite(f.ty)) {
        warn(n.loc, fmt::format("{}(): the transform flattens the 2-D object (its x/y part is singular or "
                                "not finite): its children are skipped, as OpenSCAD skips them",
                                name));
        add_build_node(p, BuildNode{CsgKind::kEmpty, true, 0, {}});
        return;
      }
      state.ext.frame = state.ext.frame * f;
    } else {
      const Mat4 product = state.world_from_local * m;
      if (!usable(m, n) || !usable(product, n)) {
        add_build_node(p, BuildNode{CsgKind::kEmpty, true, 0, {}});
        return;
      }
      state.world_from_local = product;
    }
  } else if (name == "color") {
    Args args(n, {"c", "alpha"});
    Material m = out_.materials[state.material];
    const Texture tex = out_.textures[state.material];
    m.color = color_argument(args, "c", m.color);
    if (args.has("alpha")) {
      m.color.a = args.number("alpha", 1);
      if (!(m.color.a >= 0 && m.color.a <= 1)) {
        const double a = std::isnan(m.color.a) ? 1.0 : std::clamp(m.color.a, 0.0, 1.0);
        warn(args.get("alpha")->loc, fmt::format("color(): 'alpha' {:g} is outside [0, 1]: taken as {:g}", m.color.a, a));
        m.color.a = a;
      }
    }
    if (!state.background) state.material = add_material(std::move(m), tex);
  } else if (name == "material") {
    const Args args(
        n, {"name", "color", "ambient", "diffuse", "specular", "shininess", "reflect", "transmit", "ior",
            "density", "pattern", "pattern_color", "pattern_scale", "line_width", "image"});
    Material m = material(args, out_.materials[state.material]);
    Texture t = texture(args, out_.textures[state.material]);
    if (!state.background) state.material = add_material(std::move(m), t);
  } else {
    wrapper = false;
  }
  if (wrapper) {
    const uint32_t self = add_build_node(p, BuildNode{op, true, 0, {}});
    push_children(n.children, self, state);
    return;
  }
  if (name == "camera" || name == "light" || name == "background") {
    if (!n.children.empty()) throw Error(n.loc, fmt::format("{}() takes no children", name));
    scene_setting(n, state);
    add_build_node(p, BuildNode{CsgKind::kEmpty, false, 0, {}});
    return;
  }
  if (is_extrusion(name)) {
    extrusion(p, n, state);
    return;
  }
  if (in_2d) {
    const scad::Node& ext = ast_.nodes[static_cast<size_t>(state.ext.node)];
    if (is_3d(name)) {  // ignored, as OpenSCAD ignores it (extrusion() warned of it)
      add_build_node(p, BuildNode{CsgKind::kEmpty, true, 0, {}});
      return;
    }
    if (!is_exact_2d_leaf(name))  // extrusion() meshes subtrees with others through openscad
      throw Error(n.loc, fmt::format("{}() under {}(): an extrusion takes 2-D objects (circle, square, "
                                     "polygon, text, ...) and 2-D operations",
                                     name, ext.name));
    if (!n.children.empty()) throw Error(n.loc, fmt::format("{}() takes no children", name));
    emit_primitive(p, n, state, leaf_2d(n, state.ext), name);
    return;
  }
  if (is_2d(name)) {
    // OpenSCAD: "Ignoring 2D child object for 3D operation".
    warn(n.loc, fmt::format("{}() is a 2-D object in a 3-D scene: ignored, as OpenSCAD ignores it (extrude "
                            "it with linear_extrude() or rotate_extrude())",
                            name));
    add_build_node(p, BuildNode{CsgKind::kEmpty, true, 0, {}});
    return;
  }
  if (name == "resize") {
    resize(p, n, state);
    return;
  }
  if (is_meshed_by_openscad(name)) {
    if ((name == "hull" || name == "minkowski") &&
        std::none_of(n.children.begin(), n.children.end(),
                     [&](int c) { return !is_disabled(ast_.nodes[static_cast<size_t>(c)]); })) {
      warn(n.loc, fmt::format("{}() of nothing is empty: it weighs 0, as OpenSCAD makes nothing of it", name));
      add_build_node(p, BuildNode{CsgKind::kEmpty, true, 0, {}});
      return;
    }
    ++out_.stats.openscad_meshes;
    emit_primitive(p, n, state, openscad_mesh(p.ast_node), name);
    return;
  }
  if (is_field_node(name)) {  // builder_fields.cpp
    emit_primitive(p, n, state, field_primitive(p.ast_node), name);
    return;
  }
  if (!is_primitive_name(name)) throw Error(n.loc, fmt::format("unknown node '{}'", name));
  if (!n.children.empty()) throw Error(n.loc, fmt::format("{}() is a primitive and takes no children", name));
  emit_primitive(p, n, state, primitive(n), name);
}

void SceneBuilder::emit_primitive(const Pending& p, const scad::Node& n, const State& state,
                                  std::optional<Primitive> prim, std::string_view type) {
  if (!prim) {
    add_build_node(p, BuildNode{CsgKind::kEmpty, true, 0, {}});
    return;
  }
  const auto index = static_cast<uint32_t>(out_.tree.primitives.size());
  prim->material = state.material;
  prim->xf.world_from_local = state.world_from_local * local_offset_;
  const std::optional<Mat4> inverse = prim->xf.world_from_local.inverse();
  if (!inverse || !prim->xf.world_from_local.is_finite()) {
    warn(n.loc, fmt::format("{}(): its transform is singular or not finite: skipped, as OpenSCAD draws "
                            "nothing of it",
                            n.name));
    add_build_node(p, BuildNode{CsgKind::kEmpty, true, 0, {}});
    return;
  }
  prim->xf.local_from_world = *inverse;
  prim->world_frame = true;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j)
      prim->world_frame &= prim->xf.world_from_local.m[i][j] == (i == j ? 1.0 : 0.0);
  prim->nudge = prim->xf.local_from_world.direction(kWorldNudge);
  prim->world_box = primitive_world_bounds(*prim);
  // Beyond ±1e100 squares overflow (a sphere of radius 1e200 has r² = inf):
  // refuse instead of answering wrong.
  if (prim->world_box.bounded() &&
      std::max({std::fabs(prim->world_box.lo.x), std::fabs(prim->world_box.lo.y),
                std::fabs(prim->world_box.lo.z), std::fabs(prim->world_box.hi.x),
                std::fabs(prim->world_box.hi.y), std::fabs(prim->world_box.hi.z)}) > 1e100)
    throw Error(n.loc,
                fmt::format("{}(): the primitive reaches beyond 1e100, too large to compute with", n.name));
  out_.tree.primitives.push_back(*prim);
  ++out_.stats.primitives[std::string(type)];
  PrimitiveInfo info{
      std::string(type),         node_path(p.ast_node), n.loc, static_cast<int>(state.material),
      std::max(state.region, 0), last_facets_};
  info.background = state.background;
  out_.primitive_info.push_back(std::move(info));
  add_build_node(p, BuildNode{CsgKind::kPrimitive, true, index, {}});
}

Mat4 SceneBuilder::transform_of(const scad::Node& n) const {
  const std::string_view name = n.name;
  if (name == "multmatrix") return multmatrix(Args(n, {"m"}));
  if (name == "translate") {
    Args args(n, {"v"});
    return Mat4::translate(args.vec3("v").value_or(Vec3{}));
  }
  if (name == "rotate") return rotation(Args(n, {"a", "v"}));
  if (name == "scale") return scaling(Args(n, {"v"}));
  Args args(n, {"v"});  // mirror
  const Vec3 v = args.vec3("v").value_or(Vec3{1, 0, 0});
  if (!(dot(v, v) > 0)) throw Error(n.loc, "mirror(): the normal vector must not be zero");
  return Mat4::mirror(v);
}

std::string SceneBuilder::node_path(int ast_node) const {
  constexpr int kShown = 8;
  int chain[kShown + 1] = {};
  int depth = 0;
  for (int i = ast_node; i >= 0 && depth <= kShown; i = ast_.nodes[static_cast<size_t>(i)].parent)
    chain[depth++] = i;
  std::string path = depth > kShown ? "…" : "";
  for (int k = std::min(depth, kShown); k-- > 0;) {
    const int i = chain[k];
    if (!path.empty()) path += '/';
    path += ast_.nodes[static_cast<size_t>(i)].name;
    char digits[16];
    const auto end = std::to_chars(digits, digits + sizeof digits, position_[static_cast<size_t>(i)]).ptr;
    path += '[';
    path.append(digits, end);
    path += ']';
  }
  return path;
}

Mat4 SceneBuilder::multmatrix(const Args& args) const {
  const Value* v = args.get("m");
  if (!v) return Mat4::identity();
  const char* expected = "a 4x4 (or 3x4) matrix of numbers";
  if (v->kind != Value::Kind::Vector || (v->items.size() != 3 && v->items.size() != 4))
    args.fail(*v, "m", expected);
  double rows[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  for (size_t i = 0; i < v->items.size(); ++i) {
    const Value& row = v->items[i];
    if (row.kind != Value::Kind::Vector || row.items.size() != 4) args.fail(*v, "m", expected);
    for (size_t j = 0; j < 4; ++j) {
      if (row.items[j].kind != Value::Kind::Number) args.fail(*v, "m", expected);
      rows[i][j] = row.items[j].number;
    }
  }
  if (rows[3][0] != 0 || rows[3][1] != 0 || rows[3][2] != 0 || rows[3][3] != 1)
    throw Error(
        v->loc,
        "multmatrix(): the bottom row must be [0, 0, 0, 1] (projective transforms are not supported)");
  Mat4 m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) m.m[static_cast<size_t>(i)][static_cast<size_t>(j)] = rows[i][j];
  return m;
}

Mat4 SceneBuilder::rotation(const Args& args) {
  const Value* a = args.get("a");
  if (!a) return Mat4::identity();
  if (a->kind == Value::Kind::Vector) {
    if (args.has("v")) throw Error(args.get("v")->loc, "rotate(): 'v' is only used with a single angle");
    return Mat4::rotate_xyz(Args::vec3_of(args, *a, "a", true, 0));
  }
  if (a->kind != Value::Kind::Number) args.fail(*a, "a", "a number or a vector of angles");
  const Vec3 axis = args.vec3("v", false).value_or(Vec3{0, 0, 1});
  if (!(dot(axis, axis) > 0)) throw Error(args.get("v")->loc, "rotate(): the axis 'v' must not be zero");
  return Mat4::rotate(a->number, axis);
}

Mat4 SceneBuilder::scaling(const Args& args) {
  const Value* v = args.get("v");
  if (!v) return Mat4::identity();
  if (v->kind == Value::Kind::Number) return Mat4::scale({v->number, v->number, v->number});
  return Mat4::scale(Args::vec3_of(args, *v, "v", true, 1));
}

}  // namespace raycast::scene_building
