// The volume command's pictures, through the project's PNG / PFM writers.
#include <algorithm>
#include <cmath>

#include "io/image.hpp"
#include "raycast/volume.hpp"

namespace raycast::volume {

void write_rgb(const std::string& path, int width, int height, const std::vector<float>& rgb) {
  ImageF img(width, height, 3);
  img.data = rgb;
  write_png_srgb(path, img);
}

void write_grey(const std::string& path, int width, int height, const std::vector<float>& values, double window,
                double level) {
  std::vector<uint8_t> px(values.size());
  for (size_t i = 0; i < values.size(); ++i) {
    const double g =
        std::isnan(values[i]) ? 0.0 : std::clamp((values[i] - (level - 0.5 * window)) / window, 0.0, 1.0);
    px[i] = static_cast<uint8_t>(std::lround(255 * g));
  }
  write_png8(path, width, height, 1, px.data());
}

void write_values_pfm(const std::string& path, int width, int height, const std::vector<float>& values) {
  write_pfm(path, width, height, 1, values.data());
}

void to_rgba8(const RenderResult& r, bool grey, std::vector<uint8_t>& rgba) {
  const size_t n = static_cast<size_t>(r.width) * static_cast<size_t>(r.height);
  rgba.resize(4 * n);
  for (size_t i = 0; i < n; ++i) {
    for (size_t c = 0; c < 3; ++c) {
      const float v = r.rgb[3 * i + c];
      rgba[4 * i + c] = grey ? static_cast<uint8_t>(std::lround(255 * std::clamp(v, 0.0f, 1.0f))) : linear_to_srgb8(v);
    }
    rgba[4 * i + 3] = 255;
  }
}

}  // namespace raycast::volume
