#include "io/image.hpp"

#include <fcntl.h>
#include <png.h>
#include <sys/stat.h>
#include <tbb/parallel_for.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cerrno>
#include <cmath>
#include <csetjmp>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "raycast/error.hpp"

namespace raycast {

namespace {

std::string errno_text(int err) {
  if (err == 0) return "input/output error";
  return std::generic_category().message(err);
}

double srgb_to_linear_d(double e) { return e <= 0.04045 ? e / 12.92 : std::pow((e + 0.055) / 1.055, 2.4); }

// The linear value halfway (in code space) between each pair of adjacent 8-bit
// codes: a code is the number of thresholds at or below the value, which is
// round-to-nearest of the curve without a pow() per sample.
const std::array<float, 255>& srgb8_thresholds() {
  static const std::array<float, 255> table = [] {
    std::array<float, 255> t{};
    for (int k = 0; k < 255; ++k) t[k] = static_cast<float>(srgb_to_linear_d((k + 0.5) / 255.0));
    return t;
  }();
  return table;
}

// The code at the start of each 1/4096 of [0, 1]: a value's code is its
// bucket's, plus the thresholds between the bucket's start and the value
// (at most two: the curve is steepest near 0, 12.92 * 255 codes per unit),
// which gives upper_bound's answer without its eight probes.
constexpr int kSrgb8Buckets = 4096;
const std::array<uint8_t, kSrgb8Buckets>& srgb8_bucket_codes() {
  static const std::array<uint8_t, kSrgb8Buckets> table = [] {
    const auto& t = srgb8_thresholds();
    std::array<uint8_t, kSrgb8Buckets> codes{};
    for (int b = 0; b < kSrgb8Buckets; ++b) {
      const float start = static_cast<float>(b) / kSrgb8Buckets;  // exact: a power of two
      codes[b] = static_cast<uint8_t>(std::upper_bound(t.begin(), t.end(), start) - t.begin());
    }
    return codes;
  }();
  return table;
}

const std::array<float, 256>& srgb8_to_linear_table() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (int c = 0; c < 256; ++c) t[c] = static_cast<float>(srgb_to_linear_d(c / 255.0));
    return t;
  }();
  return table;
}

const std::vector<float>& srgb16_to_linear_table() {
  static const std::vector<float> table = [] {
    std::vector<float> t(65536);
    for (int c = 0; c < 65536; ++c) t[c] = static_cast<float>(srgb_to_linear_d(c / 65535.0));
    return t;
  }();
  return table;
}

// ---- libpng glue -----------------------------------------------------------
//
// libpng reports errors through a callback that must not return. We longjmp
// back to a setjmp in a small function whose frame, like every frame between
// it and libpng's, holds only trivially destructible objects (a longjmp over a
// destructor is undefined behaviour). Everything owning memory lives in the
// callers, which never call setjmp.

struct PngState {
  std::FILE* file = nullptr;
  png_structp png = nullptr;
  png_infop info = nullptr;
  std::jmp_buf jump;
  char error[256] = {};
  char io_error[128] = {};  // png_error() copies from here into `error`
};

[[noreturn]] void on_png_error(png_structp png, png_const_charp message) {
  auto* state = static_cast<PngState*>(png_get_error_ptr(png));
  std::snprintf(state->error, sizeof state->error, "%s", message ? message : "libpng error");
  std::longjmp(state->jump, 1);
}

// Warnings are about ancillary chunks we ignore anyway; keep stderr clean.
void on_png_warning(png_structp, png_const_charp) {}

void read_bytes(png_structp png, png_bytep data, png_size_t length) {
  auto* state = static_cast<PngState*>(png_get_io_ptr(png));
  if (std::fread(data, 1, length, state->file) == length) return;
  // The std::string from errno_text() is gone before png_error() longjmps.
  if (std::ferror(state->file)) {
    std::snprintf(state->io_error, sizeof state->io_error, "%s", errno_text(errno).c_str());
    png_error(png, state->io_error);
  }
  png_error(png, "file is truncated");
}

void write_bytes(png_structp png, png_bytep data, png_size_t length) {
  auto* state = static_cast<PngState*>(png_get_io_ptr(png));
  if (std::fwrite(data, 1, length, state->file) == length) return;
  std::snprintf(state->io_error, sizeof state->io_error, "%s", errno_text(errno).c_str());
  png_error(png, state->io_error);
}

void flush_bytes(png_structp) {}  // AtomicFile::commit() flushes

// libpng's own size limits (1M x 1M) would preempt the caller's max_pixels.
constexpr png_uint_32 kPngMaxDimension = 0x7fffffff;

struct PngHeader {
  png_uint_32 width = 0, height = 0;
  int bit_depth = 0;  // after transforms: 8 or 16
  png_size_t row_bytes = 0;
};

// Reads up to the image data and sets up the transforms to 8/16-bit RGBA.
bool read_png_header(PngState* s, uint64_t max_pixels, PngHeader* h) {
  if (setjmp(s->jump)) return false;
  s->png = png_create_read_struct(PNG_LIBPNG_VER_STRING, s, on_png_error, on_png_warning);
  if (!s->png) {
    std::snprintf(s->error, sizeof s->error, "out of memory");
    return false;
  }
  s->info = png_create_info_struct(s->png);
  if (!s->info) png_error(s->png, "out of memory");
  png_set_read_fn(s->png, s, read_bytes);
  png_set_sig_bytes(s->png, 8);
  png_set_user_limits(s->png, kPngMaxDimension, kPngMaxDimension);
  png_read_info(s->png, s->info);

  png_uint_32 width = 0, height = 0;
  int bit_depth = 0, color_type = 0;
  png_get_IHDR(s->png, s->info, &width, &height, &bit_depth, &color_type, nullptr, nullptr, nullptr);
  if (static_cast<uint64_t>(width) * height > max_pixels) {
    std::snprintf(s->error, sizeof s->error, "image is %ux%u pixels, more than the limit of %llu", width,
                  height, static_cast<unsigned long long>(max_pixels));
    return false;
  }
  if (color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(s->png);
  if ((color_type & PNG_COLOR_MASK_COLOR) == 0 && bit_depth < 8) png_set_expand_gray_1_2_4_to_8(s->png);
  const bool has_trns = png_get_valid(s->png, s->info, PNG_INFO_tRNS) != 0;
  if (has_trns) png_set_tRNS_to_alpha(s->png);
  if ((color_type & PNG_COLOR_MASK_COLOR) == 0) png_set_gray_to_rgb(s->png);
  if ((color_type & PNG_COLOR_MASK_ALPHA) == 0 && !has_trns) {
    png_set_add_alpha(s->png, bit_depth == 16 ? 0xffff : 0xff, PNG_FILLER_AFTER);
  }
  png_set_interlace_handling(s->png);
  png_read_update_info(s->png, s->info);

  h->width = width;
  h->height = height;
  h->bit_depth = png_get_bit_depth(s->png, s->info);
  h->row_bytes = png_get_rowbytes(s->png, s->info);
  if (png_get_channels(s->png, s->info) != 4 || (h->bit_depth != 8 && h->bit_depth != 16) ||
      h->row_bytes != static_cast<png_size_t>(width) * 4 * (h->bit_depth / 8)) {
    png_error(s->png, "unsupported pixel format");
  }
  return true;
}

bool read_png_rows(PngState* s, png_bytep* rows) {
  if (setjmp(s->jump)) return false;
  png_read_image(s->png, rows);
  png_read_end(s->png, nullptr);
  return true;
}

// zlib level for 8-bit pictures (see write_png_rows).
constexpr int kPngLevel = 3;
// Pictures with more image data than this are compressed in parallel.
constexpr std::size_t kParallelDeflateBytes = std::size_t{1} << 19;

// The image data of an 8-bit picture (every row unfiltered: filter byte 0)
// as one zlib stream, compressed in parallel as pigz does: the rows are cut
// into runs of about 256 KB, each deflated on its own, primed with the
// 32 KB before it (so the ratio hardly changes) and ended with a sync
// flush, the last with the final block; the pieces joined make one deflate
// stream, under zlib's header and the Adler-32 of the whole, combined from
// the runs' (RFC 1950, 1951). Empty when zlib fails.
std::vector<uint8_t> deflate_rows(png_bytep* rows, std::size_t height, std::size_t row_bytes) {
  const std::size_t line = row_bytes + 1;
  const std::size_t runs = std::clamp<std::size_t>(height * line / (std::size_t{256} << 10), 1, height);
  std::vector<std::vector<uint8_t>> parts(runs);
  std::vector<uLong> adlers(runs);
  std::atomic<bool> failed{false};
  tbb::parallel_for(std::size_t{0}, runs, [&](std::size_t k) {
    const std::size_t y0 = height * k / runs, y1 = height * (k + 1) / runs;
    z_stream z{};
    if (deflateInit2(&z, kPngLevel, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
      failed = true;
      return;
    }
    const Bytef zero = 0;
    // The window's worth of rows before the run, as the decoder will have
    // seen them.
    std::vector<Bytef> dictionary;
    const std::size_t primer = y0 - std::min(y0, (std::size_t{32768} + line - 1) / line);
    for (std::size_t y = primer; y < y0; ++y) {
      dictionary.push_back(zero);
      dictionary.insert(dictionary.end(), rows[y], rows[y] + row_bytes);
    }
    const std::size_t keep = std::min<std::size_t>(dictionary.size(), 32768);
    bool ok = keep == 0 || deflateSetDictionary(&z, dictionary.data() + dictionary.size() - keep,
                                                static_cast<uInt>(keep)) == Z_OK;
    std::vector<uint8_t>& out = parts[k];
    out.resize(deflateBound(&z, static_cast<uLong>((y1 - y0) * line)) + 64);
    z.next_out = out.data();
    z.avail_out = static_cast<uInt>(out.size());
    uLong adler = adler32(0, nullptr, 0);
    for (std::size_t y = y0; y < y1 && ok; ++y) {
      adler = adler32(adler, &zero, 1);
      adler = adler32(adler, rows[y], static_cast<uInt>(row_bytes));
      z.next_in = const_cast<Bytef*>(&zero);  // zlib's next_in is not const; it only reads
      z.avail_in = 1;
      ok = deflate(&z, Z_NO_FLUSH) == Z_OK;
      z.next_in = rows[y];
      z.avail_in = static_cast<uInt>(row_bytes);
      ok = ok && deflate(&z, Z_NO_FLUSH) == Z_OK && z.avail_in == 0;
    }
    const int last = k + 1 == runs ? Z_FINISH : Z_SYNC_FLUSH;
    ok = ok && deflate(&z, last) == (last == Z_FINISH ? Z_STREAM_END : Z_OK);
    out.resize(out.size() - z.avail_out);
    adlers[k] = adler;
    deflateEnd(&z);
    if (!ok) failed = true;
  });
  if (failed) return {};
  // CMF 0x78 (deflate, 32 KB window); FLG 0x5E: levels 2 to 5, no
  // dictionary, and the check that makes CMF·256 + FLG a multiple of 31.
  std::vector<uint8_t> stream = {0x78, 0x5E};
  uLong adler = adlers[0];
  for (std::size_t k = 0; k < runs; ++k) {
    stream.insert(stream.end(), parts[k].begin(), parts[k].end());
    if (k > 0) {
      const std::size_t y0 = height * k / runs, y1 = height * (k + 1) / runs;
      adler = adler32_combine(adler, adlers[k], static_cast<z_off_t>((y1 - y0) * line));
    }
  }
  for (int shift = 24; shift >= 0; shift -= 8) stream.push_back(static_cast<uint8_t>(adler >> shift));
  return stream;
}

bool write_png_rows(PngState* s, png_uint_32 width, png_uint_32 height, int bit_depth, int color_type,
                    png_bytep* rows) {
  if (setjmp(s->jump)) return false;
  s->png = png_create_write_struct(PNG_LIBPNG_VER_STRING, s, on_png_error, on_png_warning);
  if (!s->png) {
    std::snprintf(s->error, sizeof s->error, "out of memory");
    return false;
  }
  s->info = png_create_info_struct(s->png);
  if (!s->info) png_error(s->png, "out of memory");
  png_set_write_fn(s->png, s, write_bytes, flush_bytes);
  png_set_user_limits(s->png, kPngMaxDimension, kPngMaxDimension);
  png_set_IHDR(s->png, s->info, width, height, bit_depth, color_type, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  if (bit_depth == 8) {
    // Rendered pictures (flat backgrounds, smooth shading) compress about as
    // well unfiltered at zlib level 3 as with libpng's default (every filter
    // tried per row, level 6), in a third to a half of the time: 1024x1024
    // SPD balls-4 25 ms and 814 KB against 65 ms and 831 KB, teapot-12
    // 197 KB against 178 KB (docs/benchmarks.md, third round).
    png_set_filter(s->png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
    png_set_compression_level(s->png, kPngLevel);
  }
  png_write_info(s->png, s->info);
  const std::size_t row_bytes = png_get_rowbytes(s->png, s->info);
  if (bit_depth == 8 && static_cast<std::size_t>(height) * row_bytes >= kParallelDeflateBytes) {
    // A large picture's data compressed on every core, written as IDAT
    // chunks by libpng (which adds their CRCs), then the end.
    const std::vector<uint8_t> data = deflate_rows(rows, height, row_bytes);
    if (data.empty()) png_error(s->png, "zlib failed to compress the image");
    constexpr std::size_t kChunk = std::size_t{1} << 20;
    for (std::size_t at = 0; at < data.size(); at += kChunk)
      png_write_chunk(s->png, reinterpret_cast<png_const_bytep>("IDAT"), data.data() + at,
                      std::min(kChunk, data.size() - at));
    png_write_chunk(s->png, reinterpret_cast<png_const_bytep>("IEND"), nullptr, 0);
    return true;
  }
  // Samples are native-endian; PNG stores them big-endian. libpng swaps a
  // copy of each row, never the caller's data.
  if (bit_depth == 16 && std::endian::native == std::endian::little) png_set_swap(s->png);
  png_write_image(s->png, rows);
  png_write_end(s->png, nullptr);
  return true;
}

struct ReadCleanup {
  PngState& s;
  ~ReadCleanup() {
    if (s.png) png_destroy_read_struct(&s.png, &s.info, nullptr);
    if (s.file) std::fclose(s.file);
  }
};

struct WriteCleanup {
  PngState& s;
  ~WriteCleanup() {
    if (s.png) png_destroy_write_struct(&s.png, &s.info);
  }
};

void write_png(const std::string& path, int width, int height, int channels, int bit_depth,
               const void* data) {
  const FileLoc loc{path};
  if (width <= 0 || height <= 0) {
    throw Error(loc,
                "cannot write PNG: invalid size " + std::to_string(width) + "x" + std::to_string(height));
  }
  if (channels < 1 || channels > 4) {
    throw Error(loc, "cannot write PNG: unsupported channel count " + std::to_string(channels));
  }
  if (!data) throw Error(loc, "cannot write PNG: no pixel data");
  static constexpr int kColorTypes[] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB,
                                        PNG_COLOR_TYPE_RGB_ALPHA};
  const std::size_t row_bytes = static_cast<std::size_t>(width) * static_cast<std::size_t>(channels) *
                                static_cast<std::size_t>(bit_depth / 8);
  // libpng takes non-const rows but only reads them (see write_png_rows).
  auto* bytes = const_cast<png_bytep>(static_cast<const png_byte*>(data));
  std::vector<png_bytep> rows(static_cast<std::size_t>(height));
  for (std::size_t y = 0; y < rows.size(); ++y) rows[y] = bytes + y * row_bytes;

  AtomicFile out(path);
  PngState state;
  state.file = out.stream();
  {
    WriteCleanup cleanup{state};
    if (!write_png_rows(&state, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), bit_depth,
                        kColorTypes[channels - 1], rows.data())) {
      throw Error(loc, std::string("cannot write PNG: ") + state.error);
    }
  }
  out.commit();
}

std::atomic<unsigned> temp_counter{0};

}  // namespace

// ---- ImageF and the sRGB curve ---------------------------------------------

ImageF::ImageF(int w, int h, int c) : width(w), height(h), channels(c) {
  if (w < 0 || h < 0 || c < 0) throw std::invalid_argument("ImageF: negative size");
  data.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * static_cast<std::size_t>(c), 0.0f);
}

float srgb_to_linear(float encoded) {
  return static_cast<float>(std::copysign(srgb_to_linear_d(std::fabs(double{encoded})), double{encoded}));
}

float linear_to_srgb(float linear) {
  const double l = std::fabs(double{linear});
  const double e = l <= 0.0031308 ? l * 12.92 : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055;
  return static_cast<float>(std::copysign(e, double{linear}));
}

uint8_t linear_to_srgb8(float linear) {
  if (!(linear > 0.0f)) return 0;  // NaN too
  if (linear >= 1.0f) return 255;
  const auto& t = srgb8_thresholds();
  // linear * 4096 is exact, so the bucket's start is at or below linear.
  unsigned code = srgb8_bucket_codes()[static_cast<int>(linear * kSrgb8Buckets)];
  while (code < t.size() && t[code] <= linear) ++code;
  return static_cast<uint8_t>(code);
}

// ---- Reading ---------------------------------------------------------------

ImageF read_png(const std::string& path, uint64_t max_pixels) {
  const FileLoc loc{path};
  PngState state;
  ReadCleanup cleanup{state};
  state.file = std::fopen(path.c_str(), "rb");
  if (!state.file) throw Error(loc, "cannot open file: " + errno_text(errno));

  png_byte signature[8];
  const std::size_t got = std::fread(signature, 1, sizeof signature, state.file);
  if (got < sizeof signature && std::ferror(state.file)) {
    throw Error(loc, "cannot read file: " + errno_text(errno));
  }
  if (got < sizeof signature || png_sig_cmp(signature, 0, sizeof signature) != 0) {
    throw Error(loc, "not a PNG file");
  }

  PngHeader header;
  if (!read_png_header(&state, max_pixels, &header)) {
    throw Error(loc, std::string("cannot read PNG: ") + state.error);
  }
  std::vector<png_byte> bytes(header.row_bytes * header.height);
  std::vector<png_bytep> rows(header.height);
  for (std::size_t y = 0; y < rows.size(); ++y) rows[y] = bytes.data() + y * header.row_bytes;
  if (!read_png_rows(&state, rows.data())) throw Error(loc, std::string("cannot read PNG: ") + state.error);

  ImageF image(static_cast<int>(header.width), static_cast<int>(header.height), 4);
  const std::size_t samples = image.data.size();
  float* out = image.data.data();
  if (header.bit_depth == 8) {
    const auto& lut = srgb8_to_linear_table();
    for (std::size_t i = 0; i < samples; i += 4) {
      for (int c = 0; c < 3; ++c) out[i + c] = lut[bytes[i + c]];
      out[i + 3] = bytes[i + 3] / 255.0f;
    }
  } else {
    const auto& lut = srgb16_to_linear_table();
    auto sample = [&](std::size_t i) { return static_cast<unsigned>(bytes[2 * i] << 8 | bytes[2 * i + 1]); };
    for (std::size_t i = 0; i < samples; i += 4) {
      for (int c = 0; c < 3; ++c) out[i + c] = lut[sample(i + c)];
      out[i + 3] = static_cast<float>(sample(i + 3)) / 65535.0f;
    }
  }
  return image;
}

// ---- Writing ---------------------------------------------------------------

void write_png8(const std::string& path, int width, int height, int channels, const uint8_t* data) {
  write_png(path, width, height, channels, 8, data);
}

void write_png16(const std::string& path, int width, int height, int channels, const uint16_t* data) {
  write_png(path, width, height, channels, 16, data);
}

void write_pfm(const std::string& path, int width, int height, int channels, const float* data) {
  const FileLoc loc{path};
  if (width <= 0 || height <= 0) {
    throw Error(loc,
                "cannot write PFM: invalid size " + std::to_string(width) + "x" + std::to_string(height));
  }
  if (channels != 1 && channels != 3) {
    throw Error(loc,
                "cannot write PFM: unsupported channel count " + std::to_string(channels) + " (need 1 or 3)");
  }
  if (!data) throw Error(loc, "cannot write PFM: no pixel data");

  AtomicFile out(path);
  std::FILE* f = out.stream();
  if (std::fprintf(f, "%s\n%d %d\n-1.0\n", channels == 1 ? "Pf" : "PF", width, height) < 0) {
    throw Error(loc, "cannot write PFM: " + errno_text(errno));
  }
  const std::size_t row_floats = static_cast<std::size_t>(width) * static_cast<std::size_t>(channels);
  std::vector<float> swapped;
  for (int y = height - 1; y >= 0; --y) {  // PFM stores the bottom row first
    const float* row = data + static_cast<std::size_t>(y) * row_floats;
    if constexpr (std::endian::native == std::endian::big) {
      swapped.resize(row_floats);
      for (std::size_t i = 0; i < row_floats; ++i) {
        const auto u = std::bit_cast<uint32_t>(row[i]);
        swapped[i] = std::bit_cast<float>(u >> 24 | (u >> 8 & 0xff00u) | (u << 8 & 0xff0000u) | u << 24);
      }
      row = swapped.data();
    }
    if (std::fwrite(row, sizeof(float), row_floats, f) != row_floats) {
      throw Error(loc, "cannot write PFM: " + errno_text(errno));
    }
  }
  out.commit();
}

void write_png_srgb(const std::string& path, const ImageF& image) {
  const FileLoc loc{path};
  if (image.channels < 1 || image.channels > 4) {
    throw Error(loc, "cannot write PNG: unsupported channel count " + std::to_string(image.channels));
  }
  const std::size_t samples = static_cast<std::size_t>(std::max(image.width, 0)) *
                              static_cast<std::size_t>(std::max(image.height, 0)) *
                              static_cast<std::size_t>(image.channels);
  if (image.data.size() != samples) throw Error(loc, "cannot write PNG: image data does not match its size");
  const bool has_alpha = image.channels == 2 || image.channels == 4;
  const auto n = static_cast<std::size_t>(image.channels);
  std::vector<uint8_t> codes(samples);
  for (std::size_t i = 0; i < samples; i += n) {
    for (std::size_t c = 0; c < n; ++c) {
      const float v = image.data[i + c];
      if (has_alpha && c == n - 1) {
        codes[i + c] = v > 0.0f ? static_cast<uint8_t>(std::lround(std::min(v, 1.0f) * 255.0f)) : 0;
      } else {
        codes[i + c] = linear_to_srgb8(v);
      }
    }
  }
  write_png8(path, image.width, image.height, image.channels, codes.data());
}

// ---- AtomicFile ------------------------------------------------------------

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  if (path_ == "-") {
    stream_ = stdout;
    return;
  }
  const FileLoc loc{path_};
  const std::filesystem::path dest(path_);
  const std::string name = dest.filename().string();
  if (name.empty() || name == "." || name == "..")
    throw Error(loc, "cannot write file: " + errno_text(EISDIR));

  // A new file gets the usual 0666 & ~umask; a replaced one keeps its mode.
  struct stat existing {};
  const bool keep_mode = ::stat(path_.c_str(), &existing) == 0 && S_ISREG(existing.st_mode);
  int fd = -1;
  std::string temp;
  for (int attempt = 0; fd < 0; ++attempt) {
    temp = (dest.parent_path() / ("." + name + ".tmp-" + std::to_string(::getpid()) + "-" +
                                  std::to_string(temp_counter.fetch_add(1))))
               .string();
    fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && (errno != EEXIST || attempt >= 100))
      throw Error(loc, "cannot write file: " + errno_text(errno));
  }
  if (keep_mode) (void)::fchmod(fd, existing.st_mode & 07777);
  stream_ = ::fdopen(fd, "wb");
  if (!stream_) {
    const int err = errno;
    ::close(fd);
    ::unlink(temp.c_str());
    throw Error(loc, "cannot write file: " + errno_text(err));
  }
  temp_path_ = std::move(temp);
}

AtomicFile::~AtomicFile() {
  if (!committed_) discard();
}

void AtomicFile::discard() {
  if (temp_path_.empty()) return;  // standard output: nothing to take back
  if (stream_) std::fclose(stream_);
  stream_ = nullptr;
  ::unlink(temp_path_.c_str());
  temp_path_.clear();
}

void AtomicFile::fail(const std::string& reason) {
  discard();
  committed_ = true;  // nothing left to clean up
  throw Error(FileLoc{path_}, "cannot write file: " + reason);
}

void AtomicFile::commit() {
  if (committed_) return;
  errno = 0;
  if (temp_path_.empty()) {
    if (std::fflush(stream_) != 0 || std::ferror(stream_)) fail(errno_text(errno));
    committed_ = true;
    return;
  }
  bool ok = std::fflush(stream_) == 0 && !std::ferror(stream_);
  int err = errno;
  const int closed = std::fclose(stream_);
  stream_ = nullptr;
  if (ok && closed != 0) {
    ok = false;
    err = errno;
  }
  if (!ok) fail(errno_text(err));
  if (std::rename(temp_path_.c_str(), path_.c_str()) != 0) fail(errno_text(errno));
  committed_ = true;
}

}  // namespace raycast
