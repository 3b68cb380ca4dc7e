// Writing a render's colour and maps to files.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "io/exr.hpp"
#include "io/image.hpp"
#include "raycast/render.hpp"

namespace raycast {

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && std::equal(suffix.rbegin(), suffix.rend(), s.rbegin(),
                                                 [](char a, char b) { return std::tolower(a) == b; });
}

void require_map_format(const std::string& path, const char* what) {
  if (!ends_with(path, ".png") && !ends_with(path, ".pfm") && !ends_with(path, ".exr"))
    throw Error(FileLoc{path}, std::string(what) + " must be written to a .png, .pfm or .exr file");
}

// The EXR parts of a render, each over the result's own arrays (rgba and
// ids need their own: alpha, and the id of a miss).
struct ExrPasses {
  std::vector<float> rgba;
  std::vector<uint32_t> ids;

  ExrPart color(const RenderResult& r) {
    // Linear light, premultiplied by the centre ray's coverage, as OpenEXR
    // expects: a miss is transparent black; without a depth pass every
    // pixel is opaque.
    const size_t n = static_cast<size_t>(r.width) * r.height;
    rgba.assign(4 * n, 1.0f);
    for (size_t i = 0; i < n; ++i) {
      const bool hit = r.depth.empty() || std::isfinite(r.depth[i]);
      for (int k = 0; k < 3; ++k)
        rgba[4 * i + k] = !hit                ? 0.0f
                          : r.color.empty() ? srgb_to_linear(r.srgb8[3 * i + k] / 255.0f)
                                            : r.color[3 * i + k];
      rgba[4 * i + 3] = hit ? 1.0f : 0.0f;
    }
    return {"rgba", {{"R", rgba.data(), nullptr, 4, 0}, {"G", rgba.data(), nullptr, 4, 1},
                     {"B", rgba.data(), nullptr, 4, 2}, {"A", rgba.data(), nullptr, 4, 3}}};
  }
  static ExrPart depth(const RenderResult& r) { return {"depth", {{"depth.Z", r.depth.data(), nullptr, 1, 0}}}; }
  static ExrPart normals(const RenderResult& r) {
    return {"normal", {{"normal.X", r.normals.data(), nullptr, 3, 0}, {"normal.Y", r.normals.data(), nullptr, 3, 1},
                       {"normal.Z", r.normals.data(), nullptr, 3, 2}}};
  }
  ExrPart id(const RenderResult& r) {
    // RenderResult counts from 1 with 0 for a miss; the file holds the
    // primitive index itself, and 4294967295 for a miss.
    ids.resize(r.ids.size());
    for (size_t i = 0; i < r.ids.size(); ++i) ids[i] = r.ids[i] == 0 ? 0xffffffffu : r.ids[i] - 1;
    return {"id", {{"id", nullptr, ids.data(), 1, 0}}};
  }
};

void write_one_part(const std::string& path, const RenderResult& r, ExrPart part) {
  write_exr(path, r.width, r.height, {std::move(part)});
}

}  // namespace

bool is_exr_path(const std::string& path) { return ends_with(path, ".exr"); }

void write_color_exr(const std::string& path, const RenderResult& r) {
  ExrPasses passes;
  write_one_part(path, r, passes.color(r));
}

void write_aovs(const std::string& path, const RenderResult& r) {
  if (!is_exr_path(path)) throw Error(FileLoc{path}, "--aovs writes an OpenEXR file: name it .exr");
  ExrPasses passes;
  std::vector<ExrPart> parts{passes.color(r)};
  if (!r.depth.empty()) parts.push_back(ExrPasses::depth(r));
  if (!r.normals.empty()) parts.push_back(ExrPasses::normals(r));
  if (!r.ids.empty()) parts.push_back(passes.id(r));
  write_exr(path, r.width, r.height, parts);
}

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
  require_map_format(path, "a depth map");
  if (is_exr_path(path)) {
    write_one_part(path, r, ExrPasses::depth(r));
    return 1;
  }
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
  require_map_format(path, "a normal map");
  if (is_exr_path(path)) {
    write_one_part(path, r, ExrPasses::normals(r));
    return;
  }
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
  if (is_exr_path(path)) {
    ExrPasses passes;
    write_one_part(path, r, passes.id(r));
    return;
  }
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
