// compare_with_golden(): the self-test golden in tests/golden, and the
// missing / update / size-mismatch paths in a temporary directory.
#include "support/golden.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include "io/image.hpp"

namespace raycast {
namespace {

namespace fs = std::filesystem;
using testing::compare_with_golden;
using testing::compare_with_golden_in;
using testing::GoldenDirs;

constexpr int kW = 32, kH = 24;

// Exactly representable in 8-bit sRGB, so the golden holds it without loss.
float code(int c) { return srgb_to_linear(static_cast<float>(c) / 255.0f); }

ImageF gradient() {
  ImageF image(kW, kH, 3);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      float* px = image.pixel(x, y);
      px[0] = code(x * 8);
      px[1] = code(y * 10);
      px[2] = code(255 - (x + y) * 4);
    }
  }
  return image;
}

// Sets (or unsets, with nullopt) an environment variable for one scope.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, std::optional<std::string> value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value) {
      ::setenv(name, value->c_str(), 1);
    } else {
      ::unsetenv(name);
    }
  }
  ~ScopedEnv() {
    if (old_) {
      ::setenv(name_, old_->c_str(), 1);
    } else {
      ::unsetenv(name_);
    }
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

class TempDirs {
 public:
  TempDirs() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() /
            (std::string("raycast-golden-") + info->name() + "-" + std::to_string(::getpid()));
    fs::remove_all(root_);
    dirs_ = {root_ / "golden", root_ / "diff"};
  }
  ~TempDirs() {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }
  const GoldenDirs& dirs() const { return dirs_; }

 private:
  fs::path root_;
  GoldenDirs dirs_;
};

TEST(GoldenSelftest, IdenticalImagePasses) {
  // With RAYCAST_UPDATE_GOLDEN=1 this (re)writes tests/golden/selftest_gradient.png.
  const auto result = compare_with_golden("selftest_gradient", gradient());
  EXPECT_TRUE(result.ok) << result.message;
}

TEST(GoldenSelftest, OnePixelOffBy200) {
  ScopedEnv no_update("RAYCAST_UPDATE_GOLDEN", std::nullopt);
  ImageF image = gradient();
  image.pixel(3, 5)[0] = code(3 * 8 + 200);
  const double one_pixel = 1.0 / (kW * kH);
  auto result = compare_with_golden("selftest_gradient", image, 8, one_pixel);
  EXPECT_TRUE(result.ok) << result.message;

  const fs::path diff_dir = fs::current_path() / "golden-diff";
  fs::remove(diff_dir / "selftest_gradient.actual.png");
  fs::remove(diff_dir / "selftest_gradient.diff.png");
  result = compare_with_golden("selftest_gradient", image, 8, 0.0);
  ASSERT_FALSE(result.ok);
  EXPECT_NE(result.message.find("1 of 768 pixels"), std::string::npos) << result.message;
  EXPECT_NE(result.message.find("largest difference 200, first at (3, 5)"), std::string::npos)
      << result.message;
  EXPECT_NE(result.message.find((diff_dir / "selftest_gradient.diff.png").string()), std::string::npos)
      << result.message;
  EXPECT_NE(result.message.find((diff_dir / "selftest_gradient.actual.png").string()), std::string::npos)
      << result.message;

  // The actual image is saved as is; the diff is red at the bad pixel only.
  const ImageF actual = read_png((diff_dir / "selftest_gradient.actual.png").string());
  ASSERT_EQ(actual.width, kW);
  EXPECT_EQ(linear_to_srgb8(actual.pixel(3, 5)[0]), 224);
  const ImageF diff = read_png((diff_dir / "selftest_gradient.diff.png").string());
  ASSERT_EQ(diff.width, kW);
  ASSERT_EQ(diff.height, kH);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const float* px = diff.pixel(x, y);
      if (x == 3 && y == 5) {
        EXPECT_EQ(px[0], 1.0f);
        EXPECT_EQ(px[1], 0.0f);
      } else {
        ASSERT_EQ(px[0], 0.0f) << x << "," << y;
      }
    }
  }
}

TEST(GoldenSelftest, ToleranceAndDefaultFraction) {
  ScopedEnv no_update("RAYCAST_UPDATE_GOLDEN", std::nullopt);
  // The real golden; failure images go elsewhere so as not to race with
  // OnePixelOffBy200 under a parallel ctest.
  TempDirs tmp;
  const GoldenDirs dirs{testing::default_golden_dirs().golden, tmp.dirs().diff};
  auto compare = [&](const ImageF& im, int tolerance = 8, double max_bad_fraction = 0.002) {
    return compare_with_golden_in(dirs, "selftest_gradient", im, tolerance, max_bad_fraction);
  };
  ImageF image = gradient();
  image.pixel(0, 0)[1] = code(8);  // g was 0: off by exactly the tolerance
  auto result = compare(image, 8, 0.0);
  EXPECT_TRUE(result.ok) << result.message;
  image.pixel(0, 0)[1] = code(9);
  EXPECT_FALSE(compare(image, 8, 0.0).ok);
  // The default 0.2% of 768 pixels allows one bad pixel, not two.
  EXPECT_TRUE(compare(image).ok);
  image.pixel(31, 23)[2] = code(250);
  result = compare(image);
  EXPECT_FALSE(result.ok);
  EXPECT_NE(result.message.find("2 of 768 pixels"), std::string::npos) << result.message;
}

TEST(GoldenCompare, MissingGoldenSaysHowToCreateIt) {
  ScopedEnv no_update("RAYCAST_UPDATE_GOLDEN", std::nullopt);
  TempDirs tmp;
  const auto result = compare_with_golden_in(tmp.dirs(), "sub/none", gradient());
  EXPECT_FALSE(result.ok);
  EXPECT_NE(result.message.find("does not exist"), std::string::npos) << result.message;
  EXPECT_NE(result.message.find("RAYCAST_UPDATE_GOLDEN=1"), std::string::npos) << result.message;
  EXPECT_TRUE(fs::exists(tmp.dirs().diff / "sub" / "none.actual.png"));
  EXPECT_FALSE(fs::exists(tmp.dirs().golden / "sub" / "none.png"));
}

TEST(GoldenCompare, UpdateWritesTheGoldenAndPasses) {
  TempDirs tmp;
  ImageF image(5, 4, 4);
  for (std::size_t i = 0; i < image.data.size(); ++i) image.data[i] = code(static_cast<int>(i * 13 % 256));
  {
    ScopedEnv update("RAYCAST_UPDATE_GOLDEN", "1");
    const auto result = compare_with_golden_in(tmp.dirs(), "rgba", image);
    EXPECT_TRUE(result.ok) << result.message;
    EXPECT_NE(result.message.find("wrote"), std::string::npos) << result.message;
  }
  ScopedEnv no_update("RAYCAST_UPDATE_GOLDEN", std::nullopt);
  ASSERT_TRUE(fs::exists(tmp.dirs().golden / "rgba.png"));
  auto result = compare_with_golden_in(tmp.dirs(), "rgba", image, 0, 0.0);
  EXPECT_TRUE(result.ok) << result.message;
  // Alpha counts too.
  image.pixel(2, 2)[3] = 0.0f;
  image.pixel(1, 2)[3] = 1.0f;
  result = compare_with_golden_in(tmp.dirs(), "rgba", image, 8, 0.0);
  EXPECT_FALSE(result.ok);
  EXPECT_NE(result.message.find("2 of 20 pixels"), std::string::npos) << result.message;
  // "0" does not mean update.
  ScopedEnv not_one("RAYCAST_UPDATE_GOLDEN", "0");
  EXPECT_FALSE(compare_with_golden_in(tmp.dirs(), "rgba", image, 8, 0.0).ok);
}

TEST(GoldenCompare, SizeMismatchAndBadInputFail) {
  ScopedEnv no_update("RAYCAST_UPDATE_GOLDEN", std::nullopt);
  TempDirs tmp;
  fs::create_directories(tmp.dirs().golden);
  write_png_srgb((tmp.dirs().golden / "g.png").string(), ImageF(4, 4, 3));
  auto result = compare_with_golden_in(tmp.dirs(), "g", ImageF(4, 5, 3));
  EXPECT_FALSE(result.ok);
  EXPECT_NE(result.message.find("4x5"), std::string::npos) << result.message;
  EXPECT_NE(result.message.find("4x4"), std::string::npos) << result.message;
  EXPECT_TRUE(compare_with_golden_in(tmp.dirs(), "g", ImageF(4, 4, 3)).ok);
  EXPECT_FALSE(compare_with_golden_in(tmp.dirs(), "g", ImageF(4, 4, 1)).ok);
  EXPECT_FALSE(compare_with_golden_in(tmp.dirs(), "g", ImageF()).ok);
  // A corrupt golden is a failure with the reason, not an exception.
  std::FILE* f = std::fopen((tmp.dirs().golden / "g.png").c_str(), "wb");
  std::fputs("junk", f);
  std::fclose(f);
  result = compare_with_golden_in(tmp.dirs(), "g", ImageF(4, 4, 3));
  EXPECT_FALSE(result.ok);
  EXPECT_NE(result.message.find("not a PNG"), std::string::npos) << result.message;
}

}  // namespace
}  // namespace raycast
