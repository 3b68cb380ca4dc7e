// A UTF-8 byte-order mark and CRLF line ends, in every text format: each
// reader gives the same result for the four spellings of a small fixture
// (as is, BOM, CRLF, BOM + CRLF), and an error on the first line keeps its
// column (the BOM is not counted). The maze's text maps have their own test
// of this (tests/maze/maze_test.cpp); volume headers and transfer functions
// are here.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "io/mesh_io.hpp"
#include "io/nff_reader.hpp"
#include "io/text_cursor.hpp"
#include "raycast/error.hpp"
#include "raycast/scene.hpp"
#include "raycast/volume.hpp"
#include "support/shell.hpp"

namespace raycast {
namespace {

const std::string kBom = "\xEF\xBB\xBF";

std::string crlf(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '\n') out += '\r';
    out += c;
  }
  return out;
}

// The four spellings of `text`, the plain one first.
std::vector<std::string> spellings(const std::string& text) {
  return {text, kBom + text, crlf(text), kBom + crlf(text)};
}

// Runs `parse` on the text and returns "FILE:LINE:COL" of its error ("" if none).
std::string error_location(const std::function<void()>& parse) {
  try {
    parse();
  } catch (const Error& e) {
    const std::string what = e.what();
    return what.substr(0, what.find(": "));
  }
  return "";
}

TEST(TextEncodings, BomLength) {
  EXPECT_EQ(text::bom_length(kBom + "x"), 3u);
  EXPECT_EQ(text::bom_length(kBom), 3u);
  EXPECT_EQ(text::bom_length("\xEF\xBB"), 0u);
  EXPECT_EQ(text::bom_length("\xEF\xBB\xBE"), 0u);
  EXPECT_EQ(text::bom_length("solid"), 0u);
}

// The mesh formats: every spelling of the fixture gives the plain one's
// vertices, triangles and faces, bit for bit.
TEST(TextEncodings, MeshReadersAcceptBomAndCrlf) {
  const std::string dir = std::string(RAYCAST_SOURCE_DIR) + "/tests/data/meshes/";
  const std::vector<std::pair<std::string, MeshFormat>> files = {{"cube.obj", MeshFormat::kObj},
                                                                 {"cube.off", MeshFormat::kOff},
                                                                 {"cube.stl", MeshFormat::kStl},
                                                                 {"cube_ascii.ply", MeshFormat::kPly}};
  for (const auto& [name, format] : files) {
    SCOPED_TRACE(name);
    const std::string plain = raycast::testing::slurp(dir + name);
    ASSERT_FALSE(plain.empty());
    ASSERT_EQ(plain.find('\r'), std::string::npos);
    const MeshData want = read_mesh(plain, format, name);
    ASSERT_EQ(want.triangles.size(), 12u);
    for (const std::string& text : spellings(plain)) {
      const MeshData got = read_mesh(text, format, name);
      ASSERT_EQ(got.vertices.size(), want.vertices.size());
      for (size_t i = 0; i < want.vertices.size(); ++i) {
        EXPECT_EQ(got.vertices[i].x, want.vertices[i].x);
        EXPECT_EQ(got.vertices[i].y, want.vertices[i].y);
        EXPECT_EQ(got.vertices[i].z, want.vertices[i].z);
      }
      EXPECT_EQ(got.triangles, want.triangles);
      EXPECT_EQ(got.face_of, want.face_of);
    }
  }
}

// An error on the first line is at the same column with a BOM in front.
TEST(TextEncodings, MeshErrorColumnsIgnoreTheBom) {
  const std::vector<std::tuple<std::string, MeshFormat, std::string>> cases = {
      {"v 0 0 x\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", MeshFormat::kObj, "m:1:7"},
      {"OFF 3 1 x\n", MeshFormat::kOff, "m:1:5"},  // the vertex count, which the file cannot hold
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 y 0\n3 0 1 2\n", MeshFormat::kOff, "m:5:3"},
      {"ply format\n", MeshFormat::kPly, "m:1:1"},
      {"ply\nformat ascii 1.0\nelement vertex x\n", MeshFormat::kPly, "m:3:16"},
      {"solid s\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 y\n", MeshFormat::kStl, "m:4:15"},
  };
  for (const auto& [text, format, where] : cases) {
    SCOPED_TRACE(text);
    for (const std::string& t : spellings(text))
      EXPECT_EQ(error_location([&] { read_mesh(t, format, "m"); }), where);
  }
}

TEST(TextEncodings, NffAcceptsBomAndCrlf) {
  const std::string plain =
      "v\nfrom 0 -10 0\nat 0 0 0\nup 0 0 1\nangle 40\nhither 1\nresolution 64 64\n"
      "b 0.1 0.2 0.3\nl 1 2 3\nf 1 0 0 1 0 0 0 1\ns 0.5 0.25 -1 0.75\n"
      "p 3\n0 0 0\n1 0 0\n0 1 0\n";
  const NffScene want = parse_nff(plain, "t.nff");
  ASSERT_EQ(want.spheres.size(), 1u);
  ASSERT_EQ(want.polygons.size(), 1u);
  for (const std::string& text : spellings(plain)) {
    const NffScene got = parse_nff(text, "t.nff");
    ASSERT_EQ(got.spheres.size(), 1u);
    EXPECT_EQ(got.spheres[0].center.x, 0.5);
    EXPECT_EQ(got.spheres[0].center.y, 0.25);
    EXPECT_EQ(got.spheres[0].center.z, -1);
    EXPECT_EQ(got.spheres[0].radius, 0.75);
    EXPECT_EQ(got.spheres[0].line, want.spheres[0].line);
    EXPECT_EQ(got.background.z, 0.3);
    EXPECT_EQ(got.lights.size(), 1u);
    ASSERT_EQ(got.polygons.size(), 1u);
    EXPECT_EQ(got.polygons[0].vertices.size(), 3u);
  }
  for (const std::string& text : spellings("s 0 0 zz 1\n"))
    EXPECT_EQ(error_location([&] { parse_nff(text, "t.nff"); }), "t.nff:1:7");
}

// The scene language (and the field expressions inside its strings): the
// same segments along rays through every primitive.
TEST(TextEncodings, SceneLanguageAcceptsBomAndCrlf) {
  const std::string plain =
      "// two solids\nunion() {\n  sphere(r = 1);\n  translate([3, 0, 0])\n    cube(1, center = true);\n"
      "  translate([0, 4, 0]) implicit(f = \"x^2 + y^2 +\n z^2 - 1\", bounds = [[-2, -2, -2], [2, 2, "
      "2]]);\n}\n";
  const std::vector<Ray> rays = {{{-5, 0.1, 0.2}, {1, 0, 0}}, {{0.2, 9, 0.1}, {0, -1, 0}}};
  const Scene want = Scene::from_string(plain, "s.csg");
  for (const Ray& r : rays) ASSERT_FALSE(want.segments(r).empty());
  ASSERT_EQ(want.segments(rays[0]).size(), 2u);
  for (const std::string& text : spellings(plain)) {
    const Scene got = Scene::from_string(text, "s.csg");
    for (const Ray& r : rays) {
      const std::vector<Segment> a = want.segments(r), b = got.segments(r);
      ASSERT_EQ(a.size(), b.size());
      for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].in.t, b[i].in.t);
        EXPECT_EQ(a[i].out.t, b[i].out.t);
        EXPECT_EQ(a[i].in.primitive, b[i].in.primitive);
      }
    }
  }
  for (const std::string& text : spellings("sphere(r = 1) $;\n"))
    EXPECT_EQ(error_location([&] { Scene::from_string(text, "s.csg"); }), "s.csg:1:15");
  // Inside an expression on the first line: the column of the '@'.
  for (const std::string& text : spellings("implicit(f = \"x + @\", bounds = [[-1, -1, -1], [1, 1, 1]]);\n"))
    EXPECT_EQ(error_location([&] { Scene::from_string(text, "s.csg"); }), "s.csg:1:19");
}

// A scene file read from disk, as `raycast render` reads it.
TEST(TextEncodings, SceneFilesAcceptBomAndCrlf) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "raycast_text_encodings";
  std::filesystem::create_directories(dir);
  int n = 0;
  for (const std::string& text : spellings("sphere(r = 2);\ncube(1);\n")) {
    const std::string path = (dir / fmt::format("s{}.csg", n)).string();
    std::ofstream(path, std::ios::binary) << text;
    const Scene s = Scene::load_file(path);
    const std::vector<Segment> seg = s.segments({{-5, 0, 0}, {1, 0, 0}});
    ASSERT_EQ(seg.size(), 1u) << n;
    EXPECT_NEAR(seg[0].in.t, 3, 1e-12);
    const std::string nff = (dir / fmt::format("s{}.nff", n++)).string();
    std::ofstream(nff, std::ios::binary) << text.substr(0, text.find("sphere")) << "s 0 0 0 2\n";
    EXPECT_EQ(Scene::load_file(nff).segments({{-5, 0, 0}, {1, 0, 0}}).size(), 1u);
  }
  std::filesystem::remove_all(dir);
}

// Volume headers (NRRD, MetaImage) and transfer functions (JSON).
TEST(TextEncodings, VolumeHeadersAcceptBomAndCrlf) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "raycast_text_encodings_vol";
  std::filesystem::create_directories(dir);
  std::string raw;
  for (int i = 0; i < 8; ++i) raw += static_cast<char>(10 * i);
  const std::string nrrd =
      "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nspacings: 1 2 3\n";
  const std::string mha =
      "ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementSpacing = 1 2 3\nElementType = MET_UCHAR\n"
      "ElementDataFile = LOCAL\n";
  int n = 0;
  for (const auto& [header, ext] : {std::pair{nrrd + "\n", ".nrrd"}, std::pair{mha, ".mha"}}) {
    for (const std::string& text : spellings(header)) {
      const std::string path = (dir / fmt::format("v{}{}", n++, ext)).string();
      std::ofstream(path, std::ios::binary) << text << raw;
      SCOPED_TRACE(path);
      const volume::Volume v = volume::read_volume(path);
      ASSERT_EQ(v.data.size(), 8u);
      for (int i = 0; i < 8; ++i) EXPECT_EQ(v.data[static_cast<size_t>(i)], 10 * i);
      EXPECT_EQ(std::abs(v.affine[1][1]), 2);
      EXPECT_EQ(std::abs(v.affine[2][2]), 3);
    }
  }
  const std::string tf = "{\n  \"points\": [[0, 0, 0, 0, 0],\n             [100, 1, 1, 1, 0.5]]\n}\n";
  for (const std::string& text : spellings(tf)) {
    const volume::TransferFunction f = volume::parse_transfer_function(text, "tf.json");
    ASSERT_EQ(f.points.size(), 2u);
    EXPECT_EQ(f.points[1].value, 100);
    EXPECT_EQ(f.points[1].opacity, 0.5);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace raycast
