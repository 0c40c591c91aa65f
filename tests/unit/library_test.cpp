// tests/unit/library_test.cpp — pray as a library: a mesh from arrays in
// memory (mesh/load_arrays.h) is the mesh of the same grid's .vtu, and a
// kept mesh's frames one call at a time (app/library.h) are the frames of
// the CLI's frame loop, go on without a new setup while only the view
// changes, keep the mesh through a setup that fails, and stop when
// cancelled.
#include "app/library.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <future>
#include <thread>

#include "app/renderer.h"
#include "mesh/load_arrays.h"
#include "mesh/loaders.h"
#include "mesh/scenes.h"
#include "util/cancel.h"
#include "vtu_fixture.h"

namespace pray {
namespace {

// The arrays of a fixture grid, as the Python module hands them over.
struct Arrays {
  std::vector<int64_t> offsets{0}, types;
  GridArrays grid;
};

Arrays arrays_of(const test::VtuGrid& g) {
  Arrays a;
  a.offsets.insert(a.offsets.end(), g.offsets.begin(), g.offsets.end());
  a.types.assign(g.types.begin(), g.types.end());
  a.grid.source = "arrays";
  a.grid.points = g.points.data();
  a.grid.point_count = g.points.size() / 3;
  a.grid.connectivity = g.connectivity.data();
  a.grid.connectivity_size = g.connectivity.size();
  a.grid.offsets = a.offsets.data();
  a.grid.types = a.types.data();
  a.grid.cell_count = g.types.size();
  for (const auto* list : {&g.point_data, &g.cell_data})
    for (const test::VtuData& d : *list) {
      GridDataArray array;
      array.association = list == &g.point_data ? Association::Point : Association::Cell;
      array.name = d.name;
      array.components = d.components;
      array.values = d.values.data();
      array.tuples = d.values.size() / size_t(d.components);
      a.grid.arrays.push_back(array);
    }
  return a;
}

void expect_same_raw(const RawMesh& a, const RawMesh& b, const std::string& what) {
  EXPECT_EQ(a.xyz, b.xyz) << what;
  EXPECT_EQ(a.tets, b.tets) << what;
  EXPECT_EQ(a.scalar, b.scalar) << what;
  EXPECT_EQ(a.cell_scalar, b.cell_scalar) << what;
  EXPECT_EQ(a.field, b.field) << what;
}

test::VtuGrid mixed_box() {
  test::VtuGrid g = test::box_grid(3, test::BoxCells::Mixed);
  g.points_type = "Float64";
  g.point_data.push_back({"velocity", "Float64", 3, std::vector<double>(g.points.size(), 0.5)});
  return g;
}

TEST(GridArrays, AreTheMeshOfTheirVtu) {
  const test::VtuGrid g = mixed_box();
  const std::string text = test::vtu_text(g, test::VtuLayout{});
  Arrays a = arrays_of(g);
  for (const char* field :
       {"", "f", "id", "velocity", "velocity:magnitude", "velocity:x", "velocity:z"}) {
    FieldRequest request;
    request.name = field;
    request.quiet = true;
    expect_same_raw(load_grid_arrays(a.grid, request), parse_vtu("arrays", text, request),
                    std::string("field '") + field + "'");
  }
  FieldRequest averaged;
  averaged.name = "id";
  averaged.cell_to_point = true;
  expect_same_raw(load_grid_arrays(a.grid, averaged), parse_vtu("arrays", text, averaged),
                  "cell data onto points");
  std::vector<int64_t> tet_cell;
  const RawMesh raw = load_grid_arrays(a.grid, {}, &tet_cell);
  ASSERT_EQ(tet_cell.size(), raw.tet_count());
  EXPECT_EQ(tet_cell.back(), int64_t(g.types.size()) - 1);
}

TEST(GridArrays, NameTheirFieldAsAFileDoes) {
  const test::VtuGrid g = mixed_box();
  Arrays a = arrays_of(g);
  FieldRequest vector;
  vector.name = "velocity:w";  // a fourth component of a 3-component array
  const std::string text = test::vtu_text(g, test::VtuLayout{});
  std::string from_file, from_arrays;
  try {
    parse_vtu("arrays", text, vector);
  } catch (const InputError& e) {
    from_file = e.what();
  }
  try {
    load_grid_arrays(a.grid, vector);
  } catch (const InputError& e) {
    from_arrays = e.what();
  }
  EXPECT_FALSE(from_file.empty());
  EXPECT_EQ(from_arrays, from_file);
}

TEST(GridArrays, RefuseWhatTheyCannotTrust) {
  const test::VtuGrid good = mixed_box();
  const auto message = [](const test::VtuGrid& g, const std::function<void(Arrays&)>& spoil) {
    Arrays a = arrays_of(g);
    spoil(a);
    try {
      load_grid_arrays(a.grid);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  test::VtuGrid g = good;
  g.connectivity[5] = 1000;
  EXPECT_EQ(message(g, [](Arrays&) {}),
            "arrays: connectivity: value 5: vertex index 1000 out of range [0, " +
                std::to_string(good.points.size() / 3) + ")");
  EXPECT_EQ(message(good, [](Arrays& a) { a.offsets[2] = a.offsets[1] - 1; }),
            "arrays: offsets: must not decrease: " + std::to_string(good.offsets[0] - 1) +
                " after " + std::to_string(good.offsets[0]) + " (cell 1)");
  EXPECT_EQ(message(good, [](Arrays& a) { a.types[1] = 99; }),
            "arrays: cell 1 has unknown VTK cell type 99");
  EXPECT_EQ(message(good, [](Arrays& a) { a.grid.arrays[0].tuples -= 1; }),
            "arrays: point array 'f' has " + std::to_string(good.points.size() / 3 - 1) +
                " tuples for " + std::to_string(good.points.size() / 3) + " points");
  g = good;
  g.points[4] = std::nan("");
  EXPECT_EQ(message(g, [](Arrays&) {}), "arrays: points: value 4: NaN coordinate");
  g = good;
  g.point_data[0].values[7] = INFINITY;
  EXPECT_EQ(message(g, [](Arrays&) {}), "arrays: point array 'f': value 7: infinite scalar");
}

TEST(GridArrays, LeaveOutGhostCellsAsTheVtuLoaderDoes) {
  test::VtuGrid g = mixed_box();
  test::VtuData ghost{"vtkGhostType", "UInt8", 1, std::vector<double>(g.types.size(), 0.0)};
  ghost.values[0] = 1;  // vtkDataSetAttributes::DUPLICATECELL
  g.cell_data.push_back(ghost);
  Arrays a = arrays_of(g);
  const RawMesh raw = load_grid_arrays(a.grid);
  expect_same_raw(raw, parse_vtu("arrays", test::vtu_text(g, test::VtuLayout{}), {}), "ghosts");
  EXPECT_LT(raw.tet_count(), load_grid_arrays(arrays_of(mixed_box()).grid).tet_count());
}

RenderOptions small(int size = 40) {
  RenderOptions o;
  o.scene = "shell:8";
  o.width = size;
  o.height = size - 8;
  o.backend = BackendChoice::Cpu;
  o.devices = 2;
  o.virtual_devices = 8;  // the warped estimate: frames plan from the last one's costs
  o.quiet = true;
  return o;
}

TEST(MeshRenderer, FramesOneAtATimeAreTheFrameLoopsFrames) {
  RenderOptions o = small();
  o.frames = 4;
  o.stride = 20;
  Renderer animation(build_mesh(make_scene("shell:8")), o);
  std::vector<Image> expected;
  const auto stats =
      animation.render([&](const Image& image, const FrameStats&) { expected.push_back(image); });

  MeshRenderer kept(build_mesh(make_scene("shell:8")));
  for (int f = 0; f < 4; ++f) {
    RenderOptions view = small();
    view.stride = 20;
    const Image image = kept.render(view, f);
    EXPECT_EQ(image.rgba, expected[size_t(f)].rgba) << "frame " << f;
    // planned from the frame before, as the loop plans it
    EXPECT_EQ(kept.last_stats()["frames"][0]["tiles"], stats[size_t(f)].plan.tiles)
        << "frame " << f;
  }
  EXPECT_EQ(kept.setups(), 1);
  // the fitted view turned by --rotate instead: the same setup goes on
  RenderOptions turned = small();
  turned.rotate = {0, 40, 0};
  EXPECT_EQ(kept.render(turned, 0).rgba, expected[2].rgba);
  EXPECT_EQ(kept.setups(), 1);
  // another option than the view: a new setup, the same mesh
  RenderOptions other = small();
  other.density = 3;
  kept.render(other, 0);
  EXPECT_EQ(kept.setups(), 2);
}

TEST(MeshRenderer, KeepsItsMeshThroughASetupThatFails) {
  MeshRenderer kept(build_mesh(make_scene("shell:8")));
  RenderOptions bad = small();
  bad.tf = "no-such-transfer-function";
  EXPECT_THROW(kept.render(bad, 0), InputError);
  EXPECT_FALSE(kept.mesh().tets.empty());
  Renderer fresh(build_mesh(make_scene("shell:8")), small());
  Image expected;
  fresh.render([&](const Image& image, const FrameStats&) { expected = image; });
  EXPECT_EQ(kept.render(small(), 0).rgba, expected.rgba);
}

TEST(MeshRenderer, NewScalarsRenderAsAMeshBuiltWithThem) {
  RawMesh raw = make_scene("shell:8");
  BuildMap map;
  MeshRenderer kept(build_mesh(raw, {}, &map));
  kept.render(small(), 0);
  RawMesh other = raw;
  for (size_t i = 0; i < other.scalar.size(); ++i) other.scalar[i] = std::sin(float(i));
  kept.change_mesh([&](TetMesh& mesh) {
    replace_scalars(mesh, map, other, {});
    return false;
  });
  Renderer fresh(build_mesh(other), small());
  Image expected;
  fresh.render([&](const Image& image, const FrameStats&) { expected = image; });
  EXPECT_EQ(kept.render(small(), 0).rgba, expected.rgba);
  EXPECT_EQ(kept.setups(), 1);
}

TEST(MeshRenderer, StopsBetweenTilesWhenCancelled) {
  MeshRenderer kept(build_mesh(make_scene("shell:16")));
  RenderOptions big = small();
  big.width = big.height = 1200;
  big.backend = BackendChoice::Reference;  // seconds a frame, many tiles
  big.regular_tiles = 32;
  big.virtual_devices = 0;
  auto frame = std::async(std::launch::async, [&] { return kept.render(big, 0); });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto asked = std::chrono::steady_clock::now();
  kept.cancel();
  EXPECT_THROW(frame.get(), Cancelled);
  // a tile is a small part of the frame
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - asked).count(), 2.0);
  // the next call starts over
  EXPECT_EQ(kept.render(small(), 0).width, 40);
}

}  // namespace
}  // namespace pray
