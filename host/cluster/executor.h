// host/cluster/executor.h — renders a planned frame on every device of the
// job: the devices of this process (LocalExecutor) or of all MPI ranks
// (the master's MasterExecutor, mpi_session.cpp).  Owns the division of one
// frame's work among processes and the merging of their sub-images; the
// frame loop (app) sees the same interface either way.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "plan/frame_planner.h"
#include "render/backend.h"
#include "util/fault.h"

namespace pray {

// Master-side times of the phases of section 5.2 that happen here.
struct ExchangeTimes {
  double distribution = 0;                // encoding and sending the plans
  double encode = 0;                      // slowest leader's encoding of its sub-image
  double send = 0;                        // waiting for sub-images after rendering its own
  double merge = 0;                       // decoding them into the final raster
  std::optional<int64_t> message_bytes;   // encoded sub-images received
  std::optional<int64_t> message_chunks;  // the MPI messages that carried them
  int64_t raw_bytes = 0;                  // the full rasters they stand for
};

class FrameExecutor {
 public:
  virtual ~FrameExecutor() = default;
  virtual int devices() const = 0;  // all devices of all ranks
  virtual int ranks() const { return 1; }
  virtual std::string device_name(int device) const = 0;
  virtual std::vector<double> device_weights() const = 0;
  // Renders plan on all devices into out (zeroed, full size).  counters
  // sums every rank; counters.devices lists every device with its rank.
  virtual void render(const FrameContext& ctx, int frame, const FramePlan& plan, FrameBuffers& out,
                      FrameCounters& counters, ExchangeTimes& times) = 0;
  // After the last frame (tells leaders to leave their loop).
  virtual void finish() {}
};

class LocalExecutor final : public FrameExecutor {
 public:
  explicit LocalExecutor(Backend& backend) : backend_(backend) {}
  int devices() const override { return backend_.device_count(); }
  std::string device_name(int d) const override { return backend_.device_name(d); }
  std::vector<double> device_weights() const override { return backend_.device_weights(); }
  void render(const FrameContext& ctx, int frame, const FramePlan& plan, FrameBuffers& out,
              FrameCounters& counters, ExchangeTimes&) override {
    inject_rank_fault(0, frame);  // PRAY_FAULT=throw|exit|hang@0[:F] (util/fault.h)
    backend_.render(ctx, plan.tiles, plan.assignment, out, counters);
  }

 private:
  Backend& backend_;
};

}  // namespace pray
