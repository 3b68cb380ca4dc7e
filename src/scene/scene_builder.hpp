// The scene builder (scene language -> Scene::Impl), internal to scene/:
// binds each node's arguments, folds transforms into the primitives,
// simplifies the CSG tree and flattens it. Every step is a loop over explicit
// stacks, so a tree 100,000 levels deep is fine. Its parts, one concern a file:
//   scene_builder.cpp       the node visit (the walk, transforms, node paths)
//   builder_primitives.cpp  primitives from nodes (each kind's make(), meshes, imports, openscad's meshes)
//   builder_extrusion.cpp   2-D objects under linear_extrude / rotate_extrude (extrusion.hpp)
//   builder_appearance.cpp  materials, colours, textures, camera, lights
//   builder_resize.cpp      resize()
//   builder_flatten.cpp     simplification and flattening into the CsgTree; build_scene()
//   node_args.hpp           a node's arguments bound to its parameters
#pragma once

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <memory>
#include <numbers>
#include <optional>
#include <set>
#include <span>
#include <stdexcept>
#include <string_view>
#include <unordered_map>

#include "csg/tight_bounds.hpp"
#include "geometry/field/distance.hpp"
#include "geometry/openscad_facets.hpp"
#include "geometry/polygon.hpp"
#include "geometry/primitives/revolve_profile.hpp"
#include "io/mesh_io.hpp"
#include "io/scad_parser.hpp"
#include "io/scad_writer.hpp"
#include "scene/extrusion.hpp"
#include "scene/node_args.hpp"
#include "scene/scene_impl.hpp"

namespace raycast::scene_building {

using scad::Value;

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

  void build();
  // A builder for part of a scene (resize's child): the whole model's
  // checks (warn_if_empty) are left to the outer one.
  void set_nested() { nested_ = true; }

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
    bool found = name == "polyhedron" || name == "import";  // meshes, made here
    for_each_kind([&](auto kind) {
      if constexpr (decltype(kind)::kHasNode) found |= name == decltype(kind)::kName;
    });
    return found;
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
  // 3-D objects, which an extrusion ignores (OpenSCAD: "Ignoring 3D child
  // object for 2D operation").
  static bool is_3d(std::string_view name) {
    return (name != "import" && is_primitive_name(name)) || is_extrusion(name) || name == "surface";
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

  uint32_t add_build_node(const Pending& p, BuildNode node);

  // Queues the children of BuildNode `self`, first child on top of the
  // stack; each records its slot so the child order survives the stack.
  void push_children(const std::vector<int>& children, uint32_t self, const State& state);

  // Whether a transform can be used: one that is not finite (inf, nan)
  // or flattens space (a scale of 0) skips its children, as OpenSCAD skips
  // them, with a warning.
  bool usable(const Mat4& m, const scad::Node& n) const;
  // The same as an error, where there is nothing to skip (inside a field).
  Mat4 checked(const Mat4& m, const scad::Node& n) const;

  // OpenSCAD's leniency: what it ignores or skips with a warning, raycast
  // ignores with a warning at `loc` (Scene::Impl::warnings), or refuses
  // under BuildOptions::strict (--strict, --hardwarnings).
  void warn(const FileLoc& loc, const std::string& message) const;

  // Why a cube, sphere or cylinder draws nothing in OpenSCAD (a size that
  // is 0, negative or not finite) and where, or nothing when it is a solid.
  static std::optional<std::pair<std::string, FileLoc>> degenerate(const scad::Node& n);

  // Whether the model's solid is empty though it has primitives (an
  // intersection of disjoint parts): warned, as OpenSCAD exports nothing.
  void warn_if_empty();

  uint32_t add_node_at(uint32_t parent, size_t slot, BuildNode node);

  void visit(const Pending& p);

  // Adds the primitive made for node `n` (with local_offset_ and
  // last_facets_ as its maker set them) at the build position `p`; nothing
  // is an empty node (a zero-size primitive, as in OpenSCAD).
  void emit_primitive(const Pending& p, const scad::Node& n, const State& state,
                      std::optional<Primitive> prim, std::string_view type);

  Mat4 transform_of(const scad::Node& n) const;

  // ---- Facets: OpenSCAD's $fn/$fa/$fs (docs/facets.md) ----

  static double facet_value(const std::map<std::string, double>& f, const char* key, double fallback);
  // Whether a round object with these special variables is cast as
  // OpenSCAD's polygon (--facets).
  bool faceted(const std::map<std::string, double>& f) const;
  // OpenSCAD's number of sides for radius r (its defaults: $fn 0, $fa 12, $fs 2).
  static int fragments(double r, const std::map<std::string, double>& f);

  // ---- 2-D objects under linear_extrude / rotate_extrude (extrusion.hpp) ----

  using Loops = std::vector<std::vector<Vec2>>;

  // What an extrusion's subtree holds: whether every node has an exact
  // extrusion, and how far its leaves reach from the axis (rotate_extrude's
  // number of sides follows from it, as in OpenSCAD).
  struct Scan {
    std::string not_exact;  // the first node that has no exact extrusion ("" when all do)
    std::vector<int> solids;  // 3-D objects in the 2-D subtree: ignored, as OpenSCAD ignores them
    double max_x = 0, min_x = 0;
    Loops outlines;  // every leaf's, for linear_extrude's number of slices
    bool positive_leaves = false, negative_leaves = false;  // leaves wholly at x >= 0, at x <= 0
    bool crossing_leaves = false, cuts = false;  // leaves across x = 0; a difference or intersection
  };

  Scan scan_extrusion(const scad::Node& extrusion) const;

  void extrusion(const Pending& p, const scad::Node& n, State state);

  // The points {φ in [0, angle]} (φ from +x towards +y; a negative angle
  // sweeps clockwise, the mirror image in y): two half-spaces through the
  // axis, intersected up to 180 degrees and joined beyond.
  void wedge(const Pending& at, const scad::Node& n, const State& state, double angle);

  // A 2-D leaf's outline(s) in the extrusion's plane: a circle as
  // OpenSCAD's polygon, a square's corners, a polygon's paths.
  Loops leaf_outline(const scad::Node& n, const Affine2& frame) const;

  static double circle_radius(const Args& args);

  static std::pair<double, double> square_size(const Args& args);

  // An index into `count` points in path or face `which` of a polygon or
  // polyhedron (`what`: "polygon(): path"); the message is made only on error.
  static uint32_t point_index(const Value& i, size_t count, const char* what, size_t which);

  // polygon(points, paths): one loop of all the points, or one per path
  // (the first outlines, the others cut holes: OpenSCAD's even-odd rule).
  static Loops polygon_loops(const Args& args);

  // The primitive of one exact 2-D leaf under the extrusion `ext`.
  std::optional<Primitive> leaf_2d(const scad::Node& n, const Extrusion& ext);

  std::optional<Primitive> revolve_primitive(const scad::Node& n, const Loops& loops);

  // ---- resize(newsize, auto): a scale from the child's real bounds ----

  void resize(const Pending& p, const scad::Node& n, State state);

  // The real bounds of a node's children in its own frame: they are built
  // on their own and measured by casting rays (tight_bounds).
  Box child_bounds(int ast_node) const;

  // ---- What cannot be exact: meshed by OpenSCAD ----

  // The file argument of import() and surface() as openscad must see it
  // from a temporary directory: relative to the scene file.
  std::string beside_scene(const std::string& file) const;

  // The subtree at `ast_node` meshed by openscad, as a mesh primitive in the
  // node's frame. The same text (a module used many times) is meshed once.
  std::optional<Primitive> openscad_mesh(int ast_node);

  // "difference[0]/cube[1]": names and child positions from the root, the
  // last kShown levels only (a path 100,000 levels deep helps nobody).
  // "name[position]/..." from the top, the last kShown nodes ("…/" before
  // them when there are more). Called for every primitive: no temporaries.
  std::string node_path(int ast_node) const;

  uint32_t add_material(Material m, const Texture& tex);

  Mat4 multmatrix(const Args& args) const;

  static Mat4 rotation(const Args& args);

  static Mat4 scaling(const Args& args);

  Color color_argument(const Args& args, std::string_view name, Color fallback) const;

  static Color parse_color_string(const Value& v);

  Material material(const Args& args, const Material& base) const;

  // material()'s surface pattern: checker, grid or an image (PNG, found
  // relative to the scene file).
  Texture texture(const Args& args, const Texture& base);

  void scene_setting(const scad::Node& n, const State& state);

  // Throws on a negative size; returns nothing for a zero size (empty).
  static bool check_size(double x, const Args& args, std::string_view name);

  std::optional<Primitive> primitive(const scad::Node& n);

  // ---- Field nodes (builder_fields.cpp): a subtree compiled to one implicit primitive ----

  static bool is_field_node(std::string_view name);
  struct FieldPart {
    field::Reg reg;  // the field's register
    Box box;         // where it can be negative, in the field's frame
    double lip = std::numeric_limits<double>::infinity();  // a proven Lipschitz constant; +inf: none
  };
  std::optional<Primitive> field_primitive(int ast_node);
  FieldPart compile_field(int ast_node, field::Emitter& e, const field::Point& p, int parent, int depth);

  std::optional<Primitive> polyhedron(const Args& args);
  // Refuses a polyhedron two of whose faces use an edge the same way round.
  // Warns of one wound inside out (OpenSCAD's STL of it weighs negative).
  void check_winding(const Args& args, const std::vector<Vec3>& vertices,
                     const std::vector<std::array<uint32_t, 3>>& triangles, const std::vector<uint32_t>& face_of) const;

  // A round primitive as OpenSCAD's polygon mesh (--facets).
  std::optional<Primitive> faceted_mesh(MeshData m);

  // The primitive of a triangle mesh (polyhedron, import): crossing parity
  // over the mesh's BVH.
  Primitive mesh_primitive(Mesh mesh);

  // import(file): a closed mesh from an STL, OBJ, PLY or OFF file, found
  // relative to the scene file. OpenSCAD's other arguments (layer, origin,
  // scale, timestamp) are for its 2-D formats: accepted, and scale must be 1.
  std::optional<Primitive> import_mesh(const Args& args);

  void lift_surfaces();
  void simplify_and_flatten();

  const scad::Ast& ast_;
  const BuildOptions& options_;
  Scene::Impl& out_;
  std::vector<BuildNode> build_nodes_;
  std::vector<Pending> pending_;
  std::optional<uint32_t> show_only_;
  bool has_background_ = false;
  bool nested_ = false;
  int region_level_parent_ = -1;
  std::map<std::string, double> last_facets_;
  Mat4 local_offset_;                  // set by primitive(): its local frame within the node's frame
  std::vector<int> position_;          // AST node -> index among its siblings
  std::set<uint32_t> surface_meshes_;  // meshes given surface = true
  std::map<std::string, std::optional<uint32_t>> openscad_meshes_;  // subtree text -> mesh (none: empty)
};

}  // namespace raycast::scene_building
