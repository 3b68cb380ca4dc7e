// Text maps: one character a cell, then an optional legend (docs/maze.md).
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "io/image.hpp"
#include "maze/maze_internal.hpp"
#include "raycast/error.hpp"

namespace raycast::maze {

namespace detail {

std::string default_wall_texture(char c) {
  if (c == '#') return "brick";
  static const char* const kWalls[] = {"stone", "wood", "metal", "moss", "brick"};
  return kWalls[static_cast<unsigned char>(c) % 5];
}

Texture texture_from_image(const ImageF& image, const std::string& path, const std::string& name, int x0, int y0,
                           int w, int h) {
  if (w <= 0) w = image.width;
  if (h <= 0) h = image.height;
  if (x0 < 0 || y0 < 0 || x0 + w > image.width || y0 + h > image.height)
    throw Error(FileLoc{path}, fmt::format("the tile at {},{} of size {}x{} is outside the {}x{} image", x0, y0,
                                           w, h, image.width, image.height));
  Texture t;
  t.name = name;
  t.width = w;
  t.height = h;
  t.texels.resize(static_cast<size_t>(w) * static_cast<size_t>(h));
  for (int u = 0; u < w; ++u)
    for (int v = 0; v < h; ++v) {
      const float* p = image.pixel(x0 + u, y0 + v);
      const uint32_t a = static_cast<uint32_t>(std::lround(std::clamp(p[3], 0.0f, 1.0f) * 255));
      t.texels[static_cast<size_t>(u) * static_cast<size_t>(h) + static_cast<size_t>(v)] =
          linear_to_srgb8(p[0]) | uint32_t{linear_to_srgb8(p[1])} << 8 | uint32_t{linear_to_srgb8(p[2])} << 16 |
          a << 24;
    }
  return t;
}

Texture texture_from_png(const std::string& path, const std::string& name) {
  return texture_from_image(read_png(path, 4096ull * 4096ull), path, name, 0, 0, 0, 0);
}

bool door_along_y_from_neighbours(const Map& map, int i, int j) {
  auto solid = [&](int a, int b) { return map.inside(a, b) && map.at(a, b).kind == CellKind::kSolid; };
  return !(solid(i - 1, j) && solid(i + 1, j));
}

void check_start(Map& map, const FileLoc& where) {
  if (!map.has_start) {
    for (int j = 0; j < map.height && !map.has_start; ++j)
      for (int i = 0; i < map.width && !map.has_start; ++i)
        if (map.at(i, j).kind == CellKind::kEmpty) {
          map.start = {i + 0.5, j + 0.5, 0};
          map.has_start = true;
        }
    if (!map.has_start) throw Error(FileLoc{map.source}, "the map has no open cell to start in");
    return;
  }
  const int i = static_cast<int>(std::floor(map.start.x)), j = static_cast<int>(std::floor(map.start.y));
  if (!map.inside(i, j))
    throw Error(where, fmt::format("the start {},{} is outside the {}x{} map", map.start.x, map.start.y, map.width,
                                   map.height));
  if (blocks(map, i, j))
    throw Error(where, fmt::format("the start {},{} is inside a wall (cell {},{})", map.start.x, map.start.y, i, j));
}

}  // namespace detail

namespace {

struct Token {
  std::string_view text;
  int column;  // 1-based
};

std::vector<Token> split(std::string_view line) {
  std::vector<Token> out;
  size_t k = 0;
  while (k < line.size()) {
    while (k < line.size() && (line[k] == ' ' || line[k] == '\t')) ++k;
    const size_t start = k;
    while (k < line.size() && line[k] != ' ' && line[k] != '\t') ++k;
    if (k > start) out.push_back({line.substr(start, k - start), static_cast<int>(start) + 1});
  }
  return out;
}

double number(std::string_view s, const FileLoc& loc, std::string_view key) {
  double v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v))
    throw Error(loc, fmt::format("{}: expected a number, found '{}'", key, s));
  return v;
}

std::vector<double> numbers(std::string_view s, size_t count, const FileLoc& loc, std::string_view key) {
  std::vector<double> out;
  size_t pos = 0;
  while (true) {
    const size_t comma = s.find(',', pos);
    out.push_back(number(s.substr(pos, comma == std::string_view::npos ? s.npos : comma - pos), loc, key));
    if (comma == std::string_view::npos) break;
    pos = comma + 1;
  }
  if (out.size() != count)
    throw Error(loc, fmt::format("{}: expected {} comma-separated numbers, found '{}'", key, count, s));
  return out;
}

// One legend entry: what a character's cells hold.
struct Entry {
  Cell cell;
  bool door_orientation_given = false;
  std::string sprite;
  double sprite_size = 1;
  // Which keys the entry gave: the rest comes from '.' or the character.
  bool has_texture = false, has_floor_texture = false, has_ceiling_texture = false;
  bool has_floor = false, has_ceiling = false, has_height = false;
};

}  // namespace

Map parse_text_map(const std::string& text_in, const std::string& source, const std::string& base_dir) {
  Map map;
  map.source = source;
  std::string_view text = text_in;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // UTF-8 byte-order mark

  std::vector<std::string_view> lines;
  for (size_t pos = 0; pos <= text.size();) {
    size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    std::string_view line = text.substr(pos, nl - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    pos = nl + 1;
  }
  size_t rows = 0;
  while (rows < lines.size() && lines[rows] != "---") ++rows;
  const size_t legend_start = rows + 1;
  size_t map_rows = rows;
  while (map_rows > 0 && lines[map_rows - 1].find_first_not_of(' ') == std::string_view::npos) --map_rows;
  if (map_rows == 0) throw Error(FileLoc{source, 1, 1}, "the map has no rows (expected one line of cells a row)");
  size_t width = 0;
  for (size_t r = 0; r < map_rows; ++r) {
    width = std::max(width, lines[r].size());
    for (size_t c = 0; c < lines[r].size(); ++c)
      if (static_cast<unsigned char>(lines[r][c]) < 32 || static_cast<unsigned char>(lines[r][c]) > 126)
        throw Error(FileLoc{source, static_cast<int>(r) + 1, static_cast<int>(c) + 1},
                    "a cell must be a printable ASCII character");
  }
  constexpr size_t kMaxSide = 4096;
  if (width > kMaxSide || map_rows > kMaxSide)
    throw Error(FileLoc{source}, fmt::format("the map is {}x{} cells; at most {} a side", width, map_rows, kMaxSide));
  map.width = static_cast<int>(width);
  map.height = static_cast<int>(map_rows);

  // The legend.
  std::map<char, Entry> legend;
  std::map<char, int> legend_line;
  FileLoc start_loc{source};
  const std::filesystem::path base_path(base_dir);
  auto texture = [&](std::string_view name, const FileLoc& loc) -> int16_t {
    const std::string n(name);
    int index = map.texture_index(n);
    if (index < 0) {
      const bool png = n.size() > 4 && (n.substr(n.size() - 4) == ".png" || n.substr(n.size() - 4) == ".PNG");
      if (!png)
        throw Error(loc, fmt::format("unknown texture '{}' (a built-in name, or a .png file)", n));
      const std::filesystem::path file = std::filesystem::path(n).is_absolute() ? std::filesystem::path(n) : base_path / n;
      try {
        map.textures.push_back(detail::texture_from_png(file.string(), n));
      } catch (const Error& e) {
        throw Error(loc, fmt::format("texture {}: {}", n, e.what()));
      }
      index = static_cast<int>(map.textures.size() - 1);
    }
    if (index > 32767) throw Error(loc, "too many textures");
    return static_cast<int16_t>(index);
  };
  for (size_t l = legend_start; l < lines.size(); ++l) {
    const int line_no = static_cast<int>(l) + 1;
    const std::vector<Token> tokens = split(lines[l]);
    if (tokens.empty() || tokens[0].text.substr(0, 2) == "//") continue;
    auto loc = [&](const Token& t) { return FileLoc{source, line_no, t.column}; };
    if (tokens[0].text.size() > 1) {  // map-wide settings: key=value ...
      for (const Token& t : tokens) {
        const size_t eq = t.text.find('=');
        if (eq == std::string_view::npos)
          throw Error(loc(t), fmt::format("expected a cell character or KEY=VALUE, found '{}'", t.text));
        const std::string_view key = t.text.substr(0, eq), value = t.text.substr(eq + 1);
        if (key == "start") {
          const std::vector<double> v = numbers(value, 3, loc(t), key);
          map.start = {v[0], v[1], v[2]};
          map.has_start = true;
          start_loc = loc(t);
        } else if (key == "fog") {
          map.fog = number(value, loc(t), key);
          if (!(map.fog >= 0 && map.fog <= 100)) throw Error(loc(t), "fog: expected a number from 0 to 100");
        } else if (key == "sky") {
          unsigned v = 0;
          const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), v, 16);
          if (value.size() != 6 || ec != std::errc() || end != value.data() + value.size())
            throw Error(loc(t), fmt::format("sky: expected a colour RRGGBB in hex, found '{}'", value));
          map.sky = 0xff000000u | (v >> 16 & 0xff) | (v & 0xff00) | (v & 0xff) << 16;
        } else {
          throw Error(loc(t), fmt::format("unknown setting '{}' (expected start, fog or sky)", key));
        }
      }
      continue;
    }
    const char c = tokens[0].text[0];
    if (c == ' ') continue;
    if (legend.count(c))
      throw Error(loc(tokens[0]), fmt::format("'{}' was described already on line {}", c, legend_line[c]));
    legend_line[c] = line_no;
    Entry e;
    e.cell.kind = c == '.' ? CellKind::kEmpty : CellKind::kSolid;
    bool empty = c == '.';
    for (size_t k = 1; k < tokens.size(); ++k) {
      const Token& t = tokens[k];
      const size_t eq = t.text.find('=');
      const std::string_view key = t.text.substr(0, eq);
      const std::string_view value = eq == std::string_view::npos ? std::string_view() : t.text.substr(eq + 1);
      const bool has_value = eq != std::string_view::npos;
      auto need_value = [&] {
        if (!has_value || value.empty()) throw Error(loc(t), fmt::format("{}: expected {}=VALUE", key, key));
      };
      if (key == "texture") {
        need_value();
        e.cell.wall_texture = texture(value, loc(t));
        e.has_texture = true;
      } else if (key == "floor_texture") {
        need_value();
        e.cell.floor_texture = texture(value, loc(t));
        e.has_floor_texture = true;
      } else if (key == "ceiling_texture") {
        need_value();
        e.cell.ceiling_texture = texture(value, loc(t));
        e.has_ceiling_texture = true;
      } else if (key == "height") {
        need_value();
        e.cell.height = static_cast<float>(number(value, loc(t), key));
        e.has_height = true;
        if (!(e.cell.height > 0 && e.cell.height <= 64)) throw Error(loc(t), "height: expected a number in (0, 64]");
      } else if (key == "floor") {
        need_value();
        e.cell.floor = static_cast<float>(number(value, loc(t), key));
        if (!(std::abs(e.cell.floor) <= 64)) throw Error(loc(t), "floor: expected a height in [-64, 64]");
        e.has_floor = true;
      } else if (key == "ceiling") {
        need_value();
        e.cell.ceiling = static_cast<float>(number(value, loc(t), key));
        if (!(std::abs(e.cell.ceiling) <= 64)) throw Error(loc(t), "ceiling: expected a height in [-64, 64]");
        e.has_ceiling = true;
      } else if (key == "empty") {
        empty = true;
      } else if (key == "door") {
        e.cell.kind = CellKind::kDoor;
        if (has_value) {
          if (value != "x" && value != "y")
            throw Error(loc(t), fmt::format("door: expected x (panel on x = i + 0.5) or y, found '{}'", value));
          e.cell.door_along_y = value == "x";
          e.door_orientation_given = true;
        }
      } else if (key == "open") {
        need_value();
        e.cell.open = static_cast<float>(number(value, loc(t), key));
        if (!(e.cell.open >= 0 && e.cell.open <= 1)) throw Error(loc(t), "open: expected a number in [0, 1]");
      } else if (key == "thin") {
        need_value();
        e.cell.kind = CellKind::kThin;
        if (value == "w" || value == "west") e.cell.edge = Edge::kWest;
        else if (value == "e" || value == "east") e.cell.edge = Edge::kEast;
        else if (value == "n" || value == "north") e.cell.edge = Edge::kNorth;
        else if (value == "s" || value == "south") e.cell.edge = Edge::kSouth;
        else throw Error(loc(t), fmt::format("thin: expected n, s, e or w, found '{}'", value));
      } else if (key == "diagonal") {
        need_value();
        if (value != "/" && value != "\\")
          throw Error(loc(t), fmt::format("diagonal: expected / or \\, found '{}'", value));
        e.cell.kind = CellKind::kDiagonal;
        e.cell.slash = value == "/";
      } else if (key == "sprite") {
        need_value();
        e.sprite = std::string(value);
        texture(value, loc(t));  // checked now, where its location is known
        empty = true;
      } else if (key == "sprite_size") {
        need_value();
        e.sprite_size = number(value, loc(t), key);
        if (!(e.sprite_size > 0 && e.sprite_size <= 16)) throw Error(loc(t), "sprite_size: expected a number in (0, 16]");
      } else {
        throw Error(loc(t), fmt::format("unknown key '{}' (expected texture, height, floor, ceiling, "
                                        "floor_texture, ceiling_texture, door, open, thin, diagonal, "
                                        "sprite, sprite_size or empty)",
                                        key));
      }
    }
    if (empty && e.cell.kind != CellKind::kSolid && e.cell.kind != CellKind::kEmpty)
      throw Error(loc(tokens[0]), fmt::format("'{}' cannot be both empty and a door, thin or diagonal wall", c));
    if (empty) e.cell.kind = CellKind::kEmpty;
    legend[c] = e;
  }

  // Defaults: empty cells as '.' says; walls textured by their character.
  Entry dot;
  if (auto it = legend.find('.'); it != legend.end()) dot = it->second;
  if (!dot.has_floor_texture) dot.cell.floor_texture = texture("tiles", {});
  if (!dot.has_ceiling_texture) dot.cell.ceiling_texture = texture("plaster", {});
  const Cell& base = dot.cell;
  map.cells.assign(width * map_rows, base);
  for (size_t r = 0; r < map_rows; ++r)
    for (size_t col = 0; col < lines[r].size(); ++col) {
      const char c = lines[r][col];
      if (c == '.' || c == ' ') continue;
      auto it = legend.find(c);
      Entry e;
      e.cell.kind = CellKind::kSolid;
      if (it != legend.end()) e = it->second;
      Cell cell = e.cell;
      if (!e.has_texture)
        cell.wall_texture = texture(cell.kind == CellKind::kDoor ? "door" : detail::default_wall_texture(c), {});
      if (!e.has_floor_texture)
        cell.floor_texture = cell.kind == CellKind::kSolid ? cell.wall_texture : base.floor_texture;
      if (!e.has_ceiling_texture) cell.ceiling_texture = base.ceiling_texture;
      if (!e.has_floor) cell.floor = base.floor;
      if (!e.has_ceiling) cell.ceiling = base.ceiling;
      if (!e.has_height) cell.height = cell.ceiling;
      if (!e.sprite.empty())
        map.sprites.push_back({static_cast<double>(col) + 0.5, static_cast<double>(r) + 0.5, e.sprite_size,
                               map.texture_index(e.sprite)});
      if (!(cell.ceiling > cell.floor))
        throw Error(FileLoc{source, static_cast<int>(r) + 1, static_cast<int>(col) + 1},
                    fmt::format("the ceiling ({}) must be above the floor ({})", cell.ceiling, cell.floor));
      map.at(static_cast<int>(col), static_cast<int>(r)) = cell;
    }
  for (const auto& [c, line] : legend_line) {
    bool used = c == '.';
    for (size_t r = 0; r < map_rows && !used; ++r) used = lines[r].find(c) != std::string_view::npos;
    if (!used)
      map.warnings.push_back(fmt::format("{}:{}:1: '{}' is described but not used in the map", source, line, c));
  }
  for (int j = 0; j < map.height; ++j)
    for (int i = 0; i < map.width; ++i) {
      Cell& cell = map.at(i, j);
      if (cell.kind != CellKind::kDoor) continue;
      const char c = lines[static_cast<size_t>(j)][static_cast<size_t>(i)];
      if (!legend[c].door_orientation_given) cell.door_along_y = detail::door_along_y_from_neighbours(map, i, j);
    }
  detail::check_start(map, start_loc);
  return map;
}

Map load_map(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".tmj" || ext == ".json") return load_tiled_map(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(FileLoc{path}, "cannot read the map file");
  std::stringstream s;
  s << in.rdbuf();
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return parse_text_map(s.str(), path, dir.empty() ? "." : dir);
}

}  // namespace raycast::maze
