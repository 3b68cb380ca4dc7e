// A material's surface pattern as the scene states it: scene-time data,
// filled in by the scene builder (texture(), its image loaded then) and
// kept in Scene::Impl beside the materials. Sampling it at a hit's UV is
// render's work (render/texture.hpp).
#pragma once

#include <cstdint>

#include "raycast/scene.hpp"

namespace raycast {

/// A surface pattern on top of a material's colour (see sample_texture in
/// render/texture.hpp for what each kind draws).
struct Texture {
  enum class Kind : uint8_t { kNone, kChecker, kGrid, kImage };
  Kind kind = Kind::kNone;
  Color color2{0.1, 0.1, 0.1, 1};  // the second colour of checker/grid
  double scale = 8;                // pattern repeats per unit of u and v
  double line_width = 0.05;        // grid lines, as a fraction of a cell
  int image = -1;                  // kImage: index into the images vector passed to sample_texture
};

}  // namespace raycast
