// host/cluster/executor.h — renders a planned frame on every device of the
// job: the devices of this process (LocalExecutor) or of all MPI ranks
// (the master's MasterExecutor, mpi_session.cpp).  Owns the division of one
// frame's work among processes and the merging of their sub-images; the
// frame loop (app) sees the same interface either way.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "plan/cell_frame.h"
#include "plan/frame_planner.h"
#include "render/backend.h"
#include "render/frame_cells.h"
#include "util/fault.h"
#include "util/parallel.h"
#include "util/timer.h"

namespace pray {

// One rank's frame by phase (Table 5.12's split), as it measured it: a
// leader's wait for its plan, render, encoding and sending (of its previous
// result); the master's wait for sub-images after its own tiles, render, and
// sending of the plans.
struct RankPhases {
  double wait_ms = 0, render_ms = 0, encode_ms = 0, send_ms = 0;
  int64_t rays = 0;  // its pixels with a ray (what its sub-image carries)
};

// Master-side times of the phases of section 5.2 that happen here.
struct ExchangeTimes {
  double distribution = 0;     // encoding and sending the plans
  double plan_ahead = 0;       // --pipeline: planning the next frame meanwhile
  double plan_ahead_late = 0;  // ... how long it went on after this process's own tiles were done
  double encode = 0;           // slowest leader's encoding of its sub-image
  double send = 0;             // waiting for sub-images after rendering its own
  double merge = 0;            // decoding them into the final raster
  double cells = 0;            // the master's own tiles' cells (frame_cells.h)
  std::optional<int64_t> message_bytes;       // encoded sub-images received
  std::optional<int64_t> message_chunks;      // the MPI messages that carried them
  int64_t raw_bytes = 0;                      // the full rasters they stand for
  std::optional<int> merged_while_rendering;  // sub-images merged before the own tiles were done
  std::vector<RankPhases> ranks;              // by rank; empty for a single process
};

// The next frame, planned while this one renders (--pipeline): its context
// (camera, mesh, quadtree) and plan, alive until that frame has rendered.
struct AheadFrame {
  const FrameContext* ctx = nullptr;
  int frame = 0;
  const FramePlan* plan = nullptr;
};
// Plans the next frame, or says there is none.
using PlanAhead = std::function<std::optional<AheadFrame>()>;

class FrameExecutor {
 public:
  virtual ~FrameExecutor() = default;
  virtual int devices() const = 0;  // all devices of all ranks
  virtual int ranks() const { return 1; }
  virtual std::string device_name(int device) const = 0;
  // Renders plan on all devices into out (zeroed, full size) and measures
  // the cells of the next frame's estimate into `cells` (plan.cells' grid:
  // every rank its own tiles', summed on the master; out's per-pixel costs
  // are the master's own tiles' only).  counters sums every rank;
  // counters.devices lists every device with its rank.
  // `ahead`, when set, is called once while the frame renders; the plans of
  // the frame it returns go out at once, so that a leader starts that frame
  // as soon as it has sent this one (the next render() sends them no more).
  virtual void render(const FrameContext& ctx, int frame, const FramePlan& plan, FrameBuffers& out,
                      CellFrame& cells, FrameCounters& counters, ExchangeTimes& times,
                      const PlanAhead& ahead) = 0;
  // Bytes every other rank takes before the next frame's plan: a time
  // series' next mesh (mesh_codec.h) for ranks that cannot read its files.
  // A single process has no one to send them to.
  virtual void share_mesh(std::vector<uint8_t> /*bytes*/) {}
  // After the last frame (tells leaders to leave their loop).
  virtual void finish() {}
};

class LocalExecutor final : public FrameExecutor {
 public:
  explicit LocalExecutor(Backend& backend) : backend_(backend) {}
  int devices() const override { return backend_.device_count(); }
  std::string device_name(int d) const override { return backend_.device_name(d); }
  void render(const FrameContext& ctx, int frame, const FramePlan& plan, FrameBuffers& out,
              CellFrame& cells, FrameCounters& counters, ExchangeTimes& times,
              const PlanAhead& ahead) override {
    inject_rank_fault(0, frame);  // PRAY_FAULT=throw|exit|hang@0[:F] (util/fault.h)
    out.reset(ctx.camera.width, ctx.camera.height, plan.tiles, true, usable_cpus());
    // No one to send the next frame's plans to: planned as a cluster would,
    // for the same estimate, on a thread of its own while the tiles render,
    // so that its time past the render is what a cluster's devices would
    // wait for.
    Clock::time_point rendered, planned;
    run_on_threads(ahead ? 2 : 1, [&](size_t part) {
      if (part == 1) {
        const auto t0 = Clock::now();
        ahead();
        planned = Clock::now();
        times.plan_ahead = ms_since(t0);
        return;
      }
      inject_rank_delay(0, frame);  // PRAY_FAULT=late@0
      backend_.render(ctx, plan.tiles, plan.assignment, out, counters);
      rendered = Clock::now();
      cells.reset(plan.cells, ctx.camera, plan.warp_inputs, plan.path_cost);
      add_frame_cells(out, ctx, plan.tiles, cells);
      times.cells = ms_since(rendered);
    });
    if (ahead)
      times.plan_ahead_late =
          std::max(0.0, std::chrono::duration<double, std::milli>(planned - rendered).count());
  }

 private:
  Backend& backend_;
};

}  // namespace pray
