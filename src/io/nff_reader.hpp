// raycast — reader for Eric Haines' Neutral File Format (NFF), the format of
// the Standard Procedural Databases (SPD). Produces plain data only; turning
// it into a Scene is done elsewhere. Entity definitions follow NFF.TXT of the
// SPD distribution (also quoted in SPD's readnff.c).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "raycast/error.hpp"
#include "raycast/vec.hpp"

namespace raycast {

/// The "v" block: from, at, up, angle, hither, resolution, each on its own
/// line, all required (NFF.TXT). present is false when the file has no "v".
struct NffView {
  Vec3 from, at, up;
  double angle_deg = 0;  // full field of view, in (0, 180)
  double hither = 0;     // near clipping distance, > 0
  int width = 0, height = 0;
  bool present = false;
};

/// "f red green blue Kd Ks Shine T index_of_refraction". Only finiteness is
/// checked: SPD's own teapot writes an index of refraction of 0.
struct NffMaterial {
  Vec3 color;
  double kd = 0, ks = 0, shine = 0, transmittance = 0, ior = 1;
};

/// Used by primitives that come before any "f" (NFF.TXT defines none): white,
/// diffuse only, opaque. It is appended to NffScene::materials when the first
/// such primitive is read, so every material index is valid.
inline constexpr NffMaterial kNffDefaultMaterial{{1, 1, 1}, 1, 0, 0, 0, 1};

/// "l X Y Z [R G B]"
struct NffLight {
  Vec3 position;
  std::optional<Vec3> color;
};

/// "s x y z r", r > 0. NFF.TXT lets a negative radius mean "only the inside is
/// visible"; that is refused here (a solid modeller has no one-sided spheres).
struct NffSphere {
  Vec3 center;
  double radius = 0;
  uint32_t material = 0;  // index into NffScene::materials
  uint64_t line = 0;      // where its record starts
};

/// "c" then "base.x base.y base.z base_radius" and "apex.x apex.y apex.z
/// apex_radius" (NFF.TXT: on the two following lines; SPD's writer puts all
/// eight numbers on the "c" line: both are read). The surface has no end caps.
/// Negative values for both radii mean that only the inside is visible
/// (NFF.TXT): the radii are stored as their absolute values and inside_only
/// is set. Radii >= 0, not both 0; base and apex differ.
struct NffCone {
  Vec3 base;
  double base_radius = 0;
  Vec3 apex;
  double apex_radius = 0;
  bool inside_only = false;
  uint32_t material = 0;
  uint64_t line = 0;
};

/// "p N" then N lines "x y z", or "pp N" then N lines "x y z nx ny nz"
/// (a patch: normals has one non-zero normal per vertex; empty for "p").
/// N >= 3. Planarity and convexity are not checked (SPD's gears are concave).
struct NffPolygon {
  std::vector<Vec3> vertices;
  std::vector<Vec3> normals;
  uint32_t material = 0;
  uint64_t line = 0;
};

struct NffScene {
  NffView view;
  Vec3 background;  // NFF.TXT: black when there is no "b"
  bool has_background = false;
  std::vector<NffLight> lights;
  std::vector<NffMaterial> materials;
  std::vector<NffSphere> spheres;
  std::vector<NffCone> cones;
  std::vector<NffPolygon> polygons;
};

struct NffLimits {
  uint64_t max_bytes = uint64_t{1} << 30;  // the whole text
  /// Lights, materials and primitives, plus every polygon vertex.
  uint64_t max_objects = 50'000'000;
};

/// Parses NFF text. Throws raycast::Error at FILE:LINE:COLUMN (1-based, in
/// bytes) saying what was expected and what was found. Blank lines and "#"
/// comments (whole lines or after an entity's fields) are skipped anywhere.
NffScene parse_nff(std::string_view text, const std::string& file_name, const NffLimits& limits = {});

}  // namespace raycast
