// The built-in procedural textures: every example works with no image files.
// Each is 64 x 64 texels made from integer hashes (the same bytes on every
// machine), drawn here, not taken from any game.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "raycast/maze.hpp"

namespace raycast::maze {

namespace {

constexpr int kSize = 64;

uint32_t hash2(uint32_t x, uint32_t y, uint32_t seed) {
  uint32_t h = x * 0x8da6b343u ^ y * 0xd8163841u ^ seed * 0xcb1ab31fu;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return h;
}
// Noise in [0, 1).
double noise(int x, int y, uint32_t seed) {
  return static_cast<double>(hash2(static_cast<uint32_t>(x), static_cast<uint32_t>(y), seed) >> 8) / 16777216.0;
}

uint32_t rgba(double r, double g, double b, double a = 1) {
  auto code = [](double v) { return static_cast<uint32_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255)); };
  return code(r) | code(g) << 8 | code(b) << 16 | code(a) << 24;
}

using Painter = std::function<uint32_t(int u, int v)>;

Texture paint(const std::string& name, const Painter& p) {
  Texture t;
  t.name = name;
  t.width = t.height = kSize;
  t.texels.resize(kSize * kSize);
  for (int u = 0; u < kSize; ++u)
    for (int v = 0; v < kSize; ++v) t.texels[static_cast<size_t>(u) * kSize + static_cast<size_t>(v)] = p(u, v);
  return t;
}

uint32_t brick(int u, int v) {
  const int row = v / 16, x = (u + (row % 2) * 16) % 32, y = v % 16;
  if (y < 2 || x < 2) return rgba(0.62, 0.60, 0.55);  // mortar
  const double n = 0.85 + 0.3 * noise(u, v, 1) * 0.5 + 0.15 * noise((u + (row % 2) * 16) / 32, row, 2);
  return rgba(0.62 * n, 0.22 * n, 0.16 * n);
}
uint32_t stone(int u, int v) {
  const int bx = u / 32, by = v / 21;
  const int x = u % 32, y = v % 21;
  if (x < 1 || y < 1) return rgba(0.2, 0.2, 0.22);
  const double n = 0.45 + 0.15 * noise(bx, by, 3) + 0.12 * noise(u, v, 4);
  return rgba(n, n, n * 1.05);
}
uint32_t wood(int u, int v) {
  const int plank = u / 16;
  if (u % 16 == 0) return rgba(0.18, 0.1, 0.05);
  const double grain = 0.5 + 0.5 * std::sin((v + 7 * plank) * 0.45 + 3 * noise(plank, v / 8, 5));
  const double n = 0.75 + 0.15 * grain + 0.1 * noise(u, v, 6);
  return rgba(0.55 * n, 0.34 * n, 0.17 * n);
}
uint32_t metal(int u, int v) {
  const int x = u % 32, y = v % 32;
  if ((x - 4) * (x - 4) + (y - 4) * (y - 4) <= 3) return rgba(0.8, 0.82, 0.85);  // rivet
  if (x == 0 || y == 0) return rgba(0.15, 0.17, 0.2);
  const double n = 0.38 + 0.05 * noise(u, v / 4, 7) + 0.1 * v / kSize;
  return rgba(n * 0.9, n, n * 1.2);
}
uint32_t moss(int u, int v) {
  const uint32_t s = stone(u, v);
  const double g = noise(u / 4, v / 4, 8);
  if (g < 0.35) return s;
  return rgba(0.16 + 0.1 * noise(u, v, 9), 0.38 + 0.15 * noise(u, v, 10), 0.12);
}
uint32_t tiles(int u, int v) {
  const bool dark = ((u / 16) + (v / 16)) % 2 == 1;
  if (u % 16 == 0 || v % 16 == 0) return rgba(0.3, 0.3, 0.3);
  const double n = (dark ? 0.32 : 0.6) + 0.06 * noise(u, v, 11);
  return rgba(n, n * 0.97, n * 0.9);
}
uint32_t plaster(int u, int v) {
  const double n = 0.7 + 0.08 * noise(u, v, 12) + 0.05 * noise(u / 8, v / 8, 13);
  if (u % 32 == 0 || v % 32 == 0) return rgba(0.5, 0.5, 0.48);
  return rgba(n, n, n * 0.95);
}
uint32_t grass(int u, int v) {
  const double n = 0.6 + 0.4 * noise(u, v, 14);
  return rgba(0.2 * n, 0.5 * n, 0.15 * n);
}
uint32_t door(int u, int v) {
  if (u < 3 || u > 60 || v < 3 || v > 60) return rgba(0.35, 0.35, 0.4);  // frame
  if (u >= 50 && u <= 54 && v >= 30 && v <= 34) return rgba(0.9, 0.8, 0.3);  // handle
  if ((u >= 10 && u <= 53 && (v == 10 || v == 28 || v == 36 || v == 54)) ||
      (v >= 10 && v <= 54 && (u == 10 || u == 53)))
    return rgba(0.2, 0.28, 0.4);
  const double n = 0.85 + 0.15 * noise(u, v / 3, 15);
  return rgba(0.25 * n, 0.4 * n, 0.6 * n);
}
uint32_t checker(int u, int v) { return ((u / 8) + (v / 8)) % 2 ? rgba(0.9, 0.9, 0.9) : rgba(0.1, 0.1, 0.1); }
uint32_t barrel(int u, int v) {
  const double x = (u - 31.5) / 20.0;
  if (std::abs(x) > 1 || v < 20) return 0;  // transparent
  const double shade = 0.55 + 0.45 * std::sqrt(1 - x * x);
  if (v % 14 < 2 || v > 61) return rgba(0.3 * shade, 0.3 * shade, 0.32 * shade);  // hoops
  return rgba(0.5 * shade, 0.3 * shade, 0.12 * shade);
}
uint32_t lamp(int u, int v) {
  const double dx = u - 31.5;
  if (v < 30) {  // the globe
    const double dy = v - 14.5;
    const double r2 = dx * dx + dy * dy;
    if (r2 > 13 * 13) return 0;
    const double k = 1 - r2 / (13.0 * 13.0);
    return rgba(1, 0.85 + 0.15 * k, 0.4 + 0.5 * k);
  }
  if (std::abs(dx) <= 1.5) return rgba(0.25, 0.25, 0.25);  // the post
  if (v >= 60 && std::abs(dx) <= 10) return rgba(0.2, 0.2, 0.2);  // the base
  return 0;
}
uint32_t pillar(int u, int v) {
  const double x = (u - 31.5) / 12.0;
  const bool cap = v < 6 || v > 57;
  if (std::abs(x) > (cap ? 1.4 : 1.0)) return 0;
  const double shade = cap ? 0.8 : 0.5 + 0.5 * std::sqrt(std::max(0.0, 1 - x * x));
  return rgba(0.8 * shade, 0.78 * shade, 0.7 * shade);
}

const std::vector<std::pair<std::string, Painter>>& painters() {
  static const std::vector<std::pair<std::string, Painter>> list{
      {"brick", brick},   {"stone", stone}, {"wood", wood},     {"metal", metal},
      {"moss", moss},     {"tiles", tiles}, {"plaster", plaster}, {"grass", grass},
      {"door", door},     {"checker", checker}, {"barrel", barrel}, {"lamp", lamp},
      {"pillar", pillar}};
  return list;
}

}  // namespace

std::vector<std::string> builtin_texture_names() {
  std::vector<std::string> names;
  for (const auto& [name, p] : painters()) names.push_back(name);
  return names;
}

Texture builtin_texture(const std::string& name) {
  for (const auto& [n, p] : painters())
    if (n == name) return paint(n, p);
  throw std::out_of_range("no built-in texture " + name);
}

int Map::texture_index(const std::string& name) {
  for (size_t k = 0; k < textures.size(); ++k)
    if (textures[k].name == name) return static_cast<int>(k);
  for (const auto& [n, p] : painters())
    if (n == name) {
      textures.push_back(paint(n, p));
      return static_cast<int>(textures.size() - 1);
    }
  return -1;
}

}  // namespace raycast::maze
