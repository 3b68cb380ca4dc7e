// Primitives from the scene language's leaves: each kind's make() over the
// node's arguments, faceting as OpenSCAD does, polyhedra, imported meshes and
// the subtrees openscad meshes.
#include "scene/scene_builder.hpp"

namespace raycast::scene_building {

double SceneBuilder::facet_value(const std::map<std::string, double>& f, const char* key, double fallback) {
  const auto it = f.find(key);
  return it == f.end() ? fallback : it->second;
}

bool SceneBuilder::faceted(const std::map<std::string, double>& f) const {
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

int SceneBuilder::fragments(double r, const std::map<std::string, double>& f) {
  return openscad_fragments(r, facet_value(f, "$fn", 0), facet_value(f, "$fs", 2), facet_value(f, "$fa", 12));
}

std::string SceneBuilder::beside_scene(const std::string& file) const {
  const std::string& scene_file = *ast_.file;
  const size_t slash = scene_file.find_last_of('/');
  std::string path = file;
  if (!file.empty() && file[0] != '/')
    path = (slash == std::string::npos ? std::string() : scene_file.substr(0, slash + 1)) + file;
  std::error_code ec;
  const std::filesystem::path absolute = std::filesystem::absolute(path, ec);
  return ec ? path : absolute.string();
}

std::optional<Primitive> SceneBuilder::openscad_mesh(int ast_node) {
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
  if (!it->second) {
    warn(n.loc, fmt::format("{}(): OpenSCAD's mesh of it is empty: it weighs 0", n.name));
    return std::nullopt;
  }
  Primitive prim;
  prim.type = PrimitiveType::kMesh;
  prim.mesh = *it->second;
  prim.local_box = out_.tree.meshes[prim.mesh].bounds();
  out_.stats.open_edges += static_cast<int>(out_.tree.meshes[prim.mesh].boundary_edges());
  return prim;
}

std::optional<std::pair<std::string, FileLoc>> SceneBuilder::degenerate(const scad::Node& n) {
  const std::string_view name = n.name;
  if (name != "cube" && name != "sphere" && name != "cylinder") return std::nullopt;
  // The numbers of one argument (a number or a vector of them); the node's
  // own make() reports anything else.
  auto numbers = [&](std::string_view arg) {
    std::vector<const Value*> xs;
    // Positional: cube(size), sphere(r), cylinder(h, r1, r2).
    const int position = arg == "size" || (arg == "r" && name == "sphere") || arg == "h" ? 0
                         : arg == "r1"                                                   ? 1
                         : arg == "r2"                                                   ? 2
                                                                                         : -1;
    const scad::Argument* a = n.find_arg(arg);
    if (!a && position >= 0) a = n.positional(static_cast<size_t>(position));
    if (a) {
      if (a->value.is_number()) xs.push_back(&a->value);
      if (a->value.is_vector())
        for (const Value& item : a->value.items)
          if (item.is_number()) xs.push_back(&item);
    }
    return xs;
  };
  std::optional<std::pair<std::string, FileLoc>> why;
  auto check = [&](std::string_view arg, bool zero_ok) {
    for (const Value* x : numbers(arg)) {
      if (why) return;
      if (!std::isfinite(x->number))
        why = {fmt::format("'{}' is not finite ({:g})", arg, x->number), x->loc};
      else if (x->number < 0 || (x->number == 0 && !zero_ok))
        why = {fmt::format("'{}' is {:g}", arg, x->number), x->loc};
    }
  };
  if (name == "cube") {
    check("size", false);
  } else if (name == "sphere") {
    check(n.find_arg("d") ? "d" : "r", false);
  } else {
    check("h", false);
    for (const char* r : {"r", "r1", "r2", "d", "d1", "d2"}) check(r, true);
    // Both ends of radius 0 (r = 0, or r1 = r2 = 0) are nothing.
    auto radius = [&](const char* r, const char* d) {
      const auto rs = numbers(r), ds = numbers(d), common = numbers("d"), plain = numbers("r");
      return !ds.empty()       ? ds[0]->number / 2
             : !rs.empty()     ? rs[0]->number
             : !common.empty() ? common[0]->number / 2
             : !plain.empty()  ? plain[0]->number
                               : 1.0;
    };
    if (!why && radius("r1", "d1") == 0 && radius("r2", "d2") == 0) why = {"both radii are 0", n.loc};
  }
  if (why) why->first = fmt::format("{}(): {}: nothing is drawn, as in OpenSCAD", name, why->first);
  return why;
}

std::optional<Primitive> SceneBuilder::primitive(const scad::Node& n) {
  local_offset_ = Mat4::identity();
  last_facets_.clear();
  const std::string_view name = n.name;
  if (const auto why = degenerate(n)) {
    warn(why->second, why->first);
    return std::nullopt;
  }
  std::optional<MadePrimitive> made;
  for_each_kind([&](auto kind) {
    using Kind = decltype(kind);
    if constexpr (Kind::kHasNode) {
      if (made || name != Kind::kName) return;
      const Args args(n, Kind::kArguments);
      last_facets_ = args.facets();
      made = Kind::make(KindArgs(args, [&](double r) -> std::optional<int> {
        if (!faceted(args.facets())) return std::nullopt;
        return fragments(r, args.facets());
      }));
    }
  });
  if (made) {
    switch (made->what) {
      case MadePrimitive::What::kNothing:
        return std::nullopt;
      case MadePrimitive::What::kFacets:
        return faceted_mesh(std::move(made->facets));
      case MadePrimitive::What::kPrimitive:
        local_offset_ = made->local_offset;
        if (made->field) {  // an implicit solid's tape goes to the tree's fields
          made->prim.mesh = static_cast<uint32_t>(out_.tree.fields.size());
          out_.tree.fields.push_back(std::move(*made->field));
        }
        return made->prim;
    }
  }
  if (name == "polyhedron")
    return polyhedron(Args(n, {"points", "faces", "convexity", "triangles", "surface"}));
  if (name == "import")
    return import_mesh(Args(n, {"file", "convexity", "layer", "origin", "scale", "timestamp"}));
  throw Error(n.loc, fmt::format("unknown node '{}'", name));
}

std::optional<Primitive> SceneBuilder::polyhedron(const Args& args) {
  last_facets_ = args.facets();
  args.number("convexity", 1);
  const Value* pts = args.get("points");
  if (!pts) throw Error(args.node().loc, "polyhedron(): 'points' is required");
  if (pts->kind != Value::Kind::Vector) args.fail(*pts, "points", "a vector of points");
  if (pts->items.empty()) {
    warn(args.node().loc, "polyhedron(): it has no points: nothing is drawn, as in OpenSCAD");
    return std::nullopt;
  }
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
    for (const Value& i : face.items) idx.push_back(point_index(i, vertices.size(), "polyhedron(): face", f));
    if (idx.size() < 3)
      throw Error(face.loc, fmt::format("polyhedron(): face {} has fewer than 3 points", f));
    // A face that is not planar has no one surface: with --facets openscad
    // it is split as OpenSCAD splits it (its volume is OpenSCAD's), else by
    // a fan or ear clipping (docs/openscad.md).
    if (options_.facets == Facets::kOpenscad)
      triangulate_face_as_openscad(vertices, idx, triangles);
    else
      triangulate_polygon(vertices, idx, triangles);
    face_of.resize(triangles.size(), static_cast<uint32_t>(f));
  }
  if (triangles.empty()) return std::nullopt;
  if (!args.boolean("surface", false)) check_winding(args, vertices, triangles, face_of);
  Primitive prim = mesh_primitive(Mesh(std::move(vertices), std::move(triangles), std::move(face_of)));
  // surface = true: drawn as a surface even when closed (an NFF scene's
  // polygons), never weighed as a solid.
  if (args.boolean("surface", false)) surface_meshes_.insert(prim.mesh);
  return prim;
}

void SceneBuilder::check_winding(const Args& args, const std::vector<Vec3>& vertices,
                                 const std::vector<std::array<uint32_t, 3>>& triangles,
                                 const std::vector<uint32_t>& face_of) const {
  // Each undirected edge: how often it is used each way round, and by which
  // faces. Two faces using an edge the same way round are wound against
  // each other: OpenSCAD's STL of it weighs the signed sum (a cube with one
  // face reversed weighs a third of itself), CGAL refuses it ("The given
  // mesh is not closed"), and parity would weigh the solid: no number is
  // right, so it is an error.
  struct Use {
    int forward = 0, backward = 0;
    uint32_t first_face = 0, second_face = 0;
  };
  std::unordered_map<uint64_t, Use> edges;
  edges.reserve(triangles.size() * 2);
  for (size_t t = 0; t < triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = triangles[t][static_cast<size_t>(k)], b = triangles[t][static_cast<size_t>((k + 1) % 3)];
      const uint64_t key = (static_cast<uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
      Use& use = edges[key];
      if (use.forward + use.backward == 0)
        use.first_face = face_of[t];
      else
        use.second_face = face_of[t];
      (a < b ? use.forward : use.backward) += 1;
    }
  for (const auto& [key, use] : edges)
    if ((use.forward == 2 && use.backward == 0) || (use.forward == 0 && use.backward == 2))
      throw Error(args.node().loc,
                  fmt::format("polyhedron(): faces {} and {} are wound against each other (both use the edge "
                              "from point {} to point {} the same way round), so it has no inside to weigh; "
                              "list every face's points clockwise seen from outside",
                              std::min(use.first_face, use.second_face), std::max(use.first_face, use.second_face),
                              key >> 32, key & 0xffffffffu));
  // OpenSCAD lists faces clockwise seen from outside, so a closed, well
  // wound polyhedron has a negative signed volume as listed. A positive one
  // is inside out: CGAL takes it as the solid it encloses (so does parity),
  // but openscad's STL of it alone weighs the negative volume.
  const bool closed = std::all_of(edges.begin(), edges.end(),
                                  [](const auto& e) { return e.second.forward == 1 && e.second.backward == 1; });
  if (closed && mesh_volume(vertices, triangles) > 0)
    warn(args.node().loc, "polyhedron(): its faces are wound inside out (OpenSCAD lists them clockwise seen "
                          "from outside): weighed as the solid they enclose, as CGAL takes it; openscad's "
                          "STL of it alone has the negative volume");
}

std::optional<Primitive> SceneBuilder::faceted_mesh(MeshData m) {
  if (m.triangles.empty()) return std::nullopt;
  return mesh_primitive(Mesh(std::move(m.vertices), std::move(m.triangles), std::move(m.face_of)));
}

Primitive SceneBuilder::mesh_primitive(Mesh mesh) {
  Primitive prim;
  prim.type = PrimitiveType::kMesh;
  prim.mesh = static_cast<uint32_t>(out_.tree.meshes.size());
  out_.tree.meshes.push_back(std::move(mesh));
  prim.local_box = out_.tree.meshes.back().bounds();
  out_.stats.open_edges += static_cast<int>(out_.tree.meshes.back().boundary_edges());
  return prim;
}

std::optional<Primitive> SceneBuilder::import_mesh(const Args& args) {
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

}  // namespace raycast::scene_building
