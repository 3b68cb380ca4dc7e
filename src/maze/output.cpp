// raycast maze — writing frames, depth maps and the built-in textures.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "io/image.hpp"
#include "raycast/error.hpp"
#include "raycast/maze.hpp"

namespace raycast::maze {

void write_frame_png(const std::string& path, const Frame& frame) {
  std::vector<uint8_t> rgb(frame.rgba.size() * 3);
  for (size_t k = 0; k < frame.rgba.size(); ++k) {
    const uint32_t c = frame.rgba[k];
    rgb[3 * k] = static_cast<uint8_t>(c & 0xff);
    rgb[3 * k + 1] = static_cast<uint8_t>(c >> 8 & 0xff);
    rgb[3 * k + 2] = static_cast<uint8_t>(c >> 16 & 0xff);
  }
  write_png8(path, frame.width, frame.height, 3, rgb.data());
}

double write_frame_depth(const std::string& path, const Frame& frame, const View& view) {
  const std::vector<float> d = ray_depth(frame, view);
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".png") {
    float far = 0;
    for (float v : d)
      if (std::isfinite(v)) far = std::max(far, v);
    const double scale = far > 0 ? far / 65535.0 : 1;
    std::vector<uint16_t> codes(d.size());
    for (size_t k = 0; k < d.size(); ++k)
      codes[k] = std::isfinite(d[k]) ? static_cast<uint16_t>(std::clamp(std::lround(d[k] / scale), 1l, 65535l)) : 0;
    write_png16(path, frame.width, frame.height, 1, codes.data());
    return scale;
  }
  write_pfm(path, frame.width, frame.height, 1, d.data());
  return 1;
}

void write_builtin_textures(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  for (const std::string& name : builtin_texture_names()) {
    const Texture t = builtin_texture(name);
    std::vector<uint8_t> px(static_cast<size_t>(t.width) * static_cast<size_t>(t.height) * 4);
    for (int v = 0; v < t.height; ++v)
      for (int u = 0; u < t.width; ++u) {
        const uint32_t c = t.at(u, v);
        uint8_t* p = px.data() + (static_cast<size_t>(v) * static_cast<size_t>(t.width) + static_cast<size_t>(u)) * 4;
        p[0] = static_cast<uint8_t>(c & 0xff);
        p[1] = static_cast<uint8_t>(c >> 8 & 0xff);
        p[2] = static_cast<uint8_t>(c >> 16 & 0xff);
        p[3] = static_cast<uint8_t>(c >> 24);
      }
    write_png8((std::filesystem::path(dir) / (name + ".png")).string(), t.width, t.height, 4, px.data());
  }
}

}  // namespace raycast::maze
