// Every shipped example loads and shows a model from the default view.
#include <gtest/gtest.h>

#include <filesystem>
#include <vector>

#include "raycast/render.hpp"

namespace raycast {
namespace {

// The shipped examples, and the OpenSCAD examples kept as test inputs
// (tests/data/openscad: 2-D extrusions, rotate_extrude, text meshed by openscad).
TEST(Examples, EveryExampleLoadsAndIsSeen) {
  int checked = 0;
  std::vector<std::filesystem::path> files;
  for (const char* dir : {RAYCAST_SOURCE_DIR "/examples", RAYCAST_SOURCE_DIR "/tests/data/openscad"})
    for (const auto& entry : std::filesystem::recursive_directory_iterator(dir))
      files.push_back(entry.path());
  for (const std::filesystem::path& path : files) {
    // .scad models go through openscad, which scripts/build.sh installs.
    if (path.extension() != ".csg" && path.extension() != ".scad") continue;
    SCOPED_TRACE(path.string());
    const Scene scene = Scene::load_file(path.string());
    RenderOptions o;
    o.width = 64;
    o.height = 48;
    o.want_ids = true;
    o.camera = automatic_camera(scene, 64.0 / 48, false);
    const RenderResult r = render(scene, o);
    size_t seen = 0;
    for (uint32_t id : r.ids) seen += id != 0;
    EXPECT_GT(seen, r.ids.size() / 50);  // the framed model covers a good part of the view
    ++checked;
  }
  EXPECT_GE(checked, 11);
}

}  // namespace
}  // namespace raycast
