// host/cluster/mpi_session.h — cluster mode (Figure 4.1): rank 0 is the
// master (a leader with devices that also decomposes, distributes and
// merges), every other rank a leader that renders the tiles it is sent.
// Owns: MPI start-up and shut-down, agreement on start-up errors, mesh
// broadcast, the master's executor (plans out, sub-images in, merged as they
// arrive, not in rank order), the leaders' loop, timeouts on receives and
// the stop-everything path when a rank fails (one message naming the rank,
// MPI_Abort).  Messages are those of messages.h / span_codec.h.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cluster/executor.h"
#include "cluster/span_codec.h"

namespace pray::mpi {

// True when this process was started by mpirun/srun (then pray uses MPI).
bool launched_under_mpi();

// The largest MPI message pray sends: 2^30 bytes (MPI counts are int), or
// PRAY_MPI_CHUNK_BYTES when set (the tests force small chunks with it).
// Larger messages (sub-images, plans, error reports, the mesh broadcast) go
// in chunks.
uint64_t chunk_bytes();

class Session {
 public:
  Session();
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }

  // Collective: every rank says whether its step succeeded.  When any
  // failed, returns false everywhere and `message` holds, on every rank,
  // "rank R: <its error>" for the lowest failing rank (and `exit_code` its
  // code).  `my_message` is ignored where ok.
  bool agree(bool ok, const std::string& my_message, int my_exit_code, std::string& message,
             int& exit_code);
  bool all_true(bool mine);  // logical AND over ranks
  std::vector<int> allgather(int mine);
  std::vector<std::string> gather_to_master(const std::string& mine);
  // Broadcasts bytes from rank `root` (any size; sent in chunks).
  void broadcast(std::vector<uint8_t>& bytes, int root = 0);
  // Every rank's bytes on every rank, by rank (any sizes).
  std::vector<std::vector<uint8_t>> allgather_bytes(const std::vector<uint8_t>& mine);
  // Ends every rank now: the last thing a rank does after reporting.
  [[noreturn]] void abort(int exit_code);

 private:
  int rank_ = 0, size_ = 1;
};

struct ClusterOptions {
  SpanCodecOptions codec;
  double timeout_s = 600;  // longest wait for a message before the job stops
  int width = 0, height = 0;
};

// The master's executor over all ranks.  devices_per_rank and names come
// from Session::allgather / gather_to_master at start-up.
std::unique_ptr<FrameExecutor> make_master_executor(Session& session, Backend& local,
                                                    const ClusterOptions& options,
                                                    const std::vector<int>& devices_per_rank,
                                                    const std::vector<std::string>& device_names);

// What a leader renders frame `frame` with: its context, complete except
// for camera and quadtree (its mesh what the frame walks before a near
// plane).  The same every frame, or a time series' file's: `mesh` is then
// the frame's mesh as mesh_codec.h bytes when the master sent it (ranks
// that cannot read the files), else null (the rank reads the file itself).
using LeaderFrames =
    std::function<const FrameContext&(int frame, const std::vector<uint8_t>* mesh)>;

// A leader's loop (rank > 0): receive plans until told to stop, render,
// encode, send.
void serve(Session& session, Backend& local, const LeaderFrames& frames,
           const ClusterOptions& options);

// Test hook (docs/reliability.md, util/fault.h): PRAY_FAULT=throw@R[:F] |
// exit@R[:F] | hang@R[:F] makes rank R throw, die or hang at frame F (without
// :F at the first frame it renders).
void maybe_inject_fault(int rank, int frame);

}  // namespace pray::mpi
