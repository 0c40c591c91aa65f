// tests/unit/field_render_test.cpp — what users' files render as: boxes of
// wedges, pyramids and mixed cells against the same box of hexahedra (a
// linear field cannot depend on the cells), cell data constant per cell
// against the reference backend, --range, and one mesh as .vtk and .vtu.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "mesh/loaders.h"
#include "render/frame_context.h"
#include "render/single_frame.h"
#include "test_support.h"
#include "vtu_fixture.h"

namespace pray {
namespace {

const std::string& scratch() {
  static const std::string dir = test::temp_dir("field-render");
  return dir;
}

std::string write(const std::string& name, const std::string& text) {
  return test::write_file(scratch() + "/" + name, text);
}

std::string sample(const std::string& name) {
  const char* root = std::getenv("PRAY_SOURCE_DIR");
  return std::string(root ? root : ".") + "/datasets/samples/" + name;
}

FrameResult render(Backend& b, const TetMesh& mesh, ViewAngles a, double density) {
  FrameSpec spec;
  spec.angles = a;
  spec.width = spec.height = 64;
  spec.tiles = 2;
  spec.density = density;
  return render_frame(b, mesh, spec);
}

double rmse(const Image& a, const Image& b) {
  double sum = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i) sum += std::pow(double(a.rgba[i]) - b.rgba[i], 2);
  return std::sqrt(sum / double(a.rgba.size()));
}

TetMesh box(test::BoxCells kind, const FieldRequest& field = {}, bool legacy = false) {
  const test::VtuGrid g = test::box_grid(3, kind);
  test::VtuLayout l;
  l.zlib = true;
  const std::string name = "box" + std::to_string(int(kind)) + (legacy ? ".vtk" : ".vtu");
  return build_mesh(
      load_mesh_file(write(name, legacy ? test::legacy_vtk_text(g) : test::vtu_text(g, l)), field));
}

// f = x + 2y + 3z is linear: every tetrahedral split interpolates it
// exactly, so the picture is that of the hexahedra up to rounding (and the
// walk loses no ray at the splits' faces).  The reference backend
// integrates exactly: the cpu backend's auto integrator would differ by its
// tolerance where the splits cut the rays into other segments.
TEST(MixedCells, BoxesOfWedgesPyramidsAndMixedCellsRenderLikeHexahedra) {
  auto cpu = make_reference_backend(2);
  const TetMesh hexes = box(test::BoxCells::Hexahedra);
  for (const ViewAngles a : {ViewAngles{20, 30, 0}, ViewAngles{0, 0, 0}, ViewAngles{45, 45, 10}}) {
    const FrameResult want = render(*cpu, hexes, a, 0.5);
    for (const auto kind :
         {test::BoxCells::Wedges, test::BoxCells::Pyramids, test::BoxCells::Mixed}) {
      SCOPED_TRACE(std::to_string(int(kind)) + " at " + std::to_string(a.rx) + "," +
                   std::to_string(a.ry));
      for (const bool legacy : {false, true}) {
        const FrameResult got = render(*cpu, box(kind, {}, legacy), a, 0.5);
        EXPECT_EQ(got.counters.lost_rays, 0);
        EXPECT_EQ(got.counters.rays, want.counters.rays);
        EXPECT_LT(rmse(got.buffers.image, want.buffers.image), 2e-5);
      }
    }
  }
}

// Cell data: each cell's segment at its value.  The cpu backend (the
// kernels' maths) against the reference (its own quadrature), and the
// picture is not the point field's: cells show as flat blocks.
TEST(CellData, ConstantPerCellMatchesTheReference) {
  FieldRequest cells;
  cells.name = "id";
  const TetMesh mesh = box(test::BoxCells::Mixed, cells);
  ASSERT_EQ(mesh.tet_scalar.size(), mesh.tets.size());
  auto cpu = make_cpu_backend(2);
  auto ref = make_reference_backend(2);
  for (const ViewAngles a : {ViewAngles{20, 30, 0}, ViewAngles{0, 0, 0}}) {
    const FrameResult c = render(*cpu, mesh, a, 2.0);
    const FrameResult r = render(*ref, mesh, a, 2.0);
    EXPECT_EQ(c.counters.lost_rays, 0);
    EXPECT_GT(c.counters.rays, 1000);
    EXPECT_LT(rmse(c.buffers.image, r.buffers.image), 1e-4);
    cells.cell_to_point = true;
    const FrameResult smooth = render(*cpu, box(test::BoxCells::Mixed, cells), a, 2.0);
    cells.cell_to_point = false;
    EXPECT_GT(rmse(c.buffers.image, smooth.buffers.image), 1e-3);
  }
}

// --cull with cell data: a tet is seen by its own value, and the walked
// sub-mesh keeps the values of the tets it keeps.  A transfer function
// clear below 0.5: the cells below it are left out, the picture stays.
TEST(CellData, CullingTestsEachTetAtItsValue) {
  FieldRequest cells;
  cells.name = "id";
  const TetMesh mesh = box(test::BoxCells::Mixed, cells);
  const std::string tf = write("half.tf", "0 1 0 0 0\n0.5 1 0 0 0\n0.51 0 1 0 2\n1 0 0 1 2\n");
  FrameSettings settings;
  const FrameContext ctx = make_frame_context(mesh, load_transfer_function(tf), settings);
  const std::optional<TetMesh> visible = visible_submesh(mesh, ctx);
  ASSERT_TRUE(visible) << "half the cells are transparent";
  const TetMesh& walked = *visible;
  ASSERT_EQ(walked.tet_scalar.size(), walked.tets.size());
  EXPECT_LT(walked.tets.size(), mesh.tets.size());
  EXPECT_GT(walked.tets.size(), mesh.tets.size() / 4);
  for (const float v : walked.tet_scalar) EXPECT_GE(v, 0.5f);
  auto cpu = make_cpu_backend(2);
  FrameSpec spec;
  spec.angles = {20, 30, 0};
  spec.width = spec.height = 64;
  spec.tf = tf;
  const FrameResult whole = render_frame(*cpu, mesh, spec),
                    culled = render_frame(*cpu, walked, spec);
  EXPECT_EQ(culled.counters.lost_rays, 0);
  EXPECT_LT(culled.counters.steps, whole.counters.steps);
  EXPECT_LT(rmse(culled.buffers.image, whole.buffers.image), 1e-6);
}

// A cell field whose cells hold one value renders as the point field of
// that value: constant segments are constant segments either way.
TEST(CellData, AUniformCellFieldRendersAsTheSameUniformPointField) {
  test::VtuGrid g = test::box_grid(2, test::BoxCells::Mixed);
  g.point_data[0].values.assign(g.point_data[0].values.size(), 1.0);
  g.cell_data[0].values.assign(g.cell_data[0].values.size(), 1.0);
  const std::string path = write("uniform.vtu", test::vtu_text(g, {}));
  BuildOptions range;
  range.has_range = true;
  range.range_lo = 0, range.range_hi = 2;  // the value maps to 0.5 both ways
  FieldRequest cells;
  cells.name = "id";
  const TetMesh by_cell = build_mesh(load_mesh_file(path, cells), range);
  const TetMesh by_point = build_mesh(load_mesh_file(path, FieldRequest{}), range);
  auto cpu = make_cpu_backend(1);
  const FrameResult a = render(*cpu, by_cell, {20, 30, 0}, 1.0);
  const FrameResult b = render(*cpu, by_point, {20, 30, 0}, 1.0);
  // (the point field's interpolated 0.5 may be off by an ulp)
  EXPECT_LT(rmse(a.buffers.image, b.buffers.image), 1e-6);
  EXPECT_GT(a.counters.rays, 1000);
}

// --range LO,HI: the transfer function spans LO..HI, and values outside
// take its end values: a range that holds the field wholly below its
// middle renders as the field normalised there; a field above HI renders
// as the top value everywhere.
TEST(Range, TheTransferFunctionSpansTheRangeAndClampsOutside) {
  const RawMesh raw = load_mesh_file(sample("vtk9_mixed.vtu"), FieldRequest{});  // f in [0, 8]
  BuildOptions own;
  BuildOptions wide;
  wide.has_range = true;
  wide.range_lo = 0, wide.range_hi = 16;
  const TetMesh a = build_mesh(raw, own), b = build_mesh(raw, wide);
  EXPECT_EQ(a.scalar_min, b.scalar_min);  // the field's own range is still reported
  for (size_t i = 0; i < a.vertices.size(); ++i)
    EXPECT_FLOAT_EQ(b.vertices[i].s, a.vertices[i].s / 2);
  // Everything above HI: every sample takes the top colour (= a constant
  // field at 1), so the image is that of a uniform field of 1.
  BuildOptions low;
  low.has_range = true;
  low.range_lo = -20, low.range_hi = -10;
  RawMesh top = raw;
  for (float& s : top.scalar) s = 1.0f;
  BuildOptions unit;
  unit.has_range = true;
  unit.range_lo = 0, unit.range_hi = 1;
  auto cpu = make_cpu_backend(1);
  const FrameResult clamped = render(*cpu, build_mesh(raw, low), {20, 30, 0}, 1.0);
  const FrameResult uniform = render(*cpu, build_mesh(top, unit), {20, 30, 0}, 1.0);
  EXPECT_GT(clamped.counters.rays, 1000);
  EXPECT_LT(rmse(clamped.buffers.image, uniform.buffers.image), 1e-6);
}

// The mesh VTK wrote as .vtk and as .vtu: bitwise the same image.
TEST(Formats, TheSameMeshAsVtkAndVtuRendersBitwiseTheSame) {
  auto cpu = make_cpu_backend(2);
  testing::internal::CaptureStderr();
  const TetMesh vtk = build_mesh(load_mesh_file(sample("vtk9_mixed.vtk"), FieldRequest{}));
  const TetMesh vtu = build_mesh(load_mesh_file(sample("vtk9_mixed.vtu"), FieldRequest{}));
  const TetMesh cube_vtk = build_mesh(load_mesh_file(sample("vtk9_binary_51.vtk"), FieldRequest{}));
  const TetMesh cube_vtu =
      build_mesh(load_mesh_file(sample("vtk9_appended_raw_zlib.vtu"), FieldRequest{}));
  testing::internal::GetCapturedStderr();
  for (const ViewAngles a : {ViewAngles{20, 30, 0}, ViewAngles{0, 0, 0}}) {
    EXPECT_EQ(render(*cpu, vtk, a, 1.0).buffers.image.rgba,
              render(*cpu, vtu, a, 1.0).buffers.image.rgba);
    EXPECT_EQ(render(*cpu, cube_vtk, a, 1.0).buffers.image.rgba,
              render(*cpu, cube_vtu, a, 1.0).buffers.image.rgba);
  }
}

}  // namespace
}  // namespace pray
