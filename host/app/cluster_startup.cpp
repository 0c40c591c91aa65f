#include "app/cluster_startup.h"

#ifdef PRAY_WITH_MPI

#include <unistd.h>

#include <filesystem>
#include <sstream>

#include "app/frame_loop.h"
#include "mesh/mesh_codec.h"
#include "mesh/series.h"
#include "util/error.h"
#include "util/log.h"
#include "util/timer.h"
#include "util/wire.h"

namespace pray {
namespace {

SpanCodecOptions codec_for(const RenderOptions& o, bool warp) {
  SpanCodecOptions c;
  const std::string ext = std::filesystem::path(o.out).extension().string();
  // the payload holds what the file will: 8 bits composited, half, or float
  if (ext == ".png" || ext == ".ppm")
    c.format = PixelFormat::Rgb8;
  else if (ext == ".exr" && o.half)
    c.format = PixelFormat::Half;
  c.background = o.background;
  c.path_cost = o.cost == CostMeasure::Path;
  c.warp = warp;  // the warp needs every pixel's path and entry depth (frame_loop.cpp)
  return c;
}

// Whether every file of a time series can be read here (a listing that
// fails counts as unreadable: the master then says why).
bool series_readable(const std::string& path) {
  try {
    for (const SeriesFile& f : list_mesh_series(path))
      if (::access(f.path.c_str(), R_OK) != 0) return false;
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

// What the master tells the other ranks of a series it opened: the frame
// count and the range every frame's mesh is built with.
std::vector<uint8_t> series_shape(const SeriesSource& series) {
  std::vector<uint8_t> bytes;
  wire::Writer w(bytes);
  const BuildOptions& b = series.build_options();
  w.u64(series.size());
  w.u8(b.has_range ? 1 : 0);
  w.f64(b.range_lo);
  w.f64(b.range_hi);
  return bytes;
}

void take_series_shape(const std::vector<uint8_t>& bytes, RenderOptions& o) {
  wire::Reader r(bytes.data(), bytes.size(), "series shape");
  o.frames = int(r.u64());
  o.has_range = r.u8() != 0;
  o.range_lo = r.f64();
  o.range_hi = r.f64();
}

// The start-up's steps, in the order run() takes them.
class Startup {
 public:
  Startup(mpi::Session& session, RenderOptions& o, ClusterStart& start)
      : session_(session), o_(o), start_(start), master_(session.rank() == 0) {}

  void run() {
    const auto t0 = Clock::now();
    survey_the_mesh();
    if (is_series_) share_the_series();
    if (shared_pieces())
      read_pvtu_pieces();
    else
      load_or_receive_the_mesh();
    agreed([&] {
      prepare(o_, start_.setup);
      check_frame_memory(o_, start_.setup);
    });
    start_.setup.load_ms = ms_since(t0);
    gather_devices();
  }

 private:
  // Runs `step` on this rank, then every rank learns whether it failed on
  // any: if so, every rank throws StartupFailed with the lowest failing
  // rank's line and exit code, and rank 0 prints the line.
  template <class Step>
  void agreed(Step&& step) {
    std::string error;
    int error_code = 0;
    try {
      step();
    } catch (const std::exception& e) {
      error = e.what();
      error_code = exit_code_of(e);
    }
    std::string message;
    int code = 0;
    if (session_.agree(error.empty(), error, error_code, message, code)) return;
    if (master_) log_error(message);
    throw StartupFailed(message, code);
  }

  // Whether the mesh is a time series, and whether every rank can read it.
  void survey_the_mesh() {
    is_series_ = !o_.mesh_path.empty() && is_mesh_series(o_.mesh_path);
    const bool readable = is_series_
                              ? series_readable(o_.mesh_path)
                              : o_.mesh_path.empty() || ::access(o_.mesh_path.c_str(), R_OK) == 0;
    everywhere_ = session_.all_true(readable);
    const bool series_everywhere = session_.all_true(is_series_);
    const bool series_nowhere = session_.all_true(!is_series_);
    agreed([&] {
      if (!series_everywhere && !series_nowhere)
        throw InputError(o_.mesh_path + ": a time series on some ranks, one mesh on others");
    });
  }

  // The master lists the files and fixes the range (reading each once);
  // ranks that read the files themselves take its count and range, the
  // others are sent each frame's mesh (setup.share_series_meshes).
  void share_the_series() {
    std::vector<uint8_t> shape;
    agreed([&] {
      if (!master_) return;
      open_series(o_, start_.series);
      shape = series_shape(*start_.series);
    });
    session_.broadcast(shape);
    agreed([&] {
      if (master_) return;
      take_series_shape(shape, o_);
      if (everywhere_) start_.series.emplace(o_);
    });
    start_.setup.share_series_meshes = !everywhere_;
  }

  // A .pvtu readable everywhere: each rank reads its share of the piece
  // files, every rank assembles the mesh from all the shares.
  bool shared_pieces() const {
    return everywhere_ && !is_series_ && session_.size() > 1 &&
           std::filesystem::path(o_.mesh_path).extension() == ".pvtu";
  }

  void read_pvtu_pieces() {
    std::vector<uint8_t> share;
    agreed([&] {
      share = read_pvtu_share(o_.mesh_path, field_request(o_), session_.rank(), session_.size());
    });
    std::vector<std::vector<uint8_t>> shares = session_.allgather_bytes(share);
    std::vector<uint8_t>().swap(share);
    agreed([&] {
      start_.setup.mesh =
          build_loaded(o_, assemble_pvtu_shares(o_.mesh_path, shares, field_request(o_)));
    });
  }

  // Every rank that can read the mesh loads it; where some cannot, the
  // master sends its mesh to every rank.
  void load_or_receive_the_mesh() {
    TetMesh& mesh = start_.setup.mesh;
    std::vector<uint8_t> bytes;
    agreed([&] {
      if (everywhere_ || master_) {
        if (start_.series)
          start_.series->load(0, mesh);
        else
          mesh = load_mesh(o_);
      }
      if (!everywhere_ && master_) bytes = encode_mesh(mesh);
    });
    if (everywhere_) return;
    session_.broadcast(bytes);
    agreed([&] {
      if (!master_) mesh = decode_mesh(bytes.data(), bytes.size());
    });
  }

  // Every rank's device count, and on the master every rank's device names.
  void gather_devices() {
    const Backend& backend = *start_.setup.backend;
    start_.devices_per_rank = session_.allgather(backend.device_count());
    std::string names;
    for (int d = 0; d < backend.device_count(); ++d)
      names += "rank " + std::to_string(session_.rank()) + ": " + backend.device_name(d) + "\n";
    for (const auto& block : session_.gather_to_master(names)) {
      std::istringstream lines(block);
      for (std::string line; std::getline(lines, line);) start_.device_names.push_back(line);
    }
    int all_devices = 0;
    for (const int d : start_.devices_per_rank) all_devices += d;
    mpi::ClusterOptions& co = start_.cluster;
    co.codec = codec_for(o_, planner_options(o_).warps(all_devices));
    co.timeout_s = o_.timeout;
    co.width = start_.setup.ctx.camera.width;
    co.height = start_.setup.ctx.camera.height;
  }

  mpi::Session& session_;
  RenderOptions& o_;
  ClusterStart& start_;
  const bool master_;
  bool is_series_ = false;
  bool everywhere_ = false;  // every rank can read the mesh's files
};

}  // namespace

void start_cluster(mpi::Session& session, RenderOptions& o, ClusterStart& start) {
  Startup(session, o, start).run();
}

void serve_frames(mpi::Session& session, const RenderOptions& o, ClusterStart& start) {
  RenderSetup& setup = start.setup;
  // Frame f's context before its camera (serve() clips per frame as the
  // master does): a time series' file, read here or sent.
  const auto frames = [&](int f, const std::vector<uint8_t>* mesh) -> const FrameContext& {
    if (mesh) {
      setup.mesh = decode_mesh(mesh->data(), mesh->size());
      remake_context(o, setup, /*built=*/true);
    } else if (start.series) {
      next_series_mesh(o, setup, *start.series, f);
    }
    setup.ctx.mesh = setup.base;
    return setup.ctx;
  };
  mpi::serve(session, *setup.backend, frames, start.cluster);
}

std::unique_ptr<FrameExecutor> master_executor(mpi::Session& session, ClusterStart& start) {
  return mpi::make_master_executor(session, *start.setup.backend, start.cluster,
                                   start.devices_per_rank, start.device_names);
}

}  // namespace pray

#endif
