// Boundary face projection (host/render/projection, kernels/shared): every
// pixel the entry test accepts lies in the face's row span.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "util/kernel_math.h"

namespace pray {
namespace {

// The projection tests only the pixels of each row's span (pray_face_row_span):
// every pixel centre the entry test accepts must lie in it, for faces of any
// shape and scale, centres exactly on edges and vertices, faces seen edge-on.
template <class Real>
void row_span_holds_every_entered_pixel() {
  using Km = KernelMath<Real>;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0, 1);
  const PrayTet tet{{0, 1, 2, 3}, {-1, -1, -1, -1}};
  int64_t entered = 0, spanned = 0, boxed = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    // screen positions: random, on the pixel-centre grid (ties), collinear
    // (edge-on), or a sliver; offsets from tiny to huge
    const double scale = std::pow(10.0, -2 + 5 * u(rng)), off = 4000 * u(rng);
    std::vector<Real> sv(16);
    for (int v = 0; v < 4; ++v) {
      double x = off + scale * u(rng), y = off + scale * u(rng);
      if (trial % 4 == 1) x = std::floor(x) + 0.5, y = std::floor(y) + 0.5;  // on centres
      if (trial % 4 == 2 && v == 2) {  // vertex 2 on the line of 0 and 1: edge-on faces
        const double t = u(rng);
        x = double(sv[0]) + t * (double(sv[4]) - double(sv[0]));
        y = double(sv[1]) + t * (double(sv[5]) - double(sv[1]));
      }
      if (trial % 4 == 3 && v == 3) x = double(sv[0]) + 1e-4 * scale, y = double(sv[1]);  // sliver
      sv[4 * size_t(v)] = Real(x), sv[4 * size_t(v) + 1] = Real(y);
      sv[4 * size_t(v) + 2] = Real(u(rng)), sv[4 * size_t(v) + 3] = Real(u(rng));
    }
    for (int f = 0; f < 4; ++f) {
      Real fx[3], fy[3];
      Km::face_screen(&tet, sv.data(), f, fx, fy);
      const double x0 = std::min({double(fx[0]), double(fx[1]), double(fx[2])}) - 2;
      const double x1 = std::max({double(fx[0]), double(fx[1]), double(fx[2])}) + 2;
      const double y0 = std::min({double(fy[0]), double(fy[1]), double(fy[2])}) - 2;
      const double y1 = std::max({double(fy[0]), double(fy[1]), double(fy[2])}) + 2;
      if ((x1 - x0) * (y1 - y0) > 4e4) continue;  // keep the pixel loop small
      for (double py = std::floor(y0) + 0.5; py <= y1; ++py) {
        int c0 = 0, c1 = -1;
        const bool span = Km::row_span(fx, fy, Real(py), &c0, &c1);
        for (double px = std::floor(x0) + 0.5; px <= x1; ++px) {
          typename Km::Ray ray;
          if (!Km::enter(&ray, &tet, sv.data(), f, Real(px), Real(py))) continue;
          ++entered;
          const int col = int(px - 0.5);
          ASSERT_TRUE(span && c0 <= col && col <= c1)
              << "trial " << trial << " face " << f << " pixel (" << px << ", " << py
              << ") entered outside the span [" << c0 << ", " << c1 << "]";
        }
        const int b0 = int(std::floor(x0)), b1 = int(x1 - 0.5);  // the box's columns
        boxed += b1 - b0 + 1;
        if (span) spanned += std::max(0, std::min(b1, c1) - std::max(b0, c0) + 1);
      }
    }
  }
  EXPECT_GT(entered, 100000);                       // the test saw many entered pixels
  EXPECT_LT(double(spanned), 0.6 * double(boxed));  // and the spans leave out most of the box
}

TEST(Projection, RowSpanHoldsEveryEnteredPixelFloat) {
  row_span_holds_every_entered_pixel<float>();
}
TEST(Projection, RowSpanHoldsEveryEnteredPixelDouble) {
  row_span_holds_every_entered_pixel<double>();
}

}  // namespace
}  // namespace pray
