// raycast — grid ray casting as Wolfenstein 3D and ShadowCaster did it: a
// 2-D map of cells, one ray per screen column, walls of any height, thin,
// sliding and diagonal walls, textured floors and ceilings, sprites.
//
// Coordinates (docs/maze.md): cell (i, j) is column i, row j of the text
// map and covers [i, i+1] x [j, j+1]; x grows to the right, y downward; a
// heading of 0 degrees looks along +x, 90 along +y. Heights (z) grow upward
// from the ground at 0; a plain cell has its floor at 0 and its ceiling at 1.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace raycast::maze {

/// A texture: 8-bit sRGB RGBA texels, stored column by column (texel (u, v)
/// at pixels[u * height + v], v = 0 at the top), as the wall columns read them.
struct Texture {
  std::string name;
  int width = 0, height = 0;
  std::vector<uint32_t> texels;  // R | G << 8 | B << 16 | A << 24
  uint32_t at(int u, int v) const {
    return texels[static_cast<size_t>(u) * static_cast<size_t>(height) + static_cast<size_t>(v)];
  }
};

/// What stands in a cell.
enum class CellKind : uint8_t {
  kEmpty,     // floor and ceiling only
  kSolid,     // a block from the ground up to `height`
  kThin,      // a two-sided wall on one edge of the cell (`edge`)
  kDoor,      // a sliding door across the middle of the cell (Wolfenstein's inset)
  kDiagonal,  // a two-sided wall across the cell, '/' or '\'
};
/// The edge of a thin wall: x = i (west), x = i+1 (east), y = j (north), y = j+1 (south).
enum class Edge : uint8_t { kWest, kEast, kNorth, kSouth };

struct Cell {
  CellKind kind = CellKind::kEmpty;
  Edge edge = Edge::kWest;
  /// Door: the panel lies on x = i + 0.5 (door_along_y, crossed by rays
  /// moving in x) or else on y = j + 0.5. Diagonal: '/' joins (i, j+1) to
  /// (i+1, j); '\' joins (i, j) to (i+1, j+1).
  bool door_along_y = false;
  bool slash = true;
  float height = 1;   // the top of the wall (solid, thin, door, diagonal)
  float floor = 0;    // floor height (a solid block's top is `height`)
  float ceiling = 1;  // ceiling height
  int16_t wall_texture = 0, floor_texture = 0, ceiling_texture = 0;  // Map::textures indices
  /// A door's opening, 0 closed to 1 open: the panel slides along its line
  /// and covers u in [open, 1].
  float open = 0;
  bool is_wall() const { return kind != CellKind::kEmpty; }
};

struct Sprite {
  double x = 0, y = 0;  // the foot of the billboard (it stands on its cell's floor)
  double size = 1;      // width and height of the billboard
  int texture = 0;      // Map::textures index
};

struct Pose {
  double x = 0, y = 0, heading = 0;  // heading in degrees
};

struct Map {
  std::string source;  // the file it came from
  int width = 0, height = 0;
  std::vector<Cell> cells;  // row by row: cells[j * width + i]
  std::vector<Texture> textures;
  std::vector<Sprite> sprites;
  Pose start{1.5, 1.5, 0};
  bool has_start = false;
  double fog = 0.08;          // shading: brightness 1 / (1 + fog * distance)
  uint32_t sky = 0xff000000;  // what a ray that leaves the map shows
  /// Located messages about things that are legal but likely mistakes (a
  /// legend entry for a character the map does not use); --strict fails on them.
  std::vector<std::string> warnings;

  bool inside(int i, int j) const { return i >= 0 && j >= 0 && i < width && j < height; }
  Cell& at(int i, int j) {
    return cells[static_cast<size_t>(j) * static_cast<size_t>(width) + static_cast<size_t>(i)];
  }
  const Cell& at(int i, int j) const {
    return cells[static_cast<size_t>(j) * static_cast<size_t>(width) + static_cast<size_t>(i)];
  }
  /// Index of the texture called `name` (a built-in one is added on first use);
  /// -1 when there is no such texture.
  int texture_index(const std::string& name);
};

/// Reads a map: a Tiled map (.tmj or .json) or a text map (anything else).
/// Throws raycast::Error naming the file and line:column (text) or the JSON
/// path (Tiled) of what is wrong.
Map load_map(const std::string& path);
/// A text map from a string (`source` names it in errors; `base_dir` is where
/// PNG textures named in its legend are looked for).
Map parse_text_map(const std::string& text, const std::string& source, const std::string& base_dir = ".");
/// A Tiled JSON map (.tmj) from a file.
Map load_tiled_map(const std::string& path);

/// The built-in procedural textures' names (walls, floors and sprites).
std::vector<std::string> builtin_texture_names();
/// A built-in texture by name; throws std::out_of_range for an unknown name.
Texture builtin_texture(const std::string& name);

/// The camera: a pose, the horizontal field of view and the pitch (degrees).
struct View {
  double x = 1.5, y = 1.5, heading = 0;
  double hfov = 66, pitch = 0;
};

/// One wall crossing along a column's ray.
enum class Side : uint8_t { kX, kY, kThin, kDoor, kDiagonal };
const char* side_name(Side s);
struct Hit {
  int i = -1, j = -1;  // the cell holding the wall
  Side side = Side::kX;
  double distance = 0;  // t of pos + t * ray (perpendicular to the camera plane)
  double u = 0;         // where along the wall, in [0, 1)
};

/// The ray of screen column c of `width`: dir + camera_x * plane with
/// camera_x = 2 (c + 0.5) / width - 1.
void column_ray(const View& view, int c, int width, double& rx, double& ry);

/// Casts one ray from (px, py) with direction (rx, ry) (not normalised) and
/// returns the wall crossings it meets, near to far: the first wall, then
/// the walls seen behind it over lower nearer walls (with the eye at
/// eye_z and the vertical view bounded by the slopes [down, up] of
/// (z - eye_z) / t; pass -inf, +inf for every wall the line meets until a
/// full-height one). `left_map` says whether the ray left the map.
std::vector<Hit> cast_ray(const Map& map, double px, double py, double rx, double ry, double eye_z,
                          double down_slope, double up_slope, bool* left_map = nullptr);

/// The first wall and the walls behind of every column, as `--json` prints
/// them, for a frame of width x height.
struct ColumnHits {
  bool hit = false;  // false: the ray left the map first
  Hit first;
  std::vector<Hit> behind;
};
std::vector<ColumnHits> cast_columns(const Map& map, const View& view, int width, int height);

struct Frame {
  int width = 0, height = 0;
  std::vector<uint32_t> rgba;  // 8-bit sRGB RGBA, row 0 at the top (R in the low byte)
  std::vector<float> depth;    // perpendicular distance t of each pixel; +inf: nothing
  bool keep_depth = true;      // false: `depth` is left empty (a game's frames need no copy)
};

/// Renders a frame into `frame` (resized as needed; reusing it avoids
/// allocation). The pixels do not depend on the thread count. Throws
/// raycast::Error when the eye is outside the map or inside a solid cell.
void render(const Map& map, const View& view, int width, int height, Frame& frame);
/// The frame's depth along each pixel's ray (from the eye), +inf where nothing.
std::vector<float> ray_depth(const Frame& frame, const View& view);

/// Writes the frame as an 8-bit sRGB RGB PNG ("-": standard output), whole or not at all.
void write_frame_png(const std::string& path, const Frame& frame);
/// Writes the depth along each pixel's ray: ".pfm" float (+inf: nothing) or
/// ".png" 16-bit gray (distance = code x scale, 0: nothing). Returns the scale (1 for PFM).
double write_frame_depth(const std::string& path, const Frame& frame, const View& view);
/// Writes every built-in texture as DIR/NAME.png (for drawing tilesets in Tiled).
void write_builtin_textures(const std::string& dir);

/// The eye height: 0.5 above the floor of the cell holding (x, y).
double eye_height(const Map& map, double x, double y);

/// Whether a whole cell blocks the player (outside the map, solid, a door
/// not fully open). Thin and diagonal walls block only their segment.
bool blocks(const Map& map, int i, int j);
/// The segment (ax, ay)-(bx, by) of a thin or diagonal wall in cell (i, j);
/// false for any other cell.
bool wall_segment(const Map& map, int i, int j, double& ax, double& ay, double& bx, double& by);
/// Moves the player, a square of half-side `radius` centred on (x, y), by
/// (dx, dy): x first, then y, each stopped where it would touch a wall (a
/// blocking cell, or the segment of a thin or diagonal wall), so the player
/// slides along walls and never enters or crosses one.
void move_player(const Map& map, double& x, double& y, double dx, double dy, double radius);

}  // namespace raycast::maze
