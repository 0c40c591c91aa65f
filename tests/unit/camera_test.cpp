// The explicit camera: vtkCamera's meaning and ResetCamera's
// defaults, the orbit, .pvcc files, parallel and perspective frames through
// the backends (tile and device independence, the reference, an analytic
// chord), the options on the command line.
#include "view/camera.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "mesh/clip.h"
#include "mesh/scenes.h"
#include "render/backend.h"
#include "render/single_frame.h"
#include "test_support.h"
#include "util/error.h"
#include "view/camera_file.h"

namespace pray {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool near(const glm::dvec3& a, const glm::dvec3& b, double eps = 1e-12) {
  return glm::length(a - b) <= eps;
}

TEST(Camera, MissingFieldsTakeResetCameraDefaults) {
  const TetMesh mesh = build_mesh(make_scene("cube:2"));  // [-1, 1]^3: radius sqrt(3)
  CameraRequest none;
  none.has_view_angle = true;  // only the angle: every other field from the fit
  none.values.view_angle = 40;
  const ViewCamera c = resolve_camera(none, mesh, 200, 100);
  EXPECT_FALSE(c.parallel);
  EXPECT_TRUE(near(c.focal_point, {0, 0, 0}));
  EXPECT_TRUE(near(c.view_up, {0, 1, 0}));
  const double distance = std::sqrt(3.0) / std::sin(20 * kPi / 180);
  EXPECT_TRUE(near(c.position, {0, 0, distance}, 1e-12)) << c.position.z;
  EXPECT_DOUBLE_EQ(c.parallel_scale, std::sqrt(3.0));
  // a parallel scale alone: parallel; a portrait image fits the width
  CameraRequest par;
  par.has_parallel_scale = true;
  par.values.parallel_scale = 2;
  EXPECT_TRUE(resolve_camera(par, mesh, 100, 100).parallel);
  CameraRequest portrait;
  portrait.has_focal_point = true;
  portrait.values.focal_point = {1, 0, 0};
  const ViewCamera p = resolve_camera(portrait, mesh, 50, 100);
  EXPECT_DOUBLE_EQ(p.parallel_scale, std::sqrt(3.0) * 2);
  const double half = std::atan(std::tan(15 * kPi / 180) * 0.5);
  EXPECT_TRUE(near(p.position, {1, 0, std::sqrt(3.0) / std::sin(half)}, 1e-12));
  // nonsense is refused with a reason
  CameraRequest same;
  same.has_position = same.has_focal_point = true;
  same.values.position = same.values.focal_point = {1, 2, 3};
  EXPECT_THROW(resolve_camera(same, mesh, 10, 10), InputError);
  CameraRequest up;
  up.has_view_up = true;
  up.values.view_up = {0, 0, 2};  // along the default view direction
  EXPECT_THROW(resolve_camera(up, mesh, 10, 10), InputError);
}

TEST(Camera, ParallelViewPutsTheFocalPointOnTheCentreAndScaleOnTheEdge) {
  ViewCamera v;
  v.parallel = true;
  v.position = {5, 1, 2};
  v.focal_point = {1, 1, 2};  // looking down -x
  v.view_up = {0, 0, 1};
  v.parallel_scale = 0.5;
  const Camera c = view_camera(v, 64, 32);
  EXPECT_TRUE(near(c.to_screen(v.focal_point), {32, 16, 0}));
  // up: +z to the top edge; right: view up x backward = z x x = +y
  EXPECT_TRUE(near(c.to_screen({1, 1, 2.5}), {32, 32, 0}));
  EXPECT_TRUE(near(c.to_screen({1, 1.5, 2}), {48, 16, 0}));
  EXPECT_TRUE(near(c.to_screen({2, 1, 2}), {32, 16, 1}));  // nearer the eye: larger depth
  const glm::dvec3 p{1.3, 0.2, 2.9};
  const glm::dvec3 s = c.to_screen(p);
  EXPECT_TRUE(near(c.from_screen(s.x, s.y, s.z), p, 1e-12));
}

TEST(Camera, PerspectiveViewMapsTheViewAngleToTheImageHeight) {
  ViewCamera v;
  v.position = {0, 0, 4};
  v.focal_point = {0, 0, 0};
  v.view_angle = 60;
  const Camera c = view_camera(v, 100, 80);
  EXPECT_TRUE(c.perspective);
  EXPECT_DOUBLE_EQ(c.depth_scale, 4);
  EXPECT_TRUE(near(c.to_screen({0, 0, 0}), {50, 40, 1}));
  // the top edge of the view at the focal plane: 4 tan(30 deg) up
  const glm::dvec3 top = c.to_screen({0, 4 * std::tan(kPi / 6), 0});
  EXPECT_NEAR(top.y, 80, 1e-12);
  // twice as far: half the depth, half the offset from the centre
  const glm::dvec3 far = c.to_screen({1, 0, -4});
  const glm::dvec3 mid = c.to_screen({1, 0, 0});
  EXPECT_NEAR(far.z, 0.5, 1e-15);
  EXPECT_NEAR(far.x - 50, (mid.x - 50) / 2, 1e-12);
  const glm::dvec3 p{0.3, -0.4, 1.1};
  const glm::dvec3 s = c.to_screen(p);
  EXPECT_TRUE(near(c.from_screen(s.x, s.y, s.z), p, 1e-12));
}

TEST(Camera, OrbitTurnsThePositionAboutViewUpThroughTheFocalPoint) {
  ViewCamera v;
  v.position = {1, 2, 5};
  v.focal_point = {1, 2, 3};
  v.view_up = {0, 1, 0};
  const ViewCamera q = orbit(v, 90);  // right-handed about +y: +z goes to +x
  EXPECT_TRUE(near(q.position, {3, 2, 3}, 1e-12));
  EXPECT_TRUE(near(q.focal_point, v.focal_point));
  EXPECT_TRUE(near(q.view_up, v.view_up));
  const ViewCamera back = orbit(orbit(v, 37), -37);
  EXPECT_TRUE(near(back.position, v.position, 1e-12));
}

TEST(Camera, NearPlaneOnlyForAPerspectiveEyeInsideOrNearTheMesh) {
  const TetMesh mesh = build_mesh(make_scene("cube:4"));
  ViewCamera v;
  v.position = {0.1, 0.2, 0.5};  // inside the cube, looking down -z
  v.focal_point = {0.1, 0.2, 0};
  std::array<double, 3> normal{};
  double offset = 0;
  ASSERT_TRUE(near_plane(mesh, view_camera(v, 16, 16), normal, offset));
  EXPECT_EQ(normal[2], -1);
  const double near = offset - (-0.5);  // in front of the eye along -z
  const double far = 1.5;               // the back face z = -1
  EXPECT_GE(near, 1e-3 * far);
  EXPECT_LE(near, 2e-3 * far);
  for (const Vertex& p : mesh.vertices)  // the cut passes no vertex closely
    EXPECT_GT(std::fabs(-p.z - offset), 1e-4 * far);
  v.position = {0, 0, 3};
  v.focal_point = {0, 0, 0};
  EXPECT_FALSE(near_plane(mesh, view_camera(v, 16, 16), normal, offset));
  v.position = {0, 0, -3};  // the whole mesh behind the eye: a plane that cuts it all away
  v.focal_point = {0, 0, -4};
  ASSERT_TRUE(near_plane(mesh, view_camera(v, 16, 16), normal, offset));
  EXPECT_TRUE(clip_mesh(mesh, normal, offset).tets.empty());
  v.position = {0.1, 0.2, 0.5};
  v.focal_point = {0.1, 0.2, 0};
  v.parallel = true;  // a parallel view sees the whole mesh wherever its position is
  EXPECT_FALSE(near_plane(mesh, view_camera(v, 16, 16), normal, offset));
}

// The part of a box beyond a plane: its volume, every vertex on the kept
// side, the affine field kept exactly at the new vertices, neighbours sharing
// their faces (every interior face matched, boundary = box part + cut).
TEST(Clip, TheCutPartHasTheRightVolumeAndField) {
  RawMesh raw = make_scene("cube:6");
  for (size_t i = 0; i < raw.vertex_count(); ++i)
    raw.scalar[i] = float(0.25 + 0.1 * raw.xyz[3 * i] + 0.05 * raw.xyz[3 * i + 1]);
  BuildOptions build;
  build.has_range = true;
  const TetMesh mesh = build_mesh(raw, build);
  const std::array<double, 3> n{0.6, 0.0, 0.8};  // unit normal
  const double offset = 0.37;
  const TetMesh part = clip_mesh(mesh, n, offset);
  double volume = 0;
  for (const PrayTet& t : part.tets) {
    const float* p[4];
    for (int k = 0; k < 4; ++k) p[k] = &part.vertices[size_t(t.v[k])].x;
    volume += tet_volume6(p[0], p[1], p[2], p[3]) / 6;
  }
  // the cube [-1, 1]^3 beyond the plane 0.6 x + 0.8 z = 0.37, by Monte Carlo on a grid
  int inside = 0, all = 0;
  for (int i = 0; i < 200; ++i)
    for (int k = 0; k < 200; ++k, ++all)
      inside += 0.6 * (-1 + (i + 0.5) / 100) + 0.8 * (-1 + (k + 0.5) / 100) > offset;
  EXPECT_NEAR(volume, 8.0 * inside / all, 2e-3);
  for (const Vertex& v : part.vertices) {
    EXPECT_GE(n[0] * v.x + n[2] * v.z, offset - 1e-6);
    EXPECT_NEAR(v.s, 0.25 + 0.1 * v.x + 0.05 * v.y, 1e-6);
  }
  EXPECT_EQ(part.report.non_manifold_faces, 0);
  EXPECT_EQ(part.report.folded_tets, 0);
  EXPECT_LT(part.tets.size(), mesh.tets.size());
  // the cut faces are boundary faces: their area is the plane's section of the cube
  double cut_area = 0;
  for (const int32_t code : part.external_faces) {
    const PrayTet& t = part.tets[size_t(code >> 2)];
    glm::dvec3 q[3];
    for (int k = 0; k < 3; ++k) {
      const Vertex& v = part.vertices[size_t(t.v[pray_face_local_vertex(code & 3, k)])];
      q[k] = {v.x, v.y, v.z};
    }
    bool on_plane = true;
    for (const auto& x : q)
      on_plane = on_plane && std::fabs(n[0] * x.x + n[2] * x.z - offset) < 1e-5;
    if (on_plane) cut_area += glm::length(glm::cross(q[1] - q[0], q[2] - q[0])) / 2;
  }
  // the section: y in [-1, 1] (2) times the segment of the line 0.6 x + 0.8 z = 0.37 in the square
  double seg_in = 0;
  for (int i = 0; i < 20000; ++i) {
    const double s = -3 + 6 * (i + 0.5) / 20000;  // along (0.8, -0.6) from (0.222, 0.296)
    const double x = 0.6 * offset + 0.8 * s, z = 0.8 * offset - 0.6 * s;
    seg_in += (std::fabs(x) <= 1 && std::fabs(z) <= 1) ? 6.0 / 20000 : 0;
  }
  EXPECT_NEAR(cut_area, 2 * seg_in, 2e-3);
  // nothing beyond: an empty part
  EXPECT_TRUE(clip_mesh(mesh, n, 5).tets.empty());
}

// What ParaView's "Save Camera" writes (ParaView 5.x), values changed.
std::string pvcc(const std::string& position, const std::string& parallel = "0",
                 bool with_angle = true) {
  std::string s =
      "<?xml version=\"1.0\"?>\n"
      "<PVCameraConfiguration description=\"ParaView camera configuration\" version=\"1.0\">\n"
      "  <Proxy group=\"views\" type=\"RenderView\" id=\"4814\" servers=\"21\">\n"
      "    <Property name=\"CameraPosition\" id=\"4814.CameraPosition\" "
      "number_of_elements=\"3\">\n" +
      position +
      "    </Property>\n"
      "    <Property name=\"CameraFocalPoint\" id=\"4814.CameraFocalPoint\" "
      "number_of_elements=\"3\">\n"
      "      <Element index=\"0\" value=\"0.25\"/>\n"
      "      <Element index=\"1\" value=\"0\"/>\n"
      "      <Element index=\"2\" value=\"-0.5\"/>\n"
      "    </Property>\n"
      "    <Property name=\"CameraViewUp\" id=\"4814.CameraViewUp\" number_of_elements=\"3\">\n"
      "      <Element index=\"0\" value=\"0\"/>\n"
      "      <Element index=\"1\" value=\"1\"/>\n"
      "      <Element index=\"2\" value=\"0\"/>\n"
      "    </Property>\n"
      "    <Property name=\"CenterOfRotation\" id=\"4814.CenterOfRotation\" "
      "number_of_elements=\"3\">\n"
      "      <Element index=\"0\" value=\"0\"/>\n"
      "      <Element index=\"1\" value=\"0\"/>\n"
      "      <Element index=\"2\" value=\"0\"/>\n"
      "    </Property>\n";
  if (with_angle)
    s += "    <Property name=\"CameraViewAngle\" id=\"4814.CameraViewAngle\" "
         "number_of_elements=\"1\">\n"
         "      <Element index=\"0\" value=\"35\"/>\n"
         "      <Domain name=\"range\" id=\"4814.CameraViewAngle.range\"/>\n"
         "    </Property>\n";
  s += "    <Property name=\"CameraParallelScale\" id=\"4814.CameraParallelScale\" "
       "number_of_elements=\"1\">\n"
       "      <Element index=\"0\" value=\"1.5\"/>\n"
       "    </Property>\n"
       "    <Property name=\"CameraParallelProjection\" id=\"4814.CameraParallelProjection\" "
       "number_of_elements=\"1\">\n"
       "      <Element index=\"0\" value=\"" +
       parallel +
       "\"/>\n"
       "      <Domain name=\"bool\" id=\"4814.CameraParallelProjection.bool\"/>\n"
       "    </Property>\n"
       "  </Proxy>\n"
       "</PVCameraConfiguration>\n";
  return s;
}

const char* kPosition =
    "      <Element index=\"0\" value=\"1.5\"/>\n"
    "      <Element index=\"1\" value=\"2\"/>\n"
    "      <Element index=\"2\" value=\"4.25\"/>\n";

TEST(CameraFile, ReadsParaViewsSavedCamera) {
  const std::string dir = test::temp_dir("pvcc");
  const CameraRequest c = read_camera_file(test::write_file(dir + "/a.pvcc", pvcc(kPosition)));
  EXPECT_TRUE(near(c.values.position, {1.5, 2, 4.25}));
  EXPECT_TRUE(near(c.values.focal_point, {0.25, 0, -0.5}));
  EXPECT_TRUE(near(c.values.view_up, {0, 1, 0}));
  EXPECT_EQ(c.values.view_angle, 35);
  EXPECT_EQ(c.values.parallel_scale, 1.5);
  EXPECT_FALSE(c.values.parallel);
  EXPECT_TRUE(c.has_position && c.has_focal_point && c.has_view_up && c.has_view_angle &&
              c.has_parallel_scale && c.has_parallel);
  const CameraRequest p = read_camera_file(test::write_file(dir + "/p.pvcc", pvcc(kPosition, "1")));
  EXPECT_TRUE(p.values.parallel);
}

TEST(CameraFile, BadOrPartialFilesAreInputErrorsNamingTheFile) {
  const std::string dir = test::temp_dir("pvcc-bad");
  struct Bad {
    const char* name;
    std::string text;
    const char* phrase;
  };
  const std::string two =
      "      <Element index=\"0\" value=\"1\"/>\n"
      "      <Element index=\"1\" value=\"2\"/>\n";
  const std::string nan =
      "      <Element index=\"0\" value=\"1\"/>\n"
      "      <Element index=\"1\" value=\"nan\"/>\n"
      "      <Element index=\"2\" value=\"3\"/>\n";
  const std::string twice =
      "      <Element index=\"0\" value=\"1\"/>\n"
      "      <Element index=\"0\" value=\"2\"/>\n"
      "      <Element index=\"2\" value=\"3\"/>\n";
  const Bad cases[] = {
      {"not_xml", "CameraPosition 1 2 3\n", "XML"},
      {"other_root", "<VTKFile type=\"Collection\"/>\n", "not a ParaView camera"},
      {"truncated", pvcc(kPosition).substr(0, 700), "XML"},
      {"two_elements", pvcc(two), "CameraPosition: 2 elements, not 3"},
      {"nan", pvcc(nan), "not a finite number"},
      {"index_twice", pvcc(twice), "index"},
      {"no_angle", pvcc(kPosition, "0", false), "no CameraViewAngle property"},
      {"parallel_2", pvcc(kPosition, "2"), "not 0 or 1"},
  };
  for (const Bad& b : cases) {
    const std::string path = test::write_file(dir + "/" + b.name + ".pvcc", b.text);
    try {
      read_camera_file(path);
      ADD_FAILURE() << b.name << ": accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << b.name << ": " << what;
      EXPECT_NE(what.find(b.phrase), std::string::npos) << b.name << ": " << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << b.name << ": " << what;
    }
  }
  EXPECT_THROW(read_camera_file(dir + "/missing.pvcc"), InputError);
}

FrameSpec camera_spec(const ViewCamera& v, int size, int tiles) {
  FrameSpec spec;
  spec.has_camera = true;
  spec.camera = v;
  spec.width = spec.height = size;
  spec.tiles = tiles;
  return spec;
}

ViewCamera oblique(bool parallel) {
  ViewCamera v;
  v.position = {2.2, 1.4, 3.1};
  v.focal_point = {0.1, -0.05, 0};
  v.view_up = {0.1, 1, 0};
  v.view_angle = 32;
  v.parallel_scale = 1.4;
  v.parallel = parallel;
  return v;
}

// Every backend, both projections: the image does not depend on the tiles or
// the devices (bitwise), no ray is lost, and the default (cpu, float) stays
// within its tolerance of the reference.
TEST(Camera, ExplicitViewsAreTileIndependentAndMatchTheReference) {
  const TetMesh mesh = build_mesh(make_scene("shell:12"));
  auto one = make_cpu_backend(1);
  auto three = make_cpu_backend(3);
  auto ref = make_reference_backend(2);
  for (const bool parallel : {true, false}) {
    SCOPED_TRACE(parallel ? "parallel" : "perspective");
    FrameSpec spec = camera_spec(oblique(parallel), 72, 1);
    spec.integrator.kind = PRAY_INTEGRATOR_EXACT;
    const FrameResult a = render_frame(*one, mesh, spec);
    spec.tiles = 7;
    const FrameResult b = render_frame(*three, mesh, spec);
    spec.projection = ProjectionScheme::All;
    const FrameResult c = render_frame(*three, mesh, spec);
    EXPECT_EQ(a.buffers.image.rgba, b.buffers.image.rgba);
    EXPECT_EQ(a.buffers.steps, b.buffers.steps);
    EXPECT_EQ(a.buffers.image.rgba, c.buffers.image.rgba);
    EXPECT_EQ(a.counters.lost_rays, 0);
    EXPECT_GT(a.counters.rays, 1000);
    spec.precision = Precision::Double;
    const FrameResult r = render_frame(*ref, mesh, spec);
    spec.tiles = 3;
    const FrameResult r3 = render_frame(*ref, mesh, spec);
    EXPECT_EQ(r.buffers.image.rgba, r3.buffers.image.rgba);
    EXPECT_EQ(r.counters.lost_rays, 0);
    EXPECT_NEAR(double(r.counters.rays), double(a.counters.rays), 1e-3 * double(a.counters.rays));
    double max_abs = 0;
    for (size_t i = 0; i < a.buffers.image.rgba.size(); ++i)
      max_abs = std::max(
          max_abs, std::fabs(double(a.buffers.image.rgba[i]) - double(r.buffers.image.rgba[i])));
    EXPECT_LT(max_abs, 2e-3);
  }
}

// A box with constant or linear extinction seen in perspective: each
// pixel's opacity is 1 - exp(-tau) with tau from the eye-space chord of the
// pixel's ray through the box (slab method), and with extinction k s, s
// affine in space, tau = k L (s_in + s_out) / 2: wrong if the length were
// the screen depth difference or the scalar interpolated in screen space.
TEST(Camera, PerspectiveOpacityFollowsTheEyeSpaceChord) {
  RawMesh raw;
  raw.source = "box";
  raw.field = "s";
  const double lo[3] = {-1, -0.5, -0.75}, hi[3] = {1, 0.5, 0.75};
  auto scalar = [&](double x, double y, double z) {
    return 0.1 + 0.3 * (x - lo[0]) / 2 + 0.2 * (y - lo[1]) + 0.2 * (z - lo[2]) / 1.5;
  };
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) {
        const double x = i ? hi[0] : lo[0], y = j ? hi[1] : lo[1], z = k ? hi[2] : lo[2];
        raw.add_vertex(float(x), float(y), float(z), float(scalar(x, y, z)));
      }
  raw.add_hexahedron({0, 1, 3, 2, 4, 5, 7, 6});
  BuildOptions build;
  build.has_range = true;  // s is used as it is: [0, 1] spans 0..1
  build.range_lo = 0, build.range_hi = 1;
  const TetMesh mesh = build_mesh(raw, build);
  const std::string dir = test::temp_dir("chord");
  const double k = 0.8;
  const std::string constant_tf = test::write_file(dir + "/c.tf", "0 1 1 1 0.8\n1 1 1 1 0.8\n");
  const std::string linear_tf = test::write_file(dir + "/l.tf", "0 1 1 1 0\n1 1 1 1 0.8\n");

  auto ref = make_reference_backend(2);
  auto cpu = make_cpu_backend(2);
  // an eye outside, and one inside the box (rays from the near plane)
  for (const glm::dvec3 eye : {glm::dvec3(1.7, 1.1, 2.6), glm::dvec3(0.3, -0.1, 0.4)}) {
    ViewCamera v;
    v.position = eye;
    v.focal_point = {0, 0, -0.5};
    v.view_angle = 50;
    const int size = 48;
    const Camera cam = view_camera(v, size, size);
    std::array<double, 3> normal{};
    double offset = 0;
    const bool clipped = near_plane(mesh, cam, normal, offset);
    EXPECT_EQ(clipped, eye.z < 1) << "the eye inside needs a near plane";
    for (const bool linear : {false, true}) {
      SCOPED_TRACE(std::string(clipped ? "inside" : "outside") + (linear ? ", linear" : ""));
      FrameSpec spec = camera_spec(v, size, 3);
      spec.tf = linear ? linear_tf : constant_tf;
      spec.integrator.kind = PRAY_INTEGRATOR_EXACT;
      spec.cutoff = 0;
      const FrameResult f = render_frame(*cpu, mesh, spec);
      spec.precision = Precision::Double;
      const FrameResult r = render_frame(*ref, mesh, spec);
      EXPECT_EQ(f.counters.lost_rays, 0);
      EXPECT_EQ(r.counters.lost_rays, 0);
      int hits = 0;
      for (int row = 0; row < size; ++row)
        for (int col = 0; col < size; ++col) {
          // the ray from the eye through the pixel centre, in world space
          const glm::dvec3 target = cam.from_screen(cam.pixel_x(col), cam.pixel_y(row), 1.0);
          const glm::dvec3 dir_w = glm::normalize(target - v.position);
          double t0 = -1e30, t1 = 1e30;
          for (int a = 0; a < 3; ++a) {
            const double ta = (lo[a] - v.position[a]) / dir_w[a];
            const double tb = (hi[a] - v.position[a]) / dir_w[a];
            t0 = std::max(t0, std::min(ta, tb));
            t1 = std::min(t1, std::max(ta, tb));
          }
          if (clipped) {  // the ray starts on the near plane
            const glm::dvec3 nn{normal[0], normal[1], normal[2]};
            t0 = std::max(t0, (offset - glm::dot(nn, v.position)) / glm::dot(nn, dir_w));
          }
          const size_t i = size_t(row) * size + size_t(col);
          if (!(t1 > t0 + 1e-3)) continue;  // misses or grazes the box
          ++hits;
          const double chord = t1 - t0;
          double tau = k * chord;
          if (linear) {
            const glm::dvec3 p0 = v.position + t0 * dir_w, p1 = v.position + t1 * dir_w;
            tau = k * chord * (scalar(p0.x, p0.y, p0.z) + scalar(p1.x, p1.y, p1.z)) / 2;
          }
          const double expected = 1 - std::exp(-tau);
          ASSERT_NEAR(r.buffers.image.rgba[4 * i + 3], expected, 1e-6)  // a float image
              << "pixel " << col << "," << row;
          ASSERT_NEAR(f.buffers.image.rgba[4 * i + 3], expected, 2e-5)
              << "pixel " << col << "," << row;
          // Eye-space length, a float; the screen x, y are float in both
          // precisions (docs/algorithms.md, "Coverage in float and double"),
          // which moves a face by up to half a float ulp of its screen
          // position: ~1e-7 world units here, more on a chord that crosses
          // two faces at a shallow angle near an edge.
          ASSERT_NEAR(r.buffers.path[i], chord, 1e-6 * chord + 1e-6);
        }
      EXPECT_GT(hits, size * size / 4);
    }
  }
}

// The eye inside a hole of a non-convex mesh (the shell's cavity and the
// hole through it) and inside the shell's solid part, orbiting: no lost
// ray, the image independent of tiles and devices, within tolerance of the
// reference.
TEST(Camera, EyeInsideTheVolumeAndInsideItsHole) {
  const TetMesh mesh = build_mesh(make_scene("shell:12"));
  auto one = make_cpu_backend(1);
  auto three = make_cpu_backend(3);
  auto ref = make_reference_backend(2);
  for (const glm::dvec3 eye : {glm::dvec3(0.05, 0.02, 0.1), glm::dvec3(0.1, 0.72, 0.2)}) {
    for (const double turn : {0.0, 100.0}) {
      ViewCamera v;
      v.position = eye;
      v.focal_point = {0.6, 0.3, -0.4};
      v.view_angle = 70;
      v = orbit(v, turn);
      std::array<double, 3> normal{};
      double offset = 0;
      SCOPED_TRACE("eye " + std::to_string(eye.x) + "," + std::to_string(eye.y) + "," +
                   std::to_string(eye.z) + " turned " + std::to_string(turn));
      if (turn == 0) {
        ASSERT_TRUE(near_plane(mesh, view_camera(v, 64, 64), normal, offset));
      }
      FrameSpec spec = camera_spec(v, 64, 1);
      spec.integrator.kind = PRAY_INTEGRATOR_EXACT;
      const FrameResult a = render_frame(*one, mesh, spec);
      spec.tiles = 6;
      const FrameResult b = render_frame(*three, mesh, spec);
      EXPECT_EQ(a.buffers.image.rgba, b.buffers.image.rgba);
      EXPECT_EQ(a.counters.lost_rays, 0);
      EXPECT_GT(a.counters.rays, 64 * 64 / 2);
      spec.precision = Precision::Double;
      const FrameResult r = render_frame(*ref, mesh, spec);
      EXPECT_EQ(r.counters.lost_rays, 0);
      double max_abs = 0;
      for (size_t i = 0; i < a.buffers.image.rgba.size(); ++i)
        max_abs = std::max(
            max_abs, std::fabs(double(a.buffers.image.rgba[i]) - double(r.buffers.image.rgba[i])));
      EXPECT_LT(max_abs, 2e-3);
    }
  }
}

TEST(CameraCli, OptionsFileAndStats) {
  const std::string dir = test::temp_dir("camera-cli");
  // the same camera as options and as a .pvcc: the same image
  const std::string pvcc_path = test::write_file(dir + "/view.pvcc", pvcc(kPosition));
  const std::string base = "render --scene cube:6 --backend cpu --size 40 --quiet ";
  const auto a = test::run_pray(base + "--camera " + pvcc_path + " --out " + dir +
                                "/file.exr --stats " + dir + "/file.json");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const auto b = test::run_pray(base +
                                "--camera-position 1.5,2,4.25 --camera-focal-point 0.25,0,-0.5 "
                                "--camera-view-up 0,1,0 --camera-view-angle 35 --out " +
                                dir + "/options.exr");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_EQ(test::read_file(dir + "/file.exr"), test::read_file(dir + "/options.exr"));
  const auto j = nlohmann::json::parse(test::read_file(dir + "/file.json"));
  EXPECT_EQ(j["config"]["camera"]["file"], pvcc_path);
  EXPECT_EQ(j["frames"][0]["camera"]["projection"], "perspective");
  EXPECT_EQ(j["frames"][0]["camera"]["view_angle"], 35);
  EXPECT_EQ(j["frames"][0]["camera"]["position"][2], 4.25);
  // files ParaView 5.11 wrote (pvbatch, vtkSMCameraConfigurationWriter:
  // tools/peers/camera_compare.py)
  const std::string samples = std::string(std::getenv("PRAY_SOURCE_DIR")) + "/datasets/samples/";
  for (const bool parallel : {false, true}) {
    const std::string tag = parallel ? "parallel" : "perspective";
    const auto f = test::run_pray(base + "--camera " + samples + "paraview511_" + tag +
                                  ".pvcc --out " + dir + "/pv_" + tag + ".exr");
    ASSERT_EQ(f.exit_code, 0) << f.err;
    const auto g = test::run_pray(
        base + "--camera-position 2.6,1.7,3.3 --camera-focal-point 0,0,0 --camera-view-up 0,1,0 " +
        (parallel ? "--camera-parallel-scale 1.4" : "--camera-view-angle 30") + " --out " + dir +
        "/opt_" + tag + ".exr");
    ASSERT_EQ(g.exit_code, 0) << g.err;
    EXPECT_EQ(test::read_file(dir + "/pv_" + tag + ".exr"),
              test::read_file(dir + "/opt_" + tag + ".exr"))
        << tag;
  }
  EXPECT_NE(test::read_file(dir + "/pv_parallel.exr"),
            test::read_file(dir + "/pv_perspective.exr"));
  // an option over the file's field
  const auto c = test::run_pray(base + "--camera " + pvcc_path +
                                " --camera-parallel-scale 2 --frames 2 --stride 90 --stats " + dir +
                                "/orbit.json");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  const auto o = nlohmann::json::parse(test::read_file(dir + "/orbit.json"));
  EXPECT_EQ(o["frames"][1]["camera"]["projection"], "parallel");
  // frame 1: 90 degrees about +y through the focal point: (1.25, 2, 4.75) -> (4.75, 2, -1.25)
  // from the focal point, i.e. (5, 2, -1.75)
  EXPECT_NEAR(o["frames"][1]["camera"]["position"][0].get<double>(), 5.0, 1e-12);
  EXPECT_NEAR(o["frames"][1]["camera"]["position"][2].get<double>(), -1.75, 1e-12);
  EXPECT_EQ(o["frames"][0]["lost_rays"], 0);
  EXPECT_EQ(o["frames"][1]["lost_rays"], 0);
  // the eye inside the volume, orbiting inside it: no lost ray
  const auto inside = test::run_pray(base +
                                     "--camera-position 0.1,0.2,0.5 --camera-focal-point 0,0,0 "
                                     "--frames 3 --stride 120 --stats " +
                                     dir + "/inside.json");
  ASSERT_EQ(inside.exit_code, 0) << inside.err;
  const auto in = nlohmann::json::parse(test::read_file(dir + "/inside.json"));
  for (int f = 0; f < 3; ++f) {
    EXPECT_EQ(in["frames"][f]["lost_rays"], 0);
    EXPECT_GT(in["frames"][f]["rays"], 100);
  }
  // bad input: exit 2, one line, nothing written
  struct Bad {
    std::string args, phrase;
  };
  const std::string bad_pvcc = test::write_file(dir + "/bad.pvcc", pvcc(kPosition, "0", false));
  const Bad bad[] = {
      {"--camera " + bad_pvcc, bad_pvcc},
      {"--camera " + dir + "/none.pvcc", "none.pvcc"},
      {"--camera-position 1,2", "--camera-position"},
      {"--camera-view-angle 30 --camera-parallel-scale 1", "give one"},
      {"--camera-view-angle 190", "--camera-view-angle"},
      {"--camera-parallel-scale -1", "--camera-parallel-scale"},
      {"--camera-view-up 0,0,0", "zero"},
      {"--camera-position 0,0,0 --camera-focal-point 0,0,0", "same point"},
      {"--camera-position 0,0,5 --rotate 0,30,0", "--rotate"},
  };
  for (const Bad& x : bad) {
    const std::string out = dir + "/bad_%04d.png";
    const auto r = test::run_pray(base + x.args + " --out " + out);
    EXPECT_EQ(r.exit_code, 2) << x.args << ": " << r.err;
    EXPECT_NE(r.err.find(x.phrase), std::string::npos) << x.args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << x.args << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/bad_0000.png")) << x.args;
  }
}

}  // namespace
}  // namespace pray
