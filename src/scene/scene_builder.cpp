// Scene language → Scene::Impl: binds each node's arguments, folds transforms
// into the primitives, simplifies the CSG tree and flattens it. Every step is
// a loop over explicit stacks, so a tree 100,000 levels deep is fine.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <numbers>
#include <optional>
#include <set>
#include <span>
#include <stdexcept>
#include <string_view>
#include <unordered_map>

#include "csg/tight_bounds.hpp"
#include "geometry/openscad_facets.hpp"
#include "geometry/polygon.hpp"
#include "geometry/revolve.hpp"
#include "io/mesh_io.hpp"
#include "io/scad_parser.hpp"
#include "io/scad_writer.hpp"
#include "scene/extrusion.hpp"
#include "scene/scene_impl.hpp"

namespace raycast {

namespace {

using scad::Value;

std::string describe(const Value& v) {
  switch (v.kind) {
    case Value::Kind::Undef:
      return "undef";
    case Value::Kind::Bool:
      return "a boolean";
    case Value::Kind::Number:
      return "a number";
    case Value::Kind::String:
      return "a string";
    case Value::Kind::Vector:
      return v.items.empty() ? std::string("an empty vector") : fmt::format("a vector of {}", v.items.size());
    case Value::Kind::Range:
      return "a range";
  }
  return "a value";
}

// A node's arguments bound to its parameter names: positional arguments in
// the order of `params`, named ones by name. Special variables ($fn, ...)
// are accepted on every node.
class Args {
 public:
  Args(const scad::Node& node, std::initializer_list<std::string_view> params) : node_(node) {
    if (params.size() > kMaxParams) throw std::logic_error("Args: more parameters than kMaxParams");
    size_t next = 0;
    const std::span<const std::string_view> names(params.begin(), params.size());
    for (const scad::Argument& arg : node.args) {
      std::string_view name = arg.name;
      if (name.empty()) {
        if (next >= names.size())
          throw Error(arg.loc, names.empty()
                                   ? fmt::format("{}() takes no positional arguments", node.name)
                                   : fmt::format("{}() takes at most {} positional argument{}", node.name,
                                                 names.size(), names.size() == 1 ? "" : "s"));
        name = names[next++];
      } else if (name[0] == '$') {
        if (arg.value.kind != Value::Kind::Number && arg.value.kind != Value::Kind::Undef)
          throw Error(arg.value.loc, fmt::format("{} must be a number, found {}", name, describe(arg.value)));
        if (arg.value.kind == Value::Kind::Number) facets_[std::string(name)] = arg.value.number;
        continue;
      } else if (std::find(names.begin(), names.end(), name) == names.end()) {
        std::string known;
        for (auto n : names) known += (known.empty() ? "" : ", ") + std::string(n);
        throw Error(arg.loc, fmt::format("unknown argument '{}' for {}() (it takes: {})", name, node.name,
                                         known.empty() ? "no arguments" : known));
      }
      for (const auto& [bound, v] : bound())
        if (bound == name) throw Error(arg.loc, fmt::format("argument '{}' given twice", name));
      bound_[bound_count_++] = {name, &arg.value};  // at most one per parameter: within kMaxParams
    }
  }

  const Value* get(std::string_view name) const {
    for (const auto& [bound, v] : bound())
      if (bound == name && v->kind != Value::Kind::Undef) return v;
    return nullptr;
  }
  bool has(std::string_view name) const { return get(name) != nullptr; }
  const std::map<std::string, double>& facets() const { return facets_; }

  [[noreturn]] void fail(const Value& v, std::string_view name, std::string_view expected) const {
    throw Error(v.loc,
                fmt::format("{}(): '{}' must be {}, found {}", node_.name, name, expected, describe(v)));
  }

  double number(std::string_view name, double fallback) const {
    const Value* v = get(name);
    if (!v) return fallback;
    if (v->kind != Value::Kind::Number) fail(*v, name, "a number");
    return v->number;
  }
  bool boolean(std::string_view name, bool fallback) const {
    const Value* v = get(name);
    if (!v) return fallback;
    if (v->kind == Value::Kind::Bool) return v->boolean;
    // OpenSCAD takes numbers as truth values too (center = 1).
    if (v->kind == Value::Kind::Number) return v->number != 0;
    fail(*v, name, "true or false");
  }
  std::string string(std::string_view name, std::string fallback) const {
    const Value* v = get(name);
    if (!v) return fallback;
    if (v->kind != Value::Kind::String) fail(*v, name, "a string");
    return v->string;
  }
  /// A vector of 2 or 3 numbers (z = `z_default` when only 2 are given).
  static Vec3 vec3_of(const Args& self, const Value& v, std::string_view name, bool allow2 = true,
                      double z_default = 0) {
    const char* expected = allow2 ? "a vector of 2 or 3 numbers" : "a vector of 3 numbers";
    if (v.kind != Value::Kind::Vector || v.items.size() < (allow2 ? 2u : 3u) || v.items.size() > 3)
      self.fail(v, name, expected);
    Vec3 out{0, 0, z_default};
    for (size_t i = 0; i < v.items.size(); ++i) {
      if (v.items[i].kind != Value::Kind::Number)
        throw Error(v.items[i].loc, fmt::format("{}(): '{}' must be {}, found {} at position {}",
                                                self.node().name, name, expected, describe(v.items[i]), i));
      out[static_cast<int>(i)] = v.items[i].number;
    }
    return out;
  }
  std::optional<Vec3> vec3(std::string_view name, bool allow2 = true, double z_default = 0) const {
    const Value* v = get(name);
    if (!v) return std::nullopt;
    return vec3_of(*this, *v, name, allow2, z_default);
  }
  const scad::Node& node() const { return node_; }

 private:
  // Bound in place, not in a vector: an Args is made for nearly every node
  // (its two allocations were 3.5 % of loading SPD balls-4's 14,763 nodes).
  static constexpr size_t kMaxParams = 16;  // material() has the most, 15
  std::span<const std::pair<std::string_view, const Value*>> bound() const {
    return {bound_.data(), bound_count_};
  }

  const scad::Node& node_;
  std::array<std::pair<std::string_view, const Value*>, kMaxParams> bound_{};
  size_t bound_count_ = 0;
  std::map<std::string, double> facets_;
};

// Intermediate tree, one node per scene-language node, before simplification.
struct BuildNode {
  CsgKind kind = CsgKind::kUnion;
  bool geometric = true;  // false: camera, light, disabled (*) or background (%) subtrees
  uint32_t primitive = 0;
  std::vector<uint32_t> children;
};

// Inside linear_extrude / rotate_extrude: the 2-D subtree's own transforms
// and what the extrusion does with its leaves (see extrusion.hpp).
struct Extrusion {
  enum class Kind : uint8_t { kNone, kLinear, kRotate };
  Kind kind = Kind::kNone;
  Affine2 frame;                    // the 2-D transforms met below the extrusion node
  double height = 0, z0 = 0;        // linear: z in [z0, z0 + height]
  double scale_x = 1, scale_y = 1;  // linear: the top outline's scale about the origin
  int slices = 1;                   // linear: OpenSCAD's levels when the scale differs in x and y
  bool partial = false;             // rotate: an exact sweep of less than 360 degrees (a wedge cuts it)
  int fragments = 0;                // rotate: faceted around the axis with this many sides (0: round)
  double angle = 360;               // rotate: the sweep, degrees
  int side = 1;                     // rotate: the side of the axis the shape lies on (+1: x >= 0)
  int node = -1;                    // the extrusion's AST node
};

struct State {
  Mat4 world_from_local;
  uint32_t material = 0;
  int region = -1;
  bool background = false;  // under '%': drawn, not part of the solid
  Extrusion ext;
};

class SceneBuilder {
 public:
  SceneBuilder(const scad::Ast& ast, const BuildOptions& options, Scene::Impl& out)
      : ast_(ast), options_(options), out_(out), position_(ast.nodes.size(), 0) {
    // Each node's position among its siblings, for paths: looking it up per
    // primitive would cost O(n) each under a union of n.
    for (size_t i = 0; i < ast.roots.size(); ++i)
      position_[static_cast<size_t>(ast.roots[i])] = static_cast<int>(i);
    for (const scad::Node& n : ast.nodes)
      for (size_t i = 0; i < n.children.size(); ++i)
        position_[static_cast<size_t>(n.children[i])] = static_cast<int>(i);
  }

  void build() {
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
  }

 private:
  // A node to visit: where its result goes, and the state it is visited
  // with, one copy shared by siblings (a union of thousands queues them
  // all at once); null where the node is not visited but only placed.
  struct Pending {
    int ast_node;
    uint32_t parent;  // BuildNode index
    std::shared_ptr<const State> state;
    size_t child_slot;  // position in parent's children
  };

  static bool is_primitive_name(std::string_view name) {
    static constexpr std::string_view kPrimitives[] = {"cube",      "sphere",  "cylinder",   "torus",
                                                       "halfspace", "quadric", "polyhedron", "import"};
    return std::find(std::begin(kPrimitives), std::end(kPrimitives), name) != std::end(kPrimitives);
  }

  // OpenSCAD nodes whose result cannot be exact: OpenSCAD meshes them
  // (mesh_with_openscad) and raycast casts that mesh.
  static bool is_meshed_by_openscad(std::string_view name) {
    static constexpr std::string_view kMeshed[] = {"hull", "minkowski", "surface", "roof"};
    return std::find(std::begin(kMeshed), std::end(kMeshed), name) != std::end(kMeshed);
  }
  static bool is_extrusion(std::string_view name) {
    return name == "linear_extrude" || name == "rotate_extrude";
  }
  // 2-D nodes; the exact ones (is_exact_2d) become extruded primitives.
  static bool is_2d(std::string_view name) {
    static constexpr std::string_view k2d[] = {"circle", "square", "polygon", "text", "offset", "projection"};
    return std::find(std::begin(k2d), std::end(k2d), name) != std::end(k2d);
  }
  static bool is_exact_2d_leaf(std::string_view name) {
    return name == "circle" || name == "square" || name == "polygon";
  }
  static bool is_transform(std::string_view name) {
    return name == "multmatrix" || name == "translate" || name == "rotate" || name == "scale" ||
           name == "mirror";
  }

  static bool is_group(const scad::Node& n) {
    const std::string_view name = n.name;
    return name == "group" || name == "union";
  }
  static bool is_setting(std::string_view name) {
    return name == "camera" || name == "light" || name == "background";
  }
  static bool is_disabled(const scad::Node& n) { return n.modifiers.find('*') != std::string::npos; }

  uint32_t add_build_node(const Pending& p, BuildNode node) {
    const auto index = static_cast<uint32_t>(build_nodes_.size());
    build_nodes_.push_back(std::move(node));
    build_nodes_[p.parent].children[p.child_slot] = index;
    return index;
  }

  // Queues the children of BuildNode `self`, first child on top of the
  // stack; each records its slot so the child order survives the stack.
  void push_children(const std::vector<int>& children, uint32_t self, const State& state) {
    build_nodes_[self].children.assign(children.size(), 0);
    const auto shared = std::make_shared<const State>(state);
    for (size_t i = children.size(); i-- > 0;) pending_.push_back({children[i], self, shared, i});
  }

  Mat4 checked(const Mat4& m, const scad::Node& n) const {
    if (!m.is_finite()) throw Error(n.loc, fmt::format("{}(): the transform is not finite", n.name));
    if (!m.inverse())
      throw Error(n.loc, fmt::format("{}(): the transform is singular (it flattens space)", n.name));
    return m;
  }

  uint32_t add_node_at(uint32_t parent, size_t slot, BuildNode node) {
    const auto index = static_cast<uint32_t>(build_nodes_.size());
    build_nodes_.push_back(std::move(node));
    build_nodes_[parent].children[slot] = index;
    return index;
  }

  void visit(const Pending& p) {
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
            !std::isfinite(f.ty))
          throw Error(n.loc, fmt::format("{}(): the transform flattens the 2-D object (its x/y part is "
                                         "singular or not finite)",
                                         name));
        state.ext.frame = state.ext.frame * f;
      } else {
        state.world_from_local = checked(state.world_from_local * m, n);
      }
    } else if (name == "color") {
      Args args(n, {"c", "alpha"});
      Material m = out_.materials[state.material];
      const Texture tex = out_.textures[state.material];
      m.color = color_argument(args, "c", m.color);
      if (args.has("alpha")) {
        m.color.a = args.number("alpha", 1);
        if (m.color.a < 0 || m.color.a > 1)
          throw Error(args.get("alpha")->loc, "color(): 'alpha' must be between 0 and 1");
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
      if (!is_exact_2d_leaf(name))  // extrusion() meshes subtrees with others through openscad
        throw Error(n.loc, fmt::format("{}() under {}(): an extrusion takes 2-D objects (circle, square, "
                                       "polygon, text, ...) and 2-D operations",
                                       name, ext.name));
      if (!n.children.empty()) throw Error(n.loc, fmt::format("{}() takes no children", name));
      emit_primitive(p, n, state, leaf_2d(n, state.ext), name);
      return;
    }
    if (is_2d(name))
      throw Error(n.loc, fmt::format("{}() is a 2-D object, and raycast casts rays at solids: extrude it "
                                     "with linear_extrude() or rotate_extrude()",
                                     name));
    if (name == "resize") {
      resize(p, n, state);
      return;
    }
    if (is_meshed_by_openscad(name)) {
      ++out_.stats.openscad_meshes;
      emit_primitive(p, n, state, openscad_mesh(p.ast_node), name);
      return;
    }
    if (!is_primitive_name(name)) throw Error(n.loc, fmt::format("unknown node '{}'", name));
    if (!n.children.empty())
      throw Error(n.loc, fmt::format("{}() is a primitive and takes no children", name));
    emit_primitive(p, n, state, primitive(n), name);
  }

  // Adds the primitive made for node `n` (with local_offset_ and
  // last_facets_ as its maker set them) at the build position `p`; nothing
  // is an empty node (a zero-size primitive, as in OpenSCAD).
  void emit_primitive(const Pending& p, const scad::Node& n, const State& state,
                      std::optional<Primitive> prim, std::string_view type) {
    if (!prim) {
      add_build_node(p, BuildNode{CsgKind::kEmpty, true, 0, {}});
      return;
    }
    const auto index = static_cast<uint32_t>(out_.tree.primitives.size());
    prim->material = state.material;
    prim->xf.world_from_local = state.world_from_local * local_offset_;
    const std::optional<Mat4> inverse = prim->xf.world_from_local.inverse();
    if (!inverse || !prim->xf.world_from_local.is_finite())
      throw Error(n.loc, fmt::format("{}(): the transform is singular (it flattens space)", n.name));
    prim->xf.local_from_world = *inverse;
    prim->world_frame = true;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j)
        prim->world_frame &= prim->xf.world_from_local.m[i][j] == (i == j ? 1.0 : 0.0);
    prim->nudge = prim->xf.local_from_world.direction(kWorldNudge);
    prim->world_box = prim->type == PrimitiveType::kSphere
                          ? sphere_box(*prim)
                          : transform_box(prim->xf.world_from_local, prim->local_box);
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

  Mat4 transform_of(const scad::Node& n) const {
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

  // ---- Facets: OpenSCAD's $fn/$fa/$fs (docs/facets.md) ----

  static double facet_value(const std::map<std::string, double>& f, const char* key, double fallback) {
    const auto it = f.find(key);
    return it == f.end() ? fallback : it->second;
  }
  // Whether a round object with these special variables is cast as
  // OpenSCAD's polygon (--facets).
  bool faceted(const std::map<std::string, double>& f) const {
    switch (options_.facets) {
      case Facets::kExact:
        return false;
      case Facets::kOpenscad:
        return true;
      case Facets::kAuto:
        break;
    }
    const double fn = facet_value(f, "$fn", 0);
    return fn >= 3 && fn <= kMaxAutoFacets;
  }
  // OpenSCAD's number of sides for radius r (its defaults: $fn 0, $fa 12, $fs 2).
  static int fragments(double r, const std::map<std::string, double>& f) {
    return openscad_fragments(r, facet_value(f, "$fn", 0), facet_value(f, "$fs", 2),
                              facet_value(f, "$fa", 12));
  }

  // ---- 2-D objects under linear_extrude / rotate_extrude (extrusion.hpp) ----

  using Loops = std::vector<std::vector<Vec2>>;

  // What an extrusion's subtree holds: whether every node has an exact
  // extrusion, and how far its leaves reach from the axis (rotate_extrude's
  // number of sides follows from it, as in OpenSCAD).
  struct Scan {
    std::string not_exact;  // the first node that has no exact extrusion ("" when all do)
    double max_x = 0, min_x = 0;
    Loops outlines;  // every leaf's, for linear_extrude's number of slices
    bool positive_leaves = false, negative_leaves = false;  // leaves wholly at x >= 0, at x <= 0
    bool crossing_leaves = false, cuts = false;  // leaves across x = 0; a difference or intersection
  };

  Scan scan_extrusion(const scad::Node& extrusion) const {
    Scan scan;
    bool any = false;
    struct Item {
      int node;
      Affine2 frame;
    };
    std::vector<Item> stack;
    for (int c : extrusion.children) stack.push_back({c, Affine2{}});
    while (!stack.empty()) {
      const Item it = stack.back();
      stack.pop_back();
      const scad::Node& n = ast_.nodes[static_cast<size_t>(it.node)];
      if (is_disabled(n)) continue;
      const std::string_view name = n.name;
      Affine2 frame = it.frame;
      if (name == "difference" || name == "intersection") scan.cuts = true;
      if (is_transform(name)) {
        frame = frame * Affine2::from(transform_of(n));
      } else if (name == "circle" || name == "square" || name == "polygon") {
        // Reach: the leaf's outline (a circle's polygon bounds it closely enough).
        double lo = kInf, hi = -kInf;
        for (auto& loop : leaf_outline(n, frame)) {
          for (const Vec2& q : loop) {
            scan.max_x = any ? std::max(scan.max_x, q.x) : q.x;
            scan.min_x = any ? std::min(scan.min_x, q.x) : q.x;
            lo = std::min(lo, q.x);
            hi = std::max(hi, q.x);
            any = true;
          }
          scan.outlines.push_back(std::move(loop));
        }
        if (lo >= 0 && hi > 0) scan.positive_leaves = true;
        if (hi <= 0 && lo < 0) scan.negative_leaves = true;
        if (lo < 0 && hi > 0) scan.crossing_leaves = true;
      } else if (name != "import" && (is_primitive_name(name) || is_extrusion(name))) {
        throw Error(n.loc, fmt::format("{}() under {}(): an extrusion takes 2-D objects (circle, square, "
                                       "polygon, text, ...) and 2-D operations",
                                       name, extrusion.name));
      } else if (!(is_group(n) || name == "render" || name == "difference" || name == "intersection" ||
                   name == "color" || name == "material")) {
        // OpenSCAD meshes it all; what is below (projection() takes 3-D
        // children) is its business.
        if (scan.not_exact.empty()) scan.not_exact = name;
        continue;
      }
      for (int c : n.children) stack.push_back({c, frame});
    }
    return scan;
  }

  void extrusion(const Pending& p, const scad::Node& n, State state) {
    if (state.ext.kind != Extrusion::Kind::kNone) {
      const scad::Node& outer = ast_.nodes[static_cast<size_t>(state.ext.node)];
      throw Error(n.loc, fmt::format("{}() under {}(): an extrusion takes 2-D objects", n.name, outer.name));
    }
    const bool linear = n.name == "linear_extrude";
    const Args args = linear ? Args(n, {"height", "center", "convexity", "twist", "slices", "scale",
                                        "segments", "file", "layer", "origin"})
                             : Args(n, {"angle", "convexity", "file", "layer", "origin"});
    args.number("convexity", 1);
    const Scan scan = scan_extrusion(n);
    // What cannot be exact, OpenSCAD meshes: a twist, a DXF file, text,
    // offset, 2-D hulls and the like.
    std::string why = scan.not_exact.empty() ? "" : scan.not_exact + "()";
    if (args.has("file")) why = "a 2-D file";
    if (linear && args.number("twist", 0) != 0) why = "twist";
    if (!why.empty()) {
      ++out_.stats.openscad_meshes;
      emit_primitive(p, n, state, openscad_mesh(p.ast_node), n.name);
      return;
    }
    Extrusion ext;
    ext.node = p.ast_node;
    if (linear) {
      ext.kind = Extrusion::Kind::kLinear;
      ext.height = args.number("height", 100);        // OpenSCAD's default
      if (!(ext.height > 0) || n.children.empty()) {  // OpenSCAD makes nothing of height <= 0
        add_build_node(p, BuildNode{CsgKind::kEmpty, true, 0, {}});
        return;
      }
      ext.z0 = args.boolean("center", false) ? -ext.height / 2 : 0;
      if (const Value* v = args.get("scale")) {
        if (v->kind == Value::Kind::Number) {
          ext.scale_x = ext.scale_y = v->number;
        } else {
          const Vec3 sc = Args::vec3_of(args, *v, "scale", true, 1);
          if (v->items.size() != 2) args.fail(*v, "scale", "a number or a vector of 2 numbers");
          ext.scale_x = sc.x;
          ext.scale_y = sc.y;
        }
        if (!(ext.scale_x >= 0 && ext.scale_y >= 0) || !std::isfinite(ext.scale_x) ||
            !std::isfinite(ext.scale_y))
          throw Error(v->loc, "linear_extrude(): 'scale' must not be negative");
      }
      // A scale that differs in x and y is not exact: OpenSCAD's slices.
      ext.slices = openscad_linear_extrude_slices(scan.outlines, ext.height, Vec2{ext.scale_x, ext.scale_y},
                                                  facet_value(args.facets(), "$fn", 0),
                                                  facet_value(args.facets(), "$fs", 2));
      if (args.has("slices") && ext.scale_x != ext.scale_y) {
        const double slices = args.number("slices", 1);
        if (!(slices >= 1 && slices <= 100000))
          throw Error(args.get("slices")->loc, "linear_extrude(): 'slices' must be from 1 to 100000");
        ext.slices = static_cast<int>(slices);
      }
    } else {
      ext.kind = Extrusion::Kind::kRotate;
      ext.angle = std::clamp(args.number("angle", 360), -360.0, 360.0);
      if (ext.angle == 0 || n.children.empty()) {
        add_build_node(p, BuildNode{CsgKind::kEmpty, true, 0, {}});
        return;
      }
      // OpenSCAD asks the 2-D result to lie on one side of the axis; its
      // leaves may cross it (a circle cut by a square). That side is the
      // one of the leaves that lie wholly on one side; each leaf is clipped
      // to it, which commutes with the 2-D booleans.
      if ((scan.positive_leaves && scan.negative_leaves) || (scan.crossing_leaves && !scan.cuts))
        throw Error(n.loc, fmt::format("rotate_extrude(): the 2-D shape lies on both sides of the rotation "
                                       "axis (x from {:g} to {:g}); all of it must lie on one side",
                                       scan.min_x, scan.max_x));
      ext.side = !scan.positive_leaves && scan.negative_leaves ? -1 : 1;
      if (faceted(args.facets()))
        ext.fragments = openscad_rotate_extrude_fragments(
            std::max(std::fabs(scan.min_x), std::fabs(scan.max_x)), ext.angle,
            facet_value(args.facets(), "$fn", 0), facet_value(args.facets(), "$fs", 2),
            facet_value(args.facets(), "$fa", 12));
      ext.partial = ext.fragments == 0 && std::fabs(ext.angle) < 360;
      if (ext.partial && ext.side < 0)
        throw Error(n.loc, "rotate_extrude(): a sweep of less than 360 degrees needs the shape at x >= 0");
    }
    const State outside = state;
    state.ext = ext;
    if (!ext.partial) {
      const uint32_t self = add_build_node(p, BuildNode{CsgKind::kUnion, true, 0, {}});
      push_children(n.children, self, state);
      return;
    }
    // The full revolution, cut by the wedge the sweep covers.
    const uint32_t cut = add_build_node(p, BuildNode{CsgKind::kIntersection, true, 0, {0, 0}});
    const uint32_t body = add_node_at(cut, 0, BuildNode{CsgKind::kUnion, true, 0, {}});
    push_children(n.children, body, state);
    wedge(Pending{p.ast_node, cut, nullptr, 1}, n, outside, ext.angle);
  }

  // The points {φ in [0, angle]} (φ from +x towards +y; a negative angle
  // sweeps clockwise, the mirror image in y): two half-spaces through the
  // axis, intersected up to 180 degrees and joined beyond.
  void wedge(const Pending& at, const scad::Node& n, const State& state, double angle) {
    const double a = std::fabs(angle) * std::numbers::pi / 180, flip = angle < 0 ? -1 : 1;
    auto half = [&](const Vec3& normal) {
      local_offset_ = Mat4::identity();
      last_facets_.clear();
      Primitive h;
      h.type = PrimitiveType::kHalfspace;
      h.p[0] = normal.x;
      h.p[1] = normal.y;
      h.p[2] = normal.z;
      h.local_box = Box::everything();
      return h;
    };
    const Vec3 start{0, -flip, 0};  // y >= 0: where the sweep begins
    if (std::fabs(angle) == 180) {
      emit_primitive(at, n, state, half(start), "halfspace");
      return;
    }
    const Vec3 end{-std::sin(a), flip * std::cos(a), 0};  // the side of the end plane the sweep came from
    const CsgKind kind = a < std::numbers::pi ? CsgKind::kIntersection : CsgKind::kUnion;
    const uint32_t w = add_node_at(at.parent, at.child_slot, BuildNode{kind, true, 0, {0, 0}});
    emit_primitive(Pending{at.ast_node, w, nullptr, 0}, n, state, half(start), "halfspace");
    emit_primitive(Pending{at.ast_node, w, nullptr, 1}, n, state, half(end), "halfspace");
  }

  // A 2-D leaf's outline(s) in the extrusion's plane: a circle as
  // OpenSCAD's polygon, a square's corners, a polygon's paths.
  Loops leaf_outline(const scad::Node& n, const Affine2& frame) const {
    Loops loops;
    if (n.name == "circle") {
      const Args args(n, {"r", "d"});
      const double r = circle_radius(args);
      if (r > 0) loops.push_back(openscad_circle(r, fragments(r, args.facets())));
    } else if (n.name == "square") {
      const Args args(n, {"size", "center"});
      const auto [sx, sy] = square_size(args);
      if (sx > 0 && sy > 0) {
        const double x0 = args.boolean("center", false) ? -sx / 2 : 0,
                     y0 = args.boolean("center", false) ? -sy / 2 : 0;
        loops.push_back({{x0, y0}, {x0 + sx, y0}, {x0 + sx, y0 + sy}, {x0, y0 + sy}});
      }
    } else {
      loops = polygon_loops(Args(n, {"points", "paths", "convexity"}));
    }
    for (auto& loop : loops)
      for (Vec2& q : loop) {
        double x = 0, y = 0;
        frame.apply(q.x, q.y, x, y);
        q = {x, y};
      }
    return loops;
  }

  static double circle_radius(const Args& args) {
    double r = args.number("r", 1);
    check_size(r, args, "r");
    if (args.has("d")) r = args.number("d", 2) / 2;
    check_size(r, args, args.has("d") ? "d" : "r");
    return r;
  }

  static std::pair<double, double> square_size(const Args& args) {
    double sx = 1, sy = 1;
    if (const Value* v = args.get("size")) {
      if (v->kind == Value::Kind::Number) {
        sx = sy = v->number;
      } else {
        if (v->kind != Value::Kind::Vector || v->items.size() != 2)
          args.fail(*v, "size", "a number or [x, y]");
        const Vec3 s = Args::vec3_of(args, *v, "size", true, 0);
        sx = s.x;
        sy = s.y;
      }
    }
    check_size(sx, args, "size");
    check_size(sy, args, "size");
    return {sx, sy};
  }

  // An index into `count` points in path or face `which` of a polygon or
  // polyhedron (`what`: "polygon(): path"); the message is made only on error.
  static uint32_t point_index(const Value& i, size_t count, const char* what, size_t which) {
    if (i.kind != Value::Kind::Number || i.number < 0 || i.number != std::floor(i.number) ||
        i.number >= static_cast<double>(count))
      throw Error(i.loc, fmt::format("{} {} has an index that is not a point number 0..{}", what, which,
                                     count == 0 ? 0 : count - 1));
    return static_cast<uint32_t>(i.number);
  }

  // polygon(points, paths): one loop of all the points, or one per path
  // (the first outlines, the others cut holes: OpenSCAD's even-odd rule).
  static Loops polygon_loops(const Args& args) {
    const Value* pts = args.get("points");
    if (!pts) throw Error(args.node().loc, "polygon(): 'points' is required");
    if (pts->kind != Value::Kind::Vector) args.fail(*pts, "points", "a vector of [x, y] points");
    std::vector<Vec2> points;
    points.reserve(pts->items.size());
    for (const Value& q : pts->items) {
      const Vec3 v = Args::vec3_of(args, q, "points", true, 0);
      if (!std::isfinite(v.x) || !std::isfinite(v.y))
        throw Error(q.loc, "polygon(): every point must be finite");
      points.push_back({v.x, v.y});
    }
    Loops loops;
    const Value* paths = args.get("paths");
    if (!paths) {
      if (points.size() >= 3) loops.push_back(std::move(points));
      return loops;
    }
    if (paths->kind != Value::Kind::Vector) args.fail(*paths, "paths", "a vector of index vectors");
    for (size_t k = 0; k < paths->items.size(); ++k) {
      const Value& path = paths->items[k];
      if (path.kind != Value::Kind::Vector) args.fail(path, "paths", "a vector of index vectors");
      std::vector<Vec2> loop;
      for (const Value& i : path.items)
        loop.push_back(points[point_index(i, points.size(), "polygon(): path", k)]);
      if (loop.size() >= 3) loops.push_back(std::move(loop));
    }
    return loops;
  }

  // The primitive of one exact 2-D leaf under the extrusion `ext`.
  std::optional<Primitive> leaf_2d(const scad::Node& n, const Extrusion& ext) {
    local_offset_ = Mat4::identity();
    const bool linear = ext.kind == Extrusion::Kind::kLinear;
    const Affine2& f = ext.frame;
    Primitive prim;
    if (n.name == "circle") {
      const Args args(n, {"r", "d"});
      last_facets_ = args.facets();
      const double r = circle_radius(args);
      if (!(r > 0)) return std::nullopt;
      if (!faceted(args.facets()) && linear && ext.scale_x == ext.scale_y) {
        // A cone frustum, sheared when the scale moves the centre.
        prim.type = PrimitiveType::kCylinder;
        prim.p[0] = ext.height;
        prim.p[1] = r;
        prim.p[2] = r * ext.scale_x;
        const double rmax = std::max(prim.p[1], prim.p[2]);
        prim.local_box = {{-rmax, -rmax, 0}, {rmax, rmax, ext.height}};
        local_offset_ = extruded_circle_frame(f, ext.scale_x, ext.height, ext.z0);
        return prim;
      }
      const double cx = ext.side * f.tx, rr = r * std::sqrt(std::fabs(f.det()));
      if (!faceted(args.facets()) && !linear && ext.fragments == 0 && f.is_similarity() && cx > -rr) {
        local_offset_ = Mat4::translate({0, 0, f.ty});
        if (cx == 0) {  // the half disc on the axis sweeps a ball
          prim.type = PrimitiveType::kSphere;
          prim.p[0] = rr;
          prim.local_box = {{-rr, -rr, -rr}, {rr, rr, rr}};
          return prim;
        }
        if (cx > 0) {
          // A torus: the circle's centre sweeps the major circle. Crossing
          // the axis (cx < r) it is a spindle torus, whose quartic's inside
          // is exactly the swept part of the disc at x >= 0.
          prim.type = PrimitiveType::kTorus;
          prim.p[0] = cx;
          prim.p[1] = rr;
          const double e = prim.p[0] + rr;
          prim.local_box = {{-e, -e, -rr}, {e, e, rr}};
          return prim;
        }
        local_offset_ = Mat4::identity();  // a sliver of a disc centred across the axis: as a polygon
      }
    } else if (n.name == "square" && linear && ext.scale_x == 1 && ext.scale_y == 1) {
      const Args args(n, {"size", "center"});
      last_facets_ = args.facets();
      const auto [sx, sy] = square_size(args);
      if (!(sx > 0 && sy > 0)) return std::nullopt;
      prim.type = PrimitiveType::kBlock;
      const Vec3 size{sx, sy, ext.height};
      prim.local_box = args.boolean("center", false)
                           ? Box{{-sx / 2, -sy / 2, 0}, {sx / 2, sy / 2, ext.height}}
                           : Box{{0, 0, 0}, size};
      local_offset_ = extruded_frame(f, ext.z0);
      return prim;
    } else {
      last_facets_ = Args(n, {"points", "paths", "convexity", "size", "center", "r", "d"}).facets();
    }
    Loops loops = leaf_outline(n, f);
    if (loops.empty()) return std::nullopt;
    if (linear) {
      local_offset_ = Mat4::translate({0, 0, ext.z0});
      return faceted_mesh(
          openscad_linear_extrude_mesh(loops, ext.height, false, Vec2{ext.scale_x, ext.scale_y}, ext.slices));
    }
    // rotate_extrude: a shape at x <= 0 sweeps the same solid as its mirror
    // image (the wedge, which would differ, asks for x >= 0); each loop is
    // clipped to the shape's side (Sutherland and Hodgman 1974), which keeps
    // the even-odd rule there.
    for (auto& loop : loops) {
      if (ext.side < 0)
        for (Vec2& q : loop) q.x = -q.x;
      std::vector<Vec2> clipped;
      for (size_t i = 0; i < loop.size(); ++i) {
        const Vec2 a = loop[i], b = loop[(i + 1) % loop.size()];
        if (a.x >= 0) clipped.push_back(a);
        if ((a.x >= 0) != (b.x >= 0)) clipped.push_back({0, a.y + (b.y - a.y) * (-a.x) / (b.x - a.x)});
      }
      loop = std::move(clipped);
    }
    std::erase_if(loops, [](const std::vector<Vec2>& loop) { return loop.size() < 3; });
    if (loops.empty()) return std::nullopt;
    if (ext.fragments > 0) return faceted_mesh(openscad_rotate_extrude_mesh(loops, ext.angle, ext.fragments));
    return revolve_primitive(n, loops);
  }

  std::optional<Primitive> revolve_primitive(const scad::Node& n, const Loops& loops);

  // ---- resize(newsize, auto): a scale from the child's real bounds ----

  void resize(const Pending& p, const scad::Node& n, State state) {
    const Args args(n, {"newsize", "auto", "convexity"});
    args.number("convexity", 1);
    Vec3 newsize{0, 0, 0};
    if (const Value* v = args.get("newsize")) {
      if (v->kind == Value::Kind::Number)
        newsize = {v->number, v->number, v->number};
      else
        newsize = Args::vec3_of(args, *v, "newsize", true, 0);
      for (int i = 0; i < 3; ++i)
        if (!(newsize[i] >= 0) || !std::isfinite(newsize[i]))
          throw Error(v->loc, "resize(): every 'newsize' must be a finite size >= 0 (0 keeps that axis)");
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
        state.world_from_local = checked(state.world_from_local * Mat4::scale(scale), n);
      }
    }
    const uint32_t self = add_build_node(p, BuildNode{CsgKind::kUnion, true, 0, {}});
    push_children(n.children, self, state);
  }

  // The real bounds of a node's children in its own frame: they are built
  // on their own and measured by casting rays (tight_bounds).
  Box child_bounds(int ast_node) const {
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
    builder.build();
    if (part.bounds.empty) return Box{};
    const Box loose{part.bounds.lo, part.bounds.hi};
    if (!part.bounds.bounded) return loose;
    return tight_bounds(part.tree, loose);
  }

  // ---- What cannot be exact: meshed by OpenSCAD ----

  // The file argument of import() and surface() as openscad must see it
  // from a temporary directory: relative to the scene file.
  std::string beside_scene(const std::string& file) const {
    const std::string& scene_file = *ast_.file;
    const size_t slash = scene_file.find_last_of('/');
    std::string path = file;
    if (!file.empty() && file[0] != '/')
      path = (slash == std::string::npos ? std::string() : scene_file.substr(0, slash + 1)) + file;
    std::error_code ec;
    const std::filesystem::path absolute = std::filesystem::absolute(path, ec);
    return ec ? path : absolute.string();
  }

  // The subtree at `ast_node` meshed by openscad, as a mesh primitive in the
  // node's frame. The same text (a module used many times) is meshed once.
  std::optional<Primitive> openscad_mesh(int ast_node) {
    local_offset_ = Mat4::identity();
    last_facets_.clear();
    const scad::Node& n = ast_.nodes[static_cast<size_t>(ast_node)];
    // Without the node's own modifiers: openscad would leave out a '%' node.
    std::string text =
        scad::write_subtree(ast_, ast_node, [&](const std::string& f) { return beside_scene(f); });
    text.erase(0, n.modifiers.size());
    auto it = openscad_meshes_.find(text);
    if (it == openscad_meshes_.end()) {
      MeshData data = mesh_with_openscad(text, n.loc, n.name);
      std::optional<uint32_t> mesh;
      if (!data.triangles.empty()) {
        mesh = static_cast<uint32_t>(out_.tree.meshes.size());
        out_.tree.meshes.emplace_back(std::move(data.vertices), std::move(data.triangles),
                                      std::move(data.face_of));
      }
      it = openscad_meshes_.emplace(std::move(text), mesh).first;
    }
    if (!it->second) return std::nullopt;
    Primitive prim;
    prim.type = PrimitiveType::kMesh;
    prim.mesh = *it->second;
    prim.local_box = out_.tree.meshes[prim.mesh].bounds();
    out_.stats.open_edges += static_cast<int>(out_.tree.meshes[prim.mesh].boundary_edges());
    return prim;
  }

  // "difference[0]/cube[1]": names and child positions from the root, the
  // last kShown levels only (a path 100,000 levels deep helps nobody).
  // "name[position]/..." from the top, the last kShown nodes ("…/" before
  // them when there are more). Called for every primitive: no temporaries.
  std::string node_path(int ast_node) const {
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

  static Box sphere_box(const Primitive& prim) {
    // Exact bounds of an affinely mapped sphere: half-extent along axis i is
    // r·|row i of the linear part|.
    const Mat4& m = prim.xf.world_from_local;
    Box b;
    for (int i = 0; i < 3; ++i) {
      const double h =
          prim.p[0] * std::sqrt(m.m[i][0] * m.m[i][0] + m.m[i][1] * m.m[i][1] + m.m[i][2] * m.m[i][2]);
      b.lo[i] = m.m[i][3] - h;
      b.hi[i] = m.m[i][3] + h;
    }
    return padded(b);
  }

  uint32_t add_material(Material m, const Texture& tex) {
    out_.materials.push_back(std::move(m));
    out_.textures.push_back(tex);
    return static_cast<uint32_t>(out_.materials.size() - 1);
  }

  Mat4 multmatrix(const Args& args) const {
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

  static Mat4 rotation(const Args& args) {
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

  static Mat4 scaling(const Args& args) {
    const Value* v = args.get("v");
    if (!v) return Mat4::identity();
    if (v->kind == Value::Kind::Number) return Mat4::scale({v->number, v->number, v->number});
    return Mat4::scale(Args::vec3_of(args, *v, "v", true, 1));
  }

  Color color_argument(const Args& args, std::string_view name, Color fallback) const {
    const Value* v = args.get(name);
    if (!v) return fallback;
    if (v->kind == Value::Kind::String) return parse_color_string(*v);
    if (v->kind == Value::Kind::Vector && (v->items.size() == 3 || v->items.size() == 4)) {
      double c[4] = {1, 1, 1, 1};
      for (size_t i = 0; i < v->items.size(); ++i) {
        if (v->items[i].kind != Value::Kind::Number)
          args.fail(*v, name, "a colour name, \"#rrggbb\" or [r, g, b, a]");
        c[i] = v->items[i].number;
        if (c[i] < 0 || c[i] > 1) throw Error(v->items[i].loc, "colour components must be between 0 and 1");
      }
      return {c[0], c[1], c[2], c[3]};
    }
    args.fail(*v, name, "a colour name, \"#rrggbb\" or [r, g, b, a]");
  }

  static Color parse_color_string(const Value& v) {
    const std::string& s = v.string;
    Color c;
    if (!s.empty() && s[0] == '#') {
      const std::string hex = s.substr(1);
      auto digit = [&](char ch) -> int {
        if (ch >= '0' && ch <= '9') return ch - '0';
        if (ch >= 'a' && ch <= 'f') return ch - 'a' + 10;
        if (ch >= 'A' && ch <= 'F') return ch - 'A' + 10;
        throw Error(v.loc, fmt::format("bad hex colour \"{}\"", s));
      };
      double comps[4] = {1, 1, 1, 1};
      if (hex.size() == 3 || hex.size() == 4) {
        for (size_t i = 0; i < hex.size(); ++i) comps[i] = digit(hex[i]) * 17 / 255.0;
      } else if (hex.size() == 6 || hex.size() == 8) {
        for (size_t i = 0; i < hex.size() / 2; ++i)
          comps[i] = (digit(hex[2 * i]) * 16 + digit(hex[2 * i + 1])) / 255.0;
      } else {
        throw Error(v.loc,
                    fmt::format("bad hex colour \"{}\" (expected #rgb, #rgba, #rrggbb or #rrggbbaa)", s));
      }
      return {comps[0], comps[1], comps[2], comps[3]};
    }
    if (!lookup_color_name(s, c)) throw Error(v.loc, fmt::format("unknown colour name \"{}\"", s));
    return c;
  }

  Material material(const Args& args, const Material& base) const {
    Material m = base;
    m.name = args.string("name", base.name);
    m.color = color_argument(args, "color", base.color);
    auto unit = [&](std::string_view key, double fallback) {
      const double x = args.number(key, fallback);
      if (x < 0 || x > 1)
        throw Error(args.get(key)->loc, fmt::format("material(): '{}' must be between 0 and 1", key));
      return x;
    };
    auto positive = [&](std::string_view key, double fallback) {
      const double x = args.number(key, fallback);
      if (!(x > 0)) throw Error(args.get(key)->loc, fmt::format("material(): '{}' must be positive", key));
      return x;
    };
    m.ambient = unit("ambient", base.ambient);
    m.diffuse = unit("diffuse", base.diffuse);
    m.specular = unit("specular", base.specular);
    m.reflect = unit("reflect", base.reflect);
    m.transmit = unit("transmit", base.transmit);
    m.shininess = args.number("shininess", base.shininess);
    if (m.shininess < 0)
      throw Error(args.get("shininess")->loc, "material(): 'shininess' must not be negative");
    m.ior = positive("ior", base.ior);
    m.density = positive("density", base.density);
    return m;
  }

  // material()'s surface pattern: checker, grid or an image (PNG, found
  // relative to the scene file).
  Texture texture(const Args& args, const Texture& base) {
    Texture t = base;
    if (const Value* v = args.get("pattern")) {
      const std::string kind = args.string("pattern", "");
      if (kind == "none")
        t.kind = Texture::Kind::kNone;
      else if (kind == "checker")
        t.kind = Texture::Kind::kChecker;
      else if (kind == "grid")
        t.kind = Texture::Kind::kGrid;
      else if (kind == "image")
        t.kind = Texture::Kind::kImage;
      else
        throw Error(v->loc, "material(): 'pattern' must be \"none\", \"checker\", \"grid\" or \"image\"");
    }
    t.color2 = color_argument(args, "pattern_color", t.color2);
    t.scale = args.number("pattern_scale", t.scale);
    if (!(t.scale > 0))
      throw Error(args.get("pattern_scale")->loc, "material(): 'pattern_scale' must be positive");
    t.line_width = args.number("line_width", t.line_width);
    if (!(t.line_width > 0 && t.line_width < 1))
      throw Error(args.get("line_width")->loc, "material(): 'line_width' must be between 0 and 1");
    if (const Value* v = args.get("image")) {
      const std::string file = args.string("image", "");
      std::string path = file;
      const std::string& scene_file = *ast_.file;
      const size_t slash = scene_file.find_last_of('/');
      if (!file.empty() && file[0] != '/' && slash != std::string::npos)
        path = scene_file.substr(0, slash + 1) + file;
      try {
        out_.images.push_back(read_png(path));
      } catch (const Error& e) {
        throw Error(v->loc, fmt::format("material(): cannot use image \"{}\": {}", file, e.message()));
      }
      t.image = static_cast<int>(out_.images.size() - 1);
      if (!args.has("pattern")) t.kind = Texture::Kind::kImage;
    }
    if (t.kind == Texture::Kind::kImage && t.image < 0)
      throw Error(args.node().loc, "material(): pattern \"image\" needs an 'image' file");
    return t;
  }

  void scene_setting(const scad::Node& n, const State& state) {
    const Mat4& xf = state.world_from_local;
    if (n.name == "camera") {
      Args args(n, {"eye", "center", "up", "fov", "projection", "height"});
      Camera& c = out_.camera;
      if (c.present) throw Error(n.loc, "camera(): the scene already has a camera");
      c.present = true;
      c.eye = xf.point(args.vec3("eye", false).value_or(c.eye));
      c.center = xf.point(args.vec3("center", false).value_or(c.center));
      c.up = xf.direction(args.vec3("up", false).value_or(c.up));
      c.fov = args.number("fov", c.fov);
      if (!(c.fov > 0 && c.fov < 180))
        throw Error(args.get("fov")->loc, "camera(): 'fov' must be between 0 and 180 degrees");
      const std::string projection = args.string("projection", "perspective");
      if (projection != "perspective" && projection != "ortho")
        throw Error(args.get("projection")->loc,
                    "camera(): 'projection' must be \"perspective\" or \"ortho\"");
      c.orthographic = projection == "ortho";
      c.height = args.number("height", c.height);
      if (!(c.height > 0)) throw Error(args.get("height")->loc, "camera(): 'height' must be positive");
      const Vec3 view = c.center - c.eye;
      if (!(dot(view, view) > 0)) throw Error(n.loc, "camera(): 'eye' and 'center' must differ");
      if (!(length(cross(view, c.up)) > 1e-12 * length(view) * length(c.up)))
        throw Error(n.loc, "camera(): 'up' must not be parallel to the view direction");
    } else if (n.name == "light") {
      Args args(n, {"position", "direction", "color", "intensity"});
      Light l;
      const auto pos = args.vec3("position", false);
      const auto dir = args.vec3("direction", false);
      if (pos.has_value() == dir.has_value())
        throw Error(
            n.loc,
            "light(): give exactly one of 'position' (a point light) or 'direction' (a distant light)");
      l.directional = dir.has_value();
      if (pos) l.position = xf.point(*pos);
      if (dir) {
        if (!(dot(*dir, *dir) > 0))
          throw Error(args.get("direction")->loc, "light(): 'direction' must not be zero");
        l.direction = normalize(xf.direction(*dir));
      }
      l.color = color_argument(args, "color", l.color);
      l.intensity = args.number("intensity", 1);
      if (l.intensity < 0)
        throw Error(args.get("intensity")->loc, "light(): 'intensity' must not be negative");
      out_.lights.push_back(l);
    } else {
      Args args(n, {"color"});
      if (has_background_) throw Error(n.loc, "background(): the scene already has a background");
      has_background_ = true;
      out_.background = color_argument(args, "color", out_.background);
    }
  }

  // Throws on a negative size; returns nothing for a zero size (empty).
  static bool check_size(double x, const Args& args, std::string_view name) {
    if (x < 0) {
      const Value* v = args.get(name);
      throw Error(v ? v->loc : args.node().loc,
                  fmt::format("{}(): '{}' must not be negative", args.node().name, name));
    }
    return x > 0;
  }

  std::optional<Primitive> primitive(const scad::Node& n) {
    local_offset_ = Mat4::identity();
    last_facets_.clear();
    Primitive prim;
    const std::string_view name = n.name;
    if (name == "cube") {
      Args args(n, {"size", "center"});
      last_facets_ = args.facets();
      Vec3 size{1, 1, 1};
      if (const Value* v = args.get("size")) {
        if (v->kind == Value::Kind::Number)
          size = {v->number, v->number, v->number};
        else
          size = Args::vec3_of(args, *v, "size", false);
      }
      bool nonzero = true;
      for (int i = 0; i < 3; ++i) nonzero &= check_size(size[i], args, "size");
      if (!nonzero) return std::nullopt;
      prim.type = PrimitiveType::kBlock;
      const bool center = args.boolean("center", false);
      prim.local_box = center ? Box{size * -0.5, size * 0.5} : Box{{0, 0, 0}, size};
      return prim;
    }
    if (name == "sphere") {
      Args args(n, {"r", "d"});
      last_facets_ = args.facets();
      double r = args.number("r", 1);
      check_size(r, args, "r");
      if (args.has("d")) r = args.number("d", 2) / 2;
      if (!check_size(r, args, args.has("d") ? "d" : "r")) return std::nullopt;
      if (faceted(args.facets())) return faceted_mesh(openscad_sphere_mesh(r, fragments(r, args.facets())));
      prim.type = PrimitiveType::kSphere;
      prim.p[0] = r;
      prim.local_box = {{-r, -r, -r}, {r, r, r}};
      return prim;
    }
    if (name == "cylinder") {
      Args args(n, {"h", "r1", "r2", "center", "r", "d", "d1", "d2"});
      last_facets_ = args.facets();
      const double h = args.number("h", 1);
      double r = args.number("r", 1);
      if (args.has("d")) r = args.number("d", 2) / 2;
      double r1 = args.number("r1", r), r2 = args.number("r2", r);
      if (args.has("d1")) r1 = args.number("d1", 2) / 2;
      if (args.has("d2")) r2 = args.number("d2", 2) / 2;
      const bool ok_h = check_size(h, args, "h");
      // Every size given must be valid, even one that another overrides.
      for (const char* key : {"r", "d", "r1", "r2", "d1", "d2"}) check_size(args.number(key, 0), args, key);
      if (!ok_h || (r1 == 0 && r2 == 0)) return std::nullopt;
      if (faceted(args.facets()))
        return faceted_mesh(openscad_cylinder_mesh(r1, r2, h, args.boolean("center", false),
                                                   fragments(std::max(r1, r2), args.facets())));
      prim.type = PrimitiveType::kCylinder;
      prim.p[0] = h;
      prim.p[1] = r1;
      prim.p[2] = r2;
      const double rmax = std::max(r1, r2);
      const double z0 = args.boolean("center", false) ? -h / 2 : 0;
      prim.local_box = {{-rmax, -rmax, 0}, {rmax, rmax, h}};
      // The local frame has z in [0, h]; centring is a translation folded
      // into the primitive's transform.
      local_offset_ = Mat4::translate({0, 0, z0});
      return prim;
    }
    if (name == "torus") {
      Args args(n, {"R", "r"});
      last_facets_ = args.facets();
      const double R = args.number("R", 2), r = args.number("r", 1);
      // At the argument when given, else at the node.
      auto at = [&](std::string_view arg) {
        const Value* v = args.get(arg);
        return v ? v->loc : n.loc;
      };
      if (!(R > 0)) throw Error(at("R"), "torus(): 'R' must be positive");
      if (!(r > 0)) throw Error(at("r"), "torus(): 'r' must be positive");
      prim.type = PrimitiveType::kTorus;
      prim.p[0] = R;
      prim.p[1] = r;
      const double e = R + r;
      prim.local_box = {{-e, -e, -r}, {e, e, r}};
      return prim;
    }
    if (name == "halfspace") {
      Args args(n, {"normal", "offset"});
      last_facets_ = args.facets();
      const Vec3 normal = args.vec3("normal", false).value_or(Vec3{0, 0, 1});
      if (!(length(normal) > 0))
        throw Error(args.get("normal")->loc, "halfspace(): 'normal' must not be zero");
      const double len = length(normal);
      prim.type = PrimitiveType::kHalfspace;
      prim.p[0] = normal.x / len;
      prim.p[1] = normal.y / len;
      prim.p[2] = normal.z / len;
      prim.p[3] = args.number("offset", 0) / len;
      prim.local_box = Box::everything();
      return prim;
    }
    if (name == "quadric") {
      Args args(n, {"coefficients", "bounds"});
      last_facets_ = args.facets();
      const Value* c = args.get("coefficients");
      if (!c) throw Error(n.loc, "quadric(): 'coefficients' [A, B, C, D, E, F, G, H, I, J] is required");
      if (c->kind != Value::Kind::Vector || c->items.size() != 10)
        args.fail(*c, "coefficients", "a vector of 10 numbers");
      for (size_t i = 0; i < 10; ++i) {
        if (c->items[i].kind != Value::Kind::Number) args.fail(*c, "coefficients", "a vector of 10 numbers");
        prim.p[i] = c->items[i].number;
      }
      const Value* b = args.get("bounds");
      if (!b) throw Error(n.loc, "quadric(): 'bounds' [[xmin, ymin, zmin], [xmax, ymax, zmax]] is required");
      if (b->kind != Value::Kind::Vector || b->items.size() != 2)
        args.fail(*b, "bounds", "two corner points");
      const Vec3 lo = Args::vec3_of(args, b->items[0], "bounds", false),
                 hi = Args::vec3_of(args, b->items[1], "bounds", false);
      if (!(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z))
        throw Error(b->loc, "quadric(): 'bounds' must have min < max on every axis");
      // Divided by the largest coefficient (the same surface: q < 0 is
      // q / k < 0 for k > 0), so that values and gradients stay finite
      // (a coefficient of 1e308 made the normal inf / inf).
      double largest = 0;
      for (int i = 0; i < 10; ++i) largest = std::max(largest, std::fabs(prim.p[i]));
      if (!(largest > 0)) throw Error(c->loc, "quadric(): the coefficients must not all be 0");
      for (int i = 0; i < 10; ++i) prim.p[i] /= largest;
      prim.type = PrimitiveType::kQuadric;
      prim.local_box = {lo, hi};
      return prim;
    }
    if (name == "polyhedron")
      return polyhedron(Args(n, {"points", "faces", "convexity", "triangles", "surface"}));
    if (name == "import")
      return import_mesh(Args(n, {"file", "convexity", "layer", "origin", "scale", "timestamp"}));
    throw Error(n.loc, fmt::format("unknown node '{}'", name));
  }

  std::optional<Primitive> polyhedron(const Args& args) {
    last_facets_ = args.facets();
    args.number("convexity", 1);
    const Value* pts = args.get("points");
    if (!pts) throw Error(args.node().loc, "polyhedron(): 'points' is required");
    if (pts->kind != Value::Kind::Vector) args.fail(*pts, "points", "a vector of points");
    std::vector<Vec3> vertices;
    vertices.reserve(pts->items.size());
    for (const Value& p : pts->items) vertices.push_back(Args::vec3_of(args, p, "points", false));
    const Value* faces = args.get("faces");
    if (!faces) faces = args.get("triangles");
    if (!faces) throw Error(args.node().loc, "polyhedron(): 'faces' is required");
    if (faces->kind != Value::Kind::Vector) args.fail(*faces, "faces", "a vector of faces");
    std::vector<std::array<uint32_t, 3>> triangles;
    std::vector<uint32_t> face_of;
    for (size_t f = 0; f < faces->items.size(); ++f) {
      const Value& face = faces->items[f];
      if (face.kind != Value::Kind::Vector) args.fail(face, "faces", "a vector of point indices");
      std::vector<uint32_t> idx;
      for (const Value& i : face.items)
        idx.push_back(point_index(i, vertices.size(), "polyhedron(): face", f));
      if (idx.size() < 3)
        throw Error(face.loc, fmt::format("polyhedron(): face {} has fewer than 3 points", f));
      triangulate_polygon(vertices, idx, triangles);
      face_of.resize(triangles.size(), static_cast<uint32_t>(f));
    }
    if (triangles.empty()) return std::nullopt;
    Primitive prim = mesh_primitive(Mesh(std::move(vertices), std::move(triangles), std::move(face_of)));
    // surface = true: drawn as a surface even when closed (an NFF scene's
    // polygons), never weighed as a solid.
    if (args.boolean("surface", false)) surface_meshes_.insert(prim.mesh);
    return prim;
  }

  // A round primitive as OpenSCAD's polygon mesh (--facets).
  std::optional<Primitive> faceted_mesh(MeshData m) {
    if (m.triangles.empty()) return std::nullopt;
    return mesh_primitive(Mesh(std::move(m.vertices), std::move(m.triangles), std::move(m.face_of)));
  }

  // The primitive of a triangle mesh (polyhedron, import): crossing parity
  // over the mesh's BVH.
  Primitive mesh_primitive(Mesh mesh) {
    Primitive prim;
    prim.type = PrimitiveType::kMesh;
    prim.mesh = static_cast<uint32_t>(out_.tree.meshes.size());
    out_.tree.meshes.push_back(std::move(mesh));
    prim.local_box = out_.tree.meshes.back().bounds();
    out_.stats.open_edges += static_cast<int>(out_.tree.meshes.back().boundary_edges());
    return prim;
  }

  // import(file): a closed mesh from an STL, OBJ, PLY or OFF file, found
  // relative to the scene file. OpenSCAD's other arguments (layer, origin,
  // scale, timestamp) are for its 2-D formats: accepted, and scale must be 1.
  std::optional<Primitive> import_mesh(const Args& args) {
    last_facets_ = args.facets();
    const scad::Node& n = args.node();
    args.number("convexity", 1);
    args.string("layer", "");
    args.vec3("origin");
    args.number("timestamp", 0);
    if (args.number("scale", 1) != 1)
      throw Error(args.get("scale")->loc,
                  "import(): 'scale' must be 1 for a 3-D mesh (OpenSCAD scales only 2-D imports); wrap "
                  "the import in scale() instead");
    if (!args.has("file")) throw Error(n.loc, "import(): 'file' is required");
    const std::string file = args.string("file", "");
    if (!mesh_format_for_path(file)) {
      const size_t dot = file.find_last_of('.'), slash = file.find_last_of('/');
      const std::string ext =
          dot == std::string::npos || (slash != std::string::npos && dot < slash) ? "" : file.substr(dot);
      throw Error(args.get("file")->loc,
                  ext.empty() ? fmt::format("import(): \"{}\" has no file extension to tell its format "
                                            "(supported: stl, obj, ply, off)",
                                            file)
                              : fmt::format("import(): format '{}' is not supported (supported: stl, obj, "
                                            "ply, off)",
                                            ext));
    }
    std::string path = file;
    const std::string& scene_file = *ast_.file;
    const size_t slash = scene_file.find_last_of('/');
    if (!file.empty() && file[0] != '/' && slash != std::string::npos)
      path = scene_file.substr(0, slash + 1) + file;
    MeshData data;
    try {
      data = read_mesh_file(path);
    } catch (const Error& e) {
      throw Error(n.loc, fmt::format("import(\"{}\"): {}", file, e.what()));
    }
    // An open mesh becomes a surface (lift_surfaces), or an error where it
    // would need an inside.
    return mesh_primitive(Mesh(std::move(data.vertices), std::move(data.triangles), std::move(data.face_of)));
  }

  void lift_surfaces();
  void simplify_and_flatten();

  const scad::Ast& ast_;
  const BuildOptions& options_;
  Scene::Impl& out_;
  std::vector<BuildNode> build_nodes_;
  std::vector<Pending> pending_;
  std::optional<uint32_t> show_only_;
  bool has_background_ = false;
  int region_level_parent_ = -1;
  std::map<std::string, double> last_facets_;
  Mat4 local_offset_;                  // set by primitive(): its local frame within the node's frame
  std::vector<int> position_;          // AST node -> index among its siblings
  std::set<uint32_t> surface_meshes_;  // meshes given surface = true
  std::map<std::string, std::optional<uint32_t>> openscad_meshes_;  // subtree text -> mesh (none: empty)
};

// rotate_extrude of a polygon (x >= 0): the exact solid of revolution of
// its outline in the (r, z) half-plane (kRevolve).
std::optional<Primitive> SceneBuilder::revolve_primitive(const scad::Node& n, const Loops& loops) {
  std::vector<std::vector<ProfilePoint>> profile(loops.size());
  for (size_t k = 0; k < loops.size(); ++k)
    for (const Vec2& q : loops[k])
      profile[k].push_back({std::max(q.x, 0.0), q.y});  // -0 and -1e-17 on the axis
  const std::string why = RevolveProfile::check(profile);
  if (!why.empty()) {
    // No area is no solid, as in OpenSCAD; anything else is an error.
    if (why.find("area") != std::string::npos) return std::nullopt;
    throw Error(n.loc, fmt::format("{}() under rotate_extrude(): {}", n.name, why));
  }
  return make_revolve_primitive(out_.tree, RevolveProfile::from_loops(profile));
}

}  // namespace
}  // namespace raycast

namespace raycast {
namespace {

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

}  // namespace

std::shared_ptr<Scene::Impl> build_scene(std::string_view text, const std::string& file_name,
                                         const BuildOptions& options) {
  return build_scene(scad::parse(text, file_name), options);
}

namespace {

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
