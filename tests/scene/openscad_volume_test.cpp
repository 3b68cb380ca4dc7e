// `--facets openscad` weighs what OpenSCAD's own STL export of the same
// model weighs (issue 7: within 0.1 %); `--facets exact` agrees with a
// high-$fn export within its faceting error and lies closer to the closed
// form. OpenSCAD is installed by scripts/build.sh; without it these skip.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <raycast/mass.hpp>

#include "geometry/openscad_facets.hpp"
#include "io/mesh_io.hpp"
#include "support/shell.hpp"

namespace raycast {
namespace {

constexpr double kPi = std::numbers::pi;

bool have_openscad() { return testing::shell("command -v openscad >/dev/null 2>&1").status == 0; }

std::filesystem::path temp_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / ("openscad_volume_" + name);
  std::filesystem::create_directories(dir);
  return dir;
}

// The volume of OpenSCAD's STL export of `model` (a .scad or .csg file).
double openscad_volume(const std::filesystem::path& model) {
  const std::filesystem::path stl = temp_dir(model.stem().string()) / "export.stl";
  const auto r = testing::shell("openscad -o '" + stl.string() + "' '" + model.string() + "' 2>&1");
  EXPECT_EQ(r.status, 0) << r.out;
  return mesh_volume(read_mesh_file(stl.string()));
}

double raycast_volume(const std::filesystem::path& model, Facets facets) {
  LoadOptions options;
  options.facets = facets;
  MassOptions mass;
  // A fixed grid: 0.1 % needs no adaptive refinement along every facet edge
  // (which takes minutes for a fine sphere), and the grid error is far below it.
  mass.resolution = 160;
  return mass_properties(Scene::load_file(model.string(), options), mass).volume.value;
}

std::filesystem::path write_model(const std::string& name, const std::string& text) {
  const std::filesystem::path path = temp_dir(name) / (name + ".scad");
  std::ofstream(path) << text;
  return path;
}

struct Model {
  const char* name;
  const char* text;  // OpenSCAD source, or "" for the converted example of that name in tests/data/openscad
};

class OpenscadVolume : public ::testing::TestWithParam<Model> {};

TEST_P(OpenscadVolume, FacetsOpenscadMatchesItsStlExport) {
  if (!have_openscad()) GTEST_SKIP() << "openscad is not installed";
  const Model& m = GetParam();
  const std::filesystem::path model = *m.text ? write_model(m.name, m.text)
                                              : std::filesystem::path(RAYCAST_SOURCE_DIR) /
                                                    "tests/data/openscad" / (std::string(m.name) + ".csg");
  const double theirs = openscad_volume(model), ours = raycast_volume(model, Facets::kOpenscad);
  EXPECT_NEAR(ours, theirs, 1e-3 * theirs) << m.name;
}

INSTANTIATE_TEST_SUITE_P(
    Models, OpenscadVolume,
    ::testing::Values(
        Model{"example002", ""},  // Debian's example: CSG of cubes and a cone
        // render() { ... }: one region, so mass casts each ray once.
        Model{"primitives",
              "render() {\n"
              "  sphere(r = 4);\n"
              "  translate([10, 0, 0]) cylinder(r1 = 3, r2 = 1, h = 5, center = true);\n"
              "  translate([0, 10, 0]) cylinder(r = 2, h = 3, $fn = 7);\n"
              "  translate([10, 10, 0]) sphere(3, $fa = 5, $fs = 0.5);\n"
              "}\n"},
        Model{"extrusions",
              "render() {\n"
              "  linear_extrude(height = 4, scale = 0.5) difference() { square(8, center = true); circle(2); "
              "}\n"
              "  translate([20, 0, 0]) linear_extrude(height = 3, scale = [1.5, 0.5]) square([4, 2]);\n"
              "  translate([0, 20, 0]) rotate_extrude() translate([5, 0]) circle(r = 1.5);\n"
              "  translate([20, 20, 0]) rotate_extrude(angle = 120) polygon([[1, 0], [4, 1], [3, 4], [1, "
              "3]]);\n"
              "}\n"},
        Model{"vase",
              "rotate_extrude($fn = 80) polygon(points = [[0, 0], [8, 4], [4, 8], [4, 12], [12, 16], [0, "
              "20]]);"}),
    [](const ::testing::TestParamInfo<Model>& p) { return std::string(p.param.name); });

// A washer: round with --facets exact (closed form π(R² − r²)h), faceted
// in OpenSCAD's export even at $fn = 256.
TEST(OpenscadVolume, ExactIsCloserToTheClosedFormThanAFineExport) {
  if (!have_openscad()) GTEST_SKIP() << "openscad is not installed";
  const double truth = kPi * (100 - 16) * 5;
  const auto fine = write_model("washer256",
                                "difference() { cylinder(r = 10, h = 5, $fn = 256); "
                                "translate([0, 0, -1]) cylinder(r = 4, h = 7, $fn = 256); }");
  const double export_volume = openscad_volume(fine);
  const double exact = raycast_volume(fine, Facets::kExact);
  // The 256-gon's faceting error: 1 − sin(2π/n)/(2π/n) of the area, about 1e-4.
  const double faceting = 1 - std::sin(2 * kPi / 256) / (2 * kPi / 256);
  EXPECT_NEAR(exact, export_volume, 2 * faceting * truth);
  EXPECT_LT(std::fabs(exact - truth), std::fabs(export_volume - truth) / 10);
  EXPECT_NEAR(exact, truth, 1e-5 * truth);
}

}  // namespace
}  // namespace raycast
