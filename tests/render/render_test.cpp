// Shaded pictures against analytic truth: the cosine law, shadows,
// determinism across thread counts, anti-aliasing ray counts.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <raycast/render.hpp>

#include "io/image.hpp"

namespace raycast {
namespace {

// A pixel's linear RGB.
Vec3 pixel(const RenderResult& r, int x, int y) {
  const size_t i = 3 * (static_cast<size_t>(y) * r.width + x);
  return {r.color[i], r.color[i + 1], r.color[i + 2]};
}

Camera top_down_ortho(double height) {
  Camera c;
  c.present = true;
  c.eye = {0, 0, 10};
  c.center = {0, 0, 0};
  c.up = {0, 1, 0};
  c.orthographic = true;
  c.height = height;
  return c;
}

TEST(Render, TerminatorFollowsTheCosineLaw) {
  // A white sphere lit from +x, seen from above in a parallel view: at
  // image position x the normal is (x, y, ·) and n·l = x, so the colour is
  // ambient + diffuse·max(0, x).
  const Scene scene = Scene::from_string(
      "light(direction = [-1, 0, 0]);"
      "material(color = [1, 1, 1], ambient = 0.1, diffuse = 0.7, specular = 0) sphere(1);");
  RenderOptions o;
  o.width = o.height = 201;
  o.camera = top_down_ortho(2.2);
  const RenderResult r = render(scene, o);
  const double px = 2.2 / 201;  // world units per pixel
  int lit = 0, dark = 0;
  for (int x = 0; x < 201; ++x) {
    const double wx = (x + 0.5) * px - 1.1;
    if (std::fabs(wx) > 0.98) continue;  // the silhouette
    const Vec3 c = pixel(r, x, 100);
    const double want = 0.1 + 0.7 * std::max(0.0, wx);
    EXPECT_NEAR(c.x, want, 2e-6) << "x = " << wx;
    EXPECT_NEAR(c.y, c.x, 1e-7);
    (wx > 0 ? lit : dark) += 1;
  }
  EXPECT_GT(lit, 80);
  EXPECT_GT(dark, 80);
}

// A floor (top at z = 0) and a ball above it, lit at 45 degrees so that the
// shadow falls beside the ball, seen from straight above.
const char* kShadowScene =
    "light(direction = [-1, 0, -1]);"
    "material(color = [1, 1, 1], ambient = 0.2, diffuse = 0.6, specular = 0) {"
    "  translate([-6, -6, -1]) cube([12, 12, 1]);"
    "  translate([0, 0, 3]) sphere(1);"
    "}";

TEST(Render, PointInShadowGetsOnlyAmbientAndShadowsOffRemovesExactlyThat) {
  const Scene scene = Scene::from_string(kShadowScene);
  RenderOptions o;
  o.width = o.height = 121;
  o.camera = top_down_ortho(12);
  o.want_ids = true;
  const RenderResult on = render(scene, o);
  o.shadows = false;
  const RenderResult off = render(scene, o);
  const double lit_value = 0.2 + 0.6 * std::sqrt(0.5);  // n·l = cos 45°
  const Vec3 to_light = normalize(Vec3{1, 0, 1});
  int shadowed = 0, lit = 0;
  for (int y = 0; y < o.height; ++y) {
    for (int x = 0; x < o.width; ++x) {
      const size_t i = static_cast<size_t>(y) * o.width + x;
      if (on.ids[i] != 1) continue;  // the floor is primitive 0
      const Vec3 p{(x + 0.5) * 12.0 / o.width - 6, 6 - (y + 0.5) * 12.0 / o.height, 0};
      // Distance from the ball's centre to the ray from p towards the light.
      const Vec3 c = Vec3{0, 0, 3} - p;
      const double miss = length(c - dot(c, to_light) * to_light);
      if (std::fabs(miss - 1) < 0.02) continue;  // the shadow's edge
      const Vec3 a = pixel(on, x, y), b = pixel(off, x, y);
      EXPECT_NEAR(b.x, lit_value, 1e-6);  // without shadows every floor point is lit
      if (miss < 1) {
        EXPECT_NEAR(a.x, 0.2, 1e-6) << x << "," << y;  // in shadow: ambient only
        ++shadowed;
      } else {
        EXPECT_NEAR(a.x, lit_value, 1e-6) << x << "," << y;  // elsewhere exactly the unshadowed value
        ++lit;
      }
    }
  }
  EXPECT_GT(shadowed, 100);
  EXPECT_GT(lit, 5000);
}

TEST(Render, SameResultWithOneAndTwoThreads) {
  const Scene scene = Scene::load_file(RAYCAST_SOURCE_DIR "/examples/ujoint.csg");
  for (AntiAliasing aa : {AntiAliasing::kNone, AntiAliasing::kJitter, AntiAliasing::kAdaptive}) {
    RenderOptions o;
    o.width = 96;
    o.height = 64;
    o.aa = aa;
    o.threads = 1;
    const RenderResult one = render(scene, o);
    o.threads = 2;
    const RenderResult two = render(scene, o);
    EXPECT_EQ(one.color, two.color);
    EXPECT_EQ(one.rays, two.rays);
  }
}

// Keeping only 8-bit sRGB codes gives the codes of the linear colour, for
// one ray a pixel and for each anti-aliasing mode.
TEST(Render, Srgb8IsTheColourEncoded) {
  const Scene scene = Scene::load_file(RAYCAST_SOURCE_DIR "/examples/ujoint.csg");
  for (AntiAliasing aa : {AntiAliasing::kNone, AntiAliasing::kGrid, AntiAliasing::kAdaptive}) {
    RenderOptions o;
    o.width = 80;
    o.height = 60;
    o.aa = aa;
    const RenderResult linear = render(scene, o);
    o.srgb8 = true;
    const RenderResult codes = render(scene, o);
    EXPECT_TRUE(codes.color.empty());
    ASSERT_EQ(codes.srgb8.size(), linear.color.size());
    for (size_t i = 0; i < linear.color.size(); ++i)
      ASSERT_EQ(codes.srgb8[i], linear_to_srgb8(linear.color[i])) << "sample " << i;
    EXPECT_EQ(codes.rays, linear.rays);
  }
}

// Light buffers (shadow rays toward point lights, camera rays from the
// eye) change no pixel: a grid of 216 spheres and blocks over a ground,
// two point lights, reflections, one and two threads, with and without.
TEST(Render, LightBuffersChangeNoPixel) {
  std::string text =
      "light(position = [6, -4, 9]); light(position = [-5, 7, 3], color = [1, 0.8, 0.6]);\n"
      "camera(eye = [9, -11, 7], center = [0, 0, 0], fov = 40);\n"
      "polyhedron(points = [[-9, -9, -2], [9, -9, -2], [9, 9, -2], [-9, 9, -2]], faces = [[0, 1, 2, 3]], "
      "surface = true);\n"
      "material(reflect = 0.4) {\n";
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < 6; ++k)
        text += fmt::format(
            "  translate([{}, {}, {}]) {}\n", i - 2.5, j - 2.5, k - 2.5,
            (i + j + k) % 3 ? fmt::format("sphere({});", 0.3 + 0.02 * k) : "cube(0.45, center = true);");
  text += "}\n";
  const Scene scene = Scene::from_string(text, "grid.csg");
  RenderOptions o;
  o.width = 96;
  o.height = 72;
  o.max_depth = 3;
  o.light_buffers = false;
  const RenderResult reference = render(scene, o);
  o.light_buffers = true;
  for (int threads : {1, 2}) {
    o.threads = threads;
    const RenderResult with = render(scene, o);
    EXPECT_EQ(with.color, reference.color) << threads << " threads";
    EXPECT_EQ(with.rays, reference.rays);
  }
}

TEST(Render, AdaptiveCastsExtraRaysOnlyAtEdges) {
  const Scene scene = Scene::from_string("sphere(1);");
  RenderOptions o;
  o.width = o.height = 64;
  o.samples = 16;
  o.shadows = false;
  o.aa = AntiAliasing::kNone;
  const uint64_t base = render(scene, o).primary_rays;
  EXPECT_EQ(base, 64u * 64u);
  o.aa = AntiAliasing::kGrid;
  const uint64_t grid = render(scene, o).primary_rays;
  EXPECT_EQ(grid, 64u * 64u * 17u);  // the centre sample and a 4x4 grid
  o.aa = AntiAliasing::kAdaptive;
  const RenderResult adaptive = render(scene, o);
  EXPECT_GT(adaptive.primary_rays, base);
  EXPECT_LT(adaptive.primary_rays, grid / 4);  // only the silhouette is refined
}

TEST(Render, NoCameraNoLightsStillFramesTheModel) {
  const Scene scene = Scene::from_string("translate([100, 50, 20]) cube([30, 10, 5]);");
  RenderOptions o;
  o.width = 80;
  o.height = 60;
  o.want_ids = true;
  const RenderResult r = render(scene, o);
  int hits = 0, border_hits = 0;
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) {
      const bool hit = r.ids[static_cast<size_t>(y) * r.width + x] != 0;
      hits += hit;
      border_hits += hit && (x == 0 || y == 0 || x == r.width - 1 || y == r.height - 1);
    }
  EXPECT_GT(hits, 80 * 60 / 10);                            // the model fills a good part of the view
  EXPECT_EQ(border_hits, 0);                                // and all of it is inside the frame
  EXPECT_GT(pixel(r, 40, 30).x + pixel(r, 40, 30).y, 0.2);  // lit by the default rig
}

TEST(Render, DepthIsTheDistanceFromTheEye) {
  const Scene scene = Scene::from_string("sphere(2);");
  RenderOptions o;
  o.width = o.height = 33;
  Camera c;
  c.present = true;
  c.eye = {0, -10, 0};
  c.center = {0, 0, 0};
  c.fov = 30;
  o.camera = c;
  o.want_depth = o.want_normals = true;
  const RenderResult r = render(scene, o);
  EXPECT_NEAR(r.depth[16 * 33 + 16], 8, 1e-9);  // d − r
  EXPECT_TRUE(std::isinf(r.depth[0]));
  EXPECT_NEAR(r.normals[3 * (16 * 33 + 16) + 1], -1, 1e-9);
}

TEST(Render, ImageTextureOnABoxFace) {
  // A 2x2 image on the top face of a block, seen from above with only
  // ambient light: each quadrant shows its texel's colour exactly.
  const std::string png = ::testing::TempDir() + "quadrants.png";
  const uint8_t texels[12] = {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255};  // red green / blue white
  write_png8(png, 2, 2, 3, texels);
  const Scene scene =
      Scene::from_string("material(color = [1, 1, 1], ambient = 1, diffuse = 0, specular = 0, image = \"" +
                         png + "\") translate([-1, -1, -1]) cube([2, 2, 1]);");
  RenderOptions o;
  o.width = o.height = 42;  // pixel centres 10 and 31 fall on the texel centres u, v = 0.25, 0.75
  o.camera = top_down_ortho(2);
  o.shadows = false;
  const RenderResult r = render(scene, o);
  // u grows with x and v with −y on the +z face; v = 0 is the image's top row.
  const Vec3 want[4] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  const int at[4][2] = {{10, 10}, {31, 10}, {10, 31}, {31, 31}};
  for (int k = 0; k < 4; ++k) {
    const Vec3 c = pixel(r, at[k][0], at[k][1]);
    EXPECT_NEAR(c.x, want[k].x, 1e-6) << k;
    EXPECT_NEAR(c.y, want[k].y, 1e-6) << k;
    EXPECT_NEAR(c.z, want[k].z, 1e-6) << k;
  }
  EXPECT_THROW(Scene::from_string("material(image = \"/nonexistent.png\") cube(1);", "t.csg"), Error);
}

// No fixed epsilon anywhere: the same scene at 1e-3 and at 1e6 of its size
// (camera and lights included) gives the same picture — no acne, no lost
// shadows, no speckles where faces coincide.
TEST(Render, ScaleInvariance) {
  auto scene_at = [](double s) {
    return Scene::from_string(
        "scale(" + std::to_string(s) +
        ") {"
        "camera(eye = [6, -8, 5], center = [0, 0, 0], fov = 40);"
        "light(position = [8, -6, 12]); light(direction = [1, 2, -1], intensity = 0.3);"
        "translate([-6, -6, -2]) cube([12, 12, 0.5]);"
        "difference() { cube(2.4, center = true); sphere(1.6); cube([1, 1, 5], center = true); }"
        "translate([3, 2, -0.5]) torus(R = 1, r = 0.4);"
        "difference() { translate([-3, 2, -1.5]) cube(2); translate([-3, 2, -1.5]) cube(1); }"  // coincident
                                                                                                // faces
        "}");
  };
  RenderOptions o;
  o.width = 96;
  o.height = 72;
  const RenderResult ref = render(scene_at(1), o);
  for (double s : {1e-3, 1e6}) {
    const RenderResult r = render(scene_at(s), o);
    int bad = 0;
    for (size_t i = 0; i < r.color.size(); ++i)
      bad += std::fabs(linear_to_srgb8(r.color[i]) - linear_to_srgb8(ref.color[i])) > 2;
    EXPECT_LE(bad, 3) << "scale " << s;  // a silhouette pixel or two may round the other way
  }
}

TEST(Render, CancelStopsWithoutAResult) {
  const Scene scene = Scene::from_string("sphere(1);");
  std::atomic<bool> cancel{true};
  RenderOptions o;
  o.cancel = &cancel;
  EXPECT_THROW(render(scene, o), Error);
}

TEST(Render, RejectsImpossibleOptions) {
  const Scene scene = Scene::from_string("sphere(1);");
  RenderOptions o;
  o.width = 0;
  EXPECT_THROW(render(scene, o), Error);
  o.width = 100000;
  EXPECT_THROW(render(scene, o), Error);
  o.width = 10;
  o.samples = 0;
  EXPECT_THROW(render(scene, o), Error);
}

}  // namespace
}  // namespace raycast
