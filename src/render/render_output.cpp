// Writing a render's colour and maps to files.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "io/image.hpp"
#include "raycast/render.hpp"

namespace raycast {

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && std::equal(suffix.rbegin(), suffix.rend(), s.rbegin(),
                                                 [](char a, char b) { return std::tolower(a) == b; });
}

void require_png_or_pfm(const std::string& path, const char* what) {
  if (!ends_with(path, ".png") && !ends_with(path, ".pfm"))
    throw Error(FileLoc{path}, std::string(what) + " must be written to a .png or a .pfm file");
}

}  // namespace

void write_color_png(const std::string& path, const RenderResult& r) {
  if (!r.srgb8.empty()) {
    write_png8(path, r.width, r.height, 3, r.srgb8.data());
    return;
  }
  std::vector<uint8_t> bytes(r.color.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, r.color.size(), size_t{1} << 16),
                    [&](const tbb::blocked_range<size_t>& part) {
                      for (size_t i = part.begin(); i < part.end(); ++i)
                        bytes[i] = linear_to_srgb8(r.color[i]);
                    });
  write_png8(path, r.width, r.height, 3, bytes.data());
}

double write_depth(const std::string& path, const RenderResult& r) {
  require_png_or_pfm(path, "a depth map");
  if (ends_with(path, ".pfm")) {
    write_pfm(path, r.width, r.height, 1, r.depth.data());
    return 1;
  }
  float far = 0;
  for (float d : r.depth)
    if (std::isfinite(d)) far = std::max(far, d);
  // 16 bits over [0, far]: code = depth / scale, 0 reserved for a miss.
  const double scale = far > 0 ? far / 65535.0 : 1;
  std::vector<uint16_t> codes(r.depth.size());
  for (size_t i = 0; i < r.depth.size(); ++i)
    codes[i] = std::isfinite(r.depth[i])
                   ? static_cast<uint16_t>(std::clamp(std::lround(r.depth[i] / scale), 1l, 65535l))
                   : 0;
  write_png16(path, r.width, r.height, 1, codes.data());
  return scale;
}

void write_normals(const std::string& path, const RenderResult& r) {
  require_png_or_pfm(path, "a normal map");
  if (ends_with(path, ".pfm")) {
    write_pfm(path, r.width, r.height, 3, r.normals.data());
    return;
  }
  std::vector<uint8_t> bytes(r.normals.size());
  for (size_t i = 0; i < r.normals.size(); i += 3) {
    const bool miss = r.normals[i] == 0 && r.normals[i + 1] == 0 && r.normals[i + 2] == 0;
    for (int k = 0; k < 3; ++k)
      bytes[i + k] =
          miss
              ? 0
              : static_cast<uint8_t>(std::clamp(std::lround((r.normals[i + k] * 0.5 + 0.5) * 255), 0l, 255l));
  }
  write_png8(path, r.width, r.height, 3, bytes.data());
}

void write_ids(const std::string& path, const RenderResult& r) {
  std::vector<uint8_t> bytes(r.ids.size() * 3);
  for (size_t i = 0; i < r.ids.size(); ++i) {
    if (r.ids[i] == 0) continue;
    // A hash spreads neighbouring ids over distinct, bright colours.
    uint32_t h = r.ids[i] * 2654435761u;
    h ^= h >> 15;
    h *= 2246822519u;
    h ^= h >> 13;
    for (int k = 0; k < 3; ++k) bytes[3 * i + k] = static_cast<uint8_t>(64 + ((h >> (8 * k)) & 0xff) % 192);
  }
  write_png8(path, r.width, r.height, 3, bytes.data());
}

}  // namespace raycast
