// Frames to files: the project's PNG and PFM writers (io/image).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <raycast/error.hpp>
#include <raycast/terrain.hpp>

#include "io/image.hpp"

namespace raycast {

namespace {
bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}
}  // namespace

void write_terrain_png(const std::string& path, const TerrainFrame& frame) {
  std::vector<uint8_t> rgb(frame.rgba.size() * 3);
  for (size_t i = 0; i < frame.rgba.size(); ++i) {
    const uint32_t c = frame.rgba[i];
    rgb[3 * i] = static_cast<uint8_t>(c & 0xFF);
    rgb[3 * i + 1] = static_cast<uint8_t>((c >> 8) & 0xFF);
    rgb[3 * i + 2] = static_cast<uint8_t>((c >> 16) & 0xFF);
  }
  write_png8(path, frame.width, frame.height, 3, rgb.data());
}

double write_terrain_depth(const std::string& path, const TerrainFrame& frame) {
  if (frame.depth.size() != frame.rgba.size()) throw Error(FileLoc{path}, "the frame has no depth");
  if (ends_with(path, ".pfm")) {
    write_pfm(path, frame.width, frame.height, 1, frame.depth.data());
    return 1;
  }
  if (!ends_with(path, ".png")) throw Error(FileLoc{path}, "a depth map is written as .pfm or .png");
  float far = 0;
  for (float d : frame.depth)
    if (std::isfinite(d)) far = std::max(far, d);
  // 16 bits over [0, far]: distance = code × scale, 0 for the sky.
  const double scale = far > 0 ? far / 65535.0 : 1;
  std::vector<uint16_t> codes(frame.depth.size());
  for (size_t i = 0; i < codes.size(); ++i)
    codes[i] = std::isfinite(frame.depth[i])
                   ? static_cast<uint16_t>(std::clamp(std::lround(frame.depth[i] / scale), 1L, 65535L))
                   : 0;
  write_png16(path, frame.width, frame.height, 1, codes.data());
  return scale;
}

}  // namespace raycast
