// Kernel tests (label kernel): the shared functions and whole frames under
// PoCL, against the same code compiled as C++ and against the reference.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "mesh/loaders.h"
#include "mesh/scenes.h"
#include "optics/preintegration.h"
#include "render/opencl/batch.h"
#include "render/opencl/cl_runtime.h"
#include "render/projection.h"
#include "render/single_frame.h"
#include "test_support.h"
#include "util/kernel_math.h"
#include "vtu_fixture.h"

extern const char* pray_kernel_source(const char* name);

namespace pray {
namespace {

using cl_runtime::guard;

// The self-test program in one precision.
struct SelfTest {
  cl_runtime::Devices devices;
  cl::Program program;
  cl::CommandQueue queue;

  explicit SelfTest(bool use_double) {
    cl_runtime::ensure_kernel_cache_dir();
    devices = cl_runtime::discover(1);
    if (devices.devices.empty()) throw std::runtime_error("no OpenCL device (PoCL expected)");
    program =
        cl_runtime::build_program(devices, "selftest", pray_kernel_source("selftest"),
                                  use_double ? "-cl-std=CL1.2 -DPRAY_USE_DOUBLE" : "-cl-std=CL1.2");
    queue = cl::CommandQueue(devices.context, devices.devices[0]);
  }
  template <class T>
  cl::Buffer in(const std::vector<T>& v) {
    return cl::Buffer(devices.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                      std::max<size_t>(1, v.size()) * sizeof(T), const_cast<T*>(v.data()));
  }
  cl::Buffer out(size_t bytes) {
    return cl::Buffer(devices.context, CL_MEM_WRITE_ONLY, std::max<size_t>(bytes, 4));
  }
  void run(cl::Kernel& k, size_t n) {
    queue.enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(n));
    queue.finish();
  }
  template <class T>
  std::vector<T> read(const cl::Buffer& b, size_t n) {
    std::vector<T> v(n);
    queue.enqueueReadBuffer(b, CL_TRUE, 0, n * sizeof(T), v.data());
    return v;
  }
};

template <class Real>
uint64_t bits(Real v) {
  uint64_t b = 0;
  std::memcpy(&b, &v, sizeof(Real));
  return b;
}

template <class Real>
void edge_value_matches(bool use_double) {
  SelfTest st(use_double);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coord(-40, 40);
  std::uniform_int_distribution<int> grid(-3, 3), id(0, 50);
  const int n = 20000;
  std::vector<cl_int> ids(2 * n);
  std::vector<Real> xy(6 * n);  // (x, y, z) of both ends
  for (int i = 0; i < n; ++i) {
    ids[2 * size_t(i)] = id(rng);
    ids[2 * size_t(i) + 1] = id(rng);
    for (int k = 0; k < 6; ++k)  // half the cases on a small grid: many exact ties and zeros
      xy[6 * size_t(i) + size_t(k)] = i % 2 ? Real(grid(rng)) : Real(coord(rng));
  }
  guard([&] {
    cl::Kernel k(st.program, "selftest_edge_value");
    cl::Buffer bi = st.in(ids), bx = st.in(xy), bo = st.out(n * sizeof(Real));
    k.setArg(0, bi), k.setArg(1, bx), k.setArg(2, bo), k.setArg(3, cl_int(n));
    st.run(k, size_t(n));
    const auto got = st.read<Real>(bo, size_t(n));
    for (int i = 0; i < n; ++i) {
      const size_t a = size_t(i);
      Real host;
      const Real* e = &xy[6 * a];
      if constexpr (sizeof(Real) == 4)
        host =
            km::pray_edge_value_f(ids[2 * a], e[0], e[1], e[2], ids[2 * a + 1], e[3], e[4], e[5]);
      else
        host =
            km::pray_edge_value_d(ids[2 * a], e[0], e[1], e[2], ids[2 * a + 1], e[3], e[4], e[5]);
      ASSERT_EQ(bits(got[a]), bits(host)) << "case " << i;  // bitwise, signed zeros included
    }
  });
}

TEST(KernelShared, EdgeValueIsBitwiseIdenticalFloat) {
  edge_value_matches<float>(false);
}
TEST(KernelShared, EdgeValueIsBitwiseIdenticalDouble) {
  edge_value_matches<double>(true);
}

TEST(KernelShared, TransferFunctionAndIntegratorsMatch) {
  SelfTest st(false);
  const TransferFunction tf = load_transfer_function("bands");
  const auto packed = tf.packed(1.5);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0, 1);
  const int n = 5000;
  std::vector<float> s(n), seg(3 * n);
  for (int i = 0; i < n; ++i) {
    s[size_t(i)] = u(rng) * 1.2f - 0.1f;  // beyond both ends too: clamping
    seg[3 * size_t(i)] = u(rng) * 0.3f;
    seg[3 * size_t(i) + 1] = u(rng);
    seg[3 * size_t(i) + 2] = u(rng);
  }
  guard([&] {
    cl::Buffer btf = st.in(packed), bs = st.in(s), bo = st.out(4 * n * sizeof(float));
    cl::Kernel k(st.program, "selftest_tf_eval");
    k.setArg(0, btf), k.setArg(1, cl_int(tf.size())), k.setArg(2, bs), k.setArg(3, bo),
        k.setArg(4, cl_int(n));
    st.run(k, size_t(n));
    const auto got = st.read<float>(bo, 4 * size_t(n));
    for (int i = 0; i < n; ++i) {
      const auto h = km::pray_tf_eval_f(packed.data(), tf.size(), s[size_t(i)]);
      const float hv[4] = {h.r, h.g, h.b, h.a};
      for (int c = 0; c < 4; ++c)
        ASSERT_EQ(got[4 * size_t(i) + size_t(c)], hv[c]) << i;  // same ops: bitwise
    }
    // Integrators: exp() and erfc() differ between PoCL and libm by a few
    // ulp; stated bound 16 ulp of 1 on results in [0, 1].
    const std::vector<float> table = build_preintegration_table(packed, 32, 0.05);
    cl::Buffer btable = st.in(table);
    for (int kind : {PRAY_INTEGRATOR_CONSTANT, PRAY_INTEGRATOR_LINEAR,
                     PRAY_INTEGRATOR_PREINTEGRATED, PRAY_INTEGRATOR_EXACT, PRAY_INTEGRATOR_AUTO}) {
      cl::Buffer bseg = st.in(seg), bout = st.out(4 * n * sizeof(float));
      cl::Kernel ki(st.program, "selftest_integrate");
      ki.setArg(0, btf), ki.setArg(1, cl_int(tf.size())), ki.setArg(2, cl_int(kind)),
          ki.setArg(3, cl_int(3));
      ki.setArg(4, bseg), ki.setArg(5, bout), ki.setArg(6, cl_int(n));
      ki.setArg(7, btable), ki.setArg(8, cl_int(32));
      st.run(ki, size_t(n));
      const auto res = st.read<float>(bout, 4 * size_t(n));
      km::PrayOptics_f o{};
      o.tf = packed.data();
      o.tf_n = tf.size();
      o.integrator = kind;
      o.substeps = 3;
      o.tolerance = 1e-3f;
      o.table = table.data();
      o.table_n = 32;
      for (int i = 0; i < n; ++i) {
        km::PrayAccum_f acc = km::pray_accum_init_f();
        km::pray_integrate_segment_f(&acc, &o, seg[3 * size_t(i)], seg[3 * size_t(i) + 1],
                                     seg[3 * size_t(i) + 2]);
        const float hv[4] = {acc.r, acc.g, acc.b, acc.t};
        for (int c = 0; c < 4; ++c)
          ASSERT_NEAR(res[4 * size_t(i) + size_t(c)], hv[c], 16 * 1.2e-7)
              << "kind " << kind << " case " << i;
      }
    }
  });
}

TEST(KernelShared, RayStepMatchesTheHost) {
  SelfTest st(false);
  const TetMesh mesh = build_mesh(make_scene("shell:8"));
  const Camera cam = fit_camera(mesh, {20, 35, 0}, 64, 64);
  std::vector<float> sv;
  screen_vertices(mesh, cam, sv);
  const VisibleFaces faces = find_visible_faces(mesh, sv, 64, 64);
  std::vector<int32_t> every(faces.size());
  for (size_t i = 0; i < every.size(); ++i) every[i] = int32_t(i);
  EntryLists<float> lists;
  project_faces(mesh, sv, faces, every.data(), every.size(), Tile{0, 0, 64, 64}, 64, lists);
  std::vector<cl_int> codes;
  std::vector<float> pxy;
  for (int p = 0; p < 64 * 64; ++p)
    for (int64_t e = lists.offset[size_t(p)]; e < lists.offset[size_t(p) + 1]; ++e) {
      codes.push_back(lists.face[size_t(e)]);
      pxy.push_back(float(p % 64) + 0.5f);
      pxy.push_back(float(64 - p / 64) - 0.5f);
    }
  ASSERT_GT(codes.size(), 1000u);
  const int n = int(codes.size());
  guard([&] {
    cl::Buffer bt = st.in(mesh.tets), bsv = st.in(sv), bc = st.in(codes), bp = st.in(pxy);
    cl::Buffer oi = st.out(4 * size_t(n) * sizeof(cl_int)),
               orr = st.out(4 * size_t(n) * sizeof(float));
    cl::Kernel k(st.program, "selftest_ray_step");
    k.setArg(0, bt), k.setArg(1, bsv), k.setArg(2, bc), k.setArg(3, bp), k.setArg(4, oi),
        k.setArg(5, orr), k.setArg(6, cl_int(n));
    st.run(k, size_t(n));
    const auto gi = st.read<cl_int>(oi, 4 * size_t(n));
    const auto gr = st.read<float>(orr, 4 * size_t(n));
    for (int i = 0; i < n; ++i) {
      const size_t a = size_t(i);
      km::PrayRay_f ray;
      const int entered = km::pray_ray_enter_f(&ray, mesh.tets.data(), sv.data(), codes[a],
                                               pxy[2 * a], pxy[2 * a + 1]);
      float len, s0, s1;
      int degenerate = 0;
      const int where = km::pray_ray_step_f(&ray, mesh.tets.data(), sv.data(), pxy[2 * a],
                                            pxy[2 * a + 1], &len, &s0, &s1, &degenerate);
      ASSERT_EQ(gi[4 * a], entered);
      ASSERT_EQ(entered, 1);
      ASSERT_EQ(gi[4 * a + 1], where) << i;
      ASSERT_EQ(gi[4 * a + 2], degenerate) << i;
      ASSERT_EQ(gi[4 * a + 3], where == PRAY_STEP_INSIDE ? (ray.tet << 2) | ray.face : -1) << i;
      // Exit face and point: the same operations in the same order, bitwise.
      ASSERT_EQ(gr[4 * a], len) << i;
      ASSERT_EQ(gr[4 * a + 1], s0) << i;
      ASSERT_EQ(gr[4 * a + 2], s1) << i;
      ASSERT_EQ(gr[4 * a + 3], ray.z_in) << i;
    }
  });
}

// --- whole frames -----------------------------------------------------------

std::unique_ptr<Backend> opencl(int devices, Precision p = Precision::Float) {
  OpenClOptions o;
  o.devices = devices;
  o.precision = p;
  return make_opencl_backend(o);
}

FrameResult frame(Backend& b, const TetMesh& mesh, ViewAngles a, int size, int tiles = 4,
                  Precision p = Precision::Float) {
  FrameSpec spec;
  spec.angles = a;
  spec.width = spec.height = size;
  spec.tiles = tiles;
  spec.precision = p;
  return render_frame(b, mesh, spec);
}

double rmse(const Image& a, const Image& b) {
  double sum = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i) {
    const double d = double(a.rgba[i]) - b.rgba[i];
    sum += d * d;
  }
  return std::sqrt(sum / double(a.rgba.size()));
}

TEST(KernelFrame, OpenclMatchesCpuAndReference) {
  auto cl = opencl(0);
  auto cpu = make_cpu_backend(2);
  auto ref = make_reference_backend(2);
  for (const char* scene : {"cube:32", "shell:32", "post:32"}) {
    const TetMesh mesh = build_mesh(make_scene(scene));
    for (const ViewAngles a : {ViewAngles{0, 0, 0}, ViewAngles{0, 90, 0}, ViewAngles{0, 45, 0},
                               ViewAngles{90, 0, 0}, ViewAngles{30, 20, 10}}) {
      SCOPED_TRACE(std::string(scene) + " at " + std::to_string(a.rx) + "," + std::to_string(a.ry) +
                   "," + std::to_string(a.rz));
      const FrameResult g = frame(*cl, mesh, a, 96);
      const FrameResult c = frame(*cpu, mesh, a, 96);
      EXPECT_EQ(g.counters.lost_rays, 0);
      EXPECT_EQ(g.buffers.entry, c.buffers.entry);  // same entry faces
      for (size_t i = 0; i < g.buffers.steps.size(); ++i) {
        // Same walk; only the opacity cut-off may fire a step apart (exp ulps).
        if (!((g.buffers.status[i] ^ c.buffers.status[i]) & PRAY_RAY_TERMINATED)) {
          ASSERT_EQ(g.buffers.steps[i], c.buffers.steps[i]) << "pixel " << i;
          // the same spans: the last entry and the path walked before it
          ASSERT_EQ(g.buffers.last_entry[i], c.buffers.last_entry[i]) << "pixel " << i;
          ASSERT_NEAR(g.buffers.path_before_last[i], c.buffers.path_before_last[i],
                      1e-4f * (1 + c.buffers.path[i]))
              << "pixel " << i;
        }
        for (int k = 0; k < 4; ++k)
          ASSERT_NEAR(g.buffers.image.rgba[4 * i + size_t(k)],
                      c.buffers.image.rgba[4 * i + size_t(k)], 1e-5);
      }
      if (a.rx == 0 && a.ry == 0) {  // reference is slow: the two main views
        const FrameResult r = frame(*ref, mesh, a, 96);
        EXPECT_LT(rmse(g.buffers.image, r.buffers.image), 1e-3);
      }
    }
  }
}

// Cell data (a scalar per tet, constant on it): the one-ray kernel with its
// cell_s buffer against the cpu backend, and against the reference.
TEST(KernelFrame, CellDataMatchesCpuAndReference) {
  const std::string dir = test::temp_dir("kernel-cells");
  FieldRequest cells;
  cells.name = "id";
  const TetMesh mesh = build_mesh(
      load_mesh_file(test::write_file(dir + "/box.vtu",
                                      test::vtu_text(test::box_grid(3, test::BoxCells::Mixed), {})),
                     cells));
  ASSERT_EQ(mesh.tet_scalar.size(), mesh.tets.size());
  auto cl = opencl(0);
  auto cpu = make_cpu_backend(2);
  auto ref = make_reference_backend(2);
  for (const ViewAngles a : {ViewAngles{20, 30, 0}, ViewAngles{0, 0, 0}}) {
    const FrameResult g = frame(*cl, mesh, a, 64);
    const FrameResult c = frame(*cpu, mesh, a, 64);
    EXPECT_EQ(g.counters.lost_rays, 0);
    EXPECT_EQ(g.buffers.steps, c.buffers.steps);
    for (size_t i = 0; i < g.buffers.image.rgba.size(); ++i)
      ASSERT_NEAR(g.buffers.image.rgba[i], c.buffers.image.rgba[i], 1e-5) << i;
    EXPECT_LT(rmse(g.buffers.image, frame(*ref, mesh, a, 64).buffers.image), 1e-4);
  }
}

TEST(KernelFrame, ImageDoesNotDependOnDevicesOrTiles) {
  const TetMesh mesh = build_mesh(make_scene("shell:16"));
  auto one = opencl(1);
  auto two = opencl(2);
  ASSERT_EQ(two->device_count(), 2);
  const FrameResult a = frame(*one, mesh, {10, 40, 0}, 100, 1);
  const FrameResult b = frame(*two, mesh, {10, 40, 0}, 100, 8);
  const FrameResult c = frame(*two, mesh, {10, 40, 0}, 100, 13);
  EXPECT_EQ(a.buffers.image.rgba, b.buffers.image.rgba);
  EXPECT_EQ(a.buffers.image.rgba, c.buffers.image.rgba);
  EXPECT_EQ(a.buffers.steps, c.buffers.steps);
  EXPECT_EQ(a.buffers.entry, c.buffers.entry);
}

// A frame of more batches than a device has slots (kOpenClBatchPixels each:
// while the device traverses one batch the host stages the next and copies
// the one before): every batch's pixels land where the cpu backend puts them,
// bitwise, on one device and on two, the lanes and one ray a work-item.
TEST(KernelFrame, FramesOfManyBatchesAreTheCpuBackendsImage) {
  const TetMesh mesh = build_mesh(make_scene("cube:8"));
  auto cpu = make_cpu_backend(2);
  const int size = 800;  // 640 K pixels: 3 batches or more on one device
  ASSERT_GT(int64_t(size) * size, 2 * kOpenClBatchPixels);
  const FrameResult want = frame(*cpu, mesh, {20, 30, 0}, size, 8);
  ASSERT_GT(want.counters.rays, 100000);
  OpenClOptions ray;
  ray.vector_lanes = false;
  ray.devices = 1;
  auto one_ray = make_opencl_backend(ray);
  auto one = opencl(1), two = opencl(2);
  for (Backend* b : {one.get(), two.get(), one_ray.get()}) {
    SCOPED_TRACE(std::to_string(b->device_count()) + " devices");
    const FrameResult got = frame(*b, mesh, {20, 30, 0}, size, 8);
    EXPECT_EQ(got.buffers.image.rgba, want.buffers.image.rgba);
    EXPECT_EQ(got.buffers.steps, want.buffers.steps);
    EXPECT_EQ(got.buffers.entry, want.buffers.entry);
    EXPECT_EQ(got.buffers.last_entry, want.buffers.last_entry);
    EXPECT_EQ(got.counters.rays, want.counters.rays);
    EXPECT_EQ(got.counters.cheap_pieces, want.counters.cheap_pieces);
  }
}

// An explicit camera, parallel and perspective: the kernels walk
// what the cpu backend walks (float and double; perspective with the lens on
// the one-ray kernel, parallel with the lanes where they run), and the image
// does not depend on the devices or the tiles.
TEST(KernelFrame, ExplicitCamerasMatchCpuAndAreTileIndependent) {
  const TetMesh mesh = build_mesh(make_scene("shell:16"));
  auto one = opencl(1);
  auto two = opencl(2);
  auto cpu = make_cpu_backend(2);
  auto cl_double = opencl(0, Precision::Double);
  for (const bool parallel : {false, true}) {
    SCOPED_TRACE(parallel ? "parallel" : "perspective");
    FrameSpec spec;
    spec.has_camera = true;
    spec.camera.position = {1.9, 1.2, 3.4};
    spec.camera.focal_point = {0, 0.1, 0};
    spec.camera.view_angle = 38;
    spec.camera.parallel_scale = 1.3;
    spec.camera.parallel = parallel;
    spec.width = spec.height = 90;
    spec.tiles = 1;
    const FrameResult a = render_frame(*one, mesh, spec);
    spec.tiles = 13;
    const FrameResult b = render_frame(*two, mesh, spec);
    const FrameResult c = render_frame(*cpu, mesh, spec);
    EXPECT_EQ(a.counters.lost_rays, 0);
    EXPECT_GT(a.counters.rays, 2000);
    EXPECT_EQ(a.buffers.image.rgba, b.buffers.image.rgba);
    EXPECT_EQ(a.buffers.steps, b.buffers.steps);
    EXPECT_EQ(a.buffers.entry, c.buffers.entry);
    for (size_t i = 0; i < a.buffers.steps.size(); ++i) {
      if (!((a.buffers.status[i] ^ c.buffers.status[i]) & PRAY_RAY_TERMINATED)) {
        ASSERT_EQ(a.buffers.steps[i], c.buffers.steps[i]) << "pixel " << i;
      }
      for (int k = 0; k < 4; ++k)
        ASSERT_NEAR(a.buffers.image.rgba[4 * i + size_t(k)],
                    c.buffers.image.rgba[4 * i + size_t(k)], 1e-5);
    }
    spec.precision = Precision::Double;
    const FrameResult g = render_frame(*cl_double, mesh, spec);
    const FrameResult d = render_frame(*cpu, mesh, spec);
    EXPECT_EQ(g.buffers.steps, d.buffers.steps);
    for (size_t i = 0; i < g.buffers.image.rgba.size(); ++i)
      ASSERT_NEAR(g.buffers.image.rgba[i], d.buffers.image.rgba[i], 1e-6) << i;
  }
}

TEST(KernelFrame, DoublePrecisionMatchesCpuDouble) {
  const TetMesh mesh = build_mesh(make_scene("post:12"));
  auto cl = opencl(0, Precision::Double);
  auto cpu = make_cpu_backend(2);
  const FrameResult g = frame(*cl, mesh, {0, 30, 0}, 80, 4, Precision::Double);
  const FrameResult c = frame(*cpu, mesh, {0, 30, 0}, 80, 4, Precision::Double);
  EXPECT_EQ(g.buffers.steps, c.buffers.steps);
  EXPECT_EQ(g.buffers.entry, c.buffers.entry);
  for (size_t i = 0; i < g.buffers.image.rgba.size(); ++i)
    ASSERT_NEAR(g.buffers.image.rgba[i], c.buffers.image.rgba[i], 1e-6);
}

// `count` separate slabs stacked along the view axis: every ray enters the
// mesh `count` times.
TetMesh stacked_slabs(int count) {
  RawMesh m;
  m.source = "stacked slabs";
  const int n = 4;
  for (int slab = 0; slab < count; ++slab) {
    const int32_t first = int32_t(m.vertex_count());
    auto id = [&](int i, int j, int k) { return first + int32_t(i + (n + 1) * (j + (n + 1) * k)); };
    for (int k = 0; k <= 1; ++k)
      for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
          const double x = -1 + 2.0 * i / n, y = -1 + 2.0 * j / n, z = -1 + 0.3 * slab + 0.2 * k;
          m.add_vertex(float(x), float(y), float(z),
                       float(0.5 + 0.4 * std::sin(2 * x + y + 3 * z)));
        }
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        m.add_hexahedron({id(i, j, 0), id(i + 1, j, 0), id(i + 1, j + 1, 0), id(i, j + 1, 0),
                          id(i, j, 1), id(i + 1, j, 1), id(i + 1, j + 1, 1), id(i, j + 1, 1)});
  }
  return build_mesh(m);
}

// More entries per pixel than the one-pass projection has slots: the batch
// is projected again into per-pixel lists and nothing is dropped.
TEST(KernelFrame, RaysEnteringManyTimesMatchCpu) {
  const TetMesh mesh = stacked_slabs(7);
  auto cl = opencl(2);
  auto cpu = make_cpu_backend(2);
  for (const ViewAngles a : {ViewAngles{0, 0, 0}, ViewAngles{20, 10, 0}, ViewAngles{0, 90, 0}}) {
    const FrameResult g = frame(*cl, mesh, a, 64);
    const FrameResult c = frame(*cpu, mesh, a, 64);
    EXPECT_EQ(g.counters.lost_rays, 0);
    EXPECT_EQ(g.counters.rays, c.counters.rays);
    EXPECT_EQ(g.buffers.entry, c.buffers.entry);
    EXPECT_EQ(g.buffers.steps, c.buffers.steps);
    for (size_t i = 0; i < g.buffers.image.rgba.size(); ++i)
      ASSERT_NEAR(g.buffers.image.rgba[i], c.buffers.image.rgba[i], 1e-5);
  }
}

// The spans the warped estimate reads (FrameBuffers::last_entry,
// path_before_last): every walk, OpenCL's two kernels, the cpu backend's
// lanes and single rays and the reference, reports the same last entry face
// and the length walked before it.  Seen along the slabs' normal a ray
// crosses all seven: 6 x 0.2 walked before its last entry, 7 x 0.2 in all.
TEST(KernelFrame, EveryWalkReportsTheRaysLastSpan) {
  const TetMesh mesh = stacked_slabs(7);
  OpenClOptions one_ray;
  one_ray.devices = 2;
  one_ray.vector_lanes = false;
  auto lanes = opencl(2);
  auto ray = make_opencl_backend(one_ray);
  auto cpu = make_cpu_backend(2);
  auto cpu_rays = make_cpu_backend(2, false);
  auto ref = make_reference_backend(2);
  for (const ViewAngles a : {ViewAngles{0, 0, 0}, ViewAngles{20, 10, 0}}) {
    SCOPED_TRACE(std::to_string(a.rx) + "," + std::to_string(a.ry));
    const FrameResult r = frame(*ref, mesh, a, 64);
    int crossed_all = 0, two_spans = 0;
    for (size_t i = 0; i < r.buffers.path.size(); ++i) {
      if (r.buffers.last_entry[i] == r.buffers.entry[i]) {
        EXPECT_EQ(r.buffers.path_before_last[i], 0.0f) << "pixel " << i;
        continue;
      }
      ++two_spans;
      EXPECT_GT(r.buffers.path_before_last[i], 0.0f) << "pixel " << i;
      EXPECT_LT(r.buffers.path_before_last[i], r.buffers.path[i]) << "pixel " << i;
      if (a.rx == 0 && std::fabs(r.buffers.path[i] - 1.4f) < 1e-4f) {
        ++crossed_all;
        EXPECT_NEAR(r.buffers.path_before_last[i], 1.2f, 1e-4f) << "pixel " << i;
      }
    }
    EXPECT_GT(two_spans, 1000);
    if (a.rx == 0) {
      EXPECT_GT(crossed_all, 1000);
    }
    const std::pair<const char*, Backend*> walks[] = {{"opencl lanes", lanes.get()},
                                                      {"opencl one ray", ray.get()},
                                                      {"cpu lanes", cpu.get()},
                                                      {"cpu one ray", cpu_rays.get()}};
    for (const auto& [name, b] : walks) {
      const FrameResult g = frame(*b, mesh, a, 64);
      ASSERT_EQ(g.counters.terminated_rays, 0) << name;
      int faces_differ = 0, lengths_differ = 0;
      for (size_t i = 0; i < g.buffers.path.size(); ++i) {
        faces_differ += g.buffers.last_entry[i] != r.buffers.last_entry[i];
        lengths_differ +=
            !(std::fabs(g.buffers.path_before_last[i] - r.buffers.path_before_last[i]) <= 1e-5f);
      }
      EXPECT_EQ(faces_differ, 0) << name;
      EXPECT_EQ(lengths_differ, 0) << name;
    }
  }
}

TEST(KernelFrame, ProjectionSchemesGiveTheSameImage) {
  const TetMesh mesh = build_mesh(make_scene("cube:12"));
  auto cl = opencl(2);
  FrameSpec spec;
  spec.angles = {0, 30, 0};
  spec.width = spec.height = 90;
  spec.projection = ProjectionScheme::Tiles;
  const FrameResult t = render_frame(*cl, mesh, spec);
  spec.projection = ProjectionScheme::All;
  const FrameResult a = render_frame(*cl, mesh, spec);
  EXPECT_EQ(t.buffers.image.rgba, a.buffers.image.rgba);
  EXPECT_EQ(t.buffers.entry, a.buffers.entry);
}

TEST(KernelBuild, BrokenKernelBuildIsReportedAsUnavailable) {
  OpenClOptions o;
  o.extra_build_options = "-Dfloat=no_such_type";  // a bad -D on purpose
  try {
    make_opencl_backend(o);
    FAIL() << "expected BackendUnavailable";
  } catch (const BackendUnavailable& e) {
    EXPECT_EQ(e.reason(), BackendUnavailable::Reason::BuildFailed);
    EXPECT_NE(std::string(e.what()).find("CL_BUILD_PROGRAM_FAILURE"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace pray
