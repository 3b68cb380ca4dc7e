// raycast — float images, the sRGB transfer curve, and PNG / PFM files.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace raycast {

/// A float image, row 0 at the top, `channels` interleaved floats per pixel
/// (1 = gray, 2 = gray+alpha, 3 = RGB, 4 = RGBA). Colour images hold
/// linear-light values (not sRGB-encoded); alpha is straight (not premultiplied).
struct ImageF {
  int width = 0, height = 0, channels = 0;
  std::vector<float> data;

  ImageF() = default;
  ImageF(int w, int h, int c);  // zero-filled; throws std::invalid_argument on a negative size

  float* pixel(int x, int y) { return data.data() + offset(x, y); }
  const float* pixel(int x, int y) const { return data.data() + offset(x, y); }

 private:
  std::size_t offset(int x, int y) const {
    return (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) *
           static_cast<std::size_t>(channels);
  }
};

/// The IEC 61966-2-1 piecewise sRGB curve, both directions, on [0, 1] (values
/// outside follow the same formulas, mirrored for negatives).
float srgb_to_linear(float encoded);
float linear_to_srgb(float linear);
/// Linear → 8-bit sRGB code: clamps to [0, 1] (NaN → 0) and rounds to nearest.
/// Exact inverse of srgb_to_linear(code / 255.0f) for every code.
uint8_t linear_to_srgb8(float linear);

/// Reads a PNG (1/2/4/8/16-bit; gray, gray+alpha, palette, RGB, RGBA;
/// interlaced too) into a 4-channel linear RGBA image: colour decoded from
/// sRGB (gAMA/iCCP chunks are ignored), alpha linear, tRNS becomes alpha.
/// Throws raycast::Error(FileLoc{path}, ...) on a missing or unreadable file,
/// a non-PNG, a corrupt or truncated PNG, or one with more than `max_pixels`
/// pixels (checked from the header, before any large allocation).
ImageF read_png(const std::string& path, uint64_t max_pixels = 16384ull * 16384ull);

/// Writers. `path == "-"` writes to standard output. Otherwise the file is
/// written whole or not at all (see AtomicFile). On failure they throw
/// raycast::Error(FileLoc{path}, "cannot write ...: <reason>").
///
/// 8-bit codes as given (no transfer curve applied); channels 1 to 4
/// (gray, gray+alpha, RGB, RGBA), rows top to bottom, interleaved.
void write_png8(const std::string& path, int width, int height, int channels, const uint8_t* data);
/// Like write_png8 with native-endian 16-bit samples (stored big-endian, as PNG requires).
void write_png16(const std::string& path, int width, int height, int channels, const uint16_t* data);
/// Portable float map: channels 1 ("Pf") or 3 ("PF"), data rows top to bottom
/// (stored bottom to top as PFM requires), little-endian (scale -1.0).
void write_pfm(const std::string& path, int width, int height, int channels, const float* data);
/// A linear image → 8-bit sRGB PNG; the alpha channel (of 2 or 4 channels) is
/// written linear.
void write_png_srgb(const std::string& path, const ImageF& image);

/// An output file that appears whole or not at all. Output goes to a
/// temporary file in the destination's directory (so the rename cannot cross
/// file systems); commit() renames it over the destination. Destroyed
/// uncommitted (an exception mid-write), it removes the temporary and leaves
/// any existing destination untouched. `path == "-"` means standard output,
/// written directly (and not closed).
class AtomicFile {
 public:
  /// Creates the temporary file; throws raycast::Error(FileLoc{path},
  /// "cannot write file: <reason>") when it cannot.
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::FILE* stream() const { return stream_; }
  const std::string& path() const { return path_; }
  const std::string& temp_path() const { return temp_path_; }  // "" for standard output

  /// Flushes, closes and renames; throws raycast::Error on a write error
  /// (disk full, ...) or a failed rename, after removing the temporary.
  void commit();

 private:
  [[noreturn]] void fail(const std::string& reason);
  void discard();

  std::string path_;
  std::string temp_path_;
  std::FILE* stream_ = nullptr;
  bool committed_ = false;
};

}  // namespace raycast
