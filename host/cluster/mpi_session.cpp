#include "cluster/mpi_session.h"

#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <thread>

#include "cluster/messages.h"
#include "util/error.h"
#include "util/fault.h"
#include "util/log.h"
#include "util/timer.h"

namespace pray::mpi {
namespace {

constexpr int kTagPlan = 1;
constexpr int kTagResult = 2;
constexpr int kTagError = 3;

void check(int rc, const char* call) {
  if (rc != MPI_SUCCESS) {
    char text[MPI_MAX_ERROR_STRING];
    int len = 0;
    MPI_Error_string(rc, text, &len);
    throw std::runtime_error(std::string(call) + " failed: " + std::string(text, size_t(len)));
  }
}

// Waits for any message with one of `tags` from `source` (or any), polling
// so that a dead or hung peer turns into an error after timeout_s.
MPI_Status wait_message(int source, double timeout_s, const char* what) {
  const auto start = Clock::now();
  int delay_us = 20;
  for (;;) {
    int flag = 0;
    MPI_Status st;
    check(MPI_Iprobe(source, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st), "MPI_Iprobe");
    if (flag) return st;
    if (ms_since(start) > timeout_s * 1e3)
      throw std::runtime_error(std::string("no ") + what + " after " +
                               std::to_string(int(timeout_s)) + " s (a rank hung or died)");
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us));
    delay_us = std::min(delay_us * 2, 2000);
  }
}

// Completes the requests, polling, or throws after timeout_s.  Plans must be
// delivered before the master starts rendering: larger than the eager limit,
// an Isend only progresses inside MPI calls, so the leaders would otherwise
// start when the master has finished its own tiles.
void complete_all(std::vector<MPI_Request>& requests, double timeout_s, const char* what) {
  const auto start = Clock::now();
  for (;;) {
    int done = 0;
    check(MPI_Testall(int(requests.size()), requests.data(), &done, MPI_STATUSES_IGNORE),
          "MPI_Testall");
    if (done) return;
    if (ms_since(start) > timeout_s * 1e3)
      throw std::runtime_error(std::string("could not deliver ") + what + " within " +
                               std::to_string(int(timeout_s)) + " s (a rank hung or died)");
    std::this_thread::sleep_for(std::chrono::microseconds(50));
  }
}

std::vector<uint8_t> receive_bytes(const MPI_Status& st) {
  int n = 0;
  check(MPI_Get_count(&st, MPI_BYTE, &n), "MPI_Get_count");
  std::vector<uint8_t> bytes(size_t(std::max(n, 0)));
  check(MPI_Recv(bytes.data(), n, MPI_BYTE, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD,
                 MPI_STATUS_IGNORE),
        "MPI_Recv");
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

void Session::broadcast(std::vector<uint8_t>& bytes) {
  uint64_t n = bytes.size();
  check(MPI_Bcast(&n, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD), "MPI_Bcast");
  bytes.resize(size_t(n));
  constexpr uint64_t kChunk = uint64_t(1) << 30;  // MPI counts are int
  for (uint64_t at = 0; at < n; at += kChunk) {
    const int len = int(std::min(kChunk, n - at));
    check(MPI_Bcast(bytes.data() + at, len, MPI_BYTE, 0, MPI_COMM_WORLD), "MPI_Bcast");
  }
}

void Session::abort(int exit_code) {
  std::fflush(stdout);
  std::fflush(stderr);
  MPI_Abort(MPI_COMM_WORLD, exit_code);
  std::_Exit(exit_code);  // MPI_Abort does not return; be sure
}

void maybe_inject_fault(int rank, int frame) {
  const auto& fault = injected_fault();
  if (!fault) return;
  if (fault_injected("throw", rank, frame))
    throw std::runtime_error("injected fault (PRAY_FAULT=" + fault->spec + ")");
  if (fault_injected("exit", rank, frame)) std::_Exit(3);
  if (fault_injected("hang", rank, frame))
    for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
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
    weights_.assign(size_t(offset_.back()), 1.0);
  }

  int devices() const override { return offset_.back(); }
  int ranks() const override { return session_.size(); }
  std::string device_name(int d) const override {
    return d < int(names_.size()) ? names_[size_t(d)] : "device " + std::to_string(d);
  }
  std::vector<double> device_weights() const override { return weights_; }

  void render(const FrameContext& ctx, int frame, const FramePlan& plan, FrameBuffers& out,
              FrameCounters& counters, ExchangeTimes& times) override {
    const int size = session_.size();
    // Plans out (Figure 4.9: each leader gets its tiles and its sub-quadtree).
    auto t0 = Clock::now();
    std::vector<std::vector<uint8_t>> sent(static_cast<size_t>(size));
    std::vector<MPI_Request> requests;
    for (int r = 1; r < size; ++r) {
      RankPlan rp;
      rp.frame = frame;
      rp.angles = ctx.camera.angles;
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
      sent[size_t(r)] = encode_plan(rp);
      MPI_Request req;
      check(MPI_Isend(sent[size_t(r)].data(), int(sent[size_t(r)].size()), MPI_BYTE, r, kTagPlan,
                      MPI_COMM_WORLD, &req),
            "MPI_Isend");
      requests.push_back(req);
    }
    complete_all(requests, options_.timeout_s, "the frame plans");
    times.distribution = ms_since(t0);

    // The master renders its own devices' tiles straight into the frame.
    maybe_inject_fault(0, frame);
    std::vector<std::vector<int>> own(plan.assignment.begin(),
                                      plan.assignment.begin() + offset_[1]);
    local_.render(ctx, plan.tiles, own, out, counters);
    for (auto& d : counters.devices) d.rank = 0;
    update_weights(0, local_.device_weights());

    // Sub-images in, merged as they arrive.
    t0 = Clock::now();
    double merge_ms = 0;
    int64_t bytes = 0;
    const size_t record = pixel_record_bytes(options_.codec);
    for (int pending = size - 1; pending > 0; --pending) {
      const MPI_Status st = wait_message(MPI_ANY_SOURCE, options_.timeout_s, "sub-image");
      std::vector<uint8_t> msg = receive_bytes(st);
      if (st.MPI_TAG == kTagError) {
        const int code = msg.empty() ? 1 : msg[0];
        log_error("rank " + std::to_string(st.MPI_SOURCE) + ": " +
                  std::string(msg.begin() + (msg.empty() ? 0 : 1), msg.end()));
        session_.abort(code);
      }
      const auto m0 = Clock::now();
      const RankResult res = decode_result(msg.data(), msg.size());
      if (res.frame != frame)
        throw std::runtime_error("rank " + std::to_string(res.rank) + " sent frame " +
                                 std::to_string(res.frame));
      decode_spans(res.spans.data(), res.spans.size(), options_.codec, out);
      merge_ms += ms_since(m0);
      bytes += int64_t(res.spans.size());
      times.encode = std::max(times.encode, res.encode_ms);
      counters.rays += res.counters.rays;
      counters.steps += res.counters.steps;
      counters.lost_rays += res.counters.lost_rays;
      counters.degenerate_rays += res.counters.degenerate_rays;
      counters.terminated_rays += res.counters.terminated_rays;
      for (auto d : res.counters.devices) {
        d.device += offset_[size_t(res.rank)];
        counters.devices.push_back(d);
      }
      update_weights(res.rank, res.weights);
    }
    times.send = ms_since(t0) - merge_ms;
    times.merge = merge_ms;
    times.message_bytes = bytes;
    times.raw_bytes =
        int64_t(size - 1) * int64_t(out.image.width) * out.image.height * int64_t(record);
    std::sort(counters.devices.begin(), counters.devices.end(),
              [](const DeviceReport& a, const DeviceReport& b) { return a.device < b.device; });
  }

  void finish() override {
    RankPlan done;
    done.done = true;
    const auto bytes = encode_plan(done);
    for (int r = 1; r < session_.size(); ++r)
      check(MPI_Send(bytes.data(), int(bytes.size()), MPI_BYTE, r, kTagPlan, MPI_COMM_WORLD),
            "MPI_Send");
  }

 private:
  void update_weights(int rank, const std::vector<double>& w) {
    for (size_t d = 0; d < w.size() && int(d) < per_rank_[size_t(rank)]; ++d)
      weights_[size_t(offset_[size_t(rank)]) + d] = w[d];
  }

  Session& session_;
  Backend& local_;
  ClusterOptions options_;
  std::vector<int> per_rank_, offset_;
  std::vector<std::string> names_;
  std::vector<double> weights_;
};

}  // namespace

std::unique_ptr<FrameExecutor> make_master_executor(Session& session, Backend& local,
                                                    const ClusterOptions& options,
                                                    const std::vector<int>& devices_per_rank,
                                                    const std::vector<std::string>& device_names) {
  return std::make_unique<MasterExecutor>(session, local, options, devices_per_rank, device_names);
}

void serve(Session& session, Backend& local, FrameContext ctx, const ClusterOptions& options) {
  FrameBuffers buffers;
  for (;;) {
    const MPI_Status st = [&] {
      // The master may take long between frames (its own rendering, writing
      // images): wait as long as for a sub-image.
      return wait_message(0, options.timeout_s, "plan from the master");
    }();
    const std::vector<uint8_t> bytes = receive_bytes(st);
    RankPlan plan;
    try {
      plan = decode_plan(bytes.data(), bytes.size());
      if (plan.done) return;
      for (const Tile& t : plan.tiles)
        if (t.x0 < 0 || t.y0 < 0 || t.x1 > options.width || t.y1 > options.height || t.x0 > t.x1 ||
            t.y0 > t.y1)
          throw std::runtime_error("bad plan: a tile outside the frame");
      maybe_inject_fault(session.rank(), plan.frame);
      ctx.camera = fit_camera(*ctx.mesh, plan.angles, options.width, options.height);
      ctx.quadtree = plan.quadtree.nodes.empty() ? nullptr : &plan.quadtree;
      buffers.resize(options.width, options.height);
      RankResult res;
      res.frame = plan.frame;
      res.rank = session.rank();
      local.render(ctx, plan.tiles, plan.device_tiles, buffers, res.counters);
      for (auto& d : res.counters.devices) d.rank = session.rank();
      res.weights = local.device_weights();
      const auto t0 = Clock::now();
      encode_spans(buffers, plan.tiles, options.codec, res.spans);
      res.encode_ms = ms_since(t0);
      const auto msg = encode_result(res);
      check(MPI_Send(msg.data(), int(msg.size()), MPI_BYTE, 0, kTagResult, MPI_COMM_WORLD),
            "MPI_Send");
    } catch (const std::exception& e) {
      // Report to the master, which stops the job; do not leave on our own
      // (an MPI_Finalize here would hang the others).
      const auto msg = error_bytes(exit_code_of(e), e.what());
      MPI_Send(msg.data(), int(msg.size()), MPI_BYTE, 0, kTagError, MPI_COMM_WORLD);
      std::this_thread::sleep_for(std::chrono::seconds(30));
      log_error(std::string("the master did not stop the job after: ") + e.what());
      session.abort(exit_code_of(e));
    }
  }
}

}  // namespace pray::mpi
