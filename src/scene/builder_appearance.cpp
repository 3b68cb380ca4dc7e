// Appearance and settings: materials, colours (names, hex strings), surface
// patterns and textures, camera, lights and background.
#include "scene/scene_builder.hpp"

namespace raycast::scene_building {

uint32_t SceneBuilder::add_material(Material m, const Texture& tex) {
  out_.materials.push_back(std::move(m));
  out_.textures.push_back(tex);
  return static_cast<uint32_t>(out_.materials.size() - 1);
}

Color SceneBuilder::color_argument(const Args& args, std::string_view name, Color fallback) const {
  const Value* v = args.get(name);
  if (!v) return fallback;
  if (v->kind == Value::Kind::String) return parse_color_string(*v);
  if (v->kind == Value::Kind::Vector && (v->items.size() == 3 || v->items.size() == 4)) {
    double c[4] = {1, 1, 1, 1};
    for (size_t i = 0; i < v->items.size(); ++i) {
      if (v->items[i].kind != Value::Kind::Number)
        args.fail(*v, name, "a colour name, \"#rrggbb\" or [r, g, b, a]");
      c[i] = v->items[i].number;
      if (!(c[i] >= 0 && c[i] <= 1)) {
        // OpenSCAD: "color() expects numbers between 0.0 and 1.0", and goes on.
        const double taken = std::isnan(c[i]) ? 1.0 : std::clamp(c[i], 0.0, 1.0);
        warn(v->items[i].loc, fmt::format("{}(): colour component {:g} is outside [0, 1]: taken as {:g}",
                                          args.node().name, c[i], taken));
        c[i] = taken;
      }
    }
    return {c[0], c[1], c[2], c[3]};
  }
  args.fail(*v, name, "a colour name, \"#rrggbb\" or [r, g, b, a]");
  return fallback;  // not reached: fail() throws (cppcheck does not follow the [[noreturn]] here)
}

Color SceneBuilder::parse_color_string(const Value& v) {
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

Material SceneBuilder::material(const Args& args, const Material& base) const {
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

Texture SceneBuilder::texture(const Args& args, const Texture& base) {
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

void SceneBuilder::scene_setting(const scad::Node& n, const State& state) {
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
      throw Error(args.get("projection")->loc, "camera(): 'projection' must be \"perspective\" or \"ortho\"");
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
      throw Error(n.loc,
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
    if (l.intensity < 0) throw Error(args.get("intensity")->loc, "light(): 'intensity' must not be negative");
    out_.lights.push_back(l);
  } else {
    Args args(n, {"color"});
    if (has_background_) throw Error(n.loc, "background(): the scene already has a background");
    has_background_ = true;
    out_.background = color_argument(args, "color", out_.background);
  }
}

}  // namespace raycast::scene_building
