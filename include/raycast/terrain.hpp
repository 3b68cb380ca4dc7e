// raycast — terrain from height maps: NovaLogic Comanche's Voxel Space
// column renderer, and an exact ray caster against the bilinear height field
// (`raycast terrain`, docs/terrain.md).
//
// Coordinates (../shared/CONVENTIONS.md): right-handed, Z up, metres. Height
// sample (i, j) — column i, row j of the image, row 0 at the top — stands at
// x = i · cell_x (east), y = (rows − 1 − j) · cell_y (north), at height
// code · height_scale. The surface between four samples is their bilinear
// interpolation.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "raycast/vec.hpp"

namespace raycast {

/// What lies outside the map: nothing (`kVoid`), the edge samples carried on
/// (`kClamp`), or the map repeated (`kWrap`, period columns · cell_x by rows · cell_y).
enum class TerrainOutside : uint8_t { kVoid, kClamp, kWrap };

/// How a frame is made.
enum class TerrainMethod : uint8_t {
  kVoxelSpace,  ///< per screen column, a ray marched front to back with a y-buffer (Comanche, 1992)
  kExact,       ///< per pixel, a ray against the bilinear surface through a max mipmap
};

struct TerrainLoadOptions {
  double cell = 1;          ///< metres between samples (PNG); a GeoTIFF/.hgt's own cell wins
  double height_scale = 1;  ///< metres per PNG code; a GeoTIFF/.hgt's own scale wins
  bool cell_given = false,
       height_scale_given = false;             ///< set on the command line (warned about when the file's win)
  std::string color;                           ///< optional colour map (PNG, the height map's size)
  uint64_t max_samples = 16384ull * 16384ull;  ///< larger maps are refused before allocation
};

/// What was loaded, and what had to be repaired.
struct TerrainInfo {
  std::string source;             ///< the file, or "generated N seed S"
  int columns = 0, rows = 0;      ///< samples east-west, north-south
  double cell_x = 1, cell_y = 1;  ///< metres between samples along x (east) and y (north)
  double min_height = 0, max_height = 0;
  bool geographic = false;            ///< the file's cells were degrees (converted to metres)
  bool has_color = false;             ///< a colour map was given
  uint64_t nodata_filled = 0;         ///< nodata samples filled from their neighbours
  std::vector<std::string> warnings;  ///< what --strict turns into errors
};

/// The eye: an absolute position, heading counter-clockwise from +x, pitch
/// positive up, roll positive clockwise as seen from behind, vertical field of view.
struct TerrainCamera {
  Vec3 position{0, 0, 100};
  double heading_deg = 0, pitch_deg = 0, roll_deg = 0, fov_deg = 60;
};

struct TerrainRenderOptions {
  int width = 800, height = 600;
  TerrainMethod method = TerrainMethod::kVoxelSpace;
  TerrainOutside outside = TerrainOutside::kVoid;
  double far = 0;       ///< farthest horizontal distance drawn, metres (0: 1.5 × the map's diagonal)
  bool fog = true;      ///< fade to the sky towards `far`
  bool shadows = true;  ///< sun shadows (exact per pixel; baked into Voxel Space's colours)
  double sun_azimuth_deg = 135, sun_elevation_deg = 35;  ///< azimuth counter-clockwise from +x
  // Voxel Space: the step along the column's ray is step · cell + lod · z at
  // planar distance z (the level of detail grows with distance).
  double step = 1;          ///< the first step, in cells
  double lod = 0.004;       ///< the step's growth per metre of distance
  bool mipmaps = true;      ///< Voxel Space samples height and colour mip levels matched to the step
  bool want_depth = false;  ///< fill TerrainFrame::depth
  int threads = 0;          ///< 0: all cores
  /// Exact mode: when set, called with the fraction of rows done, from the
  /// worker threads (the CLI's progress bar stores it in an atomic).
  std::function<void(double)> progress;
};

/// A rendered frame: sRGB colour, and depth along each pixel's ray (+inf for sky).
struct TerrainFrame {
  int width = 0, height = 0;
  std::vector<uint32_t> rgba;  ///< a pixel's bytes R, G, B, 255 (R the lowest byte), row 0 at the top
  std::vector<float> depth;    ///< width · height, when asked for
  double seconds = 0;          ///< the render alone
  uint64_t rays = 0;           ///< rays cast (exact: primary + shadow; Voxel Space: columns)
  uint64_t visits = 0;         ///< exact: max-mipmap blocks and cells the primary rays visited
};

/// One ray's first hit on the terrain.
struct TerrainHit {
  bool hit = false;
  double t = 0;  ///< distance in units of |dir|
  Vec3 point;    ///< where
  Vec3 normal;   ///< unit, up the slope
};

/// A height map, ready to render. Copies share the map (it is immutable).
class Terrain {
 public:
  /// A PNG (8- or 16-bit grey), or through GDAL a GeoTIFF or an SRTM .hgt
  /// tile. Throws raycast::Error naming the file on any bad input.
  static Terrain load(const std::string& path, const TerrainLoadOptions& options = {});
  /// Diamond-square, seeded: `size` × `size` samples `cell` metres apart,
  /// periodic when `size` is a power of two. The same seed at sizes 2^a and
  /// 2^b gives the same terrain, the smaller one every 2^(b−a)th sample.
  static Terrain generate(int size, uint64_t seed, double cell = 1);
  /// From heights given in memory (row j = 0 is the north edge, as in an image).
  static Terrain from_heights(int columns, int rows, std::vector<float> heights, double cell_x, double cell_y,
                              std::string source = "memory");

  const TerrainInfo& info() const;
  /// The bilinear surface's height at (x, y); NaN outside a kVoid map.
  double height_at(double x, double y, TerrainOutside outside = TerrainOutside::kVoid) const;
  /// The first hit of o + t·d, 0 <= t <= t_max, on the exact surface.
  TerrainHit cast(const Vec3& origin, const Vec3& dir, double t_max,
                  TerrainOutside outside = TerrainOutside::kVoid) const;

  /// Renders into `frame` (its buffers are reused from call to call).
  void render(const TerrainCamera& camera, const TerrainRenderOptions& options, TerrainFrame& frame) const;
  TerrainFrame render(const TerrainCamera& camera, const TerrainRenderOptions& options) const;
  /// The distance drawn when options.far is 0: 1.5 × the map's diagonal.
  double default_far() const;

  struct Impl;

 private:
  explicit Terrain(std::shared_ptr<Impl> impl);
  std::shared_ptr<Impl> impl_;
};

/// Writes the frame's colour as an 8-bit RGB PNG (whole or not at all; "-" is standard output).
void write_terrain_png(const std::string& path, const TerrainFrame& frame);
/// Writes the frame's depth: .pfm float (+inf for sky), or .png 16-bit with
/// distance = code × scale (0 for sky). Returns the scale (1 for PFM); throws
/// raycast::Error for another extension.
double write_terrain_depth(const std::string& path, const TerrainFrame& frame);

/// The direction from the eye through pixel centre (column + 0.5, row + 0.5)
/// of an exact-mode frame, not normalised: f·forward + x·right − y·up.
Vec3 terrain_pixel_dir(const TerrainCamera& camera, int width, int height, double column, double row);

}  // namespace raycast
