// host/app/cluster_startup.h — a rank's start-up in cluster mode
// (docs/cluster.md): the mesh, the context and the backend on every rank,
// and what the ranks tell each other before the first frame.
// Owns: the start-up's steps in their order and the agreement on them:
// every rank runs every step, and when a step fails on any rank, every rank
// stops with the lowest failing rank's exit code while rank 0 prints its
// line once.  Then the leaders' side of the frames (serve_frames) and the
// master's executor over every rank.
#pragma once

#ifdef PRAY_WITH_MPI

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/render_options.h"
#include "app/render_setup.h"
#include "app/series_source.h"
#include "cluster/mpi_session.h"

namespace pray {

// What a rank holds after the start-up.
struct ClusterStart {
  ClusterStart() = default;
  ClusterStart(const ClusterStart&) = delete;
  ClusterStart& operator=(const ClusterStart&) = delete;

  RenderSetup setup;
  std::optional<SeriesSource> series;  // a time series' files, where this rank reads them
  mpi::ClusterOptions cluster;
  std::vector<int> devices_per_rank;
  std::vector<std::string> device_names;  // the master's: "rank R: <device>", every rank's
};

// A start-up step failed on some rank; every rank throws it, with the code
// every rank exits with (rank 0 has printed the line).
class StartupFailed : public std::runtime_error {
 public:
  StartupFailed(const std::string& message, int exit_code)
      : std::runtime_error(message), exit_code_(exit_code) {}
  int exit_code() const { return exit_code_; }

 private:
  int exit_code_;
};

// Every rank loads the mesh itself when the file is readable everywhere,
// else rank 0 loads it and broadcasts it; a .pvtu readable everywhere is
// read a share of its pieces a rank.  `o` takes a time series' frame count
// and range from rank 0.  Collective; throws StartupFailed.
void start_cluster(mpi::Session& session, RenderOptions& o, ClusterStart& start);

// A leader's frames (rank > 0): the master's plans rendered until it says
// stop.
void serve_frames(mpi::Session& session, const RenderOptions& o, ClusterStart& start);

// The master's executor over every rank's devices.
std::unique_ptr<FrameExecutor> master_executor(mpi::Session& session, ClusterStart& start);

}  // namespace pray

#endif
