// Terrain: both renderers against analytic ground truth (a flat map, a
// ridge's silhouette), the exact caster against brute-force marching on
// random maps, the max mipmap against brute force, the generator.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <raycast/terrain.hpp>

#include "terrain/exact_caster.hpp"
#include "terrain/height_field.hpp"

namespace {

using raycast::Terrain;
using raycast::TerrainCamera;
using raycast::TerrainFrame;
using raycast::TerrainMethod;
using raycast::TerrainOutside;
using raycast::TerrainRenderOptions;
using raycast::Vec3;

constexpr double kInf = std::numeric_limits<double>::infinity();

Terrain flat_map(int n, float h, double cell) {
  return Terrain::from_heights(n, n, std::vector<float>(static_cast<size_t>(n) * n, h), cell, cell, "flat");
}

// A flat map at height h seen from height Z with pitch 0: the pixel row with
// centre r + 0.5 below the horizon H/2 meets the ground at planar distance
// (Z − h)·f/(r + 0.5 − H/2), and along the pixel's ray at that times
// sqrt(f² + x² + y²)/f for the pixel's offsets x, y from the centre.
struct FlatCase {
  int width = 96, height = 64;
  double h = 10, eye_z = 34.5, heading = 90;
  Vec3 eye() const { return {1000, 40, eye_z}; }
  double f() const { return 0.5 * height / std::tan(30 * M_PI / 180); }
  double planar(int r) const { return (eye_z - h) * f() / (r + 0.5 - 0.5 * height); }
  double along_ray(int c, int r) const {
    const double x = c + 0.5 - 0.5 * width, y = r + 0.5 - 0.5 * height;
    return planar(r) * std::sqrt(f() * f() + x * x + y * y) / f();
  }
};

TEST(TerrainExact, FlatMapDistanceToOneInABillion) {
  const FlatCase fc;
  const Terrain t = flat_map(2001, static_cast<float>(fc.h), 1.0);
  TerrainCamera cam;
  cam.position = fc.eye();
  cam.heading_deg = fc.heading;
  int checked = 0;
  for (int r = 0; r < fc.height; ++r)
    for (int c = 0; c < fc.width; ++c) {
      const Vec3 d = normalize(raycast::terrain_pixel_dir(cam, fc.width, fc.height, c + 0.5, r + 0.5));
      const raycast::TerrainHit hit = t.cast(cam.position, d, kInf);
      if (r + 0.5 <= 0.5 * fc.height) {
        EXPECT_FALSE(hit.hit) << c << "," << r;  // at or above the horizon: sky
        continue;
      }
      const double expected = fc.along_ray(c, r);
      const Vec3 p = cam.position + expected * d;
      if (p.x < 0 || p.y < 0 || p.x > 2000 || p.y > 2000) continue;  // beyond the map's edge
      ASSERT_TRUE(hit.hit) << c << "," << r;
      EXPECT_NEAR(hit.t, expected, 1e-9 * std::max(1.0, expected)) << c << "," << r;
      EXPECT_NEAR(hit.normal.z, 1.0, 1e-12);
      ++checked;
    }
  EXPECT_GT(checked, fc.width * fc.height / 3);
}

TEST(TerrainExact, FlatMapDepthFrame) {
  const FlatCase fc;
  const Terrain t = flat_map(2001, static_cast<float>(fc.h), 1.0);
  TerrainCamera cam;
  cam.position = fc.eye();
  cam.heading_deg = fc.heading;
  TerrainRenderOptions o;
  o.width = fc.width;
  o.height = fc.height;
  o.method = TerrainMethod::kExact;
  o.want_depth = true;
  o.far = 1e9;
  const TerrainFrame f = t.render(cam, o);
  for (int r = fc.height / 2 + 1; r < fc.height; ++r)
    for (int c = 0; c < fc.width; ++c) {
      const double expected = fc.along_ray(c, r);
      EXPECT_NEAR(f.depth[static_cast<size_t>(r) * fc.width + c], expected, 1e-6 * expected) << c << "," << r;
    }
  for (int r = 0; r < fc.height / 2; ++r) EXPECT_EQ(f.depth[static_cast<size_t>(r) * fc.width + 7], INFINITY);
}

// The column method finds the ground at the first sample at or beyond it,
// so its depth is late by less than one step there.
TEST(TerrainVoxelSpace, FlatMapWithinItsStep) {
  const FlatCase fc;
  const Terrain t = flat_map(2001, static_cast<float>(fc.h), 1.0);
  TerrainCamera cam;
  cam.position = fc.eye();
  cam.heading_deg = fc.heading;
  for (double step : {0.25, 1.0, 3.0}) {
    for (double lod : {0.0, 0.004, 0.02}) {
      TerrainRenderOptions o;
      o.width = fc.width;
      o.height = fc.height;
      o.want_depth = true;
      o.step = step;
      o.lod = lod;
      o.far = 1e9;
      const TerrainFrame f = t.render(cam, o);
      int checked = 0;
      for (int r = fc.height / 2 + 1; r < fc.height; ++r)
        for (int c = 0; c < fc.width; ++c) {
          const double planar = fc.planar(r);
          const double x = c + 0.5 - 0.5 * fc.width, y = r + 0.5 - 0.5 * fc.height;
          const double g = std::sqrt(fc.f() * fc.f() + x * x + y * y) / fc.f();
          const double gx = std::sqrt(1 + (x / fc.f()) * (x / fc.f()));
          // Inside the map along the column's ray (its planar reach is the forward distance).
          if (fc.eye().y + planar + 2 * (step + lod * planar) > 2000 || std::abs(fc.eye().x + planar * x / fc.f()) > 2000 || planar * gx > 1.4e3)
            continue;
          const double got = f.depth[static_cast<size_t>(r) * fc.width + c];
          const double expected = fc.along_ray(c, r);
          const double dz = step + lod * planar;  // the step at the ground (1 m cells)
          EXPECT_GE(got, expected * (1 - 1e-6)) << step << " " << lod << " " << c << "," << r;
          EXPECT_LE(got, (expected + dz * g) * (1 + 1e-6)) << step << " " << lod << " " << c << "," << r;
          ++checked;
        }
      EXPECT_GT(checked, 500);
    }
  }
}

// A single east-west ridge of height 60 at y = 300, seen from the south
// from below its crest: everything above the crest's row is sky.
TEST(TerrainSilhouette, SingleRidge) {
  const int n = 601;
  std::vector<float> h(static_cast<size_t>(n) * n, 0.0f);
  for (int j = 0; j < n; ++j) {
    const double y = n - 1 - j;  // row j stands at y = (rows − 1 − j)·cell
    const float v = static_cast<float>(60 * std::max(0.0, 1 - std::abs(y - 300) / 40));
    for (int i = 0; i < n; ++i) h[static_cast<size_t>(j) * n + i] = v;
  }
  const Terrain t = Terrain::from_heights(n, n, h, 1, 1, "ridge");
  TerrainCamera cam;
  cam.position = {300, 20, 41.3};
  cam.heading_deg = 90;
  const int width = 120, height = 90;
  const double f = 0.5 * height / std::tan(30 * M_PI / 180);
  // The crest (y = 300, z = 60) projects to this row position at every column.
  const double crest = 0.5 * height + (41.3 - 60) * f / (300 - 20);
  const int first_terrain_row = static_cast<int>(std::ceil(crest - 0.5));
  ASSERT_GT(std::abs(crest - 0.5 - std::round(crest - 0.5)), 0.05);  // not a near tie
  auto first_rows = [&](TerrainMethod m, double step) {
    TerrainRenderOptions o;
    o.width = width;
    o.height = height;
    o.method = m;
    o.want_depth = true;
    o.step = step;
    const TerrainFrame fr = t.render(cam, o);
    std::vector<int> rows(width, height);
    for (int c = 0; c < width; ++c)
      for (int r = 0; r < height; ++r)
        if (std::isfinite(fr.depth[static_cast<size_t>(r) * width + c])) {
          rows[c] = r;
          break;
        }
    return rows;
  };
  for (int r : first_rows(TerrainMethod::kExact, 1)) EXPECT_EQ(r, first_terrain_row);
  // The columns' samples may fall just short of the crest: at most a row lower.
  int exact_rows = 0;
  for (int r : first_rows(TerrainMethod::kVoxelSpace, 0.25)) {
    EXPECT_GE(r, first_terrain_row);
    EXPECT_LE(r, first_terrain_row + 1);
    exact_rows += r == first_terrain_row;
  }
  EXPECT_GT(exact_rows, width / 2);
}

raycast::terrain::HeightField random_field(std::mt19937_64& rng, int nx, int ny, double cx, double cy) {
  raycast::terrain::HeightField f;
  f.nx = nx;
  f.ny = ny;
  f.cell_x = cx;
  f.cell_y = cy;
  std::uniform_real_distribution<float> u(0, 8);
  for (int n = 0; n < nx * ny; ++n) f.h.push_back(u(rng));
  f.update_range();
  return f;
}

// The exact caster against marching with tiny steps (refined by bisection):
// the march can only find a crossing at or after the first one, and can
// step over a sliver the ray just grazes; the exact hit is never later.
TEST(TerrainExact, AgreesWithBruteForceMarching) {
  std::mt19937_64 rng(20);
  for (TerrainOutside outside : {TerrainOutside::kVoid, TerrainOutside::kClamp, TerrainOutside::kWrap}) {
    for (int map = 0; map < 3; ++map) {
      const int nx = 9 + 7 * map, ny = 13 + 5 * map;
      const double cx = 1.5, cy = 0.75;
      const raycast::terrain::HeightField f = random_field(rng, nx, ny, cx, cy);
      const raycast::terrain::MaxMipmap mip(f, outside == TerrainOutside::kWrap);
      const raycast::terrain::ExactCaster caster(f, mip, outside);
      std::uniform_real_distribution<double> ux(-0.3 * nx * cx, 1.3 * nx * cx), uy(-0.3 * ny * cy, 1.3 * ny * cy),
          uz(0, 14), ud(-1, 1);
      int hits = 0, agree = 0;
      const int rays = 250;
      for (int k = 0; k < rays; ++k) {
        const Vec3 o{ux(rng), uy(rng), uz(rng)};
        Vec3 d{ud(rng), ud(rng), ud(rng) - 0.4};
        d = normalize(d);
        const double t_max = 3 * (nx * cx + ny * cy);
        const raycast::terrain::CastHit e = caster.cast(o, d, t_max);
        const raycast::terrain::CastHit m = raycast::terrain::march_reference(f, outside, o, d, t_max, 1e-3);
        if (m.hit) {
          ASSERT_TRUE(e.hit) << "ray " << k;
          EXPECT_LE(e.t, m.t + 1e-9) << "ray " << k;
          agree += std::abs(e.t - m.t) <= 1e-7 * (1 + m.t);
        }
        if (e.hit) {
          ++hits;
          // A true hit: on the surface.
          const Vec3 p = o + e.t * d;
          const double hs = raycast::terrain::surface_height(f, outside, p.x / cx, p.y / cy);
          // A true hit: on the surface, or (void) on the map's side wall below it.
          const double u = p.x / cx, v = p.y / cy;
          const bool on_edge = outside == TerrainOutside::kVoid &&
                               (std::abs(u) < 1e-9 || std::abs(v) < 1e-9 || std::abs(u - (nx - 1)) < 1e-9 ||
                                std::abs(v - (ny - 1)) < 1e-9);
          if (e.t > 0 && !on_edge) {
            EXPECT_NEAR(p.z, hs, 1e-9 * (1 + std::abs(hs)))
                << "outside " << static_cast<int>(outside) << " map " << map << " ray " << k << " t " << e.t;
          }
          if (e.t > 0 && on_edge) {
            EXPECT_LE(p.z, raycast::terrain::surface_height(f, outside, std::clamp(u, 0.0, nx - 1.0),
                                                            std::clamp(v, 0.0, ny - 1.0)) + 1e-9);
          }
          if (!m.hit) {
            ADD_FAILURE() << "exact hit that marching missed, outside " << static_cast<int>(outside) << " map " << map << " ray " << k << " t " << e.t;
          }
        }
      }
      EXPECT_GT(hits, rays / 4);
      EXPECT_GE(agree, hits * 98 / 100) << "outside " << static_cast<int>(outside);
    }
  }
}

// Each block's bound is at least every sample its cells touch, and for a
// void map exactly their maximum.
TEST(TerrainMaxMipmap, BoundsAgainstBruteForce) {
  std::mt19937_64 rng(7);
  for (TerrainOutside outside : {TerrainOutside::kVoid, TerrainOutside::kClamp, TerrainOutside::kWrap}) {
    const raycast::terrain::HeightField f = random_field(rng, 23, 17, 1, 1);
    const bool wrap = outside == TerrainOutside::kWrap;
    const raycast::terrain::MaxMipmap mip(f, wrap);
    const int mx = wrap ? f.nx : f.nx - 1, my = wrap ? f.ny : f.ny - 1;
    for (int level = 1; level <= mip.top(); ++level) {
      const int64_t s = int64_t{1} << level;
      for (int64_t bk = -3; bk < (my + s - 1) / s + 3; ++bk)
        for (int64_t bi = -3; bi < (mx + s - 1) / s + 3; ++bi) {
          float truth = -INFINITY;
          for (int64_t ck = bk * s; ck < (bk + 1) * s; ++ck)
            for (int64_t ci = bi * s; ci < (bi + 1) * s; ++ci) {
              if (outside == TerrainOutside::kVoid && (ci < 0 || ck < 0 || ci >= mx || ck >= my)) continue;
              for (int dk = 0; dk < 2; ++dk)
                for (int di = 0; di < 2; ++di) {
                  const int64_t i = wrap ? raycast::terrain::wrap_index(ci + di, f.nx)
                                         : raycast::terrain::clamp_index(ci + di, f.nx);
                  const int64_t k = wrap ? raycast::terrain::wrap_index(ck + dk, f.ny)
                                         : raycast::terrain::clamp_index(ck + dk, f.ny);
                  truth = std::max(truth, f.at(static_cast<int>(i), static_cast<int>(k)));
                }
            }
          float b = 0;
          if (outside == TerrainOutside::kVoid) b = mip.bound<TerrainOutside::kVoid>(level, bi, bk);
          if (outside == TerrainOutside::kClamp) b = mip.bound<TerrainOutside::kClamp>(level, bi, bk);
          if (outside == TerrainOutside::kWrap) b = mip.bound<TerrainOutside::kWrap>(level, bi, bk);
          EXPECT_GE(b, truth) << level << " " << bi << " " << bk;
          if (outside == TerrainOutside::kVoid) {
            EXPECT_EQ(b, truth) << level << " " << bi << " " << bk;
          }
        }
    }
  }
}

TEST(TerrainGenerator, SeededAndTheSameTerrainAtEverySize) {
  const Terrain a = Terrain::generate(64, 5, 4.0), b = Terrain::generate(256, 5, 1.0);
  const Terrain c = Terrain::generate(64, 5, 4.0), d = Terrain::generate(64, 6, 4.0);
  int differ = 0;
  for (int k = 0; k < 64; ++k)
    for (int i = 0; i < 64; ++i) {
      const double x = i * 4.0, y = k * 4.0;
      EXPECT_EQ(a.height_at(x, y), b.height_at(x, y)) << i << "," << k;
      EXPECT_EQ(a.height_at(x, y), c.height_at(x, y));
      differ += a.height_at(x, y) != d.height_at(x, y);
    }
  EXPECT_GT(differ, 64 * 64 / 2);
  EXPECT_GT(a.info().max_height - a.info().min_height, 0.05 * 256);
  // A power-of-two map is periodic: the wrapped surface is continuous across the edge.
  const double edge = 63 * 4.0;
  for (int k = 0; k < 64; ++k) {
    const double y = k * 4.0;
    const double across = a.height_at(edge + 2.0, y, TerrainOutside::kWrap);
    const double inside = 0.5 * (a.height_at(edge, y) + a.height_at(0, y));
    EXPECT_NEAR(across, inside, 1e-4);
  }
}

TEST(TerrainRender, SameFramesForAnyThreadCount) {
  const Terrain t = Terrain::generate(256, 3);
  TerrainCamera cam;
  cam.position = {128, 10, t.info().max_height + 5};
  cam.heading_deg = 80;
  cam.pitch_deg = 3;
  cam.roll_deg = 5;
  for (TerrainMethod m : {TerrainMethod::kVoxelSpace, TerrainMethod::kExact}) {
    for (TerrainOutside outside : {TerrainOutside::kVoid, TerrainOutside::kWrap}) {
      TerrainRenderOptions o;
      o.width = 160;
      o.height = 100;
      o.method = m;
      o.outside = outside;
      o.want_depth = true;
      o.threads = 1;
      const TerrainFrame a = t.render(cam, o);
      o.threads = 2;
      const TerrainFrame b = t.render(cam, o);
      EXPECT_EQ(a.rgba, b.rgba);
      EXPECT_EQ(0, std::memcmp(a.depth.data(), b.depth.data(), a.depth.size() * sizeof(float)));
      int sky = 0;
      for (float z : a.depth) sky += !std::isfinite(z);
      EXPECT_GT(sky, 0);
      EXPECT_LT(sky, o.width * o.height);
    }
  }
}

// Mip levels matched to the step keep distant terrain still as the eye moves:
// between two frames a small step apart, the distant half of the picture
// changes less with them than without.
// Wrapped maps take the column march's scalar path, void and clamped maps
// its SSE2 path (eight columns a register, on x86-64): seen from the middle
// of the map with a short far distance, where no sample nears an edge, the
// three rules draw the same terrain, so the paths must agree (up to the
// rounding of a cell's weights, computed in double on one path and in float
// on the other). A lane given another column's ray, a lane past the block's
// last column drawing, or a y-buffer out of step would differ by whole
// pixels in many columns. 203 columns: blocks of 32 with a partial last lane group.
TEST(TerrainVoxelSpace, ScalarAndSse2PathsAgree) {
  const Terrain t = Terrain::generate(512, 9, 1.0);
  TerrainCamera cam;
  cam.position = {256, 250, t.height_at(256, 250) + 20};
  cam.heading_deg = 70;
  cam.pitch_deg = -35;
  cam.roll_deg = 7;
  TerrainRenderOptions o;
  o.width = 203;
  o.height = 120;
  o.far = 150;
  o.want_depth = true;
  o.shadows = false;
  std::vector<TerrainFrame> frames;
  for (TerrainOutside rule : {TerrainOutside::kWrap, TerrainOutside::kClamp, TerrainOutside::kVoid}) {
    o.outside = rule;
    frames.push_back(t.render(cam, o));
  }
  for (size_t m = 1; m < frames.size(); ++m) {
    size_t differ = 0, terrain = 0;
    for (size_t i = 0; i < frames[0].depth.size(); ++i) {
      const float a = frames[0].depth[i], b = frames[m].depth[i];
      terrain += std::isfinite(a) ? 1 : 0;
      if (std::isfinite(a) != std::isfinite(b) || (std::isfinite(a) && std::abs(a - b) > 1e-4 * a)) ++differ;
    }
    EXPECT_GT(terrain, frames[0].depth.size() / 2);  // the view is mostly ground
    EXPECT_LE(differ, frames[0].depth.size() / 1000) << "rule " << m;
  }
}

TEST(TerrainVoxelSpace, MipmapsSteadyTheDistance) {
  const Terrain t = Terrain::generate(1024, 9);
  TerrainCamera cam;
  cam.position = {512, 20, t.info().max_height + 20};
  cam.heading_deg = 90;
  cam.pitch_deg = -4;
  TerrainRenderOptions o;
  o.width = 320;
  o.height = 180;
  o.fog = false;
  o.lod = 0.01;
  auto flicker = [&](bool mipmaps) {
    o.mipmaps = mipmaps;
    const TerrainFrame a = t.render(cam, o);
    TerrainCamera moved = cam;
    moved.position.y += 0.37;  // a fraction of a cell: the samples slide over the map
    const TerrainFrame b = t.render(moved, o);
    double sum = 0;
    int n = 0;
    // Rows near the horizon: the distant terrain.
    const double horizon = 0.5 * o.height + 0.5 * o.height / std::tan(30 * M_PI / 180) * std::tan(-4 * M_PI / 180);
    for (int r = static_cast<int>(horizon) + 2; r < static_cast<int>(horizon) + 30; ++r)
      for (int c = 0; c < o.width; ++c) {
        const uint32_t pa = a.rgba[static_cast<size_t>(r) * o.width + c], pb = b.rgba[static_cast<size_t>(r) * o.width + c];
        for (int k = 0; k < 3; ++k) sum += std::abs(static_cast<int>((pa >> (8 * k)) & 0xFF) - static_cast<int>((pb >> (8 * k)) & 0xFF));
        ++n;
      }
    return sum / n;
  };
  const double with = flicker(true), without = flicker(false);
  EXPECT_LT(with, 0.7 * without) << with << " " << without;
}

TEST(TerrainRender, ShadowsDarkenTheGroundBehindAWall) {
  // A wall along y = 100; the sun low in the north: the ground just south of the wall is in shadow.
  const int n = 201;
  std::vector<float> h(static_cast<size_t>(n) * n, 0.0f);
  for (int i = 0; i < n; ++i) h[static_cast<size_t>(n - 1 - 100) * n + i] = 30;
  const Terrain t = Terrain::from_heights(n, n, h, 1, 1, "wall");
  TerrainCamera cam;
  cam.position = {100, 40, 80};
  cam.heading_deg = 90;
  cam.pitch_deg = -60;
  TerrainRenderOptions o;
  o.width = 64;
  o.height = 64;
  o.method = TerrainMethod::kExact;
  o.sun_azimuth_deg = 90;
  o.sun_elevation_deg = 20;
  o.fog = false;
  const TerrainFrame lit_frame = [&] {
    o.shadows = false;
    return t.render(cam, o);
  }();
  o.shadows = true;
  const TerrainFrame shadow_frame = t.render(cam, o);
  // The pixel looking at ground y = 90 (10 m south of the wall, well inside its 82 m shadow).
  const Vec3 target{100, 90, 0};
  const Vec3 rel = target - cam.position;
  // Project with the exact camera: find the pixel whose ray passes closest.
  int best = 0;
  double best_cos = -2;
  for (int r = 0; r < o.height; ++r)
    for (int c = 0; c < o.width; ++c) {
      const Vec3 d = normalize(raycast::terrain_pixel_dir(cam, o.width, o.height, c + 0.5, r + 0.5));
      const double cs = dot(d, normalize(rel));
      if (cs > best_cos) best_cos = cs, best = r * o.width + c;
    }
  const uint32_t a = lit_frame.rgba[static_cast<size_t>(best)], b = shadow_frame.rgba[static_cast<size_t>(best)];
  EXPECT_LT(b & 0xFF, (a & 0xFF) * 0.7) << std::hex << a << " " << b;
}

}  // namespace
