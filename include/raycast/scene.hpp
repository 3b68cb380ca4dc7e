// raycast — the embeddable library: load a CSG scene, cast rays at it.
//
// A Scene is immutable once loaded and safe to query from many threads at
// once. Every query takes a ray o + t·dir; t is in units of |dir| (a unit
// direction gives distances).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <span>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "raycast/error.hpp"
#include "raycast/vec.hpp"

namespace raycast {

/// A ray o + t·dir for t in [t_min, t_max].
struct Ray {
  Vec3 origin;
  Vec3 dir;
  double t_min = 0;
  double t_max = std::numeric_limits<double>::infinity();
};

/// One end of a segment. primitive == -1 means the end is not a surface
/// crossing: the ray started (or stopped) inside the solid at t_min (t_max).
struct SurfacePoint {
  double t = 0;
  int primitive = -1;
  int face = -1;
  Vec3 point;   // world coordinates
  Vec3 normal;  // world, unit, pointing out of the solid (zero when primitive == -1)
};

/// An interval of the ray inside the solid (Roth's t[i], t[i+1] with S[i],
/// S[i+1]). material is the material of the primitive entered.
struct Segment {
  SurfacePoint in;
  SurfacePoint out;
  int material = 0;
};

/// The first point where a ray enters the solid.
struct Hit {
  bool hit = false;
  SurfacePoint surface;
  int material = 0;
};

struct Color {
  double r = 1, g = 1, b = 1, a = 1;
};

/// Surface and mass properties (the scene language's material(...) node).
struct Material {
  std::string name;                  // "" for the default material
  Color color{0.98, 0.84, 0.36, 1};  // OpenSCAD's default face colour
  double ambient = 0.1, diffuse = 0.7, specular = 0.3, shininess = 40;
  double reflect = 0, transmit = 0, ior = 1;
  double density = 1;
};

struct Light {
  bool directional = false;
  Vec3 position;   // point lights
  Vec3 direction;  // directional lights: the direction the light travels
  Color color;
  double intensity = 1;
};

struct Camera {
  bool present = false;  // false: the scene had no camera(...) node
  Vec3 eye{10, -10, 10}, center{0, 0, 0}, up{0, 0, 1};
  double fov = 45;  // vertical field of view, degrees (perspective)
  bool orthographic = false;
  double height = 10;  // full view height in world units (orthographic)
};

/// Where a primitive came from, for reports.
struct PrimitiveInfo {
  std::string type;  // "cube", "sphere", ...
  std::string path;  // node path from the root, e.g. "union/difference[0]/cube[1]"
  FileLoc loc;
  int material = 0;
  int region = 0;                        // index of the top-level object it belongs to
  std::map<std::string, double> facets;  // $fn, $fa, $fs as written
  bool background = false;               // under OpenSCAD's '%': drawn, not part of the solid
};

struct Bounds {
  Vec3 lo, hi;
  bool empty = true;
  bool bounded = true;  // false when the solid is infinite (a bare half-space)
};

struct SceneStats {
  std::map<std::string, int> nodes;       // scene-language nodes by name
  std::map<std::string, int> primitives;  // primitives by type
  int csg_nodes = 0;                      // nodes of the simplified CSG tree
  int depth = 0;                          // depth of the scene-language tree
  int csg_depth = 0;                      // depth of the simplified CSG tree
  int open_edges = 0;       // polyhedron edges not shared by an even number of faces: holes in a mesh
  double bvh_build_ms = 0;  // building every hierarchy: mesh triangles, union children, the root union
  int openscad_meshes = 0;  // subtrees that cannot be exact (hull, text, ...), meshed by openscad
};

/// How round primitives (sphere, cylinder, circle, rotate_extrude) are cast.
enum class Facets {
  kAuto,      // round, except where an explicit $fn from 3 to kMaxAutoFacets asks for a polygon (a hex nut)
  kExact,     // always round
  kOpenscad,  // faceted exactly as OpenSCAD 2021.01 meshes them ($fn/$fa/$fs), so volumes match its mesh
};
/// `--facets auto` facets a primitive whose $fn is at most this.
inline constexpr int kMaxAutoFacets = 12;

struct LoadOptions {
  Facets facets = Facets::kAuto;
  std::vector<std::string> defines;  // NAME=VALUE for a .scad model, passed to openscad as -D
  /// Replace the background and the default material's colour (what has no
  /// color() or material()), as OpenSCAD's --colorscheme does.
  std::optional<Color> background, default_color;
  /// OpenSCAD is lenient: it ignores a 2-D object in a 3-D scene, skips a
  /// transform that is not finite or flattens space, a primitive of size 0,
  /// and so on, with a warning. raycast does the same (Scene::warnings());
  /// strict makes each of them an Error (--strict, --hardwarnings).
  bool strict = false;
};

class Scene {
 public:
  /// Loads a scene file. Throws raycast::Error (file, line, column, message)
  /// for every bad input.
  static Scene load_file(const std::string& path);
  /// The same with options; `defines` are allowed only for a .scad model.
  static Scene load_file(const std::string& path, const LoadOptions& options);
  /// Loads an OpenSCAD program (.scad) by running `openscad -o TMP.csg`
  /// with each NAME=VALUE of `defines` as `-D`; load_file does the same for
  /// a .scad with no definitions. Throws raycast::Error when openscad is not
  /// installed or rejects the program (with its messages).
  static Scene load_openscad(const std::string& path, const std::vector<std::string>& defines = {});
  /// Loads a scene from text; `name` is used in error messages.
  static Scene from_string(std::string_view text, const std::string& name = "<string>");
  static Scene from_string(std::string_view text, const std::string& name, const LoadOptions& options);

  /// The first entry into the solid along the ray, with its normal.
  Hit first_hit(const Ray& ray) const;
  /// Every segment of the ray inside the solid, in order.
  std::vector<Segment> segments(const Ray& ray) const;

  /// Batch queries, spread over all cores. hits.size() must equal rays.size().
  void first_hits(std::span<const Ray> rays, std::span<Hit> hits) const;
  /// Segments of every ray, flattened: ray i's segments are
  /// segments[offsets[i] .. offsets[i+1]). offsets gets rays.size() + 1 entries.
  void segments(std::span<const Ray> rays, std::vector<Segment>& segments,
                std::vector<size_t>& offsets) const;

  Bounds bounds() const;
  /// The box OpenSCAD 2021.01's preview frames with --viewall and
  /// --autocenter: the union of the boxes of every primitive that is not
  /// subtracted (not a later operand of an odd number of differences),
  /// '%' background ones included. Every operand of an intersection is in
  /// it whole, so it can be larger than bounds().
  Bounds preview_bounds() const;
  SceneStats stats() const;
  int primitive_count() const;
  const PrimitiveInfo& primitive(int index) const;
  /// The name of a face of a primitive ("side", "+x", "polygon 3", ...).
  std::string face_name(int primitive, int face) const;
  const std::vector<Material>& materials() const;
  const std::vector<Light>& lights() const;
  const Camera& camera() const;
  const Color& background() const;
  /// Names of the top-level objects (regions), in order.
  const std::vector<std::string>& regions() const;
  /// What loading skipped or ignored as OpenSCAD does, each
  /// "FILE:LINE:COL: message" (LoadOptions::strict makes each an Error).
  const std::vector<std::string>& warnings() const;

  struct Impl;
  explicit Scene(std::shared_ptr<const Impl> impl);
  const Impl& impl() const { return *impl_; }

 private:
  std::shared_ptr<const Impl> impl_;
};

}  // namespace raycast
