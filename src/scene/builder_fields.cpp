// Field nodes (issue 22): rounded_cube, capsule, ellipsoid,
// rounded_cylinder, gyroid, the smooth blends, round, shell, twist and
// bend. A field node's whole subtree (its field children, the analytic
// primitives as fields, transforms, unions, intersections and differences)
// is compiled into one tape (geometry/field/distance.hpp) and becomes one
// implicit primitive, cast like any other (geometry/primitives/implicit).
#include "geometry/field/distance.hpp"
#include "geometry/field/expression.hpp"
#include "scene/scene_builder.hpp"

namespace raycast::scene_building {

namespace {
constexpr int kMaxFieldDepth = 64;  // the compile recurses over the field's subtree
}  // namespace

bool SceneBuilder::is_field_node(std::string_view name) {
  static constexpr std::string_view kFields[] = {
      "rounded_cube",        "capsule", "ellipsoid", "rounded_cylinder", "gyroid", "smooth_union",
      "smooth_difference", "smooth_intersection", "round", "shell", "twist", "bend"};
  return std::find(std::begin(kFields), std::end(kFields), name) != std::end(kFields);
}

std::optional<Primitive> SceneBuilder::field_primitive(int ast_node) {
  local_offset_ = Mat4::identity();
  last_facets_.clear();
  field::Tape tape;
  field::Emitter e(tape);
  const FieldPart part = compile_field(ast_node, e, {tape.x(), tape.y(), tape.z()}, -1, 0);
  tape.finish(part.reg);
  tape.set_lipschitz(part.lip);
  const scad::Node& n = ast_.nodes[static_cast<size_t>(ast_node)];
  if (tape.too_long())
    throw Error(n.loc, fmt::format("{}(): the field compiles to {} operations, more than the {} allowed", n.name,
                                   tape.size(), field::Tape::kMaxLength));
  if (part.box.empty()) return std::nullopt;
  Primitive prim;
  prim.type = PrimitiveType::kImplicit;
  // Padded, so that a surface lying on its box (a rounded cube's faces)
  // is crossed inside it and named as the surface.
  Box box = part.box;
  if (box.bounded()) {
    const Vec3 pad = (box.hi - box.lo) * 1e-6 + Vec3{1e-12, 1e-12, 1e-12};
    box = {box.lo - pad, box.hi + pad};
  }
  prim.local_box = box;
  tape.bound_cells(box.lo, box.hi);
  prim.mesh = static_cast<uint32_t>(out_.tree.fields.size());
  out_.tree.fields.push_back(std::move(tape));
  return prim;
}

SceneBuilder::FieldPart SceneBuilder::compile_field(int ast_node, field::Emitter& e, const field::Point& p,
                                                    int parent, int depth) {
  const scad::Node& n = ast_.nodes[static_cast<size_t>(ast_node)];
  const std::string_view name = n.name;
  if (depth > kMaxFieldDepth)
    throw Error(n.loc, fmt::format("{}(): fields nest more than {} deep", name, kMaxFieldDepth));
  ++out_.stats.nodes[n.name];
  auto children = [&](const field::Point& q, bool smooth_ok) {
    std::vector<FieldPart> parts;
    for (int c : n.children) {
      if (is_disabled(ast_.nodes[static_cast<size_t>(c)])) continue;
      parts.push_back(compile_field(c, e, q, ast_node, depth + 1));
    }
    (void)smooth_ok;
    if (parts.empty()) throw Error(n.loc, fmt::format("{}() has no field children", name));
    return parts;
  };
  auto union_of = [&](const std::vector<FieldPart>& parts, double r) {
    // min and the smooth minimum are Lipschitz with the largest of their
    // operands' constants: the smooth minimum's partial derivatives are
    // weights in [0, 1] that sum to 1.
    FieldPart out = parts[0];
    for (size_t i = 1; i < parts.size(); ++i) {
      out.reg = field::smooth_union(e, out.reg, parts[i].reg, r);
      out.box = merge(out.box, parts[i].box);
      out.lip = std::max(out.lip, parts[i].lip);
    }
    if (r > 0 && parts.size() > 1 && out.box.bounded()) {
      const Vec3 pad{r / 4, r / 4, r / 4};  // smin reaches at most r/4 past the union
      out.box = {out.box.lo - pad, out.box.hi + pad};
    }
    return out;
  };
  auto no_children = [&] {
    if (!n.children.empty()) throw Error(n.loc, fmt::format("{}() is a field shape and takes no children", name));
  };
  // Where an argument's error points: at the argument when given, else at the node.
  auto at = [&](const Args& args, std::string_view arg) {
    const Value* given = args.get(arg);
    return given ? given->loc : n.loc;
  };
  auto positive = [&](const Args& args, std::string_view arg, double fallback) {
    const double v = args.number(arg, fallback);
    if (!(v > 0) || !std::isfinite(v))
      throw Error(at(args, arg), fmt::format("{}(): '{}' must be a positive number", name, arg));
    return v;
  };
  auto not_negative = [&](const Args& args, std::string_view arg) {
    const double v = args.number(arg, 0);
    if (!(v >= 0) || !std::isfinite(v))
      throw Error(at(args, arg), fmt::format("{}(): '{}' must not be negative", name, arg));
    return v;
  };

  // ---- Wrappers ----
  if (is_transform(name)) {
    const Mat4 m = checked(transform_of(n), n);
    const field::Point q = e.affine(*m.inverse(), p);
    FieldPart part = union_of(children(q, true), 0);
    part.box = part.box.bounded() ? transform_box(m, part.box) : Box::everything();
    part.lip *= field::largest_singular_value(*m.inverse());
    return part;
  }
  if (name == "union" || name == "group") return union_of(children(p, true), 0);
  if (name == "intersection" || name == "difference") {
    const std::vector<FieldPart> parts = children(p, true);
    FieldPart out = parts[0];
    for (size_t i = 1; i < parts.size(); ++i) {
      out.lip = std::max(out.lip, parts[i].lip);  // max and -: as min
      if (name == "intersection") {
        out.reg = e.max(out.reg, parts[i].reg);
        out.box = intersect(out.box, parts[i].box);
      } else {
        out.reg = e.max(out.reg, e.neg(parts[i].reg));
      }
    }
    return out;
  }
  // ---- Operations on fields ----
  if (name == "smooth_union" || name == "smooth_intersection" || name == "smooth_difference") {
    const Args args(n, {"r"});
    const double r = not_negative(args, "r");
    const std::vector<FieldPart> parts = children(p, true);
    if (name == "smooth_union") return union_of(parts, r);
    FieldPart out = parts[0];
    for (size_t i = 1; i < parts.size(); ++i) {
      out.lip = std::max(out.lip, parts[i].lip);  // the smooth minimum of negated fields
      if (name == "smooth_intersection") {
        out.reg = field::smooth_intersection(e, out.reg, parts[i].reg, r);
        out.box = intersect(out.box, parts[i].box);
      } else {
        out.reg = field::smooth_difference(e, out.reg, parts[i].reg, r);
      }
    }
    return out;
  }
  if (name == "round" || name == "shell") {
    const Args args(n, {name == "round" ? "r" : "t"});
    const double r = name == "round" ? not_negative(args, "r") : positive(args, "t", 1);
    FieldPart out = union_of(children(p, true), 0);
    out.reg = name == "round" ? e.sub(out.reg, e.c(r)) : e.sub(e.abs(out.reg), e.c(r / 2));
    const double pad = name == "round" ? r : r / 2;
    if (out.box.bounded()) out.box = {out.box.lo - Vec3{pad, pad, pad}, out.box.hi + Vec3{pad, pad, pad}};
    return out;
  }
  if (name == "twist") {
    const Args args(n, {"degrees_per_unit"});
    const double k = args.number("degrees_per_unit", 0);
    if (!std::isfinite(k)) throw Error(n.loc, "twist(): 'degrees_per_unit' must be a finite number");
    FieldPart out = union_of(children(field::twist(e, p, k), true), 0);
    out.lip = std::numeric_limits<double>::infinity();  // the twist stretches space without bound
    if (out.box.bounded()) {  // every turn about z of the child's box
      double rho = 0;
      for (double x : {out.box.lo.x, out.box.hi.x})
        for (double y : {out.box.lo.y, out.box.hi.y}) rho = std::max(rho, std::hypot(x, y));
      out.box = {{-rho, -rho, out.box.lo.z}, {rho, rho, out.box.hi.z}};
    }
    return out;
  }
  if (name == "bend") {
    const Args args(n, {"radius"});
    const double radius = args.number("radius", 0);
    if (!(std::fabs(radius) > 0) || !std::isfinite(radius))
      throw Error(at(args, "radius"), "bend(): 'radius' must be a non-zero number");
    FieldPart out = union_of(children(field::bend(e, p, radius), true), 0);
    out.lip = std::numeric_limits<double>::infinity();  // the bend stretches space away from its axis
    if (out.box.bounded()) {
      // The child's z in [z0, z1] is at rho = |radius - z| from the bend's axis.
      const double rho = std::max(std::fabs(radius - out.box.lo.z), std::fabs(radius - out.box.hi.z));
      out.box = {{-rho, out.box.lo.y, radius - rho}, {rho, out.box.hi.y, radius + rho}};
    }
    return out;
  }
  // ---- Field shapes ----
  if (name == "rounded_cube") {
    no_children();
    const Args args(n, {"size", "r", "center"});
    const KindArgs kargs(args, [](double) { return std::nullopt; });
    const Vec3 size = kargs.size3("size").value_or(Vec3{1, 1, 1});
    if (!(size.x > 0 && size.y > 0 && size.z > 0)) throw Error(n.loc, "rounded_cube(): 'size' must be positive");
    const double r = not_negative(args, "r");
    if (r > 0.5 * std::min({size.x, size.y, size.z}))
      throw Error(args.get("r")->loc, "rounded_cube(): 'r' must be at most half the smallest side");
    const bool center = args.boolean("center", false);
    return {field::rounded_box(e, p, size, r, center), center ? Box{size * -0.5, size * 0.5} : Box{{0, 0, 0}, size},
            1};
  }
  if (name == "capsule") {
    no_children();
    const Args args(n, {"a", "b", "r"});
    const Vec3 a = args.vec3("a", false).value_or(Vec3{0, 0, 0}), b = args.vec3("b", false).value_or(Vec3{0, 0, 1});
    const double r = positive(args, "r", 1);
    const Vec3 pad{r, r, r};
    return {field::capsule(e, p, a, b, r), Box{vmin(a, b) - pad, vmax(a, b) + pad}, 1};
  }
  if (name == "ellipsoid") {
    no_children();
    const Args args(n, {"radii"});
    const Vec3 radii = args.vec3("radii", false).value_or(Vec3{1, 1, 1});
    if (!(radii.x > 0 && radii.y > 0 && radii.z > 0))
      throw Error(n.loc, "ellipsoid(): 'radii' must be positive");
    return {field::ellipsoid(e, p, radii), Box{radii * -1, radii}};
  }
  if (name == "rounded_cylinder") {
    no_children();
    const Args args(n, {"r", "h", "rounding", "center"});
    const double r = positive(args, "r", 1), h = positive(args, "h", 1), rounding = not_negative(args, "rounding");
    if (rounding > std::min(r, h / 2))
      throw Error(args.get("rounding")->loc, "rounded_cylinder(): 'rounding' must be at most r and h/2");
    const bool center = args.boolean("center", false);
    const double z0 = center ? -h / 2 : 0;
    return {field::rounded_cylinder(e, p, r, h, rounding, center), Box{{-r, -r, z0}, {r, r, z0 + h}}, 1};
  }
  if (name == "gyroid") {
    no_children();
    const Args args(n, {"period", "thickness", "bounds"});
    const KindArgs kargs(args, [](double) { return std::nullopt; });
    const double period = positive(args, "period", 1), thickness = positive(args, "thickness", 0.1);
    Box box = Box::everything();
    if (const auto b = kargs.corners("bounds")) box = {b->first, b->second};
    field::Reg reg = field::gyroid(e, p, period, thickness);
    if (box.bounded()) reg = e.max(reg, field::box(e, p, box.lo, box.hi));
    return {reg, box};
  }
  if (name == "implicit") {
    no_children();
    const Args args(n, ImplicitShape::kArguments);
    const KindArgs kargs(args, [](double) { return std::nullopt; });
    MadePrimitive made = ImplicitShape::make(kargs);  // checks f and bounds
    const Box box = made.prim.local_box;
    const field::Reg f = field::emit_expression(args.string("f", ""), e.tape(), p[0], p[1], p[2]);
    return {e.max(f, field::box(e, p, box.lo, box.hi)), box};
  }
  // ---- The analytic primitives, through their distances ----
  if (name == "sphere" || name == "cube" || name == "cylinder" || name == "torus") {
    no_children();
    std::optional<MadePrimitive> made;
    for_each_kind([&](auto kind) {
      using Kind = decltype(kind);
      if constexpr (Kind::kHasNode) {
        if (made || name != Kind::kName) return;
        const Args args(n, Kind::kArguments);
        made = Kind::make(KindArgs(args, [](double) { return std::nullopt; }));
      }
    });
    if (!made || made->what != MadePrimitive::What::kPrimitive) return {e.c(1), Box{}, 0};  // empty (a zero size)
    const Primitive& prim = made->prim;
    const field::Point q = e.affine(*made->local_offset.inverse(), p);
    const Box box = transform_box(made->local_offset, prim.local_box);
    // Their distances are exact or (a cone's) bounds of Lipschitz constant 1, in their own frame.
    const double lip = field::largest_singular_value(*made->local_offset.inverse());
    switch (prim.type) {
      case PrimitiveType::kSphere:
        return {field::sphere(e, q, prim.params.sphere.radius), box, lip};
      case PrimitiveType::kBlock:
        return {field::box(e, q, prim.local_box.lo, prim.local_box.hi), box, lip};
      case PrimitiveType::kCylinder:
        return {field::cone(e, q, prim.params.cylinder.r_bottom, prim.params.cylinder.r_top,
                            prim.params.cylinder.height),
                box, lip};
      case PrimitiveType::kTorus:
        return {field::torus(e, q, prim.params.torus.major, prim.params.torus.minor), box, lip};
      default:
        break;
    }
  }
  const std::string_view above =
      parent >= 0 ? std::string_view(ast_.nodes[static_cast<size_t>(parent)].name) : std::string_view("a field");
  throw Error(n.loc, fmt::format("{}() under {}() is not a field (fields are the field nodes, implicit(), sphere, "
                                 "cube, cylinder, torus, transforms, union, intersection and difference)",
                                 name, above));
}

}  // namespace raycast::scene_building
