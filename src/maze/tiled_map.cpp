// raycast maze — maps drawn in the Tiled map editor (JSON .tmj, with
// embedded tilesets or external .tsj / .tsx ones). The format is Tiled's
// "JSON Map Format" and "TMX Map Format" documentation (mapeditor.org):
// tile layers hold global tile ids (gids) whose top four bits are flip and
// rotation flags; a gid belongs to the tileset with the largest firstgid
// not above it; layer data are a JSON array ("csv") or a base64 string of
// little-endian uint32, optionally zlib- or gzip-compressed.
#include <fmt/format.h>
#include <tinyxml2.h>
#include <zlib.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "io/image.hpp"
#include "maze/maze_internal.hpp"
#include "raycast/error.hpp"

namespace raycast::maze {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr uint32_t kFlipBits = 0xF0000000u;  // horizontal, vertical, diagonal flip; hexagonal rotation
constexpr uint32_t kFlipH = 0x80000000u, kFlipV = 0x40000000u, kFlipD = 0x20000000u;

// A tile's texture as Tiled draws it with the flip bits of its gid (the
// JSON/TMX format docs, "Tile Flipping"): the diagonal flip first (the x/y
// axes swapped: the image transposed about its top-left to bottom-right
// diagonal, the anti-diagonal with y up), then the horizontal flip (x
// mirrored), then the vertical (y mirrored). The 120-degree rotation bit is
// for hexagonal maps only and is ignored (the map is orthogonal).
Texture flipped(const Texture& t, uint32_t flags) {
  const bool h = (flags & kFlipH) != 0, v = (flags & kFlipV) != 0, d = (flags & kFlipD) != 0;
  Texture out;
  out.name = fmt::format("{} (flipped {}{}{})", t.name, h ? "h" : "", v ? "v" : "", d ? "d" : "");
  out.width = d ? t.height : t.width;
  out.height = d ? t.width : t.height;
  out.texels.resize(t.texels.size());
  for (int x = 0; x < out.width; ++x)
    for (int y = 0; y < out.height; ++y) {
      const int x1 = h ? out.width - 1 - x : x, y1 = v ? out.height - 1 - y : y;
      out.texels[static_cast<size_t>(x) * static_cast<size_t>(out.height) + static_cast<size_t>(y)] =
          d ? t.at(y1, x1) : t.at(x1, y1);
    }
  return out;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(FileLoc{path}, "cannot read the file");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

json parse_json(const std::string& path) {
  const std::string text = read_file(path);
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    // The byte offset as a line and column.
    int line = 1, column = 1;
    for (size_t k = 0; k + 1 < e.byte && k < text.size(); ++k) {
      if (text[k] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    std::string what = e.what();
    const size_t colon = what.find("syntax error");
    throw Error(FileLoc{path, line, column},
                "invalid JSON: " + (colon == std::string::npos ? what : what.substr(colon)));
  }
}

// A tile's properties, by name, as strings or numbers.
using Properties = std::map<std::string, json>;

struct Tile {
  std::string image;  // its own image (a collection-of-images tileset), else ""
  Properties properties;
};

struct Tileset {
  uint32_t firstgid = 1;
  std::string where;  // the tileset's file or JSON path, for errors
  fs::path dir;       // images are relative to it
  std::string image;  // the atlas, "" for a collection of images
  int tilewidth = 0, tileheight = 0, columns = 0, margin = 0, spacing = 0, tilecount = 0;
  std::map<int, Tile> tiles;
  std::map<int, int> texture;  // local id -> Map::textures index, filled as tiles are used
  std::map<int64_t, int> flipped;  // (local id, flips) -> Map::textures index of the flipped copy
};

[[noreturn]] void fail(const std::string& file, const std::string& path, const std::string& message) {
  throw Error(FileLoc{file}, path.empty() ? message : path + ": " + message);
}

const json& member(const json& j, const char* key, const std::string& file, const std::string& path) {
  if (!j.is_object()) fail(file, path, "expected an object");
  auto it = j.find(key);
  if (it == j.end()) fail(file, path, fmt::format("missing \"{}\"", key));
  return *it;
}
int int_member(const json& j, const char* key, const std::string& file, const std::string& path, int lo, int hi,
               std::optional<int> fallback = std::nullopt) {
  if (fallback && (!j.is_object() || !j.contains(key))) return *fallback;
  const json& v = member(j, key, file, path);
  if (!v.is_number_integer() || v.get<int64_t>() < lo || v.get<int64_t>() > hi)
    fail(file, path + "." + key, fmt::format("expected an integer from {} to {}", lo, hi));
  return static_cast<int>(v.get<int64_t>());
}
std::string string_member(const json& j, const char* key, const std::string& file, const std::string& path,
                          std::optional<std::string> fallback = std::nullopt) {
  if (fallback && (!j.is_object() || !j.contains(key))) return *fallback;
  const json& v = member(j, key, file, path);
  if (!v.is_string()) fail(file, path + "." + key, "expected a string");
  return v.get<std::string>();
}

Properties json_properties(const json& j, const std::string& file, const std::string& path) {
  Properties out;
  if (!j.is_object() || !j.contains("properties")) return out;
  const json& list = j["properties"];
  if (!list.is_array()) fail(file, path + ".properties", "expected an array");
  for (size_t k = 0; k < list.size(); ++k) {
    const std::string p = fmt::format("{}.properties[{}]", path, k);
    out[string_member(list[k], "name", file, p)] = member(list[k], "value", file, p);
  }
  return out;
}

Tileset json_tileset(const json& j, const std::string& file, const std::string& path, const fs::path& dir) {
  Tileset ts;
  ts.where = file;
  ts.dir = dir;
  ts.tilewidth = int_member(j, "tilewidth", file, path, 1, 4096);
  ts.tileheight = int_member(j, "tileheight", file, path, 1, 4096);
  ts.tilecount = int_member(j, "tilecount", file, path, 0, 1 << 24, 0);
  ts.columns = int_member(j, "columns", file, path, 0, 1 << 20, 0);
  ts.margin = int_member(j, "margin", file, path, 0, 4096, 0);
  ts.spacing = int_member(j, "spacing", file, path, 0, 4096, 0);
  ts.image = string_member(j, "image", file, path, "");
  if (j.contains("tiles")) {
    const json& tiles = j["tiles"];
    if (!tiles.is_array()) fail(file, path + ".tiles", "expected an array");
    for (size_t k = 0; k < tiles.size(); ++k) {
      const std::string p = fmt::format("{}.tiles[{}]", path, k);
      const int id = int_member(tiles[k], "id", file, p, 0, 1 << 24);
      Tile t;
      t.image = string_member(tiles[k], "image", file, p, "");
      t.properties = json_properties(tiles[k], file, p);
      ts.tiles[id] = std::move(t);
    }
  }
  return ts;
}

// A .tsx: <tileset tilewidth= tileheight= columns= ...><image source=/>
// <tile id=><properties><property name= value=/></properties><image source=/></tile></tileset>.
Tileset xml_tileset(const std::string& file) {
  tinyxml2::XMLDocument doc;
  const std::string text = read_file(file);
  if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS)
    throw Error(FileLoc{file, doc.ErrorLineNum(), 1}, fmt::format("invalid XML: {}", doc.ErrorStr()));
  const tinyxml2::XMLElement* root = doc.FirstChildElement("tileset");
  if (!root) throw Error(FileLoc{file, 1, 1}, "expected a <tileset> element");
  Tileset ts;
  ts.where = file;
  ts.dir = fs::path(file).parent_path();
  auto attr_int = [&](const tinyxml2::XMLElement* e, const char* name, int fallback, bool required) {
    int v = fallback;
    const tinyxml2::XMLError err = e->QueryIntAttribute(name, &v);
    if (err == tinyxml2::XML_NO_ATTRIBUTE && !required) return fallback;
    if (err != tinyxml2::XML_SUCCESS || v < 0)
      throw Error(FileLoc{file, e->GetLineNum(), 1},
                  fmt::format("<{}>: expected the attribute {} as a whole number >= 0", e->Name(), name));
    return v;
  };
  ts.tilewidth = attr_int(root, "tilewidth", 0, true);
  ts.tileheight = attr_int(root, "tileheight", 0, true);
  ts.columns = attr_int(root, "columns", 0, false);
  ts.tilecount = attr_int(root, "tilecount", 0, false);
  ts.margin = attr_int(root, "margin", 0, false);
  ts.spacing = attr_int(root, "spacing", 0, false);
  if (ts.tilewidth < 1 || ts.tileheight < 1)
    throw Error(FileLoc{file, root->GetLineNum(), 1}, "<tileset>: tilewidth and tileheight must be positive");
  if (const tinyxml2::XMLElement* img = root->FirstChildElement("image")) {
    const char* src = img->Attribute("source");
    if (!src) throw Error(FileLoc{file, img->GetLineNum(), 1}, "<image>: missing source");
    ts.image = src;
  }
  for (const tinyxml2::XMLElement* e = root->FirstChildElement("tile"); e; e = e->NextSiblingElement("tile")) {
    const int id = attr_int(e, "id", 0, true);
    Tile t;
    if (const tinyxml2::XMLElement* img = e->FirstChildElement("image")) {
      const char* src = img->Attribute("source");
      if (!src) throw Error(FileLoc{file, img->GetLineNum(), 1}, "<image>: missing source");
      t.image = src;
    }
    if (const tinyxml2::XMLElement* props = e->FirstChildElement("properties"))
      for (const tinyxml2::XMLElement* p = props->FirstChildElement("property"); p;
           p = p->NextSiblingElement("property")) {
        const char* name = p->Attribute("name");
        const char* value = p->Attribute("value");
        if (!name || !value)
          throw Error(FileLoc{file, p->GetLineNum(), 1}, "<property>: expected name and value attributes");
        const char* type = p->Attribute("type");
        const std::string ty = type ? type : "string";
        if (ty == "float" || ty == "int") {
          char* end = nullptr;
          const double v = std::strtod(value, &end);
          if (end == value || *end != '\0' || !std::isfinite(v))
            throw Error(FileLoc{file, p->GetLineNum(), 1}, fmt::format("<property {}>: expected a number", name));
          t.properties[name] = v;
        } else {
          t.properties[name] = std::string(value);
        }
      }
    ts.tiles[id] = std::move(t);
  }
  return ts;
}

// Map loading state.
struct Loader {
  Map& map;
  std::string file;
  fs::path dir;
  std::vector<Tileset> tilesets;
  std::map<std::string, std::shared_ptr<ImageF>> images;

  const ImageF& image(const fs::path& p) {
    const std::string key = p.string();
    auto it = images.find(key);
    if (it == images.end()) it = images.emplace(key, std::make_shared<ImageF>(read_png(key, 4096ull * 4096ull))).first;
    return *it->second;
  }

  // The tileset and local id of a gid (its flip bits masked off, and
  // returned in `flips` when asked for); nullptr for 0.
  Tileset* find(uint32_t gid, int& local, const std::string& path, uint32_t* flips = nullptr) {
    if (flips) *flips = gid & (kFlipH | kFlipV | kFlipD);
    gid &= ~kFlipBits;
    if (gid == 0) return nullptr;
    Tileset* best = nullptr;
    for (Tileset& ts : tilesets)
      if (ts.firstgid <= gid && (!best || ts.firstgid > best->firstgid)) best = &ts;
    if (!best) fail(file, path, fmt::format("tile id {} belongs to no tileset", gid));
    local = static_cast<int>(gid - best->firstgid);
    if (best->tilecount > 0 && local >= best->tilecount)
      fail(file, path, fmt::format("tile id {} is past the end of its tileset ({} tiles from {})", gid,
                                   best->tilecount, best->firstgid));
    return best;
  }

  const Tile* tile(const Tileset& ts, int local) {
    auto it = ts.tiles.find(local);
    return it == ts.tiles.end() ? nullptr : &it->second;
  }

  std::string property_string(const Tile* t, const char* name, const std::string& fallback) {
    if (!t) return fallback;
    auto it = t->properties.find(name);
    if (it == t->properties.end()) return fallback;
    if (it->second.is_string()) return it->second.get<std::string>();
    return it->second.dump();
  }
  double property_number(const Tile* t, const char* name, double fallback, const std::string& path) {
    if (!t) return fallback;
    auto it = t->properties.find(name);
    if (it == t->properties.end()) return fallback;
    if (!it->second.is_number()) fail(file, path, fmt::format("the tile's property {} must be a number", name));
    return it->second.get<double>();
  }

  // The texture of a tile flipped as its gid's bits say (made once per tile and flips).
  int16_t texture(Tileset& ts, int local, uint32_t flips, const std::string& path) {
    const int16_t plain = texture(ts, local, path);
    if (flips == 0) return plain;
    const int64_t key = int64_t{local} * 8 + (flips >> 29);
    if (auto it = ts.flipped.find(key); it != ts.flipped.end()) return static_cast<int16_t>(it->second);
    map.textures.push_back(flipped(map.textures[static_cast<size_t>(plain)], flips));
    const int index = static_cast<int>(map.textures.size() - 1);
    if (index > 32767) fail(file, path, "too many textures");
    ts.flipped[key] = index;
    return static_cast<int16_t>(index);
  }

  // The texture of a tile: its "texture" property (a built-in name), else its image.
  int16_t texture(Tileset& ts, int local, const std::string& path) {
    if (auto it = ts.texture.find(local); it != ts.texture.end()) return static_cast<int16_t>(it->second);
    const Tile* t = tile(ts, local);
    const std::string builtin = property_string(t, "texture", "");
    int index = -1;
    if (!builtin.empty()) {
      index = map.texture_index(builtin);
      if (index < 0) fail(file, path, fmt::format("unknown built-in texture '{}' in {}", builtin, ts.where));
    } else if (t && !t->image.empty()) {
      const fs::path p = ts.dir / t->image;
      map.textures.push_back(detail::texture_from_image(image(p), p.string(), p.string(), 0, 0, 0, 0));
      index = static_cast<int>(map.textures.size() - 1);
    } else if (!ts.image.empty()) {
      const fs::path p = ts.dir / ts.image;
      const ImageF& img = image(p);
      const int columns = ts.columns > 0 ? ts.columns
                                         : std::max(1, (img.width - 2 * ts.margin + ts.spacing) /
                                                           (ts.tilewidth + ts.spacing));
      const int x = ts.margin + (local % columns) * (ts.tilewidth + ts.spacing);
      const int y = ts.margin + (local / columns) * (ts.tileheight + ts.spacing);
      map.textures.push_back(detail::texture_from_image(img, p.string(), fmt::format("{}#{}", p.string(), local), x,
                                                        y, ts.tilewidth, ts.tileheight));
      index = static_cast<int>(map.textures.size() - 1);
    } else {
      fail(file, path, fmt::format("tile {} of {} has no image and no texture property", local, ts.where));
    }
    if (index > 32767) fail(file, path, "too many textures");
    ts.texture[local] = index;
    return static_cast<int16_t>(index);
  }

  std::vector<uint32_t> layer_data(const json& layer, const std::string& path, int w, int h) {
    const json& data = member(layer, "data", file, path);
    const size_t n = static_cast<size_t>(w) * static_cast<size_t>(h);
    std::vector<uint32_t> gids;
    const std::string encoding = string_member(layer, "encoding", file, path, "csv");
    if (encoding == "csv") {
      if (!data.is_array()) fail(file, path + ".data", "expected an array of tile ids (encoding csv)");
      if (data.size() != n)
        fail(file, path + ".data", fmt::format("expected {} tile ids ({}x{}), found {}", n, w, h, data.size()));
      gids.reserve(n);
      for (size_t k = 0; k < n; ++k) {
        if (!data[k].is_number_unsigned() || data[k].get<uint64_t>() > 0xFFFFFFFFull)
          fail(file, fmt::format("{}.data[{}]", path, k), "expected a tile id (an unsigned 32-bit integer)");
        gids.push_back(static_cast<uint32_t>(data[k].get<uint64_t>()));
      }
      return gids;
    }
    if (encoding != "base64") fail(file, path + ".encoding", fmt::format("expected csv or base64, found '{}'", encoding));
    if (!data.is_string()) fail(file, path + ".data", "expected a base64 string");
    const std::string raw = base64(data.get<std::string>(), path + ".data");
    const std::string compression = string_member(layer, "compression", file, path, "");
    std::string bytes;
    if (compression.empty()) {
      bytes = raw;
    } else if (compression == "zlib" || compression == "gzip") {
      bytes = inflate(raw, compression == "gzip", n * 4, path + ".data");
    } else if (compression == "zstd") {
      fail(file, path + ".compression", "zstd-compressed layers are not supported: save the map with zlib or gzip");
    } else {
      fail(file, path + ".compression", fmt::format("expected zlib, gzip or nothing, found '{}'", compression));
    }
    if (bytes.size() != n * 4)
      fail(file, path + ".data", fmt::format("expected {} tile ids ({}x{}), found {} bytes", n, w, h, bytes.size()));
    gids.resize(n);
    for (size_t k = 0; k < n; ++k) {
      const auto* b = reinterpret_cast<const unsigned char*>(bytes.data() + 4 * k);
      gids[k] = uint32_t{b[0]} | uint32_t{b[1]} << 8 | uint32_t{b[2]} << 16 | uint32_t{b[3]} << 24;
    }
    return gids;
  }

  std::string base64(const std::string& s, const std::string& path) {
    std::string out;
    out.reserve(s.size() * 3 / 4);
    uint32_t acc = 0;
    int bits = 0;
    size_t k = 0;
    for (; k < s.size(); ++k) {
      const char ch = s[k];
      int v;
      if (ch >= 'A' && ch <= 'Z') v = ch - 'A';
      else if (ch >= 'a' && ch <= 'z') v = ch - 'a' + 26;
      else if (ch >= '0' && ch <= '9') v = ch - '0' + 52;
      else if (ch == '+') v = 62;
      else if (ch == '/') v = 63;
      else if (ch == '=') break;
      else if (ch == ' ' || ch == '\n' || ch == '\r' || ch == '\t') continue;
      else fail(file, path, fmt::format("invalid base64 character at offset {}", k));
      acc = acc << 6 | static_cast<uint32_t>(v);
      bits += 6;
      if (bits >= 8) {
        bits -= 8;
        out.push_back(static_cast<char>(acc >> bits & 0xff));
      }
    }
    for (; k < s.size(); ++k)
      if (s[k] != '=' && s[k] != ' ' && s[k] != '\n' && s[k] != '\r')
        fail(file, path, fmt::format("invalid base64: data after the padding at offset {}", k));
    return out;
  }

  std::string inflate(const std::string& in, bool gzip, size_t expected, const std::string& path) {
    z_stream z{};
    if (inflateInit2(&z, gzip ? 16 + MAX_WBITS : MAX_WBITS) != Z_OK) fail(file, path, "cannot start zlib");
    std::string out(expected + 1, '\0');  // one more: a longer stream is an error
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
    z.avail_in = static_cast<uInt>(in.size());
    z.next_out = reinterpret_cast<Bytef*>(out.data());
    z.avail_out = static_cast<uInt>(out.size());
    const int rc = ::inflate(&z, Z_FINISH);
    const size_t produced = out.size() - z.avail_out;
    inflateEnd(&z);
    if (rc != Z_STREAM_END)
      fail(file, path, fmt::format("corrupt or truncated {} data ({})", gzip ? "gzip" : "zlib",
                                   rc == Z_BUF_ERROR ? "more data than the layer holds, or truncated" : "invalid"));
    out.resize(produced);
    return out;
  }
};

}  // namespace

Map load_tiled_map(const std::string& file) {
  const json root = parse_json(file);
  Map map;
  map.source = file;
  Loader L{map, file, fs::path(file).parent_path(), {}, {}};
  if (!root.is_object()) fail(file, "", "expected a Tiled map (a JSON object)");
  if (root.contains("infinite") && root["infinite"].is_boolean() && root["infinite"].get<bool>())
    fail(file, "infinite", "infinite maps are not supported: uncheck Map > Map Properties > Infinite");
  if (root.contains("orientation") && string_member(root, "orientation", file, "") != "orthogonal")
    fail(file, "orientation", "expected an orthogonal map");
  map.width = int_member(root, "width", file, "", 1, 4096);
  map.height = int_member(root, "height", file, "", 1, 4096);
  const int tw = int_member(root, "tilewidth", file, "", 1, 4096);
  const int th = int_member(root, "tileheight", file, "", 1, 4096);

  // Map properties: fog, sky.
  {
    Tile props;
    props.properties = json_properties(root, file, "");
    map.fog = L.property_number(&props, "fog", map.fog, "properties");
    if (!(map.fog >= 0 && map.fog <= 100)) fail(file, "properties", "fog must be from 0 to 100");
  }

  const json& sets = member(root, "tilesets", file, "");
  if (!sets.is_array()) fail(file, "tilesets", "expected an array");
  for (size_t k = 0; k < sets.size(); ++k) {
    const std::string p = fmt::format("tilesets[{}]", k);
    const int firstgid = int_member(sets[k], "firstgid", file, p, 1, 0x0FFFFFFF);
    Tileset ts;
    if (sets[k].contains("source")) {
      const std::string src = string_member(sets[k], "source", file, p);
      const fs::path path = L.dir / src;
      const std::string ext = path.extension().string();
      if (ext == ".tsx") {
        ts = xml_tileset(path.string());
      } else if (ext == ".tsj" || ext == ".json") {
        ts = json_tileset(parse_json(path.string()), path.string(), "", path.parent_path());
      } else {
        fail(file, p + ".source", fmt::format("expected a .tsj or .tsx tileset, found '{}'", src));
      }
    } else {
      ts = json_tileset(sets[k], file, p, L.dir);
    }
    ts.firstgid = static_cast<uint32_t>(firstgid);
    L.tilesets.push_back(std::move(ts));
  }

  const int16_t default_floor = static_cast<int16_t>(map.texture_index("tiles"));
  const int16_t default_ceiling = static_cast<int16_t>(map.texture_index("plaster"));
  Cell base;
  base.floor_texture = default_floor;
  base.ceiling_texture = default_ceiling;
  map.cells.assign(static_cast<size_t>(map.width) * static_cast<size_t>(map.height), base);

  // The layers, groups opened; tile layers by name, then objects (they need the cells).
  std::vector<std::pair<const json*, std::string>> tile_layers, object_layers;
  std::vector<std::pair<const json*, std::string>> stack{{&member(root, "layers", file, ""), "layers"}};
  while (!stack.empty()) {
    auto [list, path] = stack.back();
    stack.pop_back();
    if (!list->is_array()) fail(file, path, "expected an array");
    for (size_t k = 0; k < list->size(); ++k) {
      const json& layer = (*list)[k];
      const std::string p = fmt::format("{}[{}]", path, k);
      const std::string type = string_member(layer, "type", file, p);
      if (type == "group") stack.push_back({&member(layer, "layers", file, p), p + ".layers"});
      else if (type == "tilelayer") tile_layers.push_back({&layer, p});
      else if (type == "objectgroup") object_layers.push_back({&layer, p});
    }
  }
  bool have_walls = false;
  std::vector<bool> door_given(map.cells.size(), false);
  for (const std::string name : {"floor", "ceiling", "walls"})
    for (const auto& [layer, p] : tile_layers) {
      if (string_member(*layer, "name", file, p, "") != name) continue;
      const int w = int_member(*layer, "width", file, p, 1, 4096, map.width);
      const int h = int_member(*layer, "height", file, p, 1, 4096, map.height);
      if (w != map.width || h != map.height)
        fail(file, p, fmt::format("the layer is {}x{}, the map {}x{}", w, h, map.width, map.height));
      const std::vector<uint32_t> gids = L.layer_data(*layer, p, w, h);
      have_walls = have_walls || name == std::string("walls");
      for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
          const size_t at = static_cast<size_t>(j) * static_cast<size_t>(w) + static_cast<size_t>(i);
          int local = 0;
          uint32_t flips = 0;
          const std::string dp = fmt::format("{}.data[{}]", p, at);
          Tileset* ts = L.find(gids[at], local, dp, &flips);
          if (!ts) continue;
          Cell& cell = map.cells[at];
          const Tile* t = L.tile(*ts, local);
          const int16_t tex = L.texture(*ts, local, flips, dp);
          if (name == std::string("floor")) {
            cell.floor_texture = tex;
            cell.floor = static_cast<float>(L.property_number(t, "height", cell.floor, dp));
          } else if (name == std::string("ceiling")) {
            cell.ceiling_texture = tex;
            cell.ceiling = static_cast<float>(L.property_number(t, "height", cell.ceiling, dp));
          } else {
            cell.wall_texture = tex;
            const std::string kind = L.property_string(t, "kind", "solid");
            if (kind == "solid") {
              cell.kind = CellKind::kSolid;
              cell.floor_texture = tex;
            } else if (kind == "door") {
              cell.kind = CellKind::kDoor;
              const std::string o = L.property_string(t, "door", "");
              if (o != "" && o != "x" && o != "y") fail(file, dp, "the tile's door property must be x or y");
              cell.door_along_y = o == "x";
              door_given[at] = !o.empty();
              cell.open = static_cast<float>(L.property_number(t, "open", 0, dp));
              if (!(cell.open >= 0 && cell.open <= 1)) fail(file, dp, "the tile's open property must be in [0, 1]");
            } else if (kind == "thin") {
              cell.kind = CellKind::kThin;
              const std::string e = L.property_string(t, "edge", "");
              if (e == "w") cell.edge = Edge::kWest;
              else if (e == "e") cell.edge = Edge::kEast;
              else if (e == "n") cell.edge = Edge::kNorth;
              else if (e == "s") cell.edge = Edge::kSouth;
              else fail(file, dp, "a thin wall tile needs an edge property: n, s, e or w");
            } else if (kind == "diagonal") {
              cell.kind = CellKind::kDiagonal;
              const std::string d = L.property_string(t, "diagonal", "/");
              if (d != "/" && d != "\\") fail(file, dp, "the tile's diagonal property must be / or \\");
              cell.slash = d == "/";
            } else {
              fail(file, dp, fmt::format("the tile's kind must be solid, door, thin or diagonal, not '{}'", kind));
            }
            cell.height = static_cast<float>(L.property_number(t, "height", -1, dp));
          }
        }
    }
  if (!have_walls) fail(file, "layers", "no tile layer named \"walls\"");
  for (size_t at = 0; at < map.cells.size(); ++at) {
    Cell& c = map.cells[at];
    if (c.is_wall() && c.height < 0) c.height = c.ceiling;
    if (!(std::abs(c.floor) <= 64 && std::abs(c.ceiling) <= 64 && c.height <= 64))
      fail(file, "layers", fmt::format("cell {},{}: heights must be within [-64, 64]",
                                       at % static_cast<size_t>(map.width), at / static_cast<size_t>(map.width)));
    if (c.is_wall() && !(c.height > 0)) fail(file, "layers", "a wall's height must be positive");
    if (!(c.ceiling > c.floor))
      fail(file, "layers", fmt::format("cell {},{}: the ceiling ({}) must be above the floor ({})",
                                       at % static_cast<size_t>(map.width), at / static_cast<size_t>(map.width),
                                       c.ceiling, c.floor));
  }
  for (int j = 0; j < map.height; ++j)
    for (int i = 0; i < map.width; ++i) {
      const size_t at = static_cast<size_t>(j) * static_cast<size_t>(map.width) + static_cast<size_t>(i);
      if (map.cells[at].kind == CellKind::kDoor && !door_given[at])
        map.cells[at].door_along_y = detail::door_along_y_from_neighbours(map, i, j);
    }

  // Objects: the start, sprites, doors.
  FileLoc start_where{file};
  for (const auto& [layer, p] : object_layers) {
    if (string_member(*layer, "name", file, p, "") != "objects") continue;
    const json& objects = member(*layer, "objects", file, p);
    if (!objects.is_array()) fail(file, p + ".objects", "expected an array");
    for (size_t k = 0; k < objects.size(); ++k) {
      const json& o = objects[k];
      const std::string op = fmt::format("{}.objects[{}]", p, k);
      std::string kind = string_member(o, "class", file, op, "");
      if (kind.empty()) kind = string_member(o, "type", file, op, "");
      auto num = [&](const char* key, double fallback) {
        if (!o.contains(key)) return fallback;
        if (!o[key].is_number()) fail(file, op + "." + key, "expected a number");
        return o[key].get<double>();
      };
      const double x = num("x", 0), y = num("y", 0), w = num("width", 0), h = num("height", 0);
      const bool point = o.contains("point") && o["point"].is_boolean() && o["point"].get<bool>();
      const bool has_gid = o.contains("gid");
      // The centre: a tile object's (x, y) is its bottom-left corner; a rectangle's the top-left.
      double cx = x, cy = y;
      if (has_gid) {
        cx = x + w / 2;
        cy = y - h / 2;
      } else if (!point) {
        cx = x + w / 2;
        cy = y + h / 2;
      }
      cx /= tw;
      cy /= th;
      Tile props;
      props.properties = json_properties(o, file, op);
      if (kind == "start") {
        map.start = {cx, cy, L.property_number(&props, "heading", 0, op + ".properties")};
        map.has_start = true;
        start_where = FileLoc{fmt::format("{}: {}", file, op)};
      } else if (kind == "sprite") {
        Sprite s;
        s.x = cx;
        s.y = cy;
        s.size = L.property_number(&props, "size", 1, op + ".properties");
        if (!(s.size > 0 && s.size <= 16)) fail(file, op, "a sprite's size must be in (0, 16]");
        const std::string name = L.property_string(&props, "texture", "");
        if (!name.empty()) {
          s.texture = map.texture_index(name);
          if (s.texture < 0) fail(file, op, fmt::format("unknown built-in texture '{}'", name));
        } else if (has_gid) {
          if (!o["gid"].is_number_unsigned()) fail(file, op + ".gid", "expected a tile id");
          int local = 0;
          uint32_t flips = 0;
          if (o["gid"].get<uint64_t>() > 0xFFFFFFFFull) fail(file, op + ".gid", "expected a 32-bit tile id");
          Tileset* ts = L.find(static_cast<uint32_t>(o["gid"].get<uint64_t>()), local, op + ".gid", &flips);
          if (!ts) fail(file, op + ".gid", "a sprite needs a tile (gid 0 is none)");
          s.texture = L.texture(*ts, local, flips, op + ".gid");
        } else {
          fail(file, op, "a sprite needs a tile (gid) or a texture property");
        }
        const int si = static_cast<int>(std::floor(s.x)), sj = static_cast<int>(std::floor(s.y));
        if (!map.inside(si, sj)) fail(file, op, "the sprite is outside the map");
        map.sprites.push_back(s);
      } else if (kind == "door") {
        const int i = static_cast<int>(std::floor(cx)), j = static_cast<int>(std::floor(cy));
        if (!map.inside(i, j)) fail(file, op, "the door is outside the map");
        Cell& c = map.at(i, j);
        c.kind = CellKind::kDoor;
        c.wall_texture = static_cast<int16_t>(map.texture_index(L.property_string(&props, "texture", "door")));
        if (c.wall_texture < 0) fail(file, op, "unknown built-in texture for the door");
        c.height = c.ceiling;
        c.open = static_cast<float>(L.property_number(&props, "open", 0, op + ".properties"));
        if (!(c.open >= 0 && c.open <= 1)) fail(file, op, "the door's open property must be in [0, 1]");
        const std::string orient = L.property_string(&props, "door", "");
        if (orient != "" && orient != "x" && orient != "y") fail(file, op, "the door property must be x or y");
        c.door_along_y = orient.empty() ? detail::door_along_y_from_neighbours(map, i, j) : orient == "x";
      }
    }
  }
  detail::check_start(map, start_where);
  return map;
}

}  // namespace raycast::maze
