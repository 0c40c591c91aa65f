// tests/unit/renderer_test.cpp — the library entry (app/renderer.h): a
// caller's built mesh renders, through the same frame loop, the frames
// `pray render` writes.
#include "app/renderer.h"

#include <gtest/gtest.h>

#include "io/image.h"
#include "mesh/scenes.h"
#include "test_support.h"

namespace pray {
namespace {

RenderOptions animation() {
  RenderOptions o;
  o.width = 40;
  o.height = 32;
  o.frames = 3;
  o.stride = 15;
  o.pipeline = true;
  o.virtual_devices = 8;  // the warped estimate plans every frame after the first
  o.backend = BackendChoice::Cpu;
  o.devices = 2;
  o.quiet = true;
  return o;
}

std::vector<Image> render_all(Renderer& renderer, std::vector<FrameStats>* stats = nullptr) {
  std::vector<Image> images;
  std::vector<FrameStats> s = renderer.render([&](const Image& image, const FrameStats& frame) {
    EXPECT_EQ(frame.index, int(images.size()));
    images.push_back(image);
  });
  if (stats) *stats = std::move(s);
  return images;
}

TEST(Renderer, ACallersMeshRendersTheFramesOfTheCommandLine) {
  const std::string dir = test::temp_dir("renderer-cli");
  const auto ok = test::run_pray(
      "render --scene cube:8 --width 40 --height 32 --frames 3 --stride 15 --pipeline "
      "--virtual-devices 8 --backend cpu --devices 2 --quiet --out " +
      dir + "/f_%d.exr");
  ASSERT_EQ(ok.exit_code, 0) << ok.err;

  Renderer renderer(build_mesh(make_scene("cube:8")), animation());
  const std::vector<Image> images = render_all(renderer);
  ASSERT_EQ(images.size(), 3u);
  for (int f = 0; f < 3; ++f) {
    const Image written = read_image(dir + "/f_" + std::to_string(f) + ".exr");
    ASSERT_EQ(written.width, 40);
    ASSERT_EQ(written.height, 32);
    EXPECT_EQ(written.rgba, images[size_t(f)].rgba) << "frame " << f;
  }
}

TEST(Renderer, EveryRenderStartsTheAnimationAfresh) {
  Renderer renderer(build_mesh(make_scene("shell:8")), animation());
  std::vector<FrameStats> first, second;
  const std::vector<Image> a = render_all(renderer, &first);
  const std::vector<Image> b = render_all(renderer, &second);
  ASSERT_EQ(a.size(), b.size());
  for (size_t f = 0; f < a.size(); ++f) {
    EXPECT_EQ(a[f].rgba, b[f].rgba) << "frame " << f;
    // the same plans: frame 0 from no estimate, the others from the same costs
    EXPECT_EQ(first[f].plan.tiles, second[f].plan.tiles) << "frame " << f;
    EXPECT_EQ(first[f].seen.measured_costs, second[f].seen.measured_costs) << "frame " << f;
  }
  EXPECT_TRUE(first[1].seen.estimate_error.has_value());
  EXPECT_EQ(renderer.stats_json(first)["frames"].size(), 3u);
}

TEST(Renderer, RefusesBadOptionsBeforeAnyWork) {
  RenderOptions o = animation();
  o.frames = 0;
  EXPECT_THROW(Renderer(build_mesh(make_scene("cube:4")), o), InputError);
  o = animation();
  o.device_weights = DeviceWeighting::Given;
  o.given_weights = {1, 2, 3};  // three speeds for two devices
  EXPECT_THROW(Renderer(build_mesh(make_scene("cube:4")), o), InputError);
}

}  // namespace
}  // namespace pray
