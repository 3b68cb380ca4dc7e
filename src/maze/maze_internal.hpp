// raycast maze — pieces shared by the map readers (not public).
#pragma once

#include <string>

#include "io/image.hpp"
#include "raycast/error.hpp"

#include "raycast/maze.hpp"

namespace raycast::maze::detail {

/// A PNG file as a texture (column-major sRGB8 RGBA); throws raycast::Error
/// naming the file when it cannot be read.
Texture texture_from_png(const std::string& path, const std::string& name);
/// A sub-rectangle (w, h <= 0: all) of a linear RGBA image as a texture;
/// throws raycast::Error naming `path` when the rectangle is outside it.
Texture texture_from_image(const ImageF& image, const std::string& path, const std::string& name, int x0, int y0,
                           int w, int h);

/// A door's panel orientation from its neighbours: across the passage, so
/// on x = i + 0.5 (true) unless the cells left and right are solid.
bool door_along_y_from_neighbours(const Map& map, int i, int j);
/// The start pose checked (inside the map, not in a blocking cell), or
/// chosen when none was given (the first open cell's centre, facing +x);
/// `where` locates the start in errors.
void check_start(Map& map, const FileLoc& where);

/// The default wall texture for a text map's character.
std::string default_wall_texture(char c);

}  // namespace raycast::maze::detail
