// Golden-image comparison for tests: a rendered image against a reviewed PNG
// in tests/golden/. Header-only (the test glob picks up only *_test.cpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "io/image.hpp"
#include "raycast/error.hpp"

#ifndef RAYCAST_SOURCE_DIR
#error "RAYCAST_SOURCE_DIR must be defined (the test target defines it)"
#endif

namespace raycast::testing {

struct GoldenResult {
  bool ok;
  std::string message;
};

/// Where goldens are read from and failure images written to.
struct GoldenDirs {
  std::filesystem::path golden;  // <golden>/<name>.png
  std::filesystem::path diff;    // <diff>/<name>.actual.png, <name>.diff.png
};

/// tests/golden in the source tree; golden-diff in the working directory
/// (ctest runs the tests in the build directory).
inline GoldenDirs default_golden_dirs() {
  std::error_code ec;
  std::filesystem::path cwd = std::filesystem::current_path(ec);
  if (ec) cwd = ".";
  return {std::filesystem::path(RAYCAST_SOURCE_DIR) / "tests" / "golden", cwd / "golden-diff"};
}

namespace golden_detail {

// Each pixel as 4 bytes of 8-bit sRGB RGBA (alpha linear, 255 when absent).
inline std::vector<uint8_t> to_rgba8(const ImageF& image) {
  const std::size_t pixels = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
  const auto n = static_cast<std::size_t>(image.channels);
  std::vector<uint8_t> out(pixels * 4, 255);
  for (std::size_t p = 0; p < pixels; ++p) {
    const float* px = image.data.data() + p * n;
    for (std::size_t c = 0; c < 3; ++c) out[p * 4 + c] = linear_to_srgb8(px[c]);
    if (n == 4) {
      const float a = px[3];
      out[p * 4 + 3] = a > 0.0f ? static_cast<uint8_t>(std::lround(std::min(a, 1.0f) * 255.0f)) : 0;
    }
  }
  return out;
}

// Writes a PNG for a human to look at; returns "" or why it could not.
template <typename Write>
std::string try_write(const std::filesystem::path& path, Write write) {
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  try {
    write(path.string());
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

inline std::string save_actual(const GoldenDirs& dirs, const std::string& name, const ImageF& actual,
                               std::filesystem::path* where) {
  *where = dirs.diff / (name + ".actual.png");
  const std::string err = try_write(*where, [&](const std::string& p) { write_png_srgb(p, actual); });
  return err.empty() ? "actual image: " + where->string() : "(could not save the actual image: " + err + ")";
}

}  // namespace golden_detail

/// compare_with_golden() with explicit directories (for testing the comparison itself).
inline GoldenResult compare_with_golden_in(const GoldenDirs& dirs, const std::string& name,
                                           const ImageF& actual, int tolerance = 8,
                                           double max_bad_fraction = 0.002) {
  namespace fs = std::filesystem;
  using golden_detail::save_actual;
  const fs::path golden_path = dirs.golden / (name + ".png");
  const std::string label = "golden '" + name + "'";
  if (actual.channels != 3 && actual.channels != 4) {
    return {false,
            label + ": the actual image must have 3 or 4 channels, not " + std::to_string(actual.channels)};
  }
  if (actual.width <= 0 || actual.height <= 0 ||
      actual.data.size() != static_cast<std::size_t>(actual.width) * static_cast<std::size_t>(actual.height) *
                                static_cast<std::size_t>(actual.channels)) {
    return {false, label + ": the actual image is empty or its data does not match its size"};
  }

  const char* update = std::getenv("RAYCAST_UPDATE_GOLDEN");
  if (update && std::string(update) == "1") {
    const std::string err =
        golden_detail::try_write(golden_path, [&](const std::string& p) { write_png_srgb(p, actual); });
    if (!err.empty()) return {false, label + ": cannot update the golden: " + err};
    return {true, label + ": wrote " + golden_path.string()};
  }

  fs::path actual_path;
  std::error_code ec;
  if (!fs::exists(golden_path, ec)) {
    return {false, label + ": " + golden_path.string() +
                       " does not exist. To create it, run the test with RAYCAST_UPDATE_GOLDEN=1 in the "
                       "environment, look at the image and commit it. " +
                       save_actual(dirs, name, actual, &actual_path)};
  }
  ImageF golden;
  try {
    golden = read_png(golden_path.string());
  } catch (const Error& e) {
    return {false, label + ": cannot read the golden: " + e.what()};
  }
  if (golden.width != actual.width || golden.height != actual.height) {
    return {false, label + ": size " + std::to_string(actual.width) + "x" + std::to_string(actual.height) +
                       " differs from the golden's " + std::to_string(golden.width) + "x" +
                       std::to_string(golden.height) + " (" + golden_path.string() + "); " +
                       save_actual(dirs, name, actual, &actual_path)};
  }

  const std::vector<uint8_t> a = golden_detail::to_rgba8(actual);
  const std::vector<uint8_t> g = golden_detail::to_rgba8(golden);
  const std::size_t pixels = a.size() / 4;
  std::vector<int> diff(pixels);
  std::size_t bad = 0, first_bad = 0;
  int largest = 0;
  for (std::size_t p = 0; p < pixels; ++p) {
    int d = 0;
    for (std::size_t c = 0; c < 4; ++c) d = std::max(d, std::abs(int{a[p * 4 + c]} - int{g[p * 4 + c]}));
    diff[p] = d;
    largest = std::max(largest, d);
    if (d > tolerance && bad++ == 0) first_bad = p;
  }
  const double allowed = max_bad_fraction * static_cast<double>(pixels);
  if (static_cast<double>(bad) <= allowed + 1e-9) return {true, ""};

  // Differences amplified 16x in gray; red where beyond the tolerance.
  std::vector<uint8_t> diff_rgb(pixels * 3);
  for (std::size_t p = 0; p < pixels; ++p) {
    const bool beyond = diff[p] > tolerance;
    const auto v = static_cast<uint8_t>(std::min(255, diff[p] * 16));
    diff_rgb[p * 3 + 0] = beyond ? 255 : v;
    diff_rgb[p * 3 + 1] = beyond ? 0 : v;
    diff_rgb[p * 3 + 2] = beyond ? 0 : v;
  }
  const fs::path diff_path = dirs.diff / (name + ".diff.png");
  const std::string diff_err = golden_detail::try_write(diff_path, [&](const std::string& p) {
    write_png8(p, actual.width, actual.height, 3, diff_rgb.data());
  });
  const auto width = static_cast<std::size_t>(actual.width);
  char percent[32];
  std::snprintf(percent, sizeof percent, "%.3g%%",
                100.0 * static_cast<double>(bad) / static_cast<double>(pixels));
  return {false, label + ": " + std::to_string(bad) + " of " + std::to_string(pixels) + " pixels (" +
                     percent + ") differ by more than " + std::to_string(tolerance) + " (at most " +
                     std::to_string(static_cast<long long>(std::floor(allowed + 1e-9))) +
                     " may); largest difference " + std::to_string(largest) + ", first at (" +
                     std::to_string(first_bad % width) + ", " + std::to_string(first_bad / width) +
                     "). golden: " + golden_path.string() + "; " +
                     save_actual(dirs, name, actual, &actual_path) + "; " +
                     (diff_err.empty() ? "diff image: " + diff_path.string()
                                       : "(could not save the diff image: " + diff_err + ")") +
                     ". If the change is intended, rerun with RAYCAST_UPDATE_GOLDEN=1."};
}

/// Compares `actual` (linear RGB/RGBA, converted to 8-bit sRGB) with
/// tests/golden/<name>.png. Passes when at most `max_bad_fraction` of the
/// pixels differ by more than `tolerance` (0..255) in any channel. On failure
/// writes golden-diff/<name>.actual.png and <name>.diff.png under the working
/// directory and names them in `message`. RAYCAST_UPDATE_GOLDEN=1 in the
/// environment (re)writes the golden from `actual` and passes.
inline GoldenResult compare_with_golden(const std::string& name, const ImageF& actual, int tolerance = 8,
                                        double max_bad_fraction = 0.002) {
  return compare_with_golden_in(default_golden_dirs(), name, actual, tolerance, max_bad_fraction);
}

}  // namespace raycast::testing
