// What every primitive kind (geometry/primitives/*) provides, and the small
// types they share. A kind is a struct of static functions with a nested
// Params struct; geometry/primitive.hpp lists the kinds and dispatches.
//
//   struct FooShape : KindDefaults<FooShape> {
//     struct Params { ... };                    // named fields, trivially copyable
//     static constexpr std::string_view kName;  // its name ("cube"); its scene-language node if kHasNode
//     static constexpr bool kHasNode;           // made by a node of that name, through make()
//     static constexpr std::array<std::string_view, N> kArguments;  // that node's parameters, in order
//     static MadePrimitive make(const PrimitiveArgs&);  // from that node's arguments
//     static std::string face_name(uint32_t face);     // "side", "+x", ...
//     static void intersect(const Primitive&, uint32_t id, PrimitiveShapes, const Vec3& o,
//                           const Vec3& d, double t0, double t1, const SpanTolerance&, SpanList&);
//                                               // every span of the LOCAL ray in [t0, t1]
//     static Vec3 normal(const Primitive&, PrimitiveShapes, uint32_t face, const Vec3& world_p);
//                                               // outward, unit, in the WORLD frame
//     static bool contains(const Primitive&, PrimitiveShapes, const Vec3& local_p);  // strictly inside
//     static Uv uv(const Primitive&, PrimitiveShapes, uint32_t face, const Vec3& local_p);
//   optional (KindDefaults has them):
//     static bool planar_face(const Primitive&, PrimitiveShapes, uint32_t face);    // false
//     static uint32_t visible_face(const Primitive&, PrimitiveShapes, uint32_t face);  // face
//     static std::string visible_face_name(const Primitive&, PrimitiveShapes, uint32_t face);
//     static constexpr bool kTessellated;       // false
//     static Box world_bounds(const Primitive&);  // the local box under the transform
//   };
#pragma once

#include <fmt/format.h>

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "geometry/field/tape.hpp"
#include "geometry/mesh.hpp"
#include "geometry/openscad_facets.hpp"
#include "geometry/primitives/revolve_profile.hpp"
#include "math/box.hpp"
#include "math/transform.hpp"
#include "math/vec.hpp"
#include "spans/span_list.hpp"

namespace raycast {

struct Primitive;

/// Surface texture coordinates.
struct Uv {
  double u = 0, v = 0;
};

/// The shared shape data that primitives refer to by index (Primitive::mesh):
/// the meshes of kMesh, the profiles of kRevolve and the field tapes of kImplicit. Two spans, cheap to pass
/// by value; a CsgTree gives its own with CsgTree::shapes() (pass that, never
/// the tree's meshes alone: a revolve would find no profile and be empty).
struct PrimitiveShapes {
  std::span<const Mesh> meshes;
  std::span<const RevolveProfile> profiles;
  std::span<const field::Tape> fields;

  PrimitiveShapes() = default;
  explicit PrimitiveShapes(const std::vector<Mesh>& m) : meshes(m) {}
  PrimitiveShapes(const std::vector<Mesh>& m, const std::vector<RevolveProfile>& p)
      : meshes(m), profiles(p) {}
  PrimitiveShapes(const std::vector<Mesh>& m, const std::vector<RevolveProfile>& p,
                  const std::vector<field::Tape>& f)
      : meshes(m), profiles(p), fields(f) {}
};

/// The world direction of the infinitesimal move that decides rays lying in
/// a face plane (Primitive::nudge; no component zero, no two alike, so no
/// axis-aligned face is left undecided).
inline constexpr Vec3 kWorldNudge{0.5773502691896258, 0.4472135954999579, 0.6830127018922193};

/// Whether a ray lying in the plane coordinate == bound of the local frame,
/// moved along `nudge`, lies on the inside of a lower (lo) or upper bound.
inline bool nudged_inside(double nudge, bool lower_bound) { return lower_bound ? nudge > 0 : nudge < 0; }

/// A node's arguments as a kind's factory reads them. The scene builder
/// implements it over the scene language (scene/); its errors carry the
/// argument's file, line and column. Not on the per-ray path.
class PrimitiveArgs {
 public:
  /// The node's name ("sphere"), for messages.
  virtual std::string_view node_name() const = 0;
  virtual bool has(std::string_view name) const = 0;
  /// A number; `fallback` when not given; an error when it is not a number.
  virtual double number(std::string_view name, double fallback) const = 0;
  /// true/false (or a number, as OpenSCAD takes it).
  virtual bool boolean(std::string_view name, bool fallback) const = 0;
  /// A vector of 3 numbers (or 2 with z = 0 when allow2); nullopt when not given.
  virtual std::optional<Vec3> vec3(std::string_view name, bool allow2) const = 0;
  /// A size: a number n (n, n, n) or a vector of 3 numbers; nullopt when not given.
  virtual std::optional<Vec3> size3(std::string_view name) const = 0;
  /// Exactly `count` numbers; nullopt when not given.
  virtual std::optional<std::vector<double>> numbers(std::string_view name, size_t count) const = 0;
  /// Two corner points [[x, y, z], [x, y, z]]; nullopt when not given.
  virtual std::optional<std::pair<Vec3, Vec3>> corners(std::string_view name) const = 0;
  /// A string; nullopt when not given; an error when it is not a string.
  virtual std::optional<std::string> string(std::string_view name) const = 0;
  /// Throws raycast::Error at byte `offset` of the string argument `name`
  /// (its line and column in the scene file): "<node>(): '<name>': <message>".
  [[noreturn]] virtual void fail_in_string(std::string_view name, size_t offset,
                                           std::string_view message) const = 0;
  /// Throws raycast::Error at the argument `name` when it was given, else at
  /// the node: "<node>(): <message>".
  [[noreturn]] virtual void fail(std::string_view name, std::string_view message) const = 0;
  /// A size must not be negative (an error naming it); true when it is > 0.
  bool check_size(double x, std::string_view name) const {
    if (x < 0) fail(name, fmt::format("'{}' must not be negative", name));
    return x > 0;
  }
  /// When this node is to be faceted as OpenSCAD meshes it ($fn/$fa/$fs and
  /// --facets), the number of fragments for a circle of radius r; else nullopt.
  virtual std::optional<int> facet_fragments(double r) const = 0;

 protected:
  ~PrimitiveArgs() = default;
};

/// What a node's arguments make (geometry/primitive.hpp).
struct MadePrimitive;

/// The parts most kinds have alike; a kind overrides one by declaring it.
template <class Kind>
struct KindDefaults {
  /// Its faces are facets of a tessellated smooth surface: edges draws no
  /// crease between two of them meeting at less than the crease angle.
  static constexpr bool kTessellated = false;
  static bool planar_face(const Primitive&, PrimitiveShapes, uint32_t) { return false; }
  static uint32_t visible_face(const Primitive&, PrimitiveShapes, uint32_t face) { return face; }
  static std::string visible_face_name(const Primitive&, PrimitiveShapes, uint32_t face) {
    return Kind::face_name(face);
  }
  /// World bounds (defined in geometry/primitive.hpp, where Primitive is whole).
  static Box world_bounds(const Primitive& prim);
};

}  // namespace raycast
