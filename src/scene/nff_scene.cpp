// An NFF scene (Haines' SPD format) as a scene-language tree, built
// directly (no text in between: the SPD scenes hold thousands of spheres)
// and handed to the one scene builder: spheres and cones become solids in
// one union, polygons become surfaces, and the view, lights, background and
// materials become the scene's settings. Every node is located at the NFF
// record it comes from.
#include <algorithm>
#include <cmath>

#include "io/nff_reader.hpp"
#include "io/scad_parser.hpp"
#include "scene/scene_impl.hpp"

namespace raycast {

namespace {

// NFF asks for no ranges; raycast's colours and material factors are 0..1.
double unit(double x) { return std::clamp(x, 0.0, 1.0); }
Vec3 unit(const Vec3& c) { return {unit(c.x), unit(c.y), unit(c.z)}; }

// The nodes and arguments the scene-language parser would make of
// `name(arg = value, ...) { children }`.
class AstWriter {
 public:
  explicit AstWriter(const std::string& file) { ast_.file = std::make_shared<const std::string>(file); }

  // A new node, the last child of `parent` (-1: a top-level statement).
  int node(const char* name, int parent, uint64_t line) {
    const auto index = static_cast<int>(ast_.nodes.size());
    scad::Node& n = ast_.nodes.emplace_back();
    n.name = name;
    n.parent = parent;
    n.loc = loc(line);
    (parent < 0 ? ast_.roots : ast_.nodes[static_cast<size_t>(parent)].children).push_back(index);
    return index;
  }
  // An argument of node `node` (name "" for a positional one).
  void arg(int node, const char* name, scad::Value value) {
    value_loc(value, ast_.nodes[static_cast<size_t>(node)].loc);
    scad::Argument& a = ast_.nodes[static_cast<size_t>(node)].args.emplace_back();
    a.name = name;
    a.loc = value.loc;
    a.value = std::move(value);
  }

  static scad::Value number(double x) {
    scad::Value v;
    v.kind = scad::Value::Kind::Number;
    v.number = x;
    return v;
  }
  static scad::Value boolean(bool b) {
    scad::Value v;
    v.kind = scad::Value::Kind::Bool;
    v.boolean = b;
    return v;
  }
  static scad::Value vector(std::vector<scad::Value> items) {
    scad::Value v;
    v.kind = scad::Value::Kind::Vector;
    v.items = std::move(items);
    return v;
  }
  static scad::Value vec(const Vec3& p) { return vector({number(p.x), number(p.y), number(p.z)}); }

  // Room for `more` nodes: the tree is built in one go, and growing the
  // vector of a sphereflake's nodes moved each several times.
  void reserve(size_t more) { ast_.nodes.reserve(ast_.nodes.size() + more); }

  scad::Ast take() { return std::move(ast_); }

 private:
  scad::SourceLoc loc(uint64_t line) const {
    return {ast_.file.get(), static_cast<int>(std::min<uint64_t>(line, INT32_MAX)), line > 0 ? 1 : 0};
  }
  static void value_loc(scad::Value& v, const scad::SourceLoc& at) {
    v.loc = at;
    for (scad::Value& item : v.items) value_loc(item, at);
  }
  scad::Ast ast_;
};

// NFF's "f" in raycast's terms. NFF.TXT: Kd diffuse, Ks specular (also
// the reflected ray's weight in SPD's renderers; the POV-Ray exports write
// it as `reflection`), Shine the Phong power, T the transmitted ray's
// weight, then the index of refraction. NFF has no ambient term.
// SPD's teapot writes an index of refraction of 0 (meaning none).
int material(AstWriter& w, const NffMaterial& m) {
  const int n = w.node("material", -1, 0);
  w.arg(n, "color", AstWriter::vec(unit(m.color)));
  w.arg(n, "ambient", AstWriter::number(0));
  w.arg(n, "diffuse", AstWriter::number(unit(m.kd)));
  w.arg(n, "specular", AstWriter::number(unit(m.ks)));
  w.arg(n, "shininess", AstWriter::number(std::max(m.shine, 0.0)));
  w.arg(n, "reflect", AstWriter::number(unit(m.ks)));
  w.arg(n, "transmit", AstWriter::number(unit(m.transmittance)));
  w.arg(n, "ior", AstWriter::number(m.ior > 0 ? m.ior : 1));
  return n;
}

// A cylinder in a frame whose z axis runs from base to apex.
void cone(AstWriter& w, int parent, const NffCone& c) {
  const Vec3 axis = c.apex - c.base;
  const double h = length(axis);
  const Vec3 z = axis / h;
  const Vec3 helper = std::fabs(z.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  const Vec3 x = normalize(cross(helper, z)), y = cross(z, x);
  const int frame = w.node("multmatrix", parent, c.line);
  auto row = [](double a, double b, double d, double t) {
    return AstWriter::vector(
        {AstWriter::number(a), AstWriter::number(b), AstWriter::number(d), AstWriter::number(t)});
  };
  w.arg(frame, "m",
        AstWriter::vector(
            {row(x.x, y.x, z.x, c.base.x), row(x.y, y.y, z.y, c.base.y), row(x.z, y.z, z.z, c.base.z)}));
  const int cyl = w.node("cylinder", frame, c.line);
  w.arg(cyl, "h", AstWriter::number(h));
  w.arg(cyl, "r1", AstWriter::number(c.base_radius));
  w.arg(cyl, "r2", AstWriter::number(c.apex_radius));
}

}  // namespace

scad::Ast nff_to_ast(const NffScene& nff, const std::string& file_name) {
  AstWriter w(file_name);
  w.arg(w.node("background", -1, 0), "color", AstWriter::vec(unit(nff.background)));
  if (nff.view.present) {
    const int cam = w.node("camera", -1, 0);
    w.arg(cam, "eye", AstWriter::vec(nff.view.from));
    w.arg(cam, "center", AstWriter::vec(nff.view.at));
    w.arg(cam, "up", AstWriter::vec(nff.view.up));
    w.arg(cam, "fov", AstWriter::number(nff.view.angle_deg));
  }
  // SPD's renderers give each light 1/sqrt(number of lights) (its POV-Ray
  // exports write that colour), so more lights do not burn the picture out.
  const double intensity = nff.lights.empty() ? 1 : 1 / std::sqrt(static_cast<double>(nff.lights.size()));
  for (const NffLight& l : nff.lights) {
    const int light = w.node("light", -1, 0);
    w.arg(light, "position", AstWriter::vec(l.position));
    w.arg(light, "color", AstWriter::vec(unit(l.color.value_or(Vec3{1, 1, 1}))));
    w.arg(light, "intensity", AstWriter::number(intensity));
  }
  // One material block per NFF material that something uses, holding its
  // spheres and cones and one surface of all its polygons.
  const size_t count = nff.materials.size();
  std::vector<bool> used(count, false);
  for (const NffSphere& s : nff.spheres) used[s.material] = true;
  for (const NffCone& c : nff.cones) used[c.material] = true;
  for (const NffPolygon& p : nff.polygons) used[p.material] = true;
  std::vector<int> block(count, -1);
  // A block and a surface per material, two nodes per sphere and per cone.
  w.reserve(2 * count + 2 * nff.spheres.size() + 2 * nff.cones.size());
  for (size_t m = 0; m < count; ++m)
    if (used[m]) block[m] = material(w, nff.materials[m]);
  for (const NffSphere& s : nff.spheres) {
    const int move = w.node("translate", block[s.material], s.line);
    w.arg(move, "", AstWriter::vec(s.center));
    w.arg(w.node("sphere", move, s.line), "r", AstWriter::number(s.radius));
  }
  for (const NffCone& c : nff.cones) cone(w, block[c.material], c);
  for (size_t m = 0; m < count; ++m) {
    std::vector<scad::Value> points, faces;
    uint64_t first_line = 0;
    for (const NffPolygon& p : nff.polygons) {
      if (p.material != m) continue;
      if (faces.empty()) first_line = p.line;
      std::vector<scad::Value> face;
      for (const Vec3& v : p.vertices) {
        face.push_back(AstWriter::number(static_cast<double>(points.size())));
        points.push_back(AstWriter::vec(v));
      }
      faces.push_back(AstWriter::vector(std::move(face)));
    }
    if (faces.empty()) continue;
    const int surface = w.node("polyhedron", block[m], first_line);
    w.arg(surface, "points", AstWriter::vector(std::move(points)));
    w.arg(surface, "faces", AstWriter::vector(std::move(faces)));
    w.arg(surface, "surface", AstWriter::boolean(true));
  }
  return w.take();
}

std::shared_ptr<Scene::Impl> build_nff_scene(std::string text, const std::string& file_name) {
  // Each stage's input freed before the next allocates (the text, then the
  // records): the later stages reuse its memory instead of fresh pages.
  NffScene nff = parse_nff(text, file_name);
  std::string().swap(text);  // (a move assignment from an empty string keeps the buffer)
  scad::Ast ast = nff_to_ast(nff, file_name);
  nff = NffScene{};
  return build_scene(std::move(ast));
}

}  // namespace raycast
