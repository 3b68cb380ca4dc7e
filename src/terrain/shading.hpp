// Colour for terrain without a colour map (height bands and slope), the
// sun's light, the sky and the fog: one model for both renderers, so their
// pictures differ only where their geometry does.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "io/image.hpp"
#include "terrain/height_field.hpp"

namespace raycast::terrain {

struct Rgb {
  float r = 0, g = 0, b = 0;
};

inline Rgb mix(const Rgb& a, const Rgb& b, float t) {
  return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t};
}
inline float smoothstep(float e0, float e1, float x) {
  const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3 - 2 * t);
}

// Linear-light colours.
constexpr Rgb kHaze{0.62f, 0.70f, 0.80f};    // the sky at the horizon, and the fog
constexpr Rgb kZenith{0.16f, 0.30f, 0.62f};  // the sky straight up
constexpr Rgb kSun{1.00f, 0.95f, 0.85f};
constexpr Rgb kAmbient{0.28f, 0.31f, 0.36f};

/// Albedo from the height's place between the map's lowest and highest
/// samples and the slope (nz: the normal's z): water on the flat lowest
/// ground, then grass, forest, bare rock on steep ground, snow high up.
inline Rgb band_albedo(float height, float min_h, float max_h, float nz) {
  const float relief = std::max(max_h - min_h, 1e-6f);
  const float t = (height - min_h) / relief;
  if (t <= 1e-4f && nz > 0.9999f) return {0.035f, 0.09f, 0.16f};  // water
  const Rgb shore{0.42f, 0.38f, 0.24f}, grass{0.13f, 0.24f, 0.06f}, forest{0.05f, 0.12f, 0.04f},
      rock{0.23f, 0.20f, 0.17f}, snow{0.80f, 0.82f, 0.86f};
  Rgb c = mix(shore, grass, smoothstep(0.0f, 0.05f, t));
  c = mix(c, forest, smoothstep(0.15f, 0.35f, t));
  c = mix(c, rock, smoothstep(0.40f, 0.60f, t));
  // Steep ground is bare rock at any height.
  c = mix(c, rock, smoothstep(0.9f, 0.75f, nz));
  // Snow on the upper third of the relief where it can lie.
  const float snow_share = smoothstep(0.62f, 0.72f, t) * smoothstep(0.6f, 0.8f, nz);
  return mix(c, snow, snow_share);
}

/// Sun and sky light on a surface of normal n (unit), `lit` 0 in shadow.
inline Rgb shade(const Rgb& albedo, double nx, double ny, double nz, const Vec3& sun, float lit) {
  const float cosine = static_cast<float>(std::max(0.0, nx * sun.x + ny * sun.y + nz * sun.z)) * lit;
  // Sky light from above: less on a wall than on flat ground.
  const float sky = static_cast<float>(0.6 + 0.4 * nz);
  return {albedo.r * (kAmbient.r * sky + kSun.r * cosine), albedo.g * (kAmbient.g * sky + kSun.g * cosine),
          albedo.b * (kAmbient.b * sky + kSun.b * cosine)};
}

/// The sky seen along a direction of elevation slope e = dz / |horizontal|.
inline Rgb sky(double e) {
  const float t = static_cast<float>(std::max(e, 0.0));
  return mix(kHaze, kZenith, 1 - std::exp(-2.5f * t));
}

/// Share of fog at distance `dist` with everything drawn out to `far`:
/// none before half way, all of it at `far`.
inline float fog_share(double dist, double far) {
  return smoothstep(0.5f, 1.0f, static_cast<float>(dist / far));
}

inline uint32_t to_rgba8(const Rgb& c) {
  return pack_rgba(linear_to_srgb8(c.r), linear_to_srgb8(c.g), linear_to_srgb8(c.b));
}

/// A unit vector towards the sun (azimuth counter-clockwise from +x).
inline Vec3 sun_direction(double azimuth_deg, double elevation_deg) {
  const double a = azimuth_deg * M_PI / 180, e = elevation_deg * M_PI / 180;
  return {std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)};
}

}  // namespace raycast::terrain
