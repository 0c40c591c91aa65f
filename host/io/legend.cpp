#include "io/legend.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pray {
namespace {

using Colour = std::array<float, 3>;

void put(Image& image, int x, int y, const Colour& c) {
  if (x < 0 || y < 0 || x >= image.width || y >= image.height) return;
  float* p = image.pixel(x, y);
  p[0] = c[0], p[1] = c[1], p[2] = c[2], p[3] = 1;
}

void fill(Image& image, int x0, int y0, int x1, int y1, const Colour& c) {
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) put(image, x, y, c);
}

// The text's pixels at `scale` from (x, y), its top left corner.
void text_pixels(Image& image, const std::string& text, int x, int y, int scale, const Colour& c,
                 int dx = 0, int dy = 0) {
  for (size_t i = 0; i < text.size(); ++i) {
    const int code = static_cast<unsigned char>(text[i]);
    const uint8_t* rows = kLegendFont[code >= 32 && code <= 126 ? code - 32 : '?' - 32];
    const int gx = x + int(i) * kGlyphWidth * scale;
    for (int r = 0; r < kGlyphHeight; ++r)
      for (int col = 0; col < kGlyphWidth; ++col)
        if (rows[r] & (1 << (kGlyphWidth - 1 - col)))
          fill(image, gx + col * scale + dx, y + r * scale + dy, gx + (col + 1) * scale + dx,
               y + (r + 1) * scale + dy, c);
  }
}

// Text with a one-pixel outline in the other colour, readable over the
// volume as over the background.
void text(Image& image, const std::string& s, int x, int y, int scale, const Colour& ink,
          const Colour& outline) {
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      if (dx || dy) text_pixels(image, s, x, y, scale, outline, dx, dy);
  text_pixels(image, s, x, y, scale, ink);
}

int text_width(const std::string& s, int scale) {
  return int(s.size()) * kGlyphWidth * scale;
}

}  // namespace

std::string legend_label(double value, bool end) {
  char buf[32];
  std::snprintf(buf, sizeof buf, end ? "%.4g" : "%.3g", value == 0 ? 0.0 : value);
  return buf;
}

std::vector<double> legend_ticks(double lo, double hi, int inner) {
  std::vector<double> ticks{lo};
  const double range = hi - lo;
  if (range > 0 && std::isfinite(range) && inner > 0) {
    // The smallest 1, 2 or 5 x 10^k step giving at most `inner` ticks inside.
    const double raw = range / (inner + 1);
    const double decade = std::pow(10.0, std::floor(std::log10(raw)));
    double step = decade * 10;
    for (const double m : {1.0, 2.0, 5.0, 10.0})
      if (m * decade >= raw) {
        step = m * decade;
        break;
      }
    for (double k = std::ceil(lo / step);; k += 1) {
      const double v = k * step;
      if (v >= hi - 0.15 * range) break;
      if (v > lo + 0.15 * range) ticks.push_back(std::fabs(v) < step * 1e-9 ? 0.0 : v);
    }
  }
  ticks.push_back(hi);
  return ticks;
}

void draw_legend(Image& image, const Legend& legend) {
  const int w = image.width, h = image.height;
  if (w <= 0 || h <= 0 || legend.colours.empty()) return;
  const int side = std::min(w, h);
  const int scale = std::max(1, side / 512);
  const bool dark = 0.2126f * legend.background[0] + 0.7152f * legend.background[1] +
                        0.0722f * legend.background[2] <
                    0.5f;
  const Colour ink = dark ? Colour{1, 1, 1} : Colour{0, 0, 0};
  const Colour outline = dark ? Colour{0, 0, 0} : Colour{1, 1, 1};
  // ParaView's defaults: the lower right corner, a third of the height, 16
  // pixels thick.
  const int margin = std::max(2, side / 50);
  const int thickness = std::max(4, std::min(16 * scale, side / 16));
  const int length = std::max(8, h / 3);
  const int x1 = w - margin, x0 = x1 - thickness;
  const int bottom = h - margin - kGlyphHeight * scale / 2, top = bottom - length;
  const int n = int(legend.colours.size());
  for (int y = top; y < bottom; ++y) {
    const double t = double(bottom - 1 - y) / std::max(1, length - 1);  // 0 at the bottom
    const Colour& c = legend.colours[size_t(std::clamp(int(std::lround(t * (n - 1))), 0, n - 1))];
    fill(image, x0, y, x1, y + 1, c);
  }
  // A frame in the text's colour, and a tick and a label at each value.
  fill(image, x0 - 1, top - 1, x1 + 1, top, ink);
  fill(image, x0 - 1, bottom, x1 + 1, bottom + 1, ink);
  fill(image, x0 - 1, top, x0, bottom, ink);
  fill(image, x1, top, x1 + 1, bottom, ink);
  const std::vector<double> ticks = legend_ticks(legend.lo, legend.hi);
  const double range = legend.hi - legend.lo;
  for (size_t k = 0; k < ticks.size(); ++k) {
    const bool end = k == 0 || k + 1 == ticks.size();
    const double t =
        range > 0 ? (ticks[k] - legend.lo) / range : double(k) / double(ticks.size() - 1);
    const int y = bottom - 1 - int(std::lround(t * (length - 1)));
    const int tick = 4 * scale;
    fill(image, x0 - 1 - tick, y, x0 - 1, y + 1, ink);
    const std::string label = legend_label(ticks[k], end);
    text(image, label, x0 - 2 - tick - 2 * scale - text_width(label, scale),
         y - (kGlyphHeight * scale) / 2, scale, ink, outline);
  }
  // The title above the bar, its right end at the bar's.
  if (!legend.title.empty())
    text(image, legend.title, x1 - text_width(legend.title, scale),
         top - 1 - (kGlyphHeight + 4) * scale, scale, ink, outline);
}

}  // namespace pray
