// tests/unit/cli_options_test.cpp — `pray render`'s options as CLI11 reads
// them (app/main.cpp): each option's value parsed by its choice table or
// parser, with that one line on a bad value.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "app/render_options.h"
#include "test_support.h"

namespace pray {
namespace {

using test::run_pray;

TEST(CliOptions, ABadChoiceNamesTheOptionAndItsChoices) {
  const struct {
    const char* args;
    std::string line;
  } cases[] = {
      {"--backend vulkan",
       "pray: error: --backend: 'vulkan' is not auto, opencl, cpu or reference"},
      {"--assign lpt", "pray: error: --assign: 'lpt' is not makespan or random"},
      {"--estimate next", "pray: error: --estimate: 'next' is not warp or last"},
      {"--cull maybe", "pray: error: --cull: 'maybe' is not on or off"},
      {"--traversal walk", "pray: error: --traversal: 'walk' is not watertight or plane"},
      {"--tiles regular:x", "pray: error: --tiles: 'x' is not an integer"},
      {"--size 12x", "pray: error: --size: '12x' is not N or WxH"},
      {"--background 2,0,0", "pray: error: --background: components must lie in [0, 1]"},
  };
  for (const auto& c : cases) {
    const auto r = run_pray(std::string("render --scene cube:4 --quiet ") + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << ": " << r.err;
    EXPECT_EQ(r.err, c.line + "\n") << c.args;
  }
}

TEST(CliOptions, TheSizeIsGivenOnce) {
  // --size N is both sides: with --width or --height as well, one of them
  // would be dropped unsaid
  for (const char* args : {"--size 32 --width 16", "--height 16 --size 32"}) {
    const auto r = run_pray(std::string("render --scene cube:4 --backend cpu --quiet ") + args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find("excludes"), std::string::npos) << args << ": " << r.err;
  }
}

TEST(CliOptions, ValuesReachTheRunAsGiven) {
  const std::string dir = test::temp_dir("cli-options");
  const auto r = run_pray(
      "render --scene cube:4 --backend cpu --quiet --width 24 --height 16 --rotate 10,20,30 "
      "--tiles regular:3 --assign random --projection tiles --cost path --estimate last "
      "--cull off --integrator linear:3 --tolerance 0.01 --traversal plane --background "
      "0.5,0.25,0 --device-weights measured --range 0,2 --stats " +
      dir + "/s.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto config = nlohmann::json::parse(test::read_file(dir + "/s.json"))["config"];
  EXPECT_EQ(config["width"], 24);
  EXPECT_EQ(config["height"], 16);
  EXPECT_EQ(config["rotate"], nlohmann::json({10.0, 20.0, 30.0}));
  EXPECT_EQ(config["tiles"], "regular:3");
  EXPECT_EQ(config["assign"], "random");
  EXPECT_EQ(config["projection"], "tiles");
  EXPECT_EQ(config["cost"], "path");
  EXPECT_EQ(config["estimate"], "last");
  EXPECT_EQ(config["cull"], "off");
  EXPECT_EQ(config["integrator"], "linear:3");
  EXPECT_EQ(config["tolerance"], 0.01);
  EXPECT_EQ(config["traversal"], "plane");
  EXPECT_EQ(config["background"], nlohmann::json({0.5, 0.25, 0.0}));
  EXPECT_EQ(config["device_weights"], "measured");
  EXPECT_EQ(config["range"], nlohmann::json({0.0, 2.0}));
}

}  // namespace
}  // namespace pray
