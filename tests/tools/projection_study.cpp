// projection_study — Tables 5.7-5.9 at cluster scale: the face projection
// time of one device when P devices share a frame, for the three schemes.
//
//   projection_study SCENE SIZE P[,P...] [RX RY RZ]   (SCENE: cube:N ... or a mesh file)
//
// The frame's tiles are pray's plan for P devices (plan/frame_planner.h:
// the adaptive quadtree of section 4.1.1 with its balance stop and tile cap,
// from the per-pixel steps of a rendered frame of the same view), assigned
// to P devices by Makespan.  Then, on one core and one device after the other:
//   traditional  every visible face over the whole screen (what each
//                rendering thread does in the dissertation's traditional
//                scheme, so its time is the per-device time for any P);
//   tiles        faces-per-tile (4.2.1) over the device's tiles;
//   quadtree     faces-per-quadtree (4.2.2) over the device's sub-quadtree.
// The devices run in parallel, so the frame waits for the slowest: the
// report gives the maximum and the mean over devices of each scheme, and
// the counts behind them (candidate faces, entries written).  One JSON line
// per P on stdout.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <string>
#include <vector>

#include "mesh/loaders.h"
#include "mesh/scenes.h"
#include "plan/frame_planner.h"
#include "render/backend.h"
#include "render/frame_cells.h"
#include "render/projection.h"
#include "render/single_frame.h"
#include "schedule/schedule.h"
#include "tiling/cost_map.h"
#include "tiling/quadtree.h"

using namespace pray;

namespace {

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

struct Work {
  double ms = 0;
  int64_t candidates = 0;  // (face, tile) pairs projected
  int64_t entries = 0;     // per-pixel entries written
};

// Faces-per-tile or faces-per-quadtree for one device's tiles.
Work project_device(const TetMesh& mesh, const std::vector<double>& screen,
                    const VisibleFaces& faces, const Decomposition& d, const std::vector<int>& list,
                    ProjectionScheme scheme, int height) {
  Work w;
  if (list.empty()) return w;
  const auto t0 = std::chrono::steady_clock::now();
  const SubQuadtree tree = sub_quadtree(d, list);  // what the master sends (Figure 4.9)
  std::vector<std::vector<int32_t>> candidates;
  device_candidates(faces, d.tiles, list, scheme, &tree, candidates);
  EntryLists<double> lists;
  for (size_t k = 0; k < list.size(); ++k) {
    project_faces(mesh, screen, faces, candidates[k].data(), candidates[k].size(),
                  d.tiles[size_t(list[k])], height, lists);
    w.candidates += int64_t(candidates[k].size());
    w.entries += lists.entries();
  }
  w.ms = ms_since(t0);
  return w;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4 && argc != 7) {
    std::fprintf(stderr, "usage: projection_study SCENE SIZE P[,P...] [RX RY RZ]\n");
    return 2;
  }
  try {
    const std::string source = argv[1];
    const int size = std::atoi(argv[2]);
    std::vector<int> device_counts;
    for (const char* p = argv[3]; *p;) {
      char* end = nullptr;
      device_counts.push_back(int(std::strtol(p, &end, 10)));
      if (end == p || device_counts.back() < 1) throw std::runtime_error("bad P list");
      p = *end == ',' ? end + 1 : end;
    }
    if (size < 16 || device_counts.empty()) throw std::runtime_error("bad SIZE or P");
    ViewAngles angles{30, 30, 0};
    if (argc == 7) angles = {std::atof(argv[4]), std::atof(argv[5]), std::atof(argv[6])};
    const bool scene = source.find(':') != std::string::npos || source == "demo";
    const TetMesh mesh = build_mesh(scene ? make_scene(source) : load_mesh_file(source));

    // The cost estimate: the steps of every ray of a frame of this view.
    auto cpu = make_cpu_backend(0);
    FrameSpec spec;
    spec.angles = angles;
    spec.width = spec.height = size;
    spec.tiles = 32;
    const FrameResult frame = render_frame(*cpu, mesh, spec);

    const Camera camera = fit_camera(mesh, angles, size, size);
    std::vector<double> screen;
    screen_vertices(mesh, camera, screen);
    auto t0 = std::chrono::steady_clock::now();
    const VisibleFaces faces = find_visible_faces(mesh, screen, size, size);
    const double visible_ms = ms_since(t0);

    // Traditional: all visible faces over the whole screen.
    Work all;
    {
      t0 = std::chrono::steady_clock::now();
      std::vector<int32_t> every(faces.size());
      std::iota(every.begin(), every.end(), 0);
      EntryLists<double> lists;
      project_faces(mesh, screen, faces, every.data(), every.size(), Tile{0, 0, size, size}, size,
                    lists);
      all.ms = ms_since(t0);
      all.candidates = int64_t(every.size());
      all.entries = lists.entries();
    }

    for (const int devices : device_counts) {
      // The second frame of a still view: planned from the first's steps.
      FramePlanner planner{PlannerOptions{}};
      const FramePlan& first = planner.plan(size, size, devices, {});
      CellFrame cells;
      cells.reset(first.cells, camera, false, false);
      FrameContext seen;
      seen.mesh = &mesh;
      seen.camera = camera;
      add_frame_cells(frame.buffers, seen, {Tile{0, 0, size, size}}, cells);
      planner.observe(cells);
      const FramePlan& plan = planner.plan(size, size, devices, {});
      const Decomposition& d = *plan.decomposition;
      const auto& assignment = plan.assignment;
      std::printf(
          "{\"source\": \"%s\", \"size\": %d, \"devices\": %d, \"tets\": %zu, "
          "\"visible_faces\": %zu, \"tile_count\": %zu, \"visible_faces_ms\": %.3f, ",
          source.c_str(), size, devices, mesh.tets.size(), faces.size(), d.tiles.size(),
          visible_ms);
      std::printf(
          " \"traditional\": {\"max_ms\": %.3f, \"mean_ms\": %.3f, \"candidates\": %lld, "
          "\"entries\": %lld}",
          all.ms, all.ms, static_cast<long long>(all.candidates),
          static_cast<long long>(all.entries));
      for (const auto scheme : {ProjectionScheme::Tiles, ProjectionScheme::Quadtree}) {
        double max_ms = 0, sum_ms = 0;
        int64_t max_candidates = 0, entries = 0;
        for (const auto& list : assignment) {
          const Work w = project_device(mesh, screen, faces, d, list, scheme, size);
          max_ms = std::max(max_ms, w.ms);
          sum_ms += w.ms;
          max_candidates = std::max(max_candidates, w.candidates);
          entries += w.entries;
        }
        std::printf(
            ", \"%s\": {\"max_ms\": %.3f, \"mean_ms\": %.3f, \"max_candidates\": %lld, "
            "\"entries\": %lld}",
            scheme == ProjectionScheme::Tiles ? "tiles" : "quadtree", max_ms,
            sum_ms / double(devices), static_cast<long long>(max_candidates),
            static_cast<long long>(entries));
      }
      std::printf("}\n");
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "projection_study: %s\n", e.what());
    return 1;
  }
  return 0;
}
