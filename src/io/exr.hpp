// OpenEXR files (through Debian's libopenexr): float32 and uint32 channels,
// one part or several (a multi-part file), for compositors.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace raycast {

/// One channel: `name` (e.g. "R", "depth.Z"), read from `data` at
/// data[pixel * stride + offset], rows top to bottom.
struct ExrChannel {
  std::string name;
  const float* floats = nullptr;     // a FLOAT channel, or
  const uint32_t* uints = nullptr;   // a UINT channel
  int stride = 1, offset = 0;        // in elements
};

/// A part of a multi-part file (its `name` attribute); one part is written
/// as an ordinary single-part file.
struct ExrPart {
  std::string name;
  std::vector<ExrChannel> channels;
};

/// Writes the parts (scanline images, ZIP compression) whole or not at all:
/// to a temporary beside `path`, renamed when complete. Throws
/// raycast::Error(FileLoc{path}, ...) when it cannot be written.
void write_exr(const std::string& path, int width, int height, const std::vector<ExrPart>& parts);

}  // namespace raycast
