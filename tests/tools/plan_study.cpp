// plan_study — the master's planning time for P devices, by part, against
// the image size: what a frame of an orbit costs the planner once the frame
// before it has rendered (docs/benchmarks/cluster/NOTES.md).
//
//   plan_study MESH SIZE[,SIZE...] P REPEATS [STRIDE]   (MESH: cube:N ... or a mesh file)
//
// Per size, frames 0 and 1 of an orbit of STRIDE degrees (default 2) are
// planned for 2 cpu devices and P virtual ones (plan/frame_planner.h, the
// defaults of pray render), rendered and observed; then frame 2 is planned
// REPEATS times from the same observations, each time with its screen
// visibility worked out beforehand (FramePlanner::prepare, as the frame
// loop does while frame 1 renders).  One JSON line a size: cells, tiles,
// the visibility on 1 and on all threads, and the plan's critical part
// (warp, decomposition, distribution), medians over the repeats; beside them
// the modelled P-device frame (the 2 devices' render time of frame 1,
// summed, over P).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "mesh/loaders.h"
#include "mesh/scenes.h"
#include "optics/transfer_function.h"
#include "plan/estimate_warp.h"
#include "plan/frame_planner.h"
#include "render/backend.h"
#include "render/frame_cells.h"
#include "render/frame_context.h"
#include "screen/visibility.h"
#include "util/parallel.h"
#include "view/camera.h"

using namespace pray;

namespace {

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

std::vector<int> int_list(const char* text) {
  std::vector<int> out;
  for (const char* p = text; *p;) {
    char* end = nullptr;
    out.push_back(int(std::strtol(p, &end, 10)));
    if (end == p || out.back() < 1) throw std::runtime_error(std::string("bad list ") + text);
    p = *end == ',' ? end + 1 : end;
  }
  return out;
}

// A rendered frame's cells as its plan asks for them.
CellFrame render_and_measure(Backend& cpu, FrameContext& ctx, const FramePlan& plan,
                             double& render_ms_summed) {
  ctx.quadtree = plan.decomposition ? &plan.quadtree : nullptr;
  FrameBuffers buffers;
  buffers.resize(ctx.camera.width, ctx.camera.height);
  FrameCounters counters;
  cpu.render(ctx, plan.tiles, plan.assignment, buffers, counters);
  render_ms_summed = 0;
  for (const auto& d : counters.devices) render_ms_summed += d.render_ms;
  CellFrame cells;
  cells.reset(plan.cells, ctx.camera, plan.warp_inputs, plan.path_cost);
  add_frame_cells(buffers, ctx, plan.tiles, cells);
  return cells;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5 && argc != 6) {
    std::fprintf(stderr, "usage: plan_study MESH SIZE[,SIZE...] P REPEATS [STRIDE]\n");
    return 2;
  }
  try {
    const std::string source = argv[1];
    const std::vector<int> sizes = int_list(argv[2]);
    const int virtual_devices = std::atoi(argv[3]), repeats = std::max(1, std::atoi(argv[4]));
    const double stride = argc == 6 ? std::atof(argv[5]) : 2.0;
    const bool scene = source.find(':') != std::string::npos || source == "demo";
    const TetMesh mesh = build_mesh(scene ? make_scene(source) : load_mesh_file(source));
    const int devices = 2;
    auto cpu = make_cpu_backend(devices);
    FrameContext ctx = make_frame_context(mesh, load_transfer_function("rainbow"), FrameSettings{});

    for (const int size : sizes) {
      PlannerOptions po;
      po.virtual_devices = virtual_devices;
      const auto camera = [&](int f) { return fit_camera(mesh, {0, f * stride, 0}, size, size); };
      const Camera cameras[3] = {camera(0), camera(1), camera(2)};
      // Frames 0 and 1 rendered once; their cells replayed for every repeat.
      CellFrame observed[2];
      double render_ms = 0;
      {
        FramePlanner planner(po);
        for (int f = 0; f < 2; ++f) {
          ctx.camera = cameras[f];
          const FramePlan& plan = planner.plan(size, size, devices, {}, &cameras[f], &mesh);
          observed[f] = render_and_measure(*cpu, ctx, plan, render_ms);
          CellFrame copy = observed[f];
          planner.observe(copy);
        }
      }
      const CellGrid grid = po.cell_grid(size, size, devices);
      std::vector<double> visibility_one, visibility_all, warp, decomposition, distribution,
          warp_alone, warp_cpu, plan_cpu;
      size_t tiles = 0;
      for (int r = 0; r < repeats; ++r) {
        CellVisibility v;
        auto t0 = std::chrono::steady_clock::now();
        visible_cells(mesh, cameras[1], cameras[2], grid, v, 1);
        visibility_one.push_back(ms_since(t0));
        t0 = std::chrono::steady_clock::now();
        visible_cells(mesh, cameras[1], cameras[2], grid, v, usable_cpus());
        visibility_all.push_back(ms_since(t0));

        // the warp alone, wall and process CPU time (less moved by other load)
        std::vector<double> estimate;
        timespec c0{}, c1{};
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
        t0 = std::chrono::steady_clock::now();
        warp_cells(observed[1], cameras[2], grid, po.warp_points, &v, estimate);
        warp_alone.push_back(ms_since(t0));
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
        warp_cpu.push_back(1e3 * double(c1.tv_sec - c0.tv_sec) +
                           1e-6 * double(c1.tv_nsec - c0.tv_nsec));

        FramePlanner planner(po);
        for (int f = 0; f < 2; ++f) {
          planner.plan(size, size, devices, {}, &cameras[f], &mesh);
          CellFrame copy = observed[f];
          planner.observe(copy);
        }
        planner.prepare(cameras[1], cameras[2], &mesh, size, size, devices);
        // the prepared visibility done before the plan, as behind a frame's render
        std::this_thread::sleep_for(
            std::chrono::duration<double, std::milli>(2 * visibility_one.back() + 5));
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
        const FramePlan& plan = planner.plan(size, size, devices, {}, &cameras[2], &mesh);
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
        plan_cpu.push_back(1e3 * double(c1.tv_sec - c0.tv_sec) +
                           1e-6 * double(c1.tv_nsec - c0.tv_nsec));
        warp.push_back(plan.warp_ms);
        decomposition.push_back(plan.decomposition_ms - plan.visibility_ms);
        distribution.push_back(plan.distribution_ms);
        tiles = plan.tiles.size();
      }
      std::printf(
          "{\"source\": \"%s\", \"size\": %d, \"virtual_devices\": %d, \"cells\": %zu, "
          "\"cell_side\": %d, \"tiles\": %zu, \"threads\": %d, \"visibility_1_ms\": %.3f, "
          "\"visibility_all_ms\": %.3f, \"warp_ms\": %.3f, \"warp_alone_ms\": %.3f, "
          "\"warp_cpu_ms\": %.3f, \"decomposition_ms\": %.3f, "
          "\"distribution_ms\": %.3f, \"plan_cpu_ms\": %.3f, \"modelled_frame_ms\": %.3f}\n",
          source.c_str(), size, virtual_devices, grid.count(), grid.side, tiles, usable_cpus(),
          median(visibility_one), median(visibility_all), median(warp), median(warp_alone),
          median(warp_cpu), median(decomposition), median(distribution), median(plan_cpu),
          render_ms / virtual_devices);
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plan_study: %s\n", e.what());
    return 1;
  }
  return 0;
}
