#include "cluster/mpi_session.h"

#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <thread>

#include "cluster/messages.h"
#include "render/frame_context.h"
#include "util/error.h"
#include "util/fault.h"
#include "util/log.h"
#include "util/timer.h"

namespace pray::mpi {
namespace {

constexpr int kTagPlan = 1;
constexpr int kTagResult = 2;
constexpr int kTagError = 3;
constexpr int kTagMesh = 4;  // a time series' next mesh, before its frame's plan

void check(int rc, const char* call) {
  if (rc != MPI_SUCCESS) {
    char text[MPI_MAX_ERROR_STRING];
    int len = 0;
    MPI_Error_string(rc, text, &len);
    throw std::runtime_error(std::string(call) + " failed: " + std::string(text, size_t(len)));
  }
}

// Every wait polls (MPI_Iprobe, MPI_Test) and sleeps between polls, never
// spinning on a core the devices need (Open MPI's blocking calls busy-poll):
// the sleep doubles from kFirstPollUs up to kLongestPollUs, which bounds the
// latency a poll adds.
constexpr int kFirstPollUs = 10, kLongestPollUs = 250;

// Waits for a message with `tag` (or any) from any of `sources` (probed in
// turn; MPI_ANY_SOURCE for any), polling so that a dead or hung peer turns
// into an error after timeout_s.
MPI_Status wait_message_from(const std::vector<int>& sources, double timeout_s, const char* what,
                             int tag = MPI_ANY_TAG) {
  const auto start = Clock::now();
  int delay_us = kFirstPollUs;
  for (;;) {
    for (const int source : sources) {
      int flag = 0;
      MPI_Status st;
      check(MPI_Iprobe(source, tag, MPI_COMM_WORLD, &flag, &st), "MPI_Iprobe");
      if (flag) return st;
    }
    if (ms_since(start) > timeout_s * 1e3)
      throw std::runtime_error(std::string("no ") + what + " after " +
                               std::to_string(int(timeout_s)) + " s (a rank hung or died)");
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us));
    delay_us = std::min(delay_us * 2, kLongestPollUs);
  }
}

MPI_Status wait_message(int source, double timeout_s, const char* what, int tag = MPI_ANY_TAG) {
  return wait_message_from({source}, timeout_s, what, tag);
}

// Completes the requests, polling, or throws after timeout_s.  Plans must be
// delivered before the master starts rendering: larger than the eager limit,
// an Isend only progresses inside MPI calls, so the leaders would otherwise
// start when the master has finished its own tiles.
void complete_all(std::vector<MPI_Request>& requests, double timeout_s, const char* what) {
  const auto start = Clock::now();
  int delay_us = kFirstPollUs;
  for (;;) {
    int done = 0;
    check(MPI_Testall(int(requests.size()), requests.data(), &done, MPI_STATUSES_IGNORE),
          "MPI_Testall");
    if (done) return;
    if (ms_since(start) > timeout_s * 1e3)
      throw std::runtime_error(std::string("could not deliver ") + what + " within " +
                               std::to_string(int(timeout_s)) + " s (a rank hung or died)");
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us));
    delay_us = std::min(delay_us * 2, kLongestPollUs);
  }
}

// Messages of any size: MPI counts are int, so a message is its byte count
// (8 bytes), then its bytes in chunks of at most chunk_bytes() under the same
// tag (MPI keeps the order of one sender's messages of one tag).  A 16384^2
// float sub-image is 4 GiB.  The receiver allocates as chunks arrive, never
// from the count alone: a count that lies ends in a timeout, not in an
// allocation of what it claims.

// Starts sending `bytes` (header from `size_slot`, which must stay alive, as
// must `bytes`, until the requests complete).
void isend_bytes(const std::vector<uint8_t>& bytes, uint64_t& size_slot, int dest, int tag,
                 std::vector<MPI_Request>& requests) {
  size_slot = bytes.size();
  MPI_Request req;
  check(MPI_Isend(&size_slot, 1, MPI_UINT64_T, dest, tag, MPI_COMM_WORLD, &req), "MPI_Isend");
  requests.push_back(req);
  const uint64_t c = chunk_bytes();
  for (uint64_t at = 0; at < bytes.size(); at += c) {
    const int len = int(std::min<uint64_t>(c, bytes.size() - at));
    check(MPI_Isend(bytes.data() + at, len, MPI_BYTE, dest, tag, MPI_COMM_WORLD, &req),
          "MPI_Isend");
    requests.push_back(req);
  }
}

void send_bytes(const std::vector<uint8_t>& bytes, int dest, int tag, double timeout_s = 600) {
  uint64_t size = 0;
  std::vector<MPI_Request> requests;
  isend_bytes(bytes, size, dest, tag, requests);
  complete_all(requests, timeout_s, "a message");
}

// The message whose header `st` probed; `chunks` counts its MPI messages.
std::vector<uint8_t> receive_bytes(const MPI_Status& st, double timeout_s,
                                   int64_t* chunks = nullptr) {
  const int source = st.MPI_SOURCE, tag = st.MPI_TAG;
  int n = 0;
  check(MPI_Get_count(&st, MPI_BYTE, &n), "MPI_Get_count");
  if (n != int(sizeof(uint64_t)))
    throw std::runtime_error("rank " + std::to_string(source) + " sent a message without its size");
  uint64_t size = 0;
  check(MPI_Recv(&size, 1, MPI_UINT64_T, source, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
        "MPI_Recv");
  std::vector<uint8_t> bytes;
  while (bytes.size() < size) {
    const MPI_Status part = wait_message(source, timeout_s, "message chunk", tag);
    check(MPI_Get_count(&part, MPI_BYTE, &n), "MPI_Get_count");
    if (n < 0 || uint64_t(n) > size - bytes.size() || uint64_t(n) > chunk_bytes())
      throw std::runtime_error("rank " + std::to_string(source) +
                               " sent a chunk past its message's size");
    const size_t at = bytes.size();
    bytes.resize(at + size_t(n));
    std::vector<MPI_Request> request(1);
    check(MPI_Irecv(bytes.data() + at, n, MPI_BYTE, source, tag, MPI_COMM_WORLD, &request[0]),
          "MPI_Irecv");
    complete_all(request, timeout_s, "a message chunk");
    if (chunks) ++*chunks;
    if (n == 0) throw std::runtime_error("rank " + std::to_string(source) + " sent an empty chunk");
  }
  return bytes;
}

// An error report: exit code byte, then the message.
std::vector<uint8_t> error_bytes(int code, const std::string& text) {
  std::vector<uint8_t> b(text.size() + 1);
  b[0] = uint8_t(code);
  std::copy(text.begin(), text.end(), b.begin() + 1);
  return b;
}

}  // namespace

uint64_t chunk_bytes() {
  // PRAY_MPI_CHUNK_BYTES: a smaller chunk, for the tests (a test cannot send 2 GiB).
  static const uint64_t chunk = [] {
    constexpr uint64_t kMax = uint64_t(1) << 30;
    const char* text = std::getenv("PRAY_MPI_CHUNK_BYTES");
    if (!text) return kMax;
    char* end = nullptr;
    const unsigned long long v = std::strtoull(text, &end, 10);
    return end != text && *end == '\0' && v > 0 ? std::min<uint64_t>(v, kMax) : kMax;
  }();
  return chunk;
}

bool launched_under_mpi() {
  for (const char* v :
       {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE", "MPI_LOCALNRANKS"})
    if (std::getenv(v)) return true;
  return false;
}

Session::Session() {
  int provided = 0;
  check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  // Errors come back as codes (turned into exceptions by check()).
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  if (size_ > 1) set_log_prefix("pray[rank " + std::to_string(rank_) + "]");
}

Session::~Session() {
  MPI_Finalize();
}

bool Session::all_true(bool mine) {
  int in = mine ? 1 : 0, out = 0;
  check(MPI_Allreduce(&in, &out, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD), "MPI_Allreduce");
  return out == 1;
}

bool Session::agree(bool ok, const std::string& my_message, int my_exit_code, std::string& message,
                    int& exit_code) {
  int first = ok ? size_ : rank_;
  int lowest = size_;
  check(MPI_Allreduce(&first, &lowest, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD), "MPI_Allreduce");
  if (lowest == size_) return true;
  std::vector<uint8_t> bytes;
  if (rank_ == lowest) bytes = error_bytes(my_exit_code, my_message);
  int n = int(bytes.size());
  check(MPI_Bcast(&n, 1, MPI_INT, lowest, MPI_COMM_WORLD), "MPI_Bcast");
  bytes.resize(size_t(n));
  check(MPI_Bcast(bytes.data(), n, MPI_BYTE, lowest, MPI_COMM_WORLD), "MPI_Bcast");
  exit_code = bytes.empty() ? 1 : bytes[0];
  message = "rank " + std::to_string(lowest) + ": " +
            std::string(bytes.begin() + (bytes.empty() ? 0 : 1), bytes.end());
  return false;
}

std::vector<int> Session::allgather(int mine) {
  std::vector<int> all(size_t(size_), 0);
  check(MPI_Allgather(&mine, 1, MPI_INT, all.data(), 1, MPI_INT, MPI_COMM_WORLD), "MPI_Allgather");
  return all;
}

std::vector<std::string> Session::gather_to_master(const std::string& mine) {
  const int n = int(mine.size());
  std::vector<int> sizes(size_t(size_), 0), offsets(size_t(size_), 0);
  check(MPI_Gather(&n, 1, MPI_INT, sizes.data(), 1, MPI_INT, 0, MPI_COMM_WORLD), "MPI_Gather");
  int total = 0;
  for (int r = 0; r < size_; ++r) offsets[size_t(r)] = total, total += sizes[size_t(r)];
  std::vector<char> all(size_t(std::max(total, 1)));
  check(MPI_Gatherv(mine.data(), n, MPI_CHAR, all.data(), sizes.data(), offsets.data(), MPI_CHAR, 0,
                    MPI_COMM_WORLD),
        "MPI_Gatherv");
  std::vector<std::string> out;
  if (rank_ == 0)
    for (int r = 0; r < size_; ++r)
      out.emplace_back(all.data() + offsets[size_t(r)], size_t(sizes[size_t(r)]));
  return out;
}

void Session::broadcast(std::vector<uint8_t>& bytes, int root) {
  uint64_t n = bytes.size();
  check(MPI_Bcast(&n, 1, MPI_UINT64_T, root, MPI_COMM_WORLD), "MPI_Bcast");
  bytes.resize(size_t(n));
  const uint64_t chunk = chunk_bytes();  // MPI counts are int
  for (uint64_t at = 0; at < n; at += chunk) {
    const int len = int(std::min(chunk, n - at));
    check(MPI_Bcast(bytes.data() + at, len, MPI_BYTE, root, MPI_COMM_WORLD), "MPI_Bcast");
  }
}

std::vector<std::vector<uint8_t>> Session::allgather_bytes(const std::vector<uint8_t>& mine) {
  // One broadcast from each rank in turn: any sizes, in chunks.
  std::vector<std::vector<uint8_t>> all(static_cast<size_t>(size_));
  for (int r = 0; r < size_; ++r) {
    if (r == rank_) all[size_t(r)] = mine;
    broadcast(all[size_t(r)], r);
  }
  return all;
}

void Session::abort(int exit_code) {
  std::fflush(stdout);
  std::fflush(stderr);
  MPI_Abort(MPI_COMM_WORLD, exit_code);
  std::_Exit(exit_code);  // MPI_Abort does not return; be sure
}

void maybe_inject_fault(int rank, int frame) {
  inject_rank_fault(rank, frame);
}

namespace {

class MasterExecutor final : public FrameExecutor {
 public:
  MasterExecutor(Session& session, Backend& local, const ClusterOptions& options,
                 std::vector<int> devices_per_rank, std::vector<std::string> names)
      : session_(session),
        local_(local),
        options_(options),
        per_rank_(std::move(devices_per_rank)),
        names_(std::move(names)) {
    offset_.assign(per_rank_.size() + 1, 0);
    for (size_t r = 0; r < per_rank_.size(); ++r) offset_[r + 1] = offset_[r] + per_rank_[r];
  }

  int devices() const override { return offset_.back(); }
  int ranks() const override { return session_.size(); }
  std::string device_name(int d) const override {
    return d < int(names_.size()) ? names_[size_t(d)] : "device " + std::to_string(d);
  }

  void render(const FrameContext& ctx, int frame, const FramePlan& plan, FrameBuffers& out,
              CellFrame& cells, FrameCounters& counters, ExchangeTimes& times,
              const PlanAhead& ahead) override {
    const int size = session_.size();
    auto t0 = Clock::now();
    send_frame_inputs(ctx, frame, plan);
    times.distribution = ms_since(t0);

    // The master renders its own devices' tiles straight into the frame, on
    // a thread of its own, while this thread (the only one that calls MPI:
    // MPI_THREAD_FUNNELED) receives the leaders' sub-images and merges them
    // into the other tiles' pixels as they arrive: the two write disjoint
    // pixels, and a leader's result waits for no master tile.
    maybe_inject_fault(0, frame);
    std::vector<std::vector<int>> own(plan.assignment.begin(),
                                      plan.assignment.begin() + offset_[1]);
    std::vector<Tile> own_tiles_list, leader_tiles;
    std::vector<char> is_own(plan.tiles.size(), 0);
    for (const auto& list : own)
      for (const int t : list)
        own_tiles_list.push_back(plan.tiles[size_t(t)]), is_own[size_t(t)] = 1;
    for (size_t t = 0; t < plan.tiles.size(); ++t)
      if (!is_own[t]) leader_tiles.push_back(plan.tiles[t]);
    // What the own tiles render first; the leaders' below, while they render.
    out.reset(ctx.camera.width, ctx.camera.height, own_tiles_list, false, usable_cpus());
    // The leaders' cells are added into `cells` as they arrive, the own
    // tiles' into own_cells_ on the render thread (integer sums: the order
    // does not matter).
    cells.reset(plan.cells, ctx.camera, plan.warp_inputs, plan.path_cost);
    own_cells_.reset(plan.cells, ctx.camera, plan.warp_inputs, plan.path_cost);
    const auto t_render = Clock::now();
    std::atomic<bool> rendered{false};
    double render_ms = 0, cells_ms = 0;
    std::exception_ptr render_error;
    std::thread own_tiles([&] {
      try {
        inject_rank_delay(0, frame);  // PRAY_FAULT=late@0 (util/fault.h)
        local_.render(ctx, plan.tiles, own, out, counters);
        render_ms = ms_since(t_render);
        const auto t_cells = Clock::now();
        add_frame_cells(out, ctx, own_tiles_list, own_cells_);
        cells_ms = ms_since(t_cells);
      } catch (...) {
        render_error = std::current_exception();
        render_ms = ms_since(t_render);
      }
      rendered.store(true, std::memory_order_release);
    });
    struct Joiner {  // on every way out, a receive that throws included
      std::thread& t;
      ~Joiner() {
        if (t.joinable()) t.join();
      }
    } joiner{own_tiles};
    // The leaders send their busy pixels only: the others must read zero (the
    // tiles cover the image; the own tiles' pixels, being rendered, are not
    // touched).
    out.clear_image(leader_tiles);

    // --pipeline: the next frame planned and its plans on their way while
    // the own tiles render; a leader takes them once it has sent this frame.
    send_plans_ahead(ahead, times);
    const double ahead_done_ms = ahead ? ms_since(t_render) : 0;

    // Sub-images in, merged as they arrive.
    const PixelOwners owners = pixel_owners(plan, out.image.width, out.image.height);
    const size_t record = pixel_record_bytes(options_.codec);
    ResultLedger ledger(size, frame);
    Gathered g;
    times.ranks.assign(size_t(size), RankPhases{});
    // Only from the ranks this frame still waits for: with --pipeline a
    // leader may send its next frame's result before a slower one sends
    // this frame's.
    std::vector<int> waiting;
    for (int r = 1; r < size; ++r) waiting.push_back(r);
    while (!waiting.empty()) {
      const MPI_Status st = wait_message_from(waiting, options_.timeout_s, "sub-image");
      waiting.erase(std::find(waiting.begin(), waiting.end(), st.MPI_SOURCE));
      merge_result(st, !rendered.load(std::memory_order_acquire), ledger, owners, out, cells, times,
                   g);
    }
    const double all_in_ms = ms_since(t_render);
    // every leader has sent this frame and waits for the next one's plan
    complete_all(ahead_.requests, options_.timeout_s, "the next frame's plans");
    own_tiles.join();
    if (render_error) std::rethrow_exception(render_error);
    // the next frame's plans ready this long after the own tiles were done
    // (a balanced frame's leaders finish with them)
    if (ahead) times.plan_ahead_late = std::max(0.0, ahead_done_ms - render_ms);
    const auto t_add = Clock::now();
    cells.add(own_cells_);
    times.cells = cells_ms + ms_since(t_add);
    add_leaders(g, render_ms, all_in_ms,
                int64_t(out.image.width) * out.image.height * int64_t(record), counters, times);
  }

 private:
  // What a frame's leaders' results add up to, merged one by one.
  struct Gathered {
    double merge_ms = 0, merge_after_ms = 0;  // all merging; merging after the own tiles
    int64_t bytes = 0, chunks = 0;
    int merged_while_rendering = 0;
    FrameCounters leaders;  // the leaders' counts, added once the own tiles are done
  };

  // The leaders' counts after the master's own, every device by its number;
  // the frame's exchange times (`raw_frame_bytes`: a full raster's).
  void add_leaders(const Gathered& g, double render_ms, double all_in_ms, int64_t raw_frame_bytes,
                   FrameCounters& counters, ExchangeTimes& times) const {
    for (auto& d : counters.devices) d.rank = 0;
    const int64_t own_rays = counters.rays;
    counters.add(g.leaders);
    counters.devices.insert(counters.devices.end(), g.leaders.devices.begin(),
                            g.leaders.devices.end());
    std::sort(counters.devices.begin(), counters.devices.end(),
              [](const DeviceReport& a, const DeviceReport& b) { return a.device < b.device; });
    times.message_chunks = g.chunks;
    // Waiting for sub-images after the own tiles: from their end to the last
    // result, less the merging done meanwhile.
    times.send = std::max(0.0, all_in_ms - render_ms - g.merge_after_ms);
    times.merge = g.merge_ms;
    times.merged_while_rendering = g.merged_while_rendering;
    times.ranks[0] = {times.send, render_ms, 0.0, times.distribution, own_rays};
    times.message_bytes = g.bytes;
    times.raw_bytes = int64_t(session_.size() - 1) * raw_frame_bytes;
  }

  // --pipeline: the next frame planned and its plans on their way (ahead_).
  void send_plans_ahead(const PlanAhead& ahead, ExchangeTimes& times) {
    ahead_.requests.clear();
    if (!ahead) return;
    const auto t_ahead = Clock::now();
    if (const std::optional<AheadFrame> next = ahead()) {
      isend_plans(*next->ctx, next->frame, *next->plan, ahead_);
      sent_ahead_ = next->frame;
    }
    times.plan_ahead = ms_since(t_ahead);
  }

  // The frame's mesh (a time series' next file) and plans to every leader,
  // unless the plans went with the frame before (--pipeline).
  void send_frame_inputs(const FrameContext& ctx, int frame, const FramePlan& plan) {
    const int size = session_.size();
    if (!mesh_.empty()) {
      for (int r = 1; r < size; ++r) send_bytes(mesh_, r, kTagMesh);
      mesh_.clear();
      mesh_.shrink_to_fit();
    }
    if (sent_ahead_ != frame) {
      Outgoing plans;
      isend_plans(ctx, frame, plan, plans);
      complete_all(plans.requests, options_.timeout_s, "the frame plans");
    }
  }

  // Which rank renders each pixel: a sub-image may write its sender's only.
  PixelOwners pixel_owners(const FramePlan& plan, int width, int height) const {
    std::vector<int32_t> rank_of_tile(plan.tiles.size(), -1);
    for (int r = 0; r < session_.size(); ++r)
      for (int d = offset_[size_t(r)]; d < offset_[size_t(r) + 1]; ++d)
        for (const int t : plan.assignment[size_t(d)]) rank_of_tile[size_t(t)] = r;
    return PixelOwners(width, height, plan.tiles, rank_of_tile);
  }

  // The message `st` announces: a leader's error ends the job; a result is
  // checked against the ledger and its pixels and cells merged into the
  // frame (`during`: while the own tiles still render).
  void merge_result(const MPI_Status& st, bool during, ResultLedger& ledger,
                    const PixelOwners& owners, FrameBuffers& out, CellFrame& cells,
                    ExchangeTimes& times, Gathered& g) {
    std::vector<uint8_t> msg = receive_bytes(st, options_.timeout_s, &g.chunks);
    if (st.MPI_TAG == kTagError) {
      const int code = msg.empty() ? 1 : msg[0];
      log_error("rank " + std::to_string(st.MPI_SOURCE) + ": " +
                std::string(msg.begin() + (msg.empty() ? 0 : 1), msg.end()));
      session_.abort(code);
    }
    const auto m0 = Clock::now();
    ByteView spans, cell_bytes;
    RankResult res = decode_result_in_place(msg.data(), msg.size(), spans, cell_bytes);
    // The rank is the sender's, as MPI saw it; the result's own claim is
    // checked against it, and each rank is taken once a frame.
    const int rank = st.MPI_SOURCE;
    ledger.accept(rank, res, per_rank_);
    decode_spans(spans.data, spans.size, options_.codec, out, &owners, rank);
    decode_cells(cell_bytes.data, cell_bytes.size, cells);
    const double m = ms_since(m0);
    g.merge_ms += m;
    if (during)
      ++g.merged_while_rendering;
    else
      g.merge_after_ms += m;
    g.bytes += int64_t(msg.size());
    times.encode = std::max(times.encode, res.times.encode_ms);
    times.ranks[size_t(rank)] = {res.times.wait_ms, res.times.render_ms, res.times.encode_ms,
                                 res.times.send_ms, res.counters.rays};
    std::vector<DeviceReport> reports = std::move(res.counters.devices);
    g.leaders.add(res.counters);
    for (auto d : reports) {
      d.rank = rank;
      d.device += offset_[size_t(rank)];
      g.leaders.devices.push_back(d);
    }
  }

 public:
  void share_mesh(std::vector<uint8_t> bytes) override { mesh_ = std::move(bytes); }

  void finish() override {
    // A message no frame took (a rank's extra result, sent after the last
    // frame's) is an error, not a job that hangs in MPI_Finalize while its
    // sender waits for a receive that never comes.
    int flag = 0;
    MPI_Status st;
    check(MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st), "MPI_Iprobe");
    if (flag)
      throw std::runtime_error("rank " + std::to_string(st.MPI_SOURCE) +
                               " sent a message after the last frame");
    RankPlan done;
    done.done = true;
    const auto bytes = encode_plan(done);
    for (int r = 1; r < session_.size(); ++r) send_bytes(bytes, r, kTagPlan);
  }

 private:
  // Plans on their way: the bytes and headers stay alive until the requests complete.
  struct Outgoing {
    std::vector<std::vector<uint8_t>> bytes;
    std::vector<uint64_t> sizes;
    std::vector<MPI_Request> requests;
  };

  // Starts sending every leader its part of `plan` (Figure 4.9: its tiles,
  // which of its devices renders each, its sub-quadtree) and the frame's camera.
  void isend_plans(const FrameContext& ctx, int frame, const FramePlan& plan, Outgoing& out) {
    const int size = session_.size();
    out.bytes.assign(size_t(size), {});
    out.sizes.assign(size_t(size), 0);
    for (int r = 1; r < size; ++r) {
      RankPlan rp;
      rp.frame = frame;
      rp.camera = ctx.camera;
      rp.cell_side = plan.cells.side;
      std::vector<int> global;  // global tile index of each local tile
      for (int d = offset_[size_t(r)]; d < offset_[size_t(r) + 1]; ++d) {
        std::vector<int> local;
        for (const int t : plan.assignment[size_t(d)]) {
          local.push_back(int(global.size()));
          global.push_back(t);
        }
        rp.device_tiles.push_back(std::move(local));
      }
      for (const int t : global) rp.tiles.push_back(plan.tiles[size_t(t)]);
      if (ctx.quadtree) {
        rp.quadtree = restrict_quadtree(*ctx.quadtree, global);
        std::vector<int> to_local(plan.tiles.size(), -1);
        for (size_t k = 0; k < global.size(); ++k) to_local[size_t(global[k])] = int(k);
        for (auto& n : rp.quadtree.nodes)
          if (n.tile >= 0) n.tile = to_local[size_t(n.tile)];
      }
      out.bytes[size_t(r)] = encode_plan(rp);
      isend_bytes(out.bytes[size_t(r)], out.sizes[size_t(r)], r, kTagPlan, out.requests);
    }
  }

  Session& session_;
  Backend& local_;
  ClusterOptions options_;
  std::vector<int> per_rank_, offset_;
  std::vector<std::string> names_;
  CellFrame own_cells_;        // the own tiles' cells, this frame
  std::vector<uint8_t> mesh_;  // share_mesh's bytes, sent with the next frame
  int sent_ahead_ = -1;        // the frame whose plans went out with the frame before
  Outgoing ahead_;             // its plans: alive until delivered, whatever a frame throws
};

}  // namespace

std::unique_ptr<FrameExecutor> make_master_executor(Session& session, Backend& local,
                                                    const ClusterOptions& options,
                                                    const std::vector<int>& devices_per_rank,
                                                    const std::vector<std::string>& device_names) {
  return std::make_unique<MasterExecutor>(session, local, options, devices_per_rank, device_names);
}

void serve(Session& session, Backend& local, const LeaderFrames& frames,
           const ClusterOptions& options) {
  FrameBuffers buffers;
  CellFrame cells;
  auto idle_since = Clock::now();  // the previous result sent (or the loop's start)
  double last_send_ms = 0;
  FrameContext ctx;
  TetMesh clipped;            // a frame may walk its part beyond a near plane
  std::vector<uint8_t> mesh;  // a time series' next mesh, sent before its plan
  bool have_mesh = false;
  for (;;) {
    const MPI_Status st = [&] {
      // The master may take long between frames (its own rendering, writing
      // images): wait as long as for a sub-image.
      return wait_message(0, options.timeout_s, "plan from the master");
    }();
    std::vector<uint8_t> bytes = receive_bytes(st, options.timeout_s);
    if (st.MPI_TAG == kTagMesh) {
      mesh = std::move(bytes);
      have_mesh = true;
      continue;
    }
    const double wait_ms = ms_since(idle_since);
    RankPlan plan;
    try {
      if (st.MPI_TAG != kTagPlan) throw std::runtime_error("bad message: neither plan nor mesh");
      plan = decode_plan(bytes.data(), bytes.size());
      if (plan.done) return;
      for (const Tile& t : plan.tiles)
        if (t.x0 < 0 || t.y0 < 0 || t.x1 > options.width || t.y1 > options.height || t.x0 > t.x1 ||
            t.y0 > t.y1)
          throw std::runtime_error("bad plan: a tile outside the frame");
      if (plan.camera.width != options.width || plan.camera.height != options.height)
        throw std::runtime_error("bad plan: a camera for another image size");
      maybe_inject_fault(session.rank(), plan.frame);
      ctx = frames(plan.frame, have_mesh ? &mesh : nullptr);
      if (have_mesh) {
        have_mesh = false;
        std::vector<uint8_t>().swap(mesh);
      }
      ctx.camera = plan.camera;
      ctx.mesh =
          frame_mesh(*ctx.mesh, ctx.camera, clipped);  // as the master's (render_command.cpp)
      ctx.quadtree = plan.quadtree.nodes.empty() ? nullptr : &plan.quadtree;
      // what this rank renders, encodes and sums into cells: its tiles
      buffers.reset(options.width, options.height, plan.tiles, false, usable_cpus());
      RankResult res;
      res.frame = plan.frame;
      res.rank = session.rank();
      const auto t_render = Clock::now();
      inject_rank_delay(session.rank(), plan.frame);  // PRAY_FAULT=late@R (util/fault.h)
      local.render(ctx, plan.tiles, plan.device_tiles, buffers, res.counters);
      for (auto& d : res.counters.devices) d.rank = session.rank();
      res.times.render_ms = ms_since(t_render);
      const auto t0 = Clock::now();
      encode_spans(buffers, plan.tiles, options.codec, res.spans);
      cells.reset(CellGrid{options.width, options.height, plan.cell_side}, ctx.camera,
                  options.codec.warp, options.codec.path_cost);
      add_frame_cells(buffers, ctx, plan.tiles, cells);
      encode_cells(cells, res.cells);
      res.times.encode_ms = ms_since(t0);
      res.times.wait_ms = wait_ms;
      res.times.send_ms = last_send_ms;
      const std::vector<uint8_t> msg = encode_result(res);
      const auto t_send = Clock::now();
      send_bytes(msg, 0, kTagResult);
      last_send_ms = ms_since(t_send);
      idle_since = Clock::now();
      if (fault_injected("resend", session.rank(), plan.frame)) send_bytes(msg, 0, kTagResult);
    } catch (const std::exception& e) {
      // Report to the master, which stops the job; do not leave on our own
      // (an MPI_Finalize here would hang the others).
      try {
        send_bytes(error_bytes(exit_code_of(e), e.what()), 0, kTagError);
      } catch (const std::exception&) {  // the master stops the job on its timeout
      }
      std::this_thread::sleep_for(std::chrono::seconds(30));
      log_error(std::string("the master did not stop the job after: ") + e.what());
      session.abort(exit_code_of(e));
    }
  }
}

}  // namespace pray::mpi
