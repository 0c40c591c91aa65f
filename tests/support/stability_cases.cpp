#include "stability_cases.h"

#include <cctype>
#include <cmath>

#include "mesh/scenes.h"

namespace pray::stability {
namespace {

TetMesh scene(const std::string& spec) {
  return build_mesh(make_scene(spec));
}

// cube:n with every coordinate multiplied by `scale`.
TetMesh scaled_cube(int n, double scale) {
  RawMesh raw = make_scene("cube:" + std::to_string(n));
  for (auto& x : raw.xyz) x = float(x * scale);
  return build_mesh(raw);
}

// A structured block whose middle layer is `thickness` thick: its cells are
// slivers (relative volume ~ thickness / cell size).
TetMesh sliver_block(double thickness) {
  RawMesh m;
  m.source = "sliver block";
  const std::vector<double> zs = {-1, -0.5, 0, thickness, 0.5, 1};
  const int n = 6;
  const int nz = int(zs.size());
  auto id = [&](int i, int j, int k) { return int32_t(i + (n + 1) * (j + (n + 1) * k)); };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        const double x = -1 + 2.0 * i / n, y = -1 + 2.0 * j / n, z = zs[size_t(k)];
        m.add_vertex(float(x), float(y), float(z),
                     float(0.5 + 0.4 * std::sin(3 * x + 2 * y) * std::cos(2 * z)));
      }
  for (int k = 0; k + 1 < nz; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        m.add_hexahedron({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k),
                          id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1),
                          id(i, j + 1, k + 1)});
  return build_mesh(m);
}

// A perspective case: the eye at `eye` looking at `focal` with view up `up`.
Case perspective(const std::string& name, const std::string& what, std::function<TetMesh()> mesh,
                 glm::dvec3 eye, glm::dvec3 focal, glm::dvec3 up, double angle, int size) {
  Case c{name, what, std::move(mesh), {0, 0, 0}};
  c.has_camera = true;
  c.camera.position = eye;
  c.camera.focal_point = focal;
  c.camera.view_up = up;
  c.camera.view_angle = angle;
  c.size = size;
  return c;
}

}  // namespace

TetMesh cad_part(Part part, double cell, double x0) {
  // the outline in cells, from (x0, 0, 0) mm: a plate 20 x 12 x 2, a bracket 20 x 12 x 2 with a
  // 12 x 8 notch out of one corner (an L seen from above), a box 8 x 6 x 4
  const int nx = part == Part::Box ? 8 : 20, ny = part == Part::Box ? 6 : 12,
            nz = part == Part::Box ? 4 : 2;
  auto solid = [&](int i, int j) {
    if (part == Part::Bracket) return !(i >= 8 && j >= 4);
    if (part == Part::Plate) {  // two bores of radius 2.5 cells and a notch
      for (const double cx : {5.0, 15.0}) {
        const double dx = i + 0.5 - cx, dy = j + 0.5 - 6.0;
        if (dx * dx + dy * dy < 2.5 * 2.5) return false;
      }
      return !(i >= 9 && i < 11 && j < 3);
    }
    return true;
  };
  RawMesh m;
  m.source = "cad part";
  auto id = [&](int i, int j, int k) { return int32_t(i + (nx + 1) * (j + (ny + 1) * k)); };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        const double x = x0 + i * cell, y = j * cell, z = k * cell;
        m.add_vertex(float(x), float(y), float(z),
                     float(0.5 + 0.4 * std::sin(0.3 * i + 0.2 * j) * std::cos(0.5 * k)));
      }
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        if (solid(i, j))
          m.add_hexahedron({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k),
                            id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1),
                            id(i, j + 1, k + 1)});
  // the unused vertices of the removed cells stay: build_mesh keeps them unreferenced
  return build_mesh(m);
}

std::vector<Case> silhouette_cases() {
  std::vector<Case> c;
  // Decimal dimensions (0.3 mm is no float) from a decimal origin: a face's
  // screen position is then a hair off a pixel centre in double where float
  // rounds it onto the centre (plate 0.3 mm at 78 pixels: the silhouette's
  // pixels agree only because host and kernels share the screen positions);
  // binary ones (2.5 mm) land exactly on centres in both.
  const struct {
    const char* name;
    Part part;
    double cell, x0;
  } parts[] = {
      {"box 10 mm", Part::Box, 10, 0},           {"box 1.2 mm", Part::Box, 1.2, 3.3},
      {"bracket 5 mm", Part::Bracket, 5, 0},     {"bracket 0.3 mm", Part::Bracket, 0.3, 10.1},
      {"plate 2.5 mm", Part::Plate, 2.5, 0},     {"plate 0.3 mm", Part::Plate, 0.3, 10.1},
      {"plate 2.54 mm", Part::Plate, 2.54, 12.7}};
  const struct {
    const char* name;
    ViewAngles angles;
  } views[] = {{"0,0,0", {0, 0, 0}}, {"90,0,0", {90, 0, 0}}, {"0,90,0", {0, 90, 0}}};
  for (const auto& p : parts)
    for (const auto& v : views)
      for (const int size : {78, 99}) {
        const Part part = p.part;
        const double cell = p.cell, x0 = p.x0;
        Case k{std::string(p.name) + " at " + v.name + " " + std::to_string(size),
               "pixel centres in axis-aligned side faces (silhouettes)",
               [part, cell, x0] { return cad_part(part, cell, x0); }, v.angles};
        k.density = 0.2 / cell;  // optical depth of the part ~ a few, whatever its size
        k.size = size;
        c.push_back(k);
      }
  return c;
}

std::vector<Case> cases() {
  std::vector<Case> c;
  c.push_back({"cube 0 deg",
               "rays through vertices, along edges, inside faces",
               [] { return scene("cube:16"); },
               {0, 0, 0}});
  c.push_back({"cube 45 deg",
               "rays through the diagonal edges and faces",
               [] { return scene("cube:16"); },
               {0, 45, 0}});
  c.push_back({"cube 90 deg",
               "the 0 deg case seen from the side",
               [] { return scene("cube:16"); },
               {0, 90, 0}});
  c.push_back({"cube 45,45",
               "rays along the main diagonals' planes",
               [] { return scene("cube:16"); },
               {45, 45, 0}});
  c.push_back({"grazing",
               "rays grazing the side faces (1e-4 deg off axis)",
               [] { return scene("cube:16"); },
               {0, 1e-4, 0}});
  c.push_back({"coplanar faces",
               "large coplanar boundary and interior faces, vertices on pixel centres",
               [] { return scene("cube:4"); },
               {0, 0, 0}});
  c.push_back({"slivers",
               "a layer of near-zero-volume tets (1e-5 thick)",
               [] { return sliver_block(1e-5); },
               {0, 0, 0}});
  c.push_back({"slivers tilted",
               "the sliver layer seen obliquely",
               [] { return sliver_block(1e-5); },
               {30, 20, 0}});
  c.push_back({"shell hole",
               "rays through the hole and the cavity: leave and re-enter",
               [] { return scene("shell:16"); },
               {0, 0, 0}});
  c.push_back({"shell side",
               "two entries per ray through the cavity",
               [] { return scene("shell:16"); },
               {0, 90, 0}});
  c.push_back({"post",
               "a non-convex box with a cylindrical hole",
               [] { return scene("post:12"); },
               {90, 0, 0}});
  c.push_back({"boundary vertex",
               "rays starting exactly on boundary vertices",
               [] { return scene("cube:8"); },
               {0, 0, 0}});
  c.push_back({"tiny 1e-6",
               "a cube 1e-6 across",
               [] { return scaled_cube(8, 1e-6); },
               {10, 25, 0},
               "rainbow",
               1e6});
  c.push_back({"huge 1e6",
               "a cube 1e6 across",
               [] { return scaled_cube(8, 1e6); },
               {10, 25, 0},
               "rainbow",
               1e-6});
  c.push_back({"thin opaque bands",
               "opacity near 1 in thin bands of the transfer function",
               [] { return scene("cube:16"); },
               {10, 30, 0},
               "bands",
               6});
  // Perspective: the screen-space walk of kernels/shared/lens.h.
  c.push_back(perspective(
      "perspective axis",
      "the view axis on a pixel centre: a ray through a column of vertices, in two grid planes",
      [] { return scene("cube:16"); }, {0, 0, 4}, {0, 0, 0}, {0, 1, 0}, 40, 97));
  c.push_back(perspective(
      "perspective oblique", "a perspective view from a corner", [] { return scene("cube:16"); },
      {2.5, 1.9, 3.3}, {0, 0, 0}, {0, 1, 0}, 35, 96));
  c.push_back(perspective(
      "perspective wide", "a 110 degree view close to the front face: steep rays at the edges",
      [] { return scene("cube:8"); }, {0.2, 0.1, 1.6}, {0, 0, 0}, {0, 1, 0}, 110, 96));
  c.push_back(perspective(
      "perspective shell hole", "through the hole and the cavity in perspective: re-entries",
      [] { return scene("shell:16"); }, {0, 0, 3.5}, {0, 0, 0}, {0, 1, 0}, 40, 96));
  c.push_back(perspective(
      "perspective post", "the non-convex box seen along its hole", [] { return scene("post:12"); },
      {0.1, 3.2, 0.15}, {0, 0, 0}, {0, 0, 1}, 45, 96));
  c.push_back(perspective(
      "eye on a vertex", "the eye inside the volume, on a vertex of the grid: the near plane cut",
      [] { return scene("cube:16"); }, {0, 0, 0}, {0.3, -0.2, -1}, {0, 1, 0}, 80, 96));
  c.push_back(perspective(
      "eye in the cavity",
      "the eye inside the shell's cavity, looking through the hole: the cut "
      "and re-entries",
      [] { return scene("shell:16"); }, {0.05, 0.02, 0.1}, {0, 0, -1}, {0, 1, 0}, 75, 96));
  return c;
}

std::string silhouette_case_name(size_t i) {
  std::string n = silhouette_cases()[i].name;
  for (char& ch : n)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return n;
}

FrameResult render_case(Backend& backend, const Case& c, const TetMesh& mesh, int integrator,
                        int traversal, Precision precision) {
  FrameSpec spec;
  spec.angles = c.angles;
  spec.has_camera = c.has_camera;
  spec.camera = c.camera;
  spec.width = spec.height = c.size;
  spec.tiles = 4;
  spec.tf = c.tf;
  spec.density = c.density;
  spec.integrator.kind = integrator;
  spec.traversal = traversal;
  spec.precision = precision;
  return render_frame(backend, mesh, spec);
}

Error image_error(const Image& a, const Image& b) {
  Error e;
  double sum = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i) {
    const double d = std::fabs(double(a.rgba[i]) - b.rgba[i]);
    sum += d * d;
    e.max_abs = std::max(e.max_abs, d);
  }
  e.rmse = std::sqrt(sum / double(a.rgba.size()));
  return e;
}

}  // namespace pray::stability
