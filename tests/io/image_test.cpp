// Images: the sRGB curve, PNG and PFM round trips, whole-or-nothing writing,
// and clean errors (never a crash or libpng noise) for bad PNG files.
#include "io/image.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "raycast/error.hpp"

namespace raycast {
namespace {

namespace fs = std::filesystem;

// A fresh directory per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("raycast-") + info->test_suite_name() + "-" + info->name() + "-" +
                       std::to_string(::getpid());
    for (char& c : name) {
      if (c == '/') c = '_';
    }
    path_ = fs::temp_directory_path() / name;
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::set<std::string> entries() const {
    std::set<std::string> out;
    for (const auto& e : fs::directory_iterator(path_)) out.insert(e.path().filename().string());
    return out;
  }

 private:
  fs::path path_;
};

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// ---- A tiny PNG encoder, independent of libpng (stored deflate blocks) -----

uint32_t crc32(const std::string& bytes) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t n = 0; n < 256; ++n) {
      uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  uint32_t c = 0xffffffffu;
  for (unsigned char b : bytes) c = table[(c ^ b) & 0xff] ^ (c >> 8);
  return c ^ 0xffffffffu;
}

void put32(std::string& s, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) s.push_back(static_cast<char>(v >> shift & 0xff));
}

std::string chunk(const std::string& type, const std::string& data) {
  std::string out;
  put32(out, static_cast<uint32_t>(data.size()));
  out += type + data;
  put32(out, crc32(type + data));
  return out;
}

std::string zlib_stored(const std::string& raw) {
  std::string out = "\x78\x01";
  std::size_t pos = 0;
  do {
    const std::size_t len = std::min<std::size_t>(65535, raw.size() - pos);
    const bool last = pos + len == raw.size();
    out.push_back(last ? 1 : 0);
    out.push_back(static_cast<char>(len & 0xff));
    out.push_back(static_cast<char>(len >> 8));
    out.push_back(static_cast<char>(~len & 0xff));
    out.push_back(static_cast<char>((~len >> 8) & 0xff));
    out.append(raw, pos, len);
    pos += len;
  } while (pos < raw.size());
  uint32_t a = 1, b = 0;
  for (unsigned char c : raw) {
    a = (a + c) % 65521;
    b = (b + a) % 65521;
  }
  put32(out, b << 16 | a);
  return out;
}

// `scanlines`: each row's filter byte (0) and packed samples, passes in order when interlaced.
std::string make_png(uint32_t width, uint32_t height, int bit_depth, int color_type, bool interlaced,
                     const std::string& scanlines, const std::string& extra_chunks = "") {
  std::string ihdr;
  put32(ihdr, width);
  put32(ihdr, height);
  ihdr.push_back(static_cast<char>(bit_depth));
  ihdr.push_back(static_cast<char>(color_type));
  ihdr += std::string("\0\0", 2);
  ihdr.push_back(interlaced ? 1 : 0);
  return std::string("\x89PNG\r\n\x1a\n", 8) + chunk("IHDR", ihdr) + extra_chunks +
         chunk("IDAT", zlib_stored(scanlines)) + chunk("IEND", "");
}

std::string bytes_of(std::initializer_list<int> values) {
  std::string s;
  for (int v : values) s.push_back(static_cast<char>(v));
  return s;
}

// ---- Comparing decoded images -----------------------------------------------

// A decoded RGBA image back to 8-bit codes (colour sRGB-encoded, alpha linear).
std::vector<int> codes8(const ImageF& image) {
  std::vector<int> out;
  for (std::size_t i = 0; i < image.data.size(); ++i) {
    const float v = image.data[i];
    out.push_back(i % 4 == 3 ? static_cast<int>(std::lround(v * 255.0f)) : linear_to_srgb8(v));
  }
  return out;
}

int srgb16(float linear) { return static_cast<int>(std::lround(double{linear_to_srgb(linear)} * 65535.0)); }

// ---- sRGB ---------------------------------------------------------------------

TEST(ImageSrgb, KnownValues) {
  EXPECT_EQ(srgb_to_linear(0.0f), 0.0f);
  EXPECT_EQ(srgb_to_linear(1.0f), 1.0f);
  EXPECT_NEAR(srgb_to_linear(0.5f), 0.21404f, 1e-5f);
  EXPECT_NEAR(srgb_to_linear(0.04045f), 0.04045f / 12.92f, 1e-7f);  // the linear segment
  EXPECT_EQ(linear_to_srgb(0.0f), 0.0f);
  EXPECT_NEAR(linear_to_srgb(1.0f), 1.0f, 1e-7f);
  EXPECT_NEAR(linear_to_srgb(0.21404f), 0.5f, 1e-5f);
  EXPECT_NEAR(linear_to_srgb(0.0031308f), 0.04045f, 1e-5f);  // the two pieces meet
  EXPECT_EQ(linear_to_srgb8(0.0f), 0);
  EXPECT_EQ(linear_to_srgb8(1.0f), 255);
  EXPECT_EQ(linear_to_srgb8(0.5f), 188);     // 0.7354 * 255 = 187.5
  EXPECT_EQ(linear_to_srgb8(0.2140f), 127);  // 0.5 encoded is 127.5: just below
  EXPECT_EQ(linear_to_srgb8(0.2159f), 128);
  EXPECT_EQ(linear_to_srgb8(-0.5f), 0);
  EXPECT_EQ(linear_to_srgb8(7.0f), 255);
  EXPECT_EQ(linear_to_srgb8(std::nanf("")), 0);
  EXPECT_EQ(linear_to_srgb8(INFINITY), 255);
}

// The 8-bit code is the encoded value rounded to nearest (ties are a measure-
// zero set the 255 float thresholds decide): checked against pow() on every
// float of [0, 1] whose low 8 mantissa bits are zero, plus both neighbours
// of each code's threshold.
TEST(ImageSrgb, CodesAreTheRoundedCurve) {
  auto code_space = [](float v) {
    const double l = v;
    return 255.0 * (l <= 0.0031308 ? l * 12.92 : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055);
  };
  int checked = 0;
  for (uint32_t bits = 0; bits <= 0x3f800000u; bits += 256) {
    const float v = std::bit_cast<float>(bits);
    const double c = code_space(v);
    // Within 1e-4 of a half code the float threshold may round either way.
    if (std::fabs(c - std::floor(c) - 0.5) > 1e-4) {
      ASSERT_EQ(linear_to_srgb8(v), std::lround(c)) << v;
    }
    ++checked;
  }
  EXPECT_GT(checked, 4000000);
  for (int code = 1; code < 256; ++code) {
    // The smallest float whose code is `code`, found by bisection on the bits.
    uint32_t lo = 0, hi = 0x3f800000u;
    while (hi - lo > 1) {
      const uint32_t mid = lo + (hi - lo) / 2;
      (linear_to_srgb8(std::bit_cast<float>(mid)) >= code ? hi : lo) = mid;
    }
    EXPECT_EQ(linear_to_srgb8(std::bit_cast<float>(lo)), code - 1) << code;
    EXPECT_NEAR(code_space(std::bit_cast<float>(hi)), code - 0.5, 1e-4) << code;
  }
}

TEST(ImageSrgb, Monotone) {
  float prev_lin = -1, prev_enc = -1;
  int prev_code = 0;
  for (int i = 0; i <= 20000; ++i) {
    const float x = static_cast<float>(i) / 20000.0f;
    const float lin = srgb_to_linear(x), enc = linear_to_srgb(x);
    const int code = linear_to_srgb8(x);
    ASSERT_GT(lin, prev_lin) << x;
    ASSERT_GT(enc, prev_enc) << x;
    ASSERT_GE(code, prev_code) << x;
    EXPECT_NEAR(linear_to_srgb(lin), x, 2e-6f) << x;
    prev_lin = lin;
    prev_enc = enc;
    prev_code = code;
  }
}

TEST(ImageSrgb, EveryCodeRoundTrips) {
  for (int c = 0; c < 256; ++c) {
    const float lin = srgb_to_linear(static_cast<float>(c) / 255.0f);
    EXPECT_EQ(linear_to_srgb8(lin), c);
    // Half a code either side still rounds to c.
    if (c > 0) {
      EXPECT_EQ(linear_to_srgb8(srgb_to_linear((c - 0.49f) / 255.0f)), c);
    }
    if (c < 255) {
      EXPECT_EQ(linear_to_srgb8(srgb_to_linear((c + 0.49f) / 255.0f)), c);
    }
  }
}

TEST(ImageSrgb, Srgb8MatchesRoundedCurve) {
  for (int i = 0; i <= 100000; ++i) {
    const float x = static_cast<float>(i) / 100000.0f;
    const double scaled = double{linear_to_srgb(x)} * 255.0;
    if (std::fabs(scaled - std::floor(scaled) - 0.5) < 1e-4) continue;  // a tie: either is right
    ASSERT_EQ(linear_to_srgb8(x), std::lround(scaled)) << x;
  }
}

TEST(ImageF, ZeroFilledAndIndexed) {
  ImageF image(3, 2, 4);
  ASSERT_EQ(image.data.size(), 24u);
  for (float v : image.data) EXPECT_EQ(v, 0.0f);
  image.pixel(2, 1)[3] = 5.0f;
  EXPECT_EQ(image.data[(1 * 3 + 2) * 4 + 3], 5.0f);
  const ImageF& c = image;
  EXPECT_EQ(c.pixel(2, 1)[3], 5.0f);
  EXPECT_EQ(ImageF().data.size(), 0u);
}

// ---- PNG round trips ----------------------------------------------------------

class ImagePngChannels : public ::testing::TestWithParam<int> {};

// Writes w x h pixels of `channels` 8-bit samples to `path` and checks that
// reading them back gives the same codes (grey spread to RGB, opaque alpha
// added where there was none).
void expect_png8_round_trip(const std::string& path, int w, int h, int channels,
                            const std::vector<uint8_t>& data) {
  write_png8(path, w, h, channels, data.data());
  const ImageF image = read_png(path);
  ASSERT_EQ(image.width, w);
  ASSERT_EQ(image.height, h);
  ASSERT_EQ(image.channels, 4);
  const std::vector<int> got = codes8(image);
  const bool alpha = channels == 2 || channels == 4, gray = channels <= 2;
  for (std::size_t p = 0; p < static_cast<std::size_t>(w) * h; ++p) {
    const uint8_t* src = data.data() + p * channels;
    for (int c = 0; c < 3; ++c)
      ASSERT_EQ(got[p * 4 + c], src[gray ? 0 : c]) << w << "x" << h << " pixel " << p << " channel " << c;
    ASSERT_EQ(got[p * 4 + 3], alpha ? src[channels - 1] : 255) << w << "x" << h << " pixel " << p;
  }
}

TEST_P(ImagePngChannels, Png8RoundTripIsExact) {
  const int channels = GetParam(), w = 17, h = 5;
  std::vector<uint8_t> data(static_cast<std::size_t>(w * h * channels));
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<uint8_t>((i * 37 + i / 7) % 256);
  data[0] = 0;
  data[1] = 255;
  TempDir dir;
  expect_png8_round_trip(dir.file("round.png"), w, h, channels, data);
  EXPECT_EQ(dir.entries(), std::set<std::string>{"round.png"});
}

// Pictures large enough to be compressed in parallel (runs of rows
// deflated on their own and joined): the same pixels come back, for smooth
// and noisy data, and for rows longer than a run.
TEST_P(ImagePngChannels, LargePng8RoundTripIsExact) {
  const int channels = GetParam();
  for (const auto& [w, h] : {std::pair{1100, 500}, std::pair{20000, 12}}) {
    std::vector<uint8_t> data(static_cast<std::size_t>(w) * h * channels);
    uint32_t noise = 12345;
    for (std::size_t i = 0; i < data.size(); ++i) {
      noise = noise * 1664525u + 1013904223u;
      const std::size_t y = i / (static_cast<std::size_t>(w) * channels);
      // Bands of gradient, flat colour and noise, so that runs compress
      // differently and matches reach back across run boundaries.
      data[i] = y % 3 == 0 ? static_cast<uint8_t>(noise >> 24)
                           : static_cast<uint8_t>(y % 3 == 1 ? (i / 5) % 256 : 200);
    }
    TempDir dir;
    expect_png8_round_trip(dir.file("large.png"), w, h, channels, data);
  }
}

TEST_P(ImagePngChannels, Png16RoundTripIsExact) {
  const int channels = GetParam(), w = 9, h = 7;
  std::vector<uint16_t> data(static_cast<std::size_t>(w * h * channels));
  for (std::size_t i = 0; i < data.size(); ++i)
    data[i] = static_cast<uint16_t>((i * 2731 + i * i * 17) % 65536);
  data[0] = 0;
  data[1] = 65535;
  data[2] = 1;
  data[3] = 0x0102;  // distinguishes byte orders
  TempDir dir;
  const std::string path = dir.file("round16.png");
  write_png16(path, w, h, channels, data.data());
  // Byte order on disk: the reader is checked against hand-made big-endian
  // files (GrayKinds), so an exact round trip pins the writer down too.
  const std::string bytes = read_bytes(path);
  ASSERT_GT(bytes.size(), 25u);
  EXPECT_EQ(bytes[24], 16);
  const ImageF image = read_png(path);
  ASSERT_EQ(image.width, w);
  ASSERT_EQ(image.height, h);
  const bool alpha = channels == 2 || channels == 4, gray = channels <= 2;
  for (int p = 0; p < w * h; ++p) {
    const uint16_t* src = data.data() + p * channels;
    const float* px = image.pixel(p % w, p / w);
    for (int c = 0; c < 3; ++c)
      ASSERT_EQ(srgb16(px[c]), src[gray ? 0 : c]) << "pixel " << p << " channel " << c;
    ASSERT_EQ(std::lround(px[3] * 65535.0), alpha ? src[channels - 1] : 65535) << "pixel " << p;
  }
}

INSTANTIATE_TEST_SUITE_P(ImagePng, ImagePngChannels, ::testing::Values(1, 2, 3, 4));

TEST(ImagePng, WritePngSrgbEncodesColourNotAlpha) {
  ImageF image(4, 3, 4);
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 4; ++x) {
      float* px = image.pixel(x, y);
      px[0] = srgb_to_linear(static_cast<float>(x * 60) / 255.0f);
      px[1] = srgb_to_linear(static_cast<float>(y * 100) / 255.0f);
      px[2] = 0.5f;
      px[3] = static_cast<float>(x) / 3.0f;
    }
  }
  image.pixel(0, 0)[0] = -3.0f;  // clamped
  image.pixel(1, 0)[0] = 9.0f;
  TempDir dir;
  write_png_srgb(dir.file("s.png"), image);
  const std::vector<int> got = codes8(read_png(dir.file("s.png")));
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 4; ++x) {
      const int* px = got.data() + (y * 4 + x) * 4;
      const int r = x == 0 && y == 0 ? 0 : x == 1 && y == 0 ? 255 : x * 60;
      EXPECT_EQ(px[0], r);
      EXPECT_EQ(px[1], y * 100);
      EXPECT_EQ(px[2], 188);
      EXPECT_EQ(px[3], std::lround(x / 3.0 * 255.0));
    }
  }
  // Three channels: RGB, opaque.
  ImageF rgb(2, 2, 3);
  rgb.data.assign(12, 0.2159f);
  write_png_srgb(dir.file("rgb.png"), rgb);
  const std::vector<int> got_rgb = codes8(read_png(dir.file("rgb.png")));
  EXPECT_EQ(got_rgb, (std::vector<int>{128, 128, 128, 255, 128, 128, 128, 255, 128, 128, 128, 255, 128, 128,
                                       128, 255}));
}

TEST(ImagePng, WritesToStandardOutput) {
  TempDir dir;
  const std::string path = dir.file("stdout.png");
  const uint8_t data[] = {10, 20, 30, 40, 50, 60};
  std::fflush(stdout);
  const int saved = ::dup(STDOUT_FILENO);
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ASSERT_GE(saved, 0);
  ASSERT_GE(fd, 0);
  ::dup2(fd, STDOUT_FILENO);
  ::close(fd);
  std::string error;
  try {
    write_png8("-", 2, 1, 3, data);
  } catch (const Error& e) {
    error = e.what();
  }
  std::fflush(stdout);
  ::dup2(saved, STDOUT_FILENO);
  ::close(saved);
  ASSERT_EQ(error, "");
  EXPECT_EQ(codes8(read_png(path)), (std::vector<int>{10, 20, 30, 255, 40, 50, 60, 255}));
  EXPECT_EQ(dir.entries(), std::set<std::string>{"stdout.png"});  // no temporary for "-"
}

// ---- PFM ----------------------------------------------------------------------

float le_float(const std::string& bytes, std::size_t offset) {
  uint32_t u = 0;
  for (int k = 3; k >= 0; --k) u = u << 8 | static_cast<unsigned char>(bytes[offset + k]);
  return std::bit_cast<float>(u);
}

TEST(ImagePfm, RgbHeaderByteOrderAndBottomUpRows) {
  const int w = 3, h = 2;
  std::vector<float> data(w * h * 3);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<float>(i) + 0.25f;
  data[0] = -1.5f;
  TempDir dir;
  write_pfm(dir.file("a.pfm"), w, h, 3, data.data());
  const std::string bytes = read_bytes(dir.file("a.pfm"));
  const std::string header = "PF\n3 2\n-1.0\n";
  ASSERT_EQ(bytes.size(), header.size() + data.size() * 4);
  EXPECT_EQ(bytes.substr(0, header.size()), header);
  // Little-endian: 0.25f = 0x3e800000 is stored 00 00 80 3e.
  const std::size_t row_bytes = w * 3 * 4;
  for (int stored_row = 0; stored_row < h; ++stored_row) {
    const int y = h - 1 - stored_row;  // bottom row first
    for (int i = 0; i < w * 3; ++i) {
      EXPECT_EQ(le_float(bytes, header.size() + stored_row * row_bytes + i * 4), data[y * w * 3 + i]);
    }
  }
  // The last stored row is image row 0, whose first float is -1.5 = 0xbfc00000.
  EXPECT_EQ(bytes.substr(header.size() + row_bytes, 4), bytes_of({0x00, 0x00, 0xc0, 0xbf}));
}

TEST(ImagePfm, GrayHeader) {
  const float data[] = {1, 2, 3, 4, 5, 6};
  TempDir dir;
  write_pfm(dir.file("g.pfm"), 2, 3, 1, data);
  const std::string bytes = read_bytes(dir.file("g.pfm"));
  const std::string header = "Pf\n2 3\n-1.0\n";
  ASSERT_EQ(bytes.size(), header.size() + 6 * 4);
  EXPECT_EQ(bytes.substr(0, header.size()), header);
  const float expected[] = {5, 6, 3, 4, 1, 2};
  for (int i = 0; i < 6; ++i) EXPECT_EQ(le_float(bytes, header.size() + i * 4), expected[i]);
}

TEST(ImagePfm, RejectsOtherChannelCounts) {
  const float data[16] = {};
  TempDir dir;
  for (int channels : {0, 2, 4}) {
    EXPECT_THROW(write_pfm(dir.file("x.pfm"), 2, 2, channels, data), Error) << channels;
  }
  EXPECT_TRUE(dir.entries().empty());
}

// ---- Whole-or-nothing writing -------------------------------------------------

TEST(ImageAtomic, MissingDirectoryThrowsWithPathAndLeavesNothing) {
  TempDir dir;
  const std::string path = dir.file("missing/out.png");
  const uint8_t data[3] = {1, 2, 3};
  for (int kind = 0; kind < 3; ++kind) {
    try {
      if (kind == 0) write_png8(path, 1, 1, 3, data);
      if (kind == 1) write_pfm(path, 1, 1, 1, std::array<float, 1>{0.5f}.data());
      if (kind == 2) write_png_srgb(path, ImageF(1, 1, 3));
      FAIL() << "no error";
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find("cannot write"), std::string::npos) << what;
      EXPECT_NE(what.find("No such file or directory"), std::string::npos) << what;
      EXPECT_EQ(e.loc().file, path);
    }
  }
  EXPECT_TRUE(dir.entries().empty());
}

TEST(ImageAtomic, BadArgumentsLeaveNoFileAndKeepTheOldOne) {
  TempDir dir;
  const std::string path = dir.file("keep.png");
  const uint8_t data[12] = {9, 9, 9};
  write_png8(path, 1, 1, 3, data);
  const std::string before = read_bytes(path);
  EXPECT_THROW(write_png8(path, 1, 1, 5, data), Error);
  EXPECT_THROW(write_png8(path, 1, 1, 0, data), Error);
  EXPECT_THROW(write_png8(path, 0, 1, 3, data), Error);
  EXPECT_THROW(write_png16(path, 1, -1, 3, nullptr), Error);
  EXPECT_THROW(write_png8(path, 1, 1, 3, nullptr), Error);
  EXPECT_THROW(write_png_srgb(path, ImageF(2, 2, 5)), Error);
  ImageF short_data(2, 2, 3);
  short_data.data.pop_back();
  EXPECT_THROW(write_png_srgb(path, short_data), Error);
  EXPECT_EQ(read_bytes(path), before);
  EXPECT_EQ(dir.entries(), std::set<std::string>{"keep.png"});
}

TEST(ImageAtomic, ExceptionMidWriteLeavesNoTemporaryAndNoPartialFile) {
  TempDir dir;
  const std::string path = dir.file("out.txt");
  write_bytes(path, "old contents");
  std::string temp;
  try {
    AtomicFile out(path);
    temp = out.temp_path();
    EXPECT_EQ(fs::path(temp).parent_path(), fs::path(path).parent_path());
    std::fputs("half of the new", out.stream());
    std::fflush(out.stream());
    EXPECT_TRUE(fs::exists(temp));
    throw std::runtime_error("mid-write");
  } catch (const std::runtime_error&) {
  }
  EXPECT_FALSE(temp.empty());
  EXPECT_FALSE(fs::exists(temp));
  EXPECT_EQ(read_bytes(path), "old contents");
  EXPECT_EQ(dir.entries(), std::set<std::string>{"out.txt"});
}

TEST(ImageAtomic, CommitReplacesWholeAndKeepsMode) {
  TempDir dir;
  const std::string path = dir.file("out.txt");
  write_bytes(path, "old contents, longer than the new");
  ASSERT_EQ(::chmod(path.c_str(), 0640), 0);
  {
    AtomicFile out(path);
    std::fputs("new", out.stream());
    EXPECT_EQ(read_bytes(path), "old contents, longer than the new");  // untouched until commit
    out.commit();
    out.commit();  // a second commit is harmless
  }
  EXPECT_EQ(read_bytes(path), "new");
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
  EXPECT_EQ(dir.entries(), std::set<std::string>{"out.txt"});
}

TEST(ImageAtomic, RenameOntoADirectoryFailsCleanly) {
  TempDir dir;
  fs::create_directories(dir.file("sub"));
  const uint8_t data[3] = {1, 2, 3};
  try {
    write_png8(dir.file("sub"), 1, 1, 3, data);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(dir.file("sub")), std::string::npos) << e.what();
  }
  EXPECT_EQ(dir.entries(), std::set<std::string>{"sub"});
  EXPECT_TRUE(fs::is_empty(dir.file("sub")));
}

// ---- read_png errors --------------------------------------------------------

// The Error read_png throws ("" when it reads), and that libpng printed nothing.
std::string read_error(const std::string& path, uint64_t max_pixels = 16384ull * 16384ull) {
  ::testing::internal::CaptureStderr();
  std::string error;
  try {
    read_png(path, max_pixels);
  } catch (const Error& e) {
    error = e.what();
    EXPECT_EQ(e.loc().file, path);
    EXPECT_EQ(e.loc().line, 0);
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "") << path;
  return error;
}

std::string noise_png(const TempDir& dir, const std::string& name) {
  std::vector<uint8_t> data(48 * 40 * 3);
  uint32_t s = 12345;
  for (auto& v : data) {
    s = s * 1664525u + 1013904223u;
    v = static_cast<uint8_t>(s >> 24);
  }
  const std::string path = dir.file(name);
  write_png8(path, 48, 40, 3, data.data());
  return path;
}

TEST(ImageReadPng, MissingFile) {
  TempDir dir;
  const std::string err = read_error(dir.file("nope.png"));
  EXPECT_NE(err.find(dir.file("nope.png") + ": cannot open file: No such file or directory"),
            std::string::npos)
      << err;
}

TEST(ImageReadPng, NotAPng) {
  TempDir dir;
  write_bytes(dir.file("text.png"), "This is a text file, not an image.\n");
  EXPECT_NE(read_error(dir.file("text.png")).find("not a PNG file"), std::string::npos);
  write_bytes(dir.file("empty.png"), "");
  EXPECT_NE(read_error(dir.file("empty.png")).find("not a PNG file"), std::string::npos);
  write_bytes(dir.file("short.png"), "\x89PN");
  EXPECT_NE(read_error(dir.file("short.png")).find("not a PNG file"), std::string::npos);
  fs::create_directories(dir.file("adir"));
  EXPECT_NE(read_error(dir.file("adir")), "");
}

TEST(ImageReadPng, TruncatedAtEveryKindOfPlace) {
  TempDir dir;
  const std::string path = noise_png(dir, "full.png");
  const std::string full = read_bytes(path);
  ASSERT_EQ(read_error(path), "");
  // In the signature, in IHDR, in IDAT, just before IEND, inside IEND.
  for (std::size_t keep : {std::size_t{8}, std::size_t{20}, std::size_t{40}, full.size() / 2,
                           full.size() - 13, full.size() - 1}) {
    const std::string cut = dir.file("cut.png");
    write_bytes(cut, full.substr(0, keep));
    const std::string err = read_error(cut);
    EXPECT_NE(err, "") << "kept " << keep << " of " << full.size();
    EXPECT_EQ(err.rfind(cut + ": ", 0), 0u) << err;
  }
  const std::string cut = dir.file("cut.png");
  write_bytes(cut, full.substr(0, full.size() / 2));
  EXPECT_NE(read_error(cut).find("cannot read PNG: file is truncated"), std::string::npos) << read_error(cut);
}

TEST(ImageReadPng, CorruptData) {
  TempDir dir;
  const std::string full = read_bytes(noise_png(dir, "full.png"));
  for (std::size_t at : {std::size_t{12}, std::size_t{20}, std::size_t{45}, full.size() / 2}) {
    std::string bad = full;
    bad[at] = static_cast<char>(bad[at] ^ 0x5a);
    write_bytes(dir.file("bad.png"), bad);
    EXPECT_NE(read_error(dir.file("bad.png")).find("cannot read PNG"), std::string::npos) << "byte " << at;
  }
  // Garbage after the signature.
  write_bytes(dir.file("garbage.png"), full.substr(0, 8) + std::string(200, '\x7f'));
  EXPECT_NE(read_error(dir.file("garbage.png")), "");
}

TEST(ImageReadPng, HugeHeaderIsRejectedBeforeAllocating) {
  TempDir dir;
  // Claims 100000 x 100000 RGBA (40 GB decoded) with a few bytes of data.
  const std::string path = dir.file("huge.png");
  write_bytes(path, make_png(100000, 100000, 8, 6, false, std::string(16, '\0')));
  std::string err = read_error(path, 1 << 20);
  EXPECT_NE(err.find("100000x100000"), std::string::npos) << err;
  EXPECT_NE(err.find("limit"), std::string::npos) << err;
  err = read_error(path);  // the default limit, 16384^2, is smaller too
  EXPECT_NE(err.find("limit"), std::string::npos) << err;
  // Beyond libpng's own default width limit (1M), still our message.
  write_bytes(path, make_png(5000000, 1, 8, 0, false, std::string(16, '\0')));
  err = read_error(path, 1000);
  EXPECT_NE(err.find("5000000x1"), std::string::npos) << err;
  // A zero width is libpng's to reject.
  write_bytes(path, make_png(0, 10, 8, 0, false, std::string(16, '\0')));
  EXPECT_NE(read_error(path), "");
}

TEST(ImageReadPng, SmallLimitAcceptsSmallImage) {
  TempDir dir;
  const std::string path = noise_png(dir, "n.png");
  EXPECT_EQ(read_error(path, 48 * 40), "");
  EXPECT_NE(read_error(path, 48 * 40 - 1), "");
}

// ---- Other PNG kinds decode to the right RGBA -------------------------------

std::vector<int> decode8(const TempDir& dir, const std::string& png) {
  const std::string path = dir.file("kind.png");
  write_bytes(path, png);
  EXPECT_EQ(read_error(path), "");
  return codes8(read_png(path));
}

TEST(ImageReadPng, PaletteWithTransparency) {
  TempDir dir;
  const std::string plte = chunk("PLTE", bytes_of({255, 0, 0, 0, 255, 0, 0, 0, 255, 10, 20, 30}));
  const std::string trns = chunk("tRNS", bytes_of({0, 128}));  // entries 2 and 3 stay opaque
  // 8-bit indices, 4x1.
  std::vector<int> got = decode8(dir, make_png(4, 1, 8, 3, false, bytes_of({0, 0, 1, 2, 3}), plte + trns));
  EXPECT_EQ(got, (std::vector<int>{255, 0, 0, 0, 0, 255, 0, 128, 0, 0, 255, 255, 10, 20, 30, 255}));
  // 2-bit indices, 5x2: rows 0 1 2 3 0 / 3 3 2 1 0.
  got = decode8(dir, make_png(5, 2, 2, 3, false, bytes_of({0, 0x1b, 0x00, 0, 0xf9, 0x00}), plte + trns));
  const std::vector<int> expected_indices = {0, 1, 2, 3, 0, 3, 3, 2, 1, 0};
  const int rgba[4][4] = {{255, 0, 0, 0}, {0, 255, 0, 128}, {0, 0, 255, 255}, {10, 20, 30, 255}};
  ASSERT_EQ(got.size(), 40u);
  for (int p = 0; p < 10; ++p) {
    for (int c = 0; c < 4; ++c) EXPECT_EQ(got[p * 4 + c], rgba[expected_indices[p]][c]) << p;
  }
  // Without tRNS: opaque.
  got = decode8(dir, make_png(2, 1, 8, 3, false, bytes_of({0, 3, 1}), plte));
  EXPECT_EQ(got, (std::vector<int>{10, 20, 30, 255, 0, 255, 0, 255}));
}

TEST(ImageReadPng, GrayKinds) {
  TempDir dir;
  // 8-bit gray.
  EXPECT_EQ(decode8(dir, make_png(3, 1, 8, 0, false, bytes_of({0, 0, 77, 255}))),
            (std::vector<int>{0, 0, 0, 255, 77, 77, 77, 255, 255, 255, 255, 255}));
  // 1-bit gray, 10 wide: 1010000011 → two bytes per row.
  std::vector<int> got = decode8(dir, make_png(10, 1, 1, 0, false, bytes_of({0, 0xa0, 0xc0})));
  const int bits[] = {1, 0, 1, 0, 0, 0, 0, 0, 1, 1};
  ASSERT_EQ(got.size(), 40u);
  for (int p = 0; p < 10; ++p) {
    EXPECT_EQ(got[p * 4], bits[p] * 255) << p;
    EXPECT_EQ(got[p * 4 + 2], bits[p] * 255) << p;
    EXPECT_EQ(got[p * 4 + 3], 255) << p;
  }
  // 4-bit gray: 0x5 → 0x55.
  EXPECT_EQ(decode8(dir, make_png(2, 1, 4, 0, false, bytes_of({0, 0x5f}))),
            (std::vector<int>{0x55, 0x55, 0x55, 255, 255, 255, 255, 255}));
  // Gray + alpha, 8-bit.
  EXPECT_EQ(decode8(dir, make_png(2, 1, 8, 4, false, bytes_of({0, 50, 0, 200, 99}))),
            (std::vector<int>{50, 50, 50, 0, 200, 200, 200, 99}));
  // Gray with a transparent value (tRNS).
  EXPECT_EQ(decode8(dir, make_png(2, 1, 8, 0, false, bytes_of({0, 7, 8}), chunk("tRNS", bytes_of({0, 7})))),
            (std::vector<int>{7, 7, 7, 0, 8, 8, 8, 255}));
  // 16-bit gray: exact through the 16-bit curve.
  const std::string path = dir.file("g16.png");
  write_bytes(path, make_png(2, 1, 16, 0, false, bytes_of({0, 0x12, 0x34, 0xff, 0xfe})));
  const ImageF g16 = read_png(path);
  EXPECT_EQ(srgb16(g16.data[0]), 0x1234);
  EXPECT_EQ(srgb16(g16.data[2]), 0x1234);
  EXPECT_EQ(srgb16(g16.data[4]), 0xfffe);
  EXPECT_EQ(g16.data[3], 1.0f);
}

TEST(ImageReadPng, RgbWithTrnsAnd16BitRgba) {
  TempDir dir;
  EXPECT_EQ(decode8(dir, make_png(2, 1, 8, 2, false, bytes_of({0, 1, 2, 3, 4, 5, 6}),
                                  chunk("tRNS", bytes_of({0, 4, 0, 5, 0, 6})))),
            (std::vector<int>{1, 2, 3, 255, 4, 5, 6, 0}));
  const std::string path = dir.file("rgba16.png");
  write_bytes(path, make_png(1, 1, 16, 6, false, bytes_of({0, 0xab, 0xcd, 0, 1, 0xff, 0xff, 0x80, 0})));
  const ImageF im = read_png(path);
  EXPECT_EQ(srgb16(im.data[0]), 0xabcd);
  EXPECT_EQ(srgb16(im.data[1]), 1);
  EXPECT_EQ(srgb16(im.data[2]), 0xffff);
  EXPECT_EQ(std::lround(im.data[3] * 65535.0), 0x8000);
}

// Adam7 scanlines for an 8-bit RGB image.
std::string adam7(int w, int h, const std::vector<uint8_t>& rgb) {
  const int passes[7][4] = {{0, 0, 8, 8}, {4, 0, 8, 8}, {0, 4, 4, 8}, {2, 0, 4, 4},
                            {0, 2, 2, 4}, {1, 0, 2, 2}, {0, 1, 1, 2}};
  std::string out;
  for (const auto& p : passes) {
    if (p[0] >= w || p[1] >= h) continue;  // an empty pass has no rows at all
    for (int y = p[1]; y < h; y += p[3]) {
      out.push_back(0);
      for (int x = p[0]; x < w; x += p[2]) {
        for (int c = 0; c < 3; ++c) out.push_back(static_cast<char>(rgb[(y * w + x) * 3 + c]));
      }
    }
  }
  return out;
}

TEST(ImageReadPng, InterlacedMatchesPlain) {
  TempDir dir;
  for (auto [w, h] : {std::pair{11, 9}, std::pair{3, 2}, std::pair{1, 1}}) {
    std::vector<uint8_t> rgb(static_cast<std::size_t>(w * h * 3));
    for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<uint8_t>(i * 29 % 256);
    std::string plain;
    for (int y = 0; y < h; ++y) {
      plain.push_back(0);
      plain.append(reinterpret_cast<const char*>(rgb.data()) + y * w * 3, static_cast<std::size_t>(w * 3));
    }
    const std::vector<int> a = decode8(dir, make_png(w, h, 8, 2, true, adam7(w, h, rgb)));
    const std::vector<int> b = decode8(dir, make_png(w, h, 8, 2, false, plain));
    EXPECT_EQ(a, b) << w << "x" << h;
    ASSERT_EQ(a.size(), static_cast<std::size_t>(w * h * 4));
    for (int p = 0; p < w * h; ++p) EXPECT_EQ(a[p * 4 + 1], rgb[p * 3 + 1]);
  }
}

TEST(ImageReadPng, IgnoresAncillaryChunksQuietly) {
  TempDir dir;
  // A bad gAMA (zero) and an unknown chunk draw libpng warnings: none may reach stderr.
  std::string gama;
  put32(gama, 0);
  const std::string extra =
      chunk("gAMA", gama) + chunk("teXt", "hello") + chunk("tEXt", std::string("k\0v", 3));
  EXPECT_EQ(decode8(dir, make_png(1, 1, 8, 0, false, bytes_of({0, 100}), extra)),
            (std::vector<int>{100, 100, 100, 255}));
}

}  // namespace
}  // namespace raycast
