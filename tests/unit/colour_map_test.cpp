// Colour maps as ParaView defines them (optics/colour_maps.h) and the
// transfer functions made of them (optics/transfer_function.h): presets by
// forgiving names, each colour space against ParaView's own evaluation
// (tests/unit/data/paraview_colour_samples.json, written by
// tools/paraview_colour_maps.py with ParaView 5.11), ParaView's JSON.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "optics/colour_maps.h"
#include "optics/transfer_function.h"
#include "test_support.h"
#include "util/error.h"

namespace pray {
namespace {

nlohmann::json paraview_samples() {
  const char* dir = std::getenv("PRAY_SOURCE_DIR");
  const std::string text = test::read_file(std::string(dir ? dir : ".") +
                                           "/tests/unit/data/paraview_colour_samples.json");
  return nlohmann::json::parse(text);
}

TEST(ColourMaps, ParaViewsPresetsAreFoundByForgivingNames) {
  const std::pair<const char*, const char*> names[] = {
      {"Cool to Warm", "Cool to Warm"},
      {"cool to warm", "Cool to Warm"},
      {"CoolToWarm", "Cool to Warm"},
      {"Cool-to-Warm", "Cool to Warm"},
      {"COOL_TO_WARM", "Cool to Warm"},
      {"coolwarm", "Cool to Warm"},
      {"viridis", "Viridis (matplotlib)"},
      {"Viridis (matplotlib)", "Viridis (matplotlib)"},
      {"inferno", "Inferno (matplotlib)"},
      {"Plasma", "Plasma (matplotlib)"},
      {"magma", "Magma (matplotlib)"},
      {"jet", "Jet"},
      {"Rainbow Uniform", "Rainbow Uniform"},
      {"rainbow-uniform", "Rainbow Uniform"},
      {"Black-Body", "Black-Body Radiation"},
      {"black body radiation", "Black-Body Radiation"},
      {"Grayscale", "Grayscale"},
      {"greyscale", "Grayscale"},
      {"X Ray", "X Ray"},
      {"turbo", "Turbo"},
  };
  for (const auto& [asked, found] : names) {
    const ColourMapData* m = find_paraview_colour_map(asked);
    ASSERT_NE(m, nullptr) << asked;
    EXPECT_STREQ(m->name, found) << asked;
    EXPECT_TRUE(is_transfer_function_preset(asked)) << asked;
  }
  EXPECT_EQ(find_paraview_colour_map("no such map"), nullptr);
  // pray's own keep their names; paths are files, whatever they spell.
  for (const char* own : {"grey", "rainbow", "fire", "bands"})
    EXPECT_TRUE(is_transfer_function_preset(own)) << own;
  for (const char* file : {"maps/jet", "jet.json", "viridis.tf", "./viridis"})
    EXPECT_FALSE(is_transfer_function_preset(file)) << file;
}

// Every preset in every colour space (RGB, HSV, Lab, Diverging) against
// ParaView's vtkColorTransferFunction, and the transfer function made of it
// (reduced to at most 256 RGB points) within half an 8-bit step.
TEST(ColourMaps, EachPresetMatchesParaViewsOwnEvaluation) {
  const nlohmann::json ref = paraview_samples();
  const std::vector<double> s = ref["s"].get<std::vector<double>>();
  int checked = 0;
  for (const auto& [name, values] : ref["maps"].items()) {
    const ColourMapData* data = find_paraview_colour_map(name);
    ASSERT_NE(data, nullptr) << name;
    const ColourMap map = colour_map_of(*data);
    const TransferFunction tf = load_transfer_function(name);
    ASSERT_LE(tf.size(), kMaxTransferPoints) << name;
    ASSERT_GE(tf.size(), 2) << name;
    EXPECT_EQ(tf.points.front().s, 0.0) << name;
    EXPECT_EQ(tf.points.back().s, 1.0) << name;
    for (size_t i = 1; i < tf.points.size(); ++i) ASSERT_GT(tf.points[i].s, tf.points[i - 1].s);
    for (size_t k = 0; k < s.size(); ++k) {
      const Rgb exact = map.at(s[k]), table = tf.colour_at(s[k]);
      for (size_t c = 0; c < 3; ++c) {
        const double want = values[k][c].get<double>();
        EXPECT_NEAR(exact[c], want, 2e-5) << name << " at " << s[k] << " channel " << c;
        EXPECT_NEAR(table[c], want, 1.0 / 512 + 2e-5) << name << " at " << s[k];
      }
    }
    // ParaView's default opacity: a ramp from 0 at the bottom of the range.
    for (const auto& p : tf.points) EXPECT_NEAR(p.a, kColourMapRampTop * p.s, 1e-3) << name;
    ++checked;
  }
  EXPECT_GE(checked, 20);
  for (const char* needed :
       {"Cool to Warm", "Viridis (matplotlib)", "Inferno (matplotlib)", "Plasma (matplotlib)",
        "Jet", "Rainbow Uniform", "Black-Body Radiation", "Grayscale"})
    EXPECT_TRUE(ref["maps"].contains(needed)) << needed;
}

TEST(ColourMaps, OpacityNodesFollowVtkPiecewiseFunction) {
  const nlohmann::json ref = paraview_samples()["opacity"];
  std::vector<OpacityNode> nodes;
  for (const auto& n : ref["nodes"])
    nodes.push_back(
        {n[0].get<double>(), n[1].get<double>(), n[2].get<double>(), n[3].get<double>()});
  const auto values = ref["values"].get<std::vector<double>>();
  for (size_t k = 0; k < values.size(); ++k)
    EXPECT_NEAR(opacity_at(nodes, double(k) / 40), values[k], 2e-6) << k;
}

// ParaView's Export Preset: a list with one object, RGBPoints and opacity
// Points in data units.
const char* kExported = R"([{
  "ColorSpace" : "RGB",
  "Name" : "exported",
  "Points" : [10, 0, 0.5, 0, 15, 0.25, 0.5, 0, 20, 1, 0.5, 0],
  "RGBPoints" : [10, 0, 0, 1, 15, 0, 1, 0, 20, 1, 0, 0]
}])";

TEST(ColourMaps, ParaViewJsonPlacesItsPointsInDataUnits) {
  const std::string dir = test::temp_dir("tf-json");
  const std::string path = test::write_file(dir + "/map.json", kExported);
  // Over the field's range 10..20: the points at s 0, 0.5, 1, linear between,
  // the opacity per unit distance as given.
  const TransferFunction tf = load_transfer_function(path, 10, 20);
  ASSERT_EQ(tf.size(), 3);
  EXPECT_DOUBLE_EQ(tf.points[1].s, 0.5);
  EXPECT_DOUBLE_EQ(tf.points[1].g, 1.0);
  EXPECT_DOUBLE_EQ(tf.points[1].a, 0.25);
  EXPECT_DOUBLE_EQ(tf.points[2].a, 1.0);
  // Over 0..40 (--range): the map covers s 0.25..0.75, its ends held outside.
  const TransferFunction wide = load_transfer_function(path, 0, 40);
  ASSERT_EQ(wide.size(), 5);
  EXPECT_DOUBLE_EQ(wide.points[1].s, 0.25);
  EXPECT_DOUBLE_EQ(wide.points[0].b, 1.0);
  EXPECT_DOUBLE_EQ(wide.points[0].a, 0.0);
  EXPECT_DOUBLE_EQ(wide.points[4].r, 1.0);
  EXPECT_DOUBLE_EQ(wide.points[4].a, 1.0);
  // Over 15..20: cut at 15, where the colour is green.
  const TransferFunction cut = load_transfer_function(path, 15, 20);
  ASSERT_EQ(cut.size(), 2);
  EXPECT_DOUBLE_EQ(cut.points[0].g, 1.0);
  EXPECT_DOUBLE_EQ(cut.points[0].a, 0.25);
  // Without opacity Points: ParaView's default ramp over the range.
  const std::string colours = test::write_file(
      dir + "/colours.json", R"({"ColorSpace": "Diverging", "RGBPoints": [0, 0.23, 0.3, 0.75,
                                  1, 0.71, 0.02, 0.15]})");
  const TransferFunction ramp = load_transfer_function(colours, 0, 1);
  EXPECT_DOUBLE_EQ(ramp.points.front().a, 0.0);
  EXPECT_DOUBLE_EQ(ramp.points.back().a, kColourMapRampTop);
  EXPECT_GT(ramp.size(), 2);  // the Diverging path, sampled
}

TEST(ColourMaps, BadJsonIsOneLineNamingTheProblem) {
  const std::string dir = test::temp_dir("tf-json-bad");
  const std::pair<const char*, const char*> bad[] = {
      {"[", "not JSON"},
      {"[]", "empty list"},
      {R"({"Points": [0, 0, 0.5, 0]})", "RGBPoints"},
      {R"({"IndexedColors": [1, 0, 0]})", "categorical"},
      {R"({"RGBPoints": [0, 0, 0, 0, 1]})", "4 per point"},
      {R"({"RGBPoints": [0, 0, 0, 2]})", "colour must lie in [0, 1]"},
      {R"({"RGBPoints": [1, 0, 0, 0, 0, 1, 1, 1]})", "must not decrease"},
      {R"({"RGBPoints": [0, 0, 0, 0, 0, 1, 1, 1, 0, 1, 0, 1]})", "nor repeat twice"},
      {R"({"RGBPoints": [0, 0, 0, "x"]})", "not a number"},
      {R"({"RGBPoints": [0, 0, 0, 0], "ColorSpace": "Step"})", "ColorSpace"},
      {R"({"RGBPoints": [0, 0, 0, 0], "Points": [0, 2, 0.5, 0]})", "opacity must lie"},
      {R"({"RGBPoints": [0, 0, 0, 0], "Points": [0, 1, 0, 0]})", "midpoint"},
  };
  for (const auto& [text, phrase] : bad) {
    const std::string path = test::write_file(dir + "/bad.json", text);
    try {
      load_transfer_function(path);
      ADD_FAILURE() << text;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(phrase), std::string::npos) << what;
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
}

}  // namespace
}  // namespace pray
