// OpenSCAD's camera habits against openscad's own PNG export (under
// xvfb-run): the same arguments give the same silhouette (intersection over
// union of the object masks >= 0.99) on Debian's OpenSCAD examples, with
// --facets openscad so that both cast the same facets. Skipped where
// openscad, xvfb-run or the examples are missing. (Models with '#'
// highlights are left out: OpenSCAD's preview draws them, raycast does not.)
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "io/image.hpp"
#include "support/shell.hpp"

namespace raycast {
namespace {

using testing::kRaycast;
using testing::shell;

const std::string kExamples = "/usr/share/openscad/examples";

bool have_openscad_png() {
  static const bool have = shell("command -v openscad >/dev/null && command -v xvfb-run >/dev/null").status == 0 &&
                           std::filesystem::exists(kExamples + "/Basics/CSG.scad");
  return have;
}

std::filesystem::path temp_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / name;
  std::filesystem::create_directories(dir);
  return dir;
}

// Pixels that differ from the picture's background (Cornfield's for both:
// raycast renders with --colorscheme Cornfield).
std::vector<bool> object_mask(const ImageF& img) {
  const float bg[3] = {srgb_to_linear(255 / 255.0f), srgb_to_linear(255 / 255.0f), srgb_to_linear(229 / 255.0f)};
  std::vector<bool> mask(static_cast<size_t>(img.width) * img.height);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const float* p = img.pixel(x, y);
      mask[static_cast<size_t>(y) * img.width + x] =
          std::abs(p[0] - bg[0]) + std::abs(p[1] - bg[1]) + std::abs(p[2] - bg[2]) > 0.02f;
    }
  return mask;
}

struct Overlap {
  double iou = 0;
  size_t a = 0, b = 0;
};

// Renders `model` with both programs and the same `args`; writes the
// pictures and a diff (red: openscad only, blue: raycast only) beside them.
Overlap compare(const std::string& model, const std::string& args, const std::string& name) {
  const std::filesystem::path dir = temp_dir("openscad_camera");
  const std::string theirs = (dir / (name + ".openscad.png")).string();
  const std::string ours = (dir / (name + ".raycast.png")).string();
  const auto o = shell("xvfb-run -a openscad -o '" + theirs + "' --imgsize=320,240 " + args + " '" + model +
                       "' >/dev/null 2>&1");
  EXPECT_EQ(o.status, 0) << "openscad failed on " << model;
  const auto r = shell(kRaycast + " render '" + model + "' --quiet --facets openscad --colorscheme Cornfield " +
                       "--imgsize=320,240 " + args + " -o '" + ours + "' 2>&1");
  EXPECT_EQ(r.status, 0) << r.out;
  if (o.status != 0 || r.status != 0) return {};
  const ImageF a = read_png(theirs), b = read_png(ours);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  if (a.width != b.width || a.height != b.height) return {};
  const std::vector<bool> ma = object_mask(a), mb = object_mask(b);
  Overlap out;
  size_t both = 0, either = 0;
  std::vector<uint8_t> diff(ma.size() * 3, 255);
  for (size_t i = 0; i < ma.size(); ++i) {
    out.a += ma[i];
    out.b += mb[i];
    both += ma[i] && mb[i];
    either += ma[i] || mb[i];
    if (ma[i] && mb[i]) diff[3 * i] = diff[3 * i + 1] = diff[3 * i + 2] = 128;
    if (ma[i] && !mb[i]) diff[3 * i + 1] = diff[3 * i + 2] = 0;
    if (!ma[i] && mb[i]) diff[3 * i] = diff[3 * i + 1] = 0;
  }
  write_png8((dir / (name + ".diff.png")).string(), a.width, a.height, 3, diff.data());
  out.iou = either ? static_cast<double>(both) / static_cast<double>(either) : 1;
  return out;
}

struct Case {
  const char* model;
  const char* args;
  const char* name;
};

TEST(OpenscadCamera, SilhouettesMatchOpenscadsExport) {
  if (!have_openscad_png()) GTEST_SKIP() << "openscad, xvfb-run or its examples are not installed";
  const Case cases[] = {
      {"Basics/CSG.scad", "--camera=40,-60,50,0,0,0", "csg_vector"},
      {"Basics/CSG.scad", "--camera=5,3,1,60,0,35,90", "csg_gimbal"},
      {"Basics/CSG.scad", "--camera=0,0,0,70,0,200,10 --viewall --autocenter", "csg_viewall"},
      {"Basics/CSG.scad", "--camera=0,0,0,55,0,25,70 --projection=o", "csg_ortho"},
      {"Old/example003.scad", "--camera=0,0,0,30,20,-40,160", "example003_gimbal_roll"},
      {"Old/example002.scad", "--camera=0,0,0,60,0,30,1 --viewall --autocenter --projection=ortho",
       "example002_preview_box"},
      {"Basics/rotate_extrude.scad", "--camera=0,0,0,60,0,30,1 --viewall --autocenter --projection=ortho",
       "rotate_extrude_ortho_viewall"},
      {"Old/example002.scad", "--camera=-50,-50,40,0,0,0", "example002_vector"},
  };
  for (const Case& c : cases) {
    const Overlap o = compare(kExamples + "/" + c.model, c.args, c.name);
    EXPECT_GE(o.iou, 0.99) << c.model << " " << c.args << ": " << o.a << " openscad pixels, " << o.b
                           << " raycast pixels; pictures and diff in " << temp_dir("openscad_camera");
    EXPECT_GT(o.a, 1000u) << c.model << " " << c.args << ": the model should fill part of the picture";
  }
}

TEST(OpenscadCamera, ViewpointVariablesInTheModelAreUsed) {
  if (!have_openscad_png()) GTEST_SKIP() << "openscad or xvfb-run is not installed";
  const std::filesystem::path dir = temp_dir("openscad_vp");
  // Only $vpr and $vpd set: OpenSCAD takes the others at their defaults.
  std::ofstream(dir / "front.scad") << "cube([10, 20, 5]);\ntranslate([10, 20, 5]) sphere(3);\n"
                                    << "$vpr = [70, 0, 30];\n$vpd = 80;\n";
  const Overlap o = compare((dir / "front.scad").string(), "", "vp_front");
  EXPECT_GE(o.iou, 0.99) << o.a << " openscad pixels, " << o.b << " raycast pixels";
  EXPECT_GT(o.a, 1000u);
}

TEST(OpenscadCamera, UsageErrorsNameTheFlag) {
  const std::string model = RAYCAST_SOURCE_DIR "/examples/ujoint.csg";
  struct Bad {
    const char* args;
    const char* message;
  };
  const Bad bad[] = {
      {"--camera=1,2,3,4,5", "--camera: expected"},
      {"--camera=0,0,0,55,0,25,0", "gimbal distance"},
      {"--imgsize=640x480", "--imgsize: expected WIDTH,HEIGHT"},
      {"--imgsize=0,10", "--imgsize: expected WIDTH,HEIGHT"},
      {"--projection=x", "--projection: expected perspective, ortho, p, o or orthogonal, found 'x'"},
      {"--colorscheme=Neon", "--colorscheme: unknown scheme 'Neon'"},
  };
  for (const Bad& b : bad) {
    const auto r = shell(kRaycast + " render " + model + " -o /dev/null " + b.args + " 2>&1");
    EXPECT_EQ(r.status, 2) << b.args << ": " << r.out;
    EXPECT_NE(r.out.find(b.message), std::string::npos) << b.args << ": " << r.out;
  }
}

TEST(OpenscadCamera, ColorSchemeSetsBackgroundAndFaces) {
  const std::filesystem::path dir = temp_dir("openscad_scheme");
  std::ofstream(dir / "cube.csg") << "cube(10, center = true);\n";
  const std::string out = (dir / "cube.png").string();
  const auto r = shell(kRaycast + " render " + (dir / "cube.csg").string() +
                       " --colorscheme=Starnight --size 64x48 --shadows off -o " + out + " 2>&1");
  ASSERT_EQ(r.status, 0) << r.out;
  const ImageF img = read_png(out);
  const float* corner = img.pixel(0, 0);
  EXPECT_EQ(linear_to_srgb8(corner[0]), 0);  // Starnight's background is black
  EXPECT_EQ(linear_to_srgb8(corner[2]), 0);
  // The cube in the middle takes Starnight's pale yellow faces (lit, so
  // only the hue is checked: red and green above blue).
  const float* mid = img.pixel(32, 24);
  EXPECT_GT(mid[0], mid[2]);
  EXPECT_GT(mid[1], mid[2]);
  EXPECT_GT(mid[0] + mid[1] + mid[2], 0.1f);
}

}  // namespace
}  // namespace raycast
