// NFF files as scenes: solids, surfaces, the view, lights and materials;
// and the polygon triangulation that surfaces need.
#include <cstring>
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "geometry/polygon.hpp"
#include "raycast/render.hpp"
#include "scene/scene_impl.hpp"
#include "support/shell.hpp"

namespace raycast {
namespace {

const std::string kBalls1 = RAYCAST_SOURCE_DIR "/tests/data/spd/balls-1.nff";

std::string write_temp(const std::string& name, const std::string& text) {
  const std::filesystem::path path = std::filesystem::path(::testing::TempDir()) / name;
  std::ofstream(path) << text;
  return path.string();
}

TEST(NffScene, Balls1LoadsWithItsViewLightsAndMaterials) {
  const Scene scene = Scene::load_file(kBalls1);
  // 10 spheres and the ground polygon, a surface.
  EXPECT_EQ(scene.primitive_count(), 11);
  EXPECT_EQ(scene.impl().tree.surfaces.size(), 1u);
  const Camera& c = scene.camera();
  ASSERT_TRUE(c.present);
  EXPECT_EQ(c.eye.x, 2.1);
  EXPECT_EQ(c.eye.z, 1.7);
  EXPECT_EQ(c.fov, 45);
  ASSERT_EQ(scene.lights().size(), 3u);
  EXPECT_NEAR(scene.lights()[0].intensity, 1 / std::sqrt(3.0), 1e-15);
  EXPECT_NEAR(scene.background().b, 0.753, 1e-12);
  // The eye looks at the centre sphere (radius 0.5 at the origin).
  const Vec3 eye = c.eye;
  const Hit hit = scene.first_hit(Ray{eye, normalize(-eye)});
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.surface.t, length(eye) - 0.5, 1e-12);
  const Material& m = scene.materials()[static_cast<size_t>(hit.material)];
  EXPECT_NEAR(m.diffuse, 0.5, 1e-12);  // f 1 0.9 0.7 0.5 0.5 3.0827 0 1
  EXPECT_NEAR(m.specular, 0.5, 1e-12);
  EXPECT_NEAR(m.reflect, 0.5, 1e-12);
  EXPECT_NEAR(m.color.g, 0.9, 1e-12);
  // Straight down beside the flake: the ground at z = -0.5, seen from either side.
  for (double dz : {-1.0, 1.0}) {
    const Hit ground = scene.first_hit(Ray{{5, 5, -0.5 - 2 * dz}, {0, 0, dz}});
    ASSERT_TRUE(ground.hit);
    EXPECT_NEAR(ground.surface.t, 2, 1e-12);
    EXPECT_NEAR(scene.materials()[static_cast<size_t>(ground.material)].color.b, 0.33, 1e-12);
  }
}

TEST(NffScene, RenderUsesTheFileView) {
  const Scene scene = Scene::load_file(kBalls1);
  RenderOptions o;
  o.width = o.height = 32;
  const RenderResult r = render(scene, o);
  EXPECT_EQ(r.camera.eye.x, 2.1);
  EXPECT_EQ(r.camera.eye.z, 1.7);
}

TEST(NffScene, ConesBecomeFrustaAlongTheirAxis) {
  const std::string path = write_temp("cone.nff",
                                      "f 1 0 0 1 0 1 0 1\n"
                                      "c\n1 1 1 0.5\n1 1 3 0.25\n");
  const Scene scene = Scene::load_file(path);
  // Across the axis at the middle height the radius is 0.375.
  const Hit hit = scene.first_hit(Ray{{-4, 1, 2}, {1, 0, 0}});
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.surface.t, 5 - 0.375, 1e-12);
  // Along the axis from below: the base cap at z = 1.
  EXPECT_NEAR(scene.first_hit(Ray{{1, 1, -1}, {0, 0, 1}}).surface.t, 2, 1e-12);
}

TEST(NffScene, ConcavePolygonsAreCoveredExactly) {
  // An L-shaped polygon (concave at (1, 1)): a fan from its first point
  // would cover the notch [1, 2] x [1, 2].
  const std::string path = write_temp("ell.nff",
                                      "f 1 1 1 1 0 1 0 1\n"
                                      "p 6\n2 1 0\n1 1 0\n1 2 0\n0 2 0\n0 0 0\n2 0 0\n");
  const Scene scene = Scene::load_file(path);
  EXPECT_FALSE(scene.first_hit(Ray{{1.5, 1.5, 1}, {0, 0, -1}}).hit);
  EXPECT_TRUE(scene.first_hit(Ray{{0.5, 1.5, 1}, {0, 0, -1}}).hit);
  EXPECT_TRUE(scene.first_hit(Ray{{1.5, 0.5, 1}, {0, 0, -1}}).hit);
}

// The tree built straight from an NFF scene is the scene text it stands
// for: the same primitives (transforms and parameters to the bit), in the
// same order, with the same materials, lights, view and surfaces; and
// each primitive is located at its NFF record.
TEST(NffScene, TreeIsTheSceneTextItStandsFor) {
  const std::string nff =
      "v\nfrom 1 -4 2.5\nat 0 0 0.1\nup 0 0 1\nangle 40\nhither 0.01\nresolution 64 64\n"
      "b 0.1 0.2 0.3\n"
      "l 3 4 5\n"
      "l -2 1 6 0.5 0.25 1\n"
      "f 1 0.5 0.25 0.6 0.4 7.5 0.1 1.33\n"
      "s 0.1 0.2 0.3 0.75\n"
      "s -1 0 0.5 0.125\n"
      "p 3\n-3 -3 -1\n3 -3 -1\n0 3 -1\n"
      "f 0.2 0.9 0.4 1.5 0 0 0 0\n"
      "c\n0 0 1 0.3\n0.5 0.25 2 0.1\n"
      "p 4\n4 4 0\n5 4 0\n5 5 0\n4 5 0\n"
      "s 2 2 2 0.5\n";
  const std::string text =
      "background(color = [0.1, 0.2, 0.3]);\n"
      "camera(eye = [1, -4, 2.5], center = [0, 0, 0.1], up = [0, 0, 1], fov = 40);\n"
      "light(position = [3, 4, 5], color = [1, 1, 1], intensity = 0.7071067811865475);\n"
      "light(position = [-2, 1, 6], color = [0.5, 0.25, 1], intensity = 0.7071067811865475);\n"
      "material(color = [1, 0.5, 0.25], ambient = 0, diffuse = 0.6, specular = 0.4, shininess = 7.5,"
      " reflect = 0.4, transmit = 0.1, ior = 1.33) {\n"
      "  translate([0.1, 0.2, 0.3]) sphere(r = 0.75);\n"
      "  translate([-1, 0, 0.5]) sphere(r = 0.125);\n"
      "  polyhedron(points = [[-3, -3, -1], [3, -3, -1], [0, 3, -1]], faces = [[0, 1, 2]], surface = true);\n"
      "}\n"
      "material(color = [0.2, 0.9, 0.4], ambient = 0, diffuse = 1, specular = 0, shininess = 0, reflect = 0,"
      " transmit = 0, ior = 1) {\n"
      "  translate([2, 2, 2]) sphere(r = 0.5);\n"
      "  multmatrix(m = [[M]]) cylinder(h = H, r1 = 0.3, r2 = 0.1);\n"
      "  polyhedron(points = [[4, 4, 0], [5, 4, 0], [5, 5, 0], [4, 5, 0]], faces = [[0, 1, 2, 3]], surface = true);\n"
      "}\n";
  // The cone's frame, as the NFF scene makes it: z from base to apex.
  const Vec3 base{0, 0, 1}, apex{0.5, 0.25, 2};
  const double h = length(apex - base);
  const Vec3 z = (apex - base) / h;
  const Vec3 x = normalize(cross(Vec3{1, 0, 0}, z)), y = cross(z, x);
  std::string scad = text;
  scad.replace(scad.find("[M]"), 3,
               fmt::format("[{}, {}, {}, 0], [{}, {}, {}, 0], [{}, {}, {}, 1]", x.x, y.x, z.x, x.y, y.y, z.y, x.z,
                           y.z, z.z));
  scad.replace(scad.find("H,"), 1, fmt::format("{}", h));
  const auto from_nff = build_nff_scene(nff, "t.nff");
  const auto from_text = build_scene(scad, "t.csg");
  const CsgTree& a = from_nff->tree;
  const CsgTree& b = from_text->tree;
  ASSERT_EQ(a.primitives.size(), b.primitives.size());
  for (size_t i = 0; i < a.primitives.size(); ++i) {
    const Primitive &p = a.primitives[i], &q = b.primitives[i];
    EXPECT_EQ(p.type, q.type) << i;
    EXPECT_EQ(p.material, q.material) << i;
    EXPECT_EQ(p.surface, q.surface) << i;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) {
        EXPECT_EQ(p.xf.world_from_local.m[r][c], q.xf.world_from_local.m[r][c]) << i;
        EXPECT_EQ(p.xf.local_from_world.m[r][c], q.xf.local_from_world.m[r][c]) << i;
      }
    // The parameters, whatever the kind: every member is doubles, the record starts zeroed.
    EXPECT_EQ(std::memcmp(&p.params, &q.params, sizeof p.params), 0) << i;
    EXPECT_EQ(from_nff->primitive_info[i].path, from_text->primitive_info[i].path) << i;
  }
  ASSERT_EQ(a.meshes.size(), b.meshes.size());
  for (size_t m = 0; m < a.meshes.size(); ++m) EXPECT_EQ(a.meshes[m].vertices(), b.meshes[m].vertices());
  ASSERT_EQ(from_nff->materials.size(), from_text->materials.size());
  for (size_t m = 0; m < from_nff->materials.size(); ++m) {
    const Material &p = from_nff->materials[m], &q = from_text->materials[m];
    EXPECT_EQ(p.color.r, q.color.r);
    EXPECT_EQ(p.color.g, q.color.g);
    EXPECT_EQ(p.diffuse, q.diffuse);
    EXPECT_EQ(p.specular, q.specular);
    EXPECT_EQ(p.shininess, q.shininess);
    EXPECT_EQ(p.reflect, q.reflect);
    EXPECT_EQ(p.transmit, q.transmit);
    EXPECT_EQ(p.ior, q.ior);
  }
  ASSERT_EQ(from_nff->lights.size(), 2u);
  ASSERT_EQ(from_text->lights.size(), 2u);
  for (size_t l = 0; l < 2; ++l) {
    EXPECT_EQ(from_nff->lights[l].position, from_text->lights[l].position);
    EXPECT_EQ(from_nff->lights[l].color.b, from_text->lights[l].color.b);
    EXPECT_EQ(from_nff->lights[l].intensity, from_text->lights[l].intensity);
  }
  EXPECT_EQ(from_nff->camera.eye, from_text->camera.eye);
  EXPECT_EQ(from_nff->camera.fov, from_text->camera.fov);
  EXPECT_EQ(from_nff->background.g, from_text->background.g);
  // Located at their records: the spheres at lines 12, 13 and 27, the
  // polygons at 14 and 22, the cone at 19.
  std::vector<int> lines;
  for (const PrimitiveInfo& info : from_nff->primitive_info) {
    EXPECT_EQ(info.loc.file, "t.nff");
    lines.push_back(info.loc.line);
  }
  EXPECT_EQ(lines, (std::vector<int>{12, 13, 14, 27, 19, 22}));
}

TEST(NffScene, ErrorsNameTheFileAndMassRefusesSurfaces) {
  const std::string bad = write_temp("bad.nff", "s 0 0 0 x\n");
  try {
    Scene::load_file(bad);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.loc().file, bad);
    EXPECT_EQ(e.loc().line, 1);
  }
  const auto r = testing::shell(testing::kRaycast + " mass " + kBalls1 + " 2>&1");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("open surfaces (4 open edges"), std::string::npos) << r.out;
}

// Triangles of a polygon cover it once: their areas sum to its area.
TEST(Polygon, TrianglesCoverConvexAndConcavePolygons) {
  auto area = [](const std::vector<Vec3>& p, const std::vector<std::array<uint32_t, 3>>& tris) {
    double sum = 0;
    for (const auto& t : tris) sum += 0.5 * length(cross(p[t[1]] - p[t[0]], p[t[2]] - p[t[0]]));
    return sum;
  };
  // A comb in the plane x + y + z = 1 (tilted, so no axis is special).
  std::vector<Vec3> comb2d{{0, 0, 0}, {5, 0, 0}, {5, 3, 0}, {4, 3, 0}, {4, 1, 0}, {3, 1, 0},
                           {3, 3, 0}, {2, 3, 0}, {2, 1, 0}, {1, 1, 0}, {1, 3, 0}, {0, 3, 0}};
  const Vec3 u = normalize(Vec3{1, -1, 0}), v = normalize(Vec3{1, 1, -2});
  std::vector<Vec3> comb;
  for (const Vec3& p : comb2d) comb.push_back(Vec3{0.2, 0.3, 0.5} + p.x * u + p.y * v);
  for (bool reversed : {false, true}) {
    std::vector<uint32_t> face;
    for (uint32_t i = 0; i < comb.size(); ++i)
      face.push_back(reversed ? static_cast<uint32_t>(comb.size()) - 1 - i : i);
    std::vector<std::array<uint32_t, 3>> tris;
    triangulate_polygon(comb, face, tris);
    EXPECT_EQ(tris.size(), comb.size() - 2);
    EXPECT_NEAR(area(comb, tris), 5 * 1 + 3 * 1 * 2, 1e-12);  // the spine plus three teeth of 1 x 2
  }
  const std::vector<Vec3> square{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  std::vector<std::array<uint32_t, 3>> tris;
  triangulate_polygon(square, std::vector<uint32_t>{0, 1, 2, 3}, tris);
  ASSERT_EQ(tris.size(), 2u);
  EXPECT_EQ(tris[0], (std::array<uint32_t, 3>{0, 1, 2}));  // convex: the fan
}

}  // namespace
}  // namespace raycast
