// libFuzzer target: raycast maze's text maps (src/maze/text_map.cpp) and
// what is drawn from them. Any text either parses or throws raycast::Error
// naming the map; a parsed map is rendered (a small frame from its start,
// and its columns' wall lists) and every pixel must be written, with a
// positive or +inf depth. Anything else — a crash, a sanitizer report,
// another exception, a hang — is a bug.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "raycast/error.hpp"
#include "raycast/maze.hpp"

namespace {

[[noreturn]] void fail(const char* what, const std::string& text) {
  std::fprintf(stderr, "\n==== raycast fuzz: %s\n---- map ----\n%s\n-------------\n", what, text.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace raycast::maze;
  const std::string text(reinterpret_cast<const char*>(data), size);
  Map map;
  try {
    // No base directory: a .png named in the legend is not found (and must be an Error).
    map = parse_text_map(text, "fuzz.txt", "/nonexistent");
  } catch (const raycast::Error& e) {
    if (e.loc().file.rfind("fuzz.txt", 0) != 0 || e.message().empty()) fail("error without the map's name", text);
    return 0;
  }
  if (map.width * map.height > 64 * 64) return 0;  // big maps are fine, just slow to fuzz
  View view{map.start.x, map.start.y, map.start.heading, 66, 10};
  Frame frame;
  frame.rgba.assign(24 * 16, 0);
  try {
    render(map, view, 24, 16, frame);
  } catch (const raycast::Error&) {
    // Only a start on a door or thin wall cell can be refused (render refuses solid cells).
    return 0;
  }
  for (size_t k = 0; k < frame.rgba.size(); ++k) {
    if ((frame.rgba[k] >> 24) != 0xff) fail("a pixel left unwritten", text);
    if (!(frame.depth[k] > 0)) fail("a depth not positive", text);
  }
  for (const ColumnHits& c : cast_columns(map, view, 24, 16)) {
    if (!c.hit) continue;
    if (!(c.first.distance >= 0) || !(c.first.u >= 0 && c.first.u < 1)) fail("a bad first hit", text);
    double last = c.first.distance;
    for (const Hit& h : c.behind) {
      if (!(h.distance >= last)) fail("walls behind out of order", text);
      last = h.distance;
    }
  }
  return 0;
}
