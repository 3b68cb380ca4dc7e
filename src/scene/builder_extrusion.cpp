// OpenSCAD's 2-D objects under linear_extrude and rotate_extrude, made exact
// (scene/extrusion.hpp).
#include "scene/scene_builder.hpp"

namespace raycast::scene_building {

SceneBuilder::Scan SceneBuilder::scan_extrusion(const scad::Node& extrusion) const {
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
    } else if (is_3d(name)) {
      scan.solids.push_back(it.node);  // ignored, with a warning
      continue;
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

void SceneBuilder::extrusion(const Pending& p, const scad::Node& n, State state) {
  if (state.ext.kind != Extrusion::Kind::kNone) {  // a 3-D object in a 2-D subtree: the outer one warned
    add_build_node(p, BuildNode{CsgKind::kEmpty, true, 0, {}});
    return;
  }
  const bool linear = n.name == "linear_extrude";
  const Args args = linear ? Args(n, {"height", "center", "convexity", "twist", "slices", "scale", "segments",
                                      "file", "layer", "origin"})
                           : Args(n, {"angle", "convexity", "file", "layer", "origin"});
  args.number("convexity", 1);
  const Scan scan = scan_extrusion(n);
  for (auto it = scan.solids.rbegin(); it != scan.solids.rend(); ++it) {
    const scad::Node& solid = ast_.nodes[static_cast<size_t>(*it)];
    warn(solid.loc, fmt::format("{}() is a 3-D object under {}(), which takes 2-D objects: ignored, as "
                                "OpenSCAD ignores it",
                                solid.name, n.name));
  }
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

void SceneBuilder::wedge(const Pending& at, const scad::Node& n, const State& state, double angle) {
  const double a = std::fabs(angle) * std::numbers::pi / 180, flip = angle < 0 ? -1 : 1;
  auto half = [&](const Vec3& normal) {
    local_offset_ = Mat4::identity();
    last_facets_.clear();
    Primitive h;
    h.type = PrimitiveType::kHalfspace;
    h.params.halfspace = {{normal.x, normal.y, normal.z}, 0};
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

SceneBuilder::Loops SceneBuilder::leaf_outline(const scad::Node& n, const Affine2& frame) const {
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

double SceneBuilder::circle_radius(const Args& args) {
  double r = args.number("r", 1);
  check_size(r, args, "r");
  if (args.has("d")) r = args.number("d", 2) / 2;
  check_size(r, args, args.has("d") ? "d" : "r");
  return r;
}

std::pair<double, double> SceneBuilder::square_size(const Args& args) {
  double sx = 1, sy = 1;
  if (const Value* v = args.get("size")) {
    if (v->kind == Value::Kind::Number) {
      sx = sy = v->number;
    } else {
      if (v->kind != Value::Kind::Vector || v->items.size() != 2) args.fail(*v, "size", "a number or [x, y]");
      const Vec3 s = Args::vec3_of(args, *v, "size", true, 0);
      sx = s.x;
      sy = s.y;
    }
  }
  check_size(sx, args, "size");
  check_size(sy, args, "size");
  return {sx, sy};
}

uint32_t SceneBuilder::point_index(const Value& i, size_t count, const char* what, size_t which) {
  if (i.kind != Value::Kind::Number || i.number < 0 || i.number != std::floor(i.number) ||
      i.number >= static_cast<double>(count))
    throw Error(i.loc, fmt::format("{} {} has an index that is not a point number 0..{}", what, which,
                                   count == 0 ? 0 : count - 1));
  return static_cast<uint32_t>(i.number);
}

SceneBuilder::Loops SceneBuilder::polygon_loops(const Args& args) {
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

std::optional<Primitive> SceneBuilder::leaf_2d(const scad::Node& n, const Extrusion& ext) {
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
      prim.params.cylinder = {ext.height, r, r * ext.scale_x};
      const double rmax = std::max(prim.params.cylinder.r_bottom, prim.params.cylinder.r_top);
      prim.local_box = {{-rmax, -rmax, 0}, {rmax, rmax, ext.height}};
      local_offset_ = extruded_circle_frame(f, ext.scale_x, ext.height, ext.z0);
      return prim;
    }
    const double cx = ext.side * f.tx, rr = r * std::sqrt(std::fabs(f.det()));
    if (!faceted(args.facets()) && !linear && ext.fragments == 0 && f.is_similarity() && cx > -rr) {
      local_offset_ = Mat4::translate({0, 0, f.ty});
      if (cx == 0) {  // the half disc on the axis sweeps a ball
        prim.type = PrimitiveType::kSphere;
        prim.params.sphere.radius = rr;
        prim.local_box = {{-rr, -rr, -rr}, {rr, rr, rr}};
        return prim;
      }
      if (cx > 0) {
        // A torus: the circle's centre sweeps the major circle. Crossing
        // the axis (cx < r) it is a spindle torus, whose quartic's inside
        // is exactly the swept part of the disc at x >= 0.
        prim.type = PrimitiveType::kTorus;
        prim.params.torus = {cx, rr};
        const double e = cx + rr;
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
    prim.local_box = args.boolean("center", false) ? Box{{-sx / 2, -sy / 2, 0}, {sx / 2, sy / 2, ext.height}}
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

bool SceneBuilder::check_size(double x, const Args& args, std::string_view name) {
  if (x < 0) {
    const Value* v = args.get(name);
    throw Error(v ? v->loc : args.node().loc,
                fmt::format("{}(): '{}' must not be negative", args.node().name, name));
  }
  return x > 0;
}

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

}  // namespace raycast::scene_building
