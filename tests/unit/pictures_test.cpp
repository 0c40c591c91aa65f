// What a ParaView user sees of `pray render`: the picture does not depend on
// the mesh's units (the opacity unit distance), geometry without a field
// shows, vectors render by magnitude or component, a ParaView colour-map
// JSON renders (docs/cli.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "io/image.h"
#include "test_support.h"
#include "vtu_fixture.h"

namespace pray {
namespace {

using test::run_pray;

// A 4 x 4 x 4 box of hexahedra (f = x + 2y + 3z), its points times `scale`.
std::string box_vtk(double scale) {
  test::VtuGrid g = test::box_grid(4, test::BoxCells::Hexahedra);
  for (double& p : g.points) p *= scale;
  return test::legacy_vtk_text(g);
}

double covered(const Image& image) {
  double alpha = 0;
  for (size_t i = 3; i < image.rgba.size(); i += 4) alpha += image.rgba[i];
  return alpha / double(image.width * image.height);
}

const std::string kCommon = " --backend cpu --size 64 --rotate 20,30,0 --quiet";

// The same box in metres and in decimetres (x 10), seen by the same camera
// in its units, renders the same picture: the default opacity unit
// distance grows with the mesh (ParaView's diagonal / cube root of the
// cells); with a unit of 1 world length for both, the larger box is far
// more opaque.  (The fitted view rounds its pixels per world unit to 4
// significant bits, so it frames the two boxes a few per cent apart.)
TEST(Pictures, ScalingAMeshTenfoldKeepsItsPicture) {
  const std::string dir = test::temp_dir("pictures-scale");
  const std::string small = test::write_file(dir + "/box.vtk", box_vtk(1));
  const std::string large = test::write_file(dir + "/box10.vtk", box_vtk(10));
  const std::string view =
      " --backend cpu --size 64 --quiet --camera-position 12,9,16 "
      "--camera-focal-point 2,2,2 --camera-parallel-scale 4";
  const std::string view10 =
      " --backend cpu --size 64 --quiet --camera-position 120,90,160 "
      "--camera-focal-point 20,20,20 --camera-parallel-scale 40";
  const auto both = [&](const std::string& options) {
    EXPECT_EQ(
        run_pray("render --mesh " + small + options + view + " --out " + dir + "/a.exr").exit_code,
        0);
    EXPECT_EQ(run_pray("render --mesh " + large + options + view10 + " --out " + dir + "/b.exr")
                  .exit_code,
              0);
    const Image a = read_image(dir + "/a.exr");
    EXPECT_GT(covered(a), 0.05);
    return compare_images(a, read_image(dir + "/b.exr"));
  };
  for (const char* tf : {"", " --tf rainbow", " --tf viridis --density 3"}) {
    SCOPED_TRACE(tf);
    const ImageDiff d = both(tf);
    EXPECT_GT(d.psnr, 100.0) << "rmse " << d.rmse;
    EXPECT_LT(d.max_abs, 1e-5);
  }
  // A fixed unit: the box ten times larger absorbs ten times as much.
  EXPECT_LT(both(" --opacity-unit-distance 1").psnr, 30.0);
}

// --opacity-unit-distance D divides the extinction by D, --density K
// multiplies it: a unit twice the default is density 0.5, bit for bit.
TEST(Pictures, OpacityUnitDistanceAndDensityAreOneScale) {
  const std::string dir = test::temp_dir("pictures-unit");
  const std::string box = test::write_file(dir + "/box.vtk", box_vtk(1));
  const auto r = run_pray("render --mesh " + box + kCommon + " --stats " + dir + "/s.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const double unit =
      nlohmann::json::parse(test::read_file(dir + "/s.json"))["config"]["opacity_unit_distance"]
          .get<double>();
  // ParaView's default: the diagonal (4 sqrt 3) over the cube root of the
  // cells (64 hexahedra, 6 tetrahedra each).
  EXPECT_NEAR(unit, 4 * std::sqrt(3.0) / std::cbrt(64.0 * 6), 1e-12);
  char twice[40];
  std::snprintf(twice, sizeof twice, "%.17g", 2 * unit);
  ASSERT_EQ(run_pray("render --mesh " + box + " --opacity-unit-distance " + twice + kCommon +
                     " --out " + dir + "/u.exr")
                .exit_code,
            0);
  ASSERT_EQ(
      run_pray("render --mesh " + box + " --density 0.5" + kCommon + " --out " + dir + "/d.exr")
          .exit_code,
      0);
  EXPECT_EQ(read_image(dir + "/u.exr").rgba, read_image(dir + "/d.exr").rgba);
  const auto bad = run_pray("render --mesh " + box + " --opacity-unit-distance -1" + kCommon);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--opacity-unit-distance"), std::string::npos) << bad.err;
}

// A TetGen mesh without attributes and a .vtk whose field is zero
// everywhere render visibly, with a note saying so.
TEST(Pictures, GeometryWithoutAFieldShowsWithANote) {
  const std::string dir = test::temp_dir("pictures-nofield");
  test::write_file(dir + "/tet.node", "5 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n5 1 1 1\n");
  const std::string ele = test::write_file(dir + "/tet.ele", "2 4 0\n1 1 2 3 4\n2 2 3 4 5\n");
  auto r =
      run_pray("render --mesh " + ele + " --backend cpu --size 64 --out " + dir + "/tetgen.exr");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("no scalar (the nodes have no attribute): rendering the geometry with a "
                       "constant scalar"),
            std::string::npos)
      << r.err;
  EXPECT_GT(covered(read_image(dir + "/tetgen.exr")), 0.01);

  test::VtuGrid g = test::box_grid(2, test::BoxCells::Hexahedra);
  g.point_data = {{"zero", "Float32", 1, std::vector<double>(g.points.size() / 3, 0.0)}};
  const std::string zero = test::write_file(dir + "/zero.vtk", test::legacy_vtk_text(g));
  r = run_pray("render --mesh " + zero + " --backend cpu --size 64 --out " + dir + "/zero.exr");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("field 'zero' is constant (0): rendering it at the middle of the transfer "
                       "function"),
            std::string::npos)
      << r.err;
  EXPECT_GT(covered(read_image(dir + "/zero.exr")), 0.05);
  // --range places the constant: at the bottom of the default map the
  // opacity ramp is 0, nothing shows.
  ASSERT_EQ(
      run_pray("render --mesh " + zero + " --range 0,1" + kCommon + " --out " + dir + "/bottom.exr")
          .exit_code,
      0);
  EXPECT_EQ(covered(read_image(dir + "/bottom.exr")), 0.0);
}

// A colour map exported from ParaView renders, its points in data units.
TEST(Pictures, AParaViewColourMapJsonRenders) {
  const std::string dir = test::temp_dir("pictures-json");
  const std::string box = test::write_file(dir + "/box.vtk", box_vtk(1));
  // f = x + 2y + 3z over [0, 24]; opaque red above 12, nothing below.
  const std::string map = test::write_file(dir + "/map.json", R"([{
    "ColorSpace": "RGB", "Name": "red above 12",
    "RGBPoints": [0, 1, 0, 0, 24, 1, 0, 0],
    "Points": [0, 0, 0.5, 0, 12, 0, 0.5, 0, 12.001, 1, 0.5, 0, 24, 1, 0.5, 0]}])");
  const auto r =
      run_pray("render --mesh " + box + " --tf " + map + kCommon + " --out " + dir + "/red.exr");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Image red = read_image(dir + "/red.exr");
  double g = 0, b = 0, rr = 0;
  for (size_t i = 0; i < red.rgba.size(); i += 4)
    rr += red.rgba[i], g += red.rgba[i + 1], b += red.rgba[i + 2];
  EXPECT_GT(rr, 1.0);
  EXPECT_EQ(g + b, 0.0);
  // The same map over --range 100,200 lies below the range: all opaque red.
  const auto shifted = run_pray("render --mesh " + box + " --tf " + map + " --range 100,200" +
                                kCommon + " --out " + dir + "/shifted.exr");
  ASSERT_EQ(shifted.exit_code, 0) << shifted.err;
  EXPECT_GT(covered(read_image(dir + "/shifted.exr")), covered(red));
}

}  // namespace
}  // namespace pray
