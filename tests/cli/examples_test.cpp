// Every shipped example loads and shows a model from the default view.
#include <gtest/gtest.h>

#include <filesystem>

#include "raycast/render.hpp"

namespace raycast {
namespace {

TEST(Examples, EveryExampleLoadsAndIsSeen) {
  int checked = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(RAYCAST_SOURCE_DIR "/examples")) {
    // .scad models go through openscad, which scripts/build.sh installs.
    if (entry.path().extension() != ".csg" && entry.path().extension() != ".scad") continue;
    SCOPED_TRACE(entry.path().string());
    const Scene scene = Scene::load_file(entry.path().string());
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
  EXPECT_GE(checked, 8);
}

}  // namespace
}  // namespace raycast
