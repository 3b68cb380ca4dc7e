// Tests for raycast::lookup_color_name (src/scene/color_names.cpp): the SVG 1.1 / CSS3 colour
// keywords that OpenSCAD's color("name") accepts, plus "transparent". "rebeccapurple" (CSS Color
// Level 4) is deliberately not in the table.

#include <gtest/gtest.h>

#include <cstddef>
#include <string>
#include <string_view>

#include "raycast/scene.hpp"

namespace raycast {

// Declared in src/scene/scene_impl.hpp; repeated here so the test depends only on raycast/scene.hpp.
bool lookup_color_name(std::string_view name, Color& out);
// Test hooks defined in src/scene/color_names.cpp.
std::size_t color_name_table_size();
std::string_view color_name_table_entry(std::size_t i);

namespace {

constexpr double kEps = 1e-12;

void expect_rgb(std::string_view name, int r, int g, int b, double a = 1.0) {
  SCOPED_TRACE(std::string(name));
  Color c{0.5, 0.5, 0.5, 0.5};
  ASSERT_TRUE(lookup_color_name(name, c));
  EXPECT_NEAR(c.r, r / 255.0, kEps);
  EXPECT_NEAR(c.g, g / 255.0, kEps);
  EXPECT_NEAR(c.b, b / 255.0, kEps);
  EXPECT_NEAR(c.a, a, kEps);
}

TEST(ColorNames, TableIsSortedUniqueAndLowerCase) {
  const std::size_t n = color_name_table_size();
  ASSERT_GT(n, 0u);
  for (std::size_t i = 0; i < n; ++i) {
    const std::string_view name = color_name_table_entry(i);
    ASSERT_FALSE(name.empty()) << i;
    for (char ch : name) EXPECT_TRUE(ch >= 'a' && ch <= 'z') << name;
    if (i > 0) {
      EXPECT_LT(color_name_table_entry(i - 1), name) << "at index " << i;
    }
  }
  EXPECT_EQ(color_name_table_entry(n), "");
}

TEST(ColorNames, CountIs147PlusTransparent) { EXPECT_EQ(color_name_table_size(), 148u); }

TEST(ColorNames, EveryTableEntryIsFound) {
  for (std::size_t i = 0; i < color_name_table_size(); ++i) {
    Color c;
    EXPECT_TRUE(lookup_color_name(color_name_table_entry(i), c)) << color_name_table_entry(i);
  }
}

TEST(ColorNames, KnownValues) {
  expect_rgb("red", 255, 0, 0);
  expect_rgb("black", 0, 0, 0);
  expect_rgb("white", 255, 255, 255);
  expect_rgb("green", 0, 128, 0);
  expect_rgb("lime", 0, 255, 0);
  expect_rgb("steelblue", 70, 130, 180);
  expect_rgb("lightgoldenrodyellow", 250, 250, 210);
  expect_rgb("aliceblue", 240, 248, 255);
  expect_rgb("yellowgreen", 154, 205, 50);
  expect_rgb("cornflowerblue", 100, 149, 237);
  expect_rgb("darkslategray", 47, 79, 79);
  expect_rgb("mediumspringgreen", 0, 250, 154);
  expect_rgb("navajowhite", 255, 222, 173);
  expect_rgb("rosybrown", 188, 143, 143);
  expect_rgb("gray", 128, 128, 128);
}

TEST(ColorNames, TransparentHasZeroAlpha) { expect_rgb("transparent", 0, 0, 0, 0.0); }

TEST(ColorNames, GreyAndGrayAliasesAgree) {
  for (const char* base :
       {"gray", "darkgray", "dimgray", "lightgray", "slategray", "darkslategray", "lightslategray"}) {
    std::string gray = base;
    std::string grey = gray;
    grey[grey.rfind("gray") + 2] = 'e';
    Color a, b;
    ASSERT_TRUE(lookup_color_name(gray, a)) << gray;
    ASSERT_TRUE(lookup_color_name(grey, b)) << grey;
    EXPECT_EQ(a.r, b.r) << grey;
    EXPECT_EQ(a.g, b.g) << grey;
    EXPECT_EQ(a.b, b.b) << grey;
    EXPECT_EQ(a.a, b.a) << grey;
  }
}

TEST(ColorNames, AquaIsCyanAndFuchsiaIsMagenta) {
  expect_rgb("aqua", 0, 255, 255);
  expect_rgb("cyan", 0, 255, 255);
  expect_rgb("fuchsia", 255, 0, 255);
  expect_rgb("magenta", 255, 0, 255);
}

TEST(ColorNames, CaseInsensitive) {
  expect_rgb("SteelBlue", 70, 130, 180);
  expect_rgb("STEELBLUE", 70, 130, 180);
  expect_rgb("sTeElBlUe", 70, 130, 180);
  expect_rgb("Red", 255, 0, 0);
  expect_rgb("LightGoldenrodYellow", 250, 250, 210);
  expect_rgb("Transparent", 0, 0, 0, 0.0);
}

TEST(ColorNames, UnknownNamesAreRejectedAndLeaveOutUntouched) {
  for (const char* name :
       {"", "rebeccapurple", "RebeccaPurple", "notacolor", "re", "redd", "red ", " red", "steel blue",
        "steel_blue", "aliceblu", "yellowgreenx", "zzz", "aaa", "#ff0000", "grEy1"}) {
    Color c{0.25, 0.5, 0.75, 0.125};
    EXPECT_FALSE(lookup_color_name(name, c)) << '"' << name << '"';
    EXPECT_EQ(c.r, 0.25) << name;
    EXPECT_EQ(c.g, 0.5) << name;
    EXPECT_EQ(c.b, 0.75) << name;
    EXPECT_EQ(c.a, 0.125) << name;
  }
}

TEST(ColorNames, NonAsciiBytesDoNotMatch) {
  Color c;
  EXPECT_FALSE(
      lookup_color_name("r\xC3\xA9"
                        "d",
                        c));
  EXPECT_FALSE(lookup_color_name(std::string_view("red\0", 4), c));
}

}  // namespace
}  // namespace raycast
