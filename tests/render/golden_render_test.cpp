// Golden images: small renders of every primitive, operator and shading
// feature, compared with reviewed PNGs in tests/golden/ (a tolerance, and a
// difference image in build/golden-diff/ on failure). Regenerate after a
// deliberate change with RAYCAST_UPDATE_GOLDEN=1 and look at every image.
#include <gtest/gtest.h>

#include <raycast/render.hpp>

#include "io/image.hpp"
#include "support/golden.hpp"

namespace raycast {
namespace {

ImageF to_image(const RenderResult& r) {
  ImageF img(r.width, r.height, 3);
  std::copy(r.color.begin(), r.color.end(), img.data.begin());
  return img;
}

// A fixed view and light rig for the cases that do not set their own.
const char* kStage =
    "camera(eye = [6, -8, 5], center = [0, 0, 0], fov = 40);"
    "light(position = [8, -6, 12], intensity = 0.8);"
    "light(direction = [1, 2, -1], intensity = 0.25);"
    "background(color = [0.2, 0.22, 0.26]);";

const char* kFloor = "color([0.8, 0.8, 0.8]) translate([-6, -6, -2]) cube([12, 12, 0.5]);";

struct GoldenCase {
  const char* name;
  std::string scene;
  RenderOptions options;
  friend void PrintTo(const GoldenCase& c, std::ostream* os) { *os << c.name; }
};

RenderOptions small(AntiAliasing aa = AntiAliasing::kNone, int samples = 4) {
  RenderOptions o;
  o.width = 80;
  o.height = 60;
  o.aa = aa;
  o.samples = samples;
  o.threads = 2;
  return o;
}

std::vector<GoldenCase> cases() {
  const std::string stage = std::string(kStage) + kFloor;
  std::vector<GoldenCase> c = {
      {"prim_cube", stage + "rotate([0, 0, 20]) cube([3, 2, 1.5], center = true);", small()},
      {"prim_sphere", stage + "sphere(1.8);", small()},
      {"prim_cylinder", stage + "cylinder(h = 3, r = 1.2, center = true);", small()},
      {"prim_cone", stage + "cylinder(h = 3, r1 = 1.6, r2 = 0.2, center = true);", small()},
      {"prim_torus", stage + "rotate([30, 0, 0]) torus(R = 1.8, r = 0.6);", small()},
      {"prim_halfspace",
       "camera(eye = [6, -8, 1], center = [0, 0, 0], fov = 40); light(position = [8, -6, 12]);"
       "halfspace(normal = [0.1, 0.2, 1], offset = -1);",
       small()},
      {"prim_quadric",
       stage + "quadric(coefficients = [1, 1, -0.3, 0, 0, 0, 0, 0, 0, -0.5], bounds = [[-2, -2, -1.5], [2, "
               "2, 1.5]]);",
       small()},
      {"prim_polyhedron",
       stage + "polyhedron(points = [[2, 0, -1], [-1, 1.7, -1], [-1, -1.7, -1], [0, 0, 2]], "
               "faces = [[0, 1, 2], [0, 3, 1], [1, 3, 2], [2, 3, 0]]);",
       small()},
      {"op_union", stage + "union() { cube(2.4, center = true); sphere(1.6); }", small()},
      {"op_intersection", stage + "intersection() { cube(2.4, center = true); sphere(1.6); }", small()},
      {"op_difference",
       stage +
           "difference() { cube(2.4, center = true); sphere(1.6); cylinder(h = 5, r = 0.5, center = true); }",
       small()},
      {"shadows", stage + "translate([0, 0, 1]) sphere(1); translate([-1.5, 1.5, -1.5]) cube(1);", small()},
      {"two_lights",
       "camera(eye = [6, -8, 5], center = [0, 0, 0], fov = 40);"
       "light(position = [6, -2, 6], color = [1, 0.3, 0.2]); light(position = [-6, -4, 6], color = [0.2, "
       "0.4, 1]);" +
           std::string(kFloor) + "material(color = [1, 1, 1]) sphere(1.5);",
       small()},
      {"reflection",
       std::string(kStage) + "material(color = [0.9, 0.9, 0.95], reflect = 0.8, diffuse = 0.2) sphere(1.5);"
                             "material(pattern = \"checker\", pattern_scale = 8, color = [0.9, 0.9, 0.9]) "
                             "translate([-6, -6, -2.01]) cube([12, 12, 0.5]);",
       small()},
      {"refraction",
       stage + "material(color = [0.95, 1, 0.95], transmit = 0.9, ior = 1.5, diffuse = 0.05, specular = 0.6) "
               "sphere(1.5);"
               "material(pattern = \"checker\", pattern_scale = 8, color = [1, 0.9, 0.4]) "
               "translate([-6, 4, -2]) cube([12, 0.5, 8]);",
       small()},
      {"textures",
       stage +
           "material(pattern = \"checker\", pattern_scale = 8, color = [1, 0.5, 0.2]) translate([-1.2, 0, "
           "0]) "
           "sphere(1);"
           "material(pattern = \"grid\", pattern_scale = 4, color = [0.4, 0.8, 1]) translate([1.5, 0, 0]) "
           "cube(1.6, center = true);",
       small()},
      {"ortho",
       stage + "camera_ortho_marker();",  // replaced below
       small()},
      {"aa_grid", stage + "difference() { cube(2.4, center = true); sphere(1.6); }",
       small(AntiAliasing::kGrid, 9)},
      {"aa_jitter", stage + "difference() { cube(2.4, center = true); sphere(1.6); }",
       small(AntiAliasing::kJitter, 8)},
      {"aa_adaptive", stage + "difference() { cube(2.4, center = true); sphere(1.6); }",
       small(AntiAliasing::kAdaptive, 16)},
      {"no_camera_no_lights",
       "difference() { cube([30, 20, 8]); translate([15, 10, -1]) cylinder(r = 6, h = 10); }", small()},
  };
  // The orthographic case: the U-joint-like drilled block from a parallel view.
  for (GoldenCase& g : c) {
    if (std::string(g.name) != "ortho") continue;
    g.scene = std::string(kFloor) +
              "light(position = [8, -6, 12]); difference() { cube(2.4, center = true); rotate([0, 90, 0]) "
              "cylinder(h = 5, r = 0.6, center = true); }";
    Camera cam;
    cam.present = true;
    cam.eye = {6, -8, 5};
    cam.orthographic = true;
    cam.height = 6;
    g.options.camera = cam;
  }
  return c;
}

class GoldenRender : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(GoldenRender, MatchesTheReviewedImage) {
  const GoldenCase& g = GetParam();
  const Scene scene = Scene::from_string(g.scene, g.name);
  const RenderResult r = render(scene, g.options);
  const testing::GoldenResult result =
      testing::compare_with_golden(std::string("render_") + g.name, to_image(r));
  EXPECT_TRUE(result.ok) << result.message;
}

INSTANTIATE_TEST_SUITE_P(All, GoldenRender, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<GoldenCase>& p) { return p.param.name; });

}  // namespace
}  // namespace raycast
