#include "render/texture.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "geometry/primitive_support.hpp"

namespace raycast {

namespace {

using primitive_support::wrap01;

// Sign-safe parity of an integer-valued double (fmod keeps the sign, so -1
// is odd too); no conversion to an integer type that could overflow.
bool odd(double integral) { return std::fmod(integral, 2.0) != 0; }

// Distance of x from the nearest integer, in [0, 0.5]; NaN stays NaN.
double from_integer(double x) {
  const double f = x - std::floor(x);
  return std::min(f, 1 - f);
}

Color sample_image(const ImageF& img, const Uv& uv, const Color& base) {
  const int w = img.width, h = img.height, c = img.channels;
  if (w <= 0 || h <= 0 || c <= 0 ||
      img.data.size() < static_cast<size_t>(w) * static_cast<size_t>(h) * static_cast<size_t>(c))
    return base;
  // Texel (i, j) has its centre at ((i + 0.5) / w, (j + 0.5) / h), row 0 on
  // top. Wrapping first bounds tx to [-0.5, w - 0.5], so the int conversions
  // below are safe for any uv.
  const double tx = wrap01(uv.u) * w - 0.5, ty = wrap01(uv.v) * h - 0.5;
  const double fx0 = std::floor(tx), fy0 = std::floor(ty);
  const double fx = tx - fx0, fy = ty - fy0;
  int x0 = static_cast<int>(fx0), y0 = static_cast<int>(fy0);
  if (x0 < 0) x0 += w;
  if (y0 < 0) y0 += h;
  const int x1 = x0 + 1 < w ? x0 + 1 : 0, y1 = y0 + 1 < h ? y0 + 1 : 0;
  auto texel = [&](int x, int y) {
    return img.data.data() + (static_cast<size_t>(y) * static_cast<size_t>(w) + static_cast<size_t>(x)) *
                                 static_cast<size_t>(c);
  };
  const float* t00 = texel(x0, y0);
  const float* t10 = texel(x1, y0);
  const float* t01 = texel(x0, y1);
  const float* t11 = texel(x1, y1);
  auto lerp2 = [&](int k) {
    const double top = t00[k] + fx * (t10[k] - t00[k]);
    const double bottom = t01[k] + fx * (t11[k] - t01[k]);
    return top + fy * (bottom - top);
  };
  double r, g, b, a = 1;
  if (c >= 3) {
    r = lerp2(0);
    g = lerp2(1);
    b = lerp2(2);
    if (c >= 4) a = lerp2(3);
  } else {
    r = g = b = lerp2(0);
    if (c == 2) a = lerp2(1);
  }
  return {r * base.r, g * base.g, b * base.b, a * base.a};
}

}  // namespace

Color sample_texture(const Texture& tex, const std::vector<ImageF>& images, const Uv& uv, const Color& base) {
  switch (tex.kind) {
    case Texture::Kind::kNone:
      return base;
    case Texture::Kind::kChecker: {
      // floor, not truncation: the cells either side of 0 differ in parity,
      // so there is no double-width square at the origin.
      const bool second = odd(std::floor(uv.u * tex.scale)) != odd(std::floor(uv.v * tex.scale));
      return second ? tex.color2 : base;
    }
    case Texture::Kind::kGrid: {
      const double half = 0.5 * tex.line_width;
      const bool line = from_integer(uv.u * tex.scale) < half || from_integer(uv.v * tex.scale) < half;
      return line ? tex.color2 : base;
    }
    case Texture::Kind::kImage:
      if (tex.image < 0 || static_cast<size_t>(tex.image) >= images.size()) return base;
      return sample_image(images[static_cast<size_t>(tex.image)], uv, base);
  }
  return base;
}

}  // namespace raycast
