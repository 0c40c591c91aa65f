// The colour legend (io/legend.h): ticks, labels, where the bar and its text
// go, and `pray render --legend`.
#include "io/legend.h"

#include <gtest/gtest.h>

#include <string>

#include "test_support.h"

namespace pray {
namespace {

TEST(Legend, TicksAreTheEndsAndRoundValuesBetween) {
  EXPECT_EQ(legend_ticks(0, 1), (std::vector<double>{0, 0.2, 0.4, 0.6000000000000001, 0.8, 1}));
  EXPECT_EQ(legend_ticks(0.1, 0.9), (std::vector<double>{0.1, 0.4, 0.6000000000000001, 0.9}));
  EXPECT_EQ(legend_ticks(-50, 50), (std::vector<double>{-50, -20, 0, 20, 50}));
  EXPECT_EQ(legend_ticks(3, 3), (std::vector<double>{3, 3}));
  EXPECT_EQ(legend_label(0.25, false), "0.25");
  EXPECT_EQ(legend_label(1.23456, false), "1.23");
  EXPECT_EQ(legend_label(1.23456, true), "1.235");
  EXPECT_EQ(legend_label(-0.0, false), "0");
  EXPECT_EQ(legend_label(2.5e-7, true), "2.5e-07");
}

TEST(Legend, TheFontHasEveryPrintableCharacter) {
  for (int c = 33; c < 127; ++c) {
    int bits = 0;
    for (const uint8_t row : kLegendFont[c - 32]) bits += row != 0;
    EXPECT_GT(bits, 0) << char(c);
  }
  for (const uint8_t row : kLegendFont[0]) EXPECT_EQ(row, 0);  // the space
}

Legend red_to_blue() {
  Legend l;
  l.title = "temperature";
  l.lo = 300, l.hi = 400;
  for (int k = 0; k < 256; ++k) l.colours.push_back({1 - float(k) / 255, 0, float(k) / 255});
  return l;
}

// ParaView's default place: at the right, vertical, in the lower part; the
// bar's colours from the bottom (lo) to the top (hi); white text on black,
// black on white; nothing drawn in the left half.
TEST(Legend, TheBarStandsAtTheRightWithItsLabels) {
  Image image(512, 512);
  const Legend legend = red_to_blue();
  draw_legend(image, legend);
  int bar_top = -1, bar_bottom = -1;
  const int x = 512 - 10 - 8;  // the bar's middle: 10 pixels margin, 16 wide
  for (int y = 0; y < 512; ++y) {
    const float* p = image.pixel(x, y);
    if (p[3] == 1 && (p[0] > 0.1f || p[2] > 0.1f) && p[1] == 0) {
      if (bar_top < 0) bar_top = y;
      bar_bottom = y;
    }
  }
  ASSERT_GE(bar_top, 0);
  EXPECT_NEAR(bar_bottom - bar_top + 1, 512 / 3, 2);
  EXPECT_GT(bar_top, 256);                          // the lower half
  EXPECT_GT(image.pixel(x, bar_bottom)[0], 0.95f);  // red at the bottom (lo)
  EXPECT_GT(image.pixel(x, bar_top)[2], 0.95f);     // blue at the top (hi)
  int white = 0, left_half = 0, above = 0;
  for (int y = 0; y < 512; ++y)
    for (int xx = 0; xx < 512; ++xx) {
      const float* p = image.pixel(xx, y);
      if (p[3] == 0) continue;
      left_half += xx < 256;
      const bool is_white = p[0] == 1 && p[1] == 1 && p[2] == 1;
      white += is_white;
      above += is_white && y < bar_top - 2;
    }
  EXPECT_EQ(left_half, 0);
  EXPECT_GT(white, 200);  // labels "300", "320", ... "400" and the title
  EXPECT_GT(above, 40);   // the title above the bar
  // The same pixels every time; black text on a light background.
  Image again(512, 512);
  draw_legend(again, legend);
  EXPECT_EQ(again.rgba, image.rgba);
  Legend light = legend;
  light.background = {1, 1, 1};
  Image on_white(512, 512);
  draw_legend(on_white, light);
  int black = 0;
  for (size_t i = 0; i < on_white.rgba.size(); i += 4)
    black += on_white.rgba[i + 3] == 1 &&
             on_white.rgba[i] + on_white.rgba[i + 1] + on_white.rgba[i + 2] == 0;
  EXPECT_GT(black, 200);
  // Tiny images: drawn within them, nothing outside.
  Image tiny(20, 12);
  draw_legend(tiny, legend);
}

TEST(Legend, RenderDrawsItOnlyWhenAsked) {
  const std::string dir = test::temp_dir("legend-cli");
  const std::string common = "render --scene cube:4 --backend cpu --size 256 --quiet --out ";
  ASSERT_EQ(test::run_pray(common + dir + "/plain.exr").exit_code, 0);
  ASSERT_EQ(test::run_pray(common + dir + "/legend.exr --legend").exit_code, 0);
  const Image plain = read_image(dir + "/plain.exr"), legend = read_image(dir + "/legend.exr");
  int differ = 0, left = 0;
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x) {
      bool d = false;
      for (int c = 0; c < 4; ++c) d = d || plain.pixel(x, y)[c] != legend.pixel(x, y)[c];
      differ += d;
      left += d && x < 128;
    }
  EXPECT_GT(differ, 100);
  EXPECT_EQ(left, 0);
}

}  // namespace
}  // namespace pray
