// OpenEXR outputs read back with OpenEXR's own reader: every channel's
// values are the render's, misses are +inf depth and id 4294967295, the
// colour is linear and premultiplied, several passes land in one
// multi-part file, and the command line writes them.
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfInputPart.h>
#include <ImfMultiPartInputFile.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <raycast/render.hpp>
#include <raycast/scene.hpp>
#include <string>
#include <vector>

#include "io/image.hpp"
#include "support/shell.hpp"

namespace raycast {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::path(::testing::TempDir()) / name).string();
}

// One channel of a part, read as floats or uints.
template <class T>
std::vector<T> read_channel(Imf::InputPart& part, const std::string& name, Imf::PixelType type) {
  const Imath::Box2i dw = part.header().dataWindow();
  const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
  std::vector<T> v(static_cast<size_t>(w) * h);
  Imf::FrameBuffer fb;
  fb.insert(name, Imf::Slice(type, reinterpret_cast<char*>(v.data()), sizeof(T), sizeof(T) * w));
  part.setFrameBuffer(fb);
  part.readPixels(dw.min.y, dw.max.y);
  return v;
}

RenderResult render_sphere(bool srgb8) {
  const Scene scene = Scene::from_string("sphere(r = 1);\ntranslate([2.5, 0, 0]) cube(1, center = true);\n");
  RenderOptions o;
  o.width = 48;
  o.height = 32;
  o.want_depth = o.want_normals = o.want_ids = true;
  o.srgb8 = srgb8;
  Camera c;
  c.present = true;
  c.eye = {1, -8, 2};
  c.center = {1, 0, 0};
  c.fov = 40;
  o.camera = c;
  return render(scene, o);
}

TEST(Exr, MultiPartAovsHoldEveryPassExactly) {
  const RenderResult r = render_sphere(false);
  const std::string path = temp_path("aovs.exr");
  write_aovs(path, r);
  Imf::MultiPartInputFile file(path.c_str());
  ASSERT_EQ(file.parts(), 4);
  std::map<std::string, int> part_of;
  for (int i = 0; i < file.parts(); ++i) part_of[file.header(i).name()] = i;
  ASSERT_EQ(part_of.size(), 4u);
  const size_t n = static_cast<size_t>(r.width) * r.height;

  Imf::InputPart depth(file, part_of.at("depth"));
  const std::vector<float> z = read_channel<float>(depth, "depth.Z", Imf::FLOAT);
  size_t misses = 0;
  for (size_t i = 0; i < n; ++i) {
    if (std::isinf(r.depth[i])) {
      EXPECT_TRUE(std::isinf(z[i]) && z[i] > 0);
      ++misses;
    } else {
      EXPECT_EQ(z[i], r.depth[i]);  // float32 in, float32 out
    }
  }
  EXPECT_GT(misses, 0u);
  EXPECT_LT(misses, n);

  Imf::InputPart ids(file, part_of.at("id"));
  const std::vector<uint32_t> id = read_channel<uint32_t>(ids, "id", Imf::UINT);
  for (size_t i = 0; i < n; ++i) EXPECT_EQ(id[i], r.ids[i] == 0 ? 4294967295u : r.ids[i] - 1);
  // Both primitives are seen: ids 0 and 1.
  EXPECT_NE(std::find(id.begin(), id.end(), 0u), id.end());
  EXPECT_NE(std::find(id.begin(), id.end(), 1u), id.end());

  Imf::InputPart normal(file, part_of.at("normal"));
  for (int k = 0; k < 3; ++k) {
    const std::vector<float> c = read_channel<float>(normal, std::string("normal.") + "XYZ"[k], Imf::FLOAT);
    for (size_t i = 0; i < n; ++i) EXPECT_EQ(c[i], r.normals[3 * i + k]);
  }

  Imf::InputPart rgba(file, part_of.at("rgba"));
  const std::vector<float> red = read_channel<float>(rgba, "R", Imf::FLOAT);
  const std::vector<float> alpha = read_channel<float>(rgba, "A", Imf::FLOAT);
  for (size_t i = 0; i < n; ++i) {
    const bool hit = std::isfinite(r.depth[i]);
    EXPECT_EQ(alpha[i], hit ? 1.0f : 0.0f);
    EXPECT_EQ(red[i], hit ? r.color[3 * i] : 0.0f);  // linear, premultiplied
  }
}

TEST(Exr, SinglePassFilesAndTheColourFromSrgbCodes) {
  const RenderResult r = render_sphere(true);
  const std::string depth_path = temp_path("depth.exr");
  write_depth(depth_path, r);
  Imf::InputFile depth_file(depth_path.c_str());
  EXPECT_NE(depth_file.header().channels().findChannel("depth.Z"), nullptr);
  const Imath::Box2i dw = depth_file.header().dataWindow();
  EXPECT_EQ(dw.max.x + 1, r.width);
  EXPECT_EQ(dw.max.y + 1, r.height);

  const std::string color_path = temp_path("color.exr");
  write_color_exr(color_path, r);
  Imf::MultiPartInputFile file(color_path.c_str());
  ASSERT_EQ(file.parts(), 1);
  Imf::InputPart part(file, 0);
  const std::vector<float> green = read_channel<float>(part, "G", Imf::FLOAT);
  for (size_t i = 0; i < green.size(); ++i) {
    if (std::isfinite(r.depth[i])) {
      EXPECT_EQ(green[i], srgb_to_linear(r.srgb8[3 * i + 1] / 255.0f));
    }
  }
}

TEST(Exr, CommandLineWritesExrAndRefusesOtherNames) {
  using testing::kRaycast;
  using testing::shell;
  const std::string scene = RAYCAST_SOURCE_DIR "/examples/ujoint.csg";
  const std::string aovs = temp_path("cli_aovs.exr"), color = temp_path("cli.exr"), z = temp_path("cli_z.exr");
  const auto ok = shell(kRaycast + " render " + scene + " --size 40x30 --quiet -o " + color + " --aovs " + aovs +
                        " --depth " + z + " 2>&1");
  ASSERT_EQ(ok.status, 0) << ok.out;
  EXPECT_EQ(Imf::MultiPartInputFile(aovs.c_str()).parts(), 4);
  EXPECT_NE(Imf::InputFile(color.c_str()).header().channels().findChannel("A"), nullptr);
  EXPECT_NE(Imf::InputFile(z.c_str()).header().channels().findChannel("depth.Z"), nullptr);
  const auto bad = shell(kRaycast + " render " + scene + " --size 40x30 -o /dev/null --aovs x.png 2>&1");
  EXPECT_EQ(bad.status, 2) << bad.out;
  EXPECT_NE(bad.out.find("--aovs: expected an OpenEXR file name"), std::string::npos) << bad.out;
}

}  // namespace
}  // namespace raycast
