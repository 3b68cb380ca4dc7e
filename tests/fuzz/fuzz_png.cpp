// libFuzzer target: raycast::read_png on arbitrary bytes. Either an image
// comes back, well-formed, or raycast::Error; anything else is a bug.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "io/image.hpp"
#include "raycast/error.hpp"

namespace {

constexpr uint64_t kMaxPixels = 1 << 16;

const std::string& temp_path() {
  static const std::string path = "/tmp/raycast_fuzz_png." + std::to_string(getpid()) + ".png";
  return path;
}

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "\n==== raycast fuzz_png: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = temp_path();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) fail("cannot create the temporary file");
  if (size > 0 && std::fwrite(data, 1, size, f) != size) fail("cannot write the temporary file");
  if (std::fclose(f) != 0) fail("cannot close the temporary file");
  raycast::ImageF image;
  try {
    image = raycast::read_png(path, kMaxPixels);
  } catch (const raycast::Error& e) {
    if (e.loc().file != path) fail("the error does not name the file");
    if (std::getenv("FUZZ_PNG_VERBOSE")) std::fprintf(stderr, "error: %s\n", e.what());
    return 0;
  }
  if (image.width <= 0 || image.height <= 0 || image.channels != 4) fail("bad image shape");
  if (static_cast<uint64_t>(image.width) * static_cast<uint64_t>(image.height) > kMaxPixels)
    fail("image larger than max_pixels");
  if (image.data.size() != static_cast<size_t>(image.width) * image.height * 4) fail("bad data size");
  if (std::getenv("FUZZ_PNG_VERBOSE")) std::fprintf(stderr, "ok: %dx%d\n", image.width, image.height);
  for (const float v : image.data)
    if (!(v >= 0.0f && v <= 1.0f)) fail("sample outside [0, 1]");
  return 0;
}
