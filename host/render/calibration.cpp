#include "render/calibration.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tiling/regular.h"
#include "util/atomic_file.h"
#include "util/log.h"
#include "util/parallel.h"
#include "util/private_dir.h"
#include "util/timer.h"

extern const char* pray_kernel_source(const char* name);

namespace pray {
namespace {

// "AMD EPYC 7B13", or "unknown CPU".
std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) {
        std::string v = line.substr(colon + 1);
        v.erase(0, v.find_first_not_of(" \t"));
        return v;
      }
    }
  return "unknown CPU";
}

// This build: its version, the kernels' sources and this file's compile
// time (FNV-1a), so that a rebuilt pray races again.
std::string build_id() {
  uint64_t h = 1469598103934665603ull;
  auto mix = [&](const char* s) {
    for (; s && *s; ++s) h = (h ^ uint64_t(static_cast<unsigned char>(*s))) * 1099511628211ull;
  };
  mix(PRAY_VERSION);
  mix(__DATE__ " " __TIME__);
  for (const char* name : {"project", "traverse"}) mix(pray_kernel_source(name));
  char text[32];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return text;
}

std::string env_or(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v ? v : fallback;
}

// The cache file's text, or "" when there is none to read: only a regular
// file of at most 4 MiB is read (a FIFO planted there would hang the open
// or the read, a device never end), never through a symbolic link.
std::string read_cache_text(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return "";
  struct stat st {};
  std::string text;
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size <= (4 << 20)) {
    text.resize(size_t(st.st_size));
    size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = ::read(fd, text.data() + done, text.size() - done);
      if (n <= 0) break;
      done += size_t(n);
    }
    text.resize(done);
  }
  ::close(fd);
  return text;
}

// An entry as choose_path writes it: {"chosen": name, "rates": [{"name":
// name, "msteps_per_s": number, "ms": number}, ...]}.
bool valid_entry(const nlohmann::json& e) {
  if (!e.is_object() || !e.contains("chosen") || !e["chosen"].is_string()) return false;
  if (!e.contains("rates")) return true;
  if (!e["rates"].is_array()) return false;
  for (const auto& r : e["rates"])
    if (!r.is_object() || !r.contains("name") || !r["name"].is_string() ||
        !r.contains("msteps_per_s") || !r["msteps_per_s"].is_number() || !r.contains("ms") ||
        !r["ms"].is_number())
      return false;
  return true;
}

// The cache's valid entries; `damaged` tells whether anything was left out
// (a file that is not JSON, an entry of the wrong shape), which the next
// write then drops.
nlohmann::json read_cache(const std::string& path, bool& damaged) {
  damaged = false;
  const std::string text = read_cache_text(path);
  nlohmann::json out = nlohmann::json::object();
  if (text.empty()) return out;
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) {
    damaged = true;
    return out;
  }
  for (const auto& [key, entry] : j.items()) {
    if (valid_entry(entry))
      out[key] = entry;
    else
      damaged = true;
  }
  return out;
}

// Through a temporary file created exclusively (util/atomic_file.h: never
// through a planted symlink) and renamed into place: concurrent ranks and
// runs never read half a file; the last writer wins.  Only over a regular
// file or nothing: whatever else is at the name stays, and nothing is cached.
void write_cache(const std::string& path, const nlohmann::json& j) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) return;
  try {
    AtomicFile file(path);
    if (file.in_place()) return;
    const std::string text = j.dump(1) + "\n";
    file.write(text.data(), text.size());
    file.commit();
  } catch (const std::exception&) {  // a cache that cannot be written only costs a race next time
  }
}

// The cache folder, if only this user can write it (util/private_dir.h: made
// 0700 when missing); otherwise one warning a process and no cache.
bool usable_cache_folder(const std::string& path) {
  const std::string folder = std::filesystem::path(path).parent_path().string();
  const std::string why = make_private_dir(folder);
  if (why.empty()) return true;
  static std::once_flag warned;
  std::call_once(warned, [&] {
    log_warning("path cache " + folder + ": " + why + "; the race's choice is not cached");
  });
  return false;
}

// A timed run renders the sample again until it has taken this long: a
// sample of a few milliseconds is timed at the scheduler's and the timer's
// grain, and one preempted render would decide the race.
constexpr double kMinTimedRunMs = 20;

struct SampleRun {
  int64_t steps = 0;  // of all renders
  int renders = 0;
  double ms = 0;  // wall time of all renders
};

// Renders the sample once (`min_ms` 0) or again and again until `min_ms`
// have passed.
SampleRun render_sample(Backend& backend, const FrameContext& ctx, const std::vector<Tile>& sample,
                        double min_ms) {
  std::vector<std::vector<int>> device_tiles(size_t(std::max(1, backend.device_count())));
  for (size_t t = 0; t < sample.size(); ++t)
    device_tiles[t % device_tiles.size()].push_back(int(t));
  FrameBuffers out;
  out.resize(ctx.camera.width, ctx.camera.height);
  SampleRun run;
  const auto t0 = Clock::now();
  do {
    FrameCounters counters;
    backend.render(ctx, sample, device_tiles, out, counters);
    run.steps += counters.steps;
    ++run.renders;
    run.ms = ms_since(t0);
  } while (run.ms < min_ms);
  return run;
}

// The size of the work, in classes: pixels to the nearest power of 4 (the
// image side to a power of 2) and tetrahedra to the nearest power of 8 (the
// mesh's resolution to a power of 2).  The ranking depends on it: a small
// frame is dominated by what a render costs before its first step (threads
// woken, kernels launched), a large one by the rate of steps, so a choice
// raced on a test's 64^2 frame must not serve a 1024^2 one.
std::string work_class(const FrameContext& ctx) {
  const double pixels = std::max(1.0, double(ctx.camera.width) * ctx.camera.height);
  const double tets = ctx.mesh ? std::max<double>(1, double(ctx.mesh->tets.size())) : 1;
  std::ostringstream w;
  w << "pixels 4^" << std::lround(std::log2(pixels) / 2) << " tets 8^"
    << std::lround(std::log2(tets) / 3);
  return w.str();
}

}  // namespace

std::string calibration_key(const FrameContext& ctx, int devices) {
  std::ostringstream k;
  k << cpu_model() << " | cpus " << usable_cpus() << " | " << opencl_platform_version()
    << " | POCL_MAX_PTHREAD_COUNT=" << env_or("POCL_MAX_PTHREAD_COUNT", "-") << " | ranks here "
    << env_or("OMPI_COMM_WORLD_LOCAL_SIZE", "1") << " | pray " << build_id() << " | "
    << (ctx.precision == Precision::Double ? "double" : "float") << " integrator "
    << ctx.integrator.kind << " traversal " << ctx.traversal << " devices " << devices << " | "
    << (ctx.camera.perspective ? "perspective" : "parallel")
    << (ctx.mesh && !ctx.mesh->tet_scalar.empty() ? " cell data" : "") << " | " << work_class(ctx);
  return k.str();
}

std::string calibration_cache_path() {
  std::string dir;
  if (const char* d = std::getenv("PRAY_CACHE_DIR"))
    dir = d;
  else if (const char* p = std::getenv("POCL_CACHE_DIR"))
    dir = p;
  else if (const char* x = std::getenv("XDG_CACHE_HOME"))
    dir = std::string(x) + "/pray";
  else if (const char* h = std::getenv("HOME"))
    dir = std::string(h) + "/.cache/pray";
  else  // the shared temp folder: a folder of this user's in it (private, or not used)
    dir = std::filesystem::temp_directory_path().string() + "/pray-cache-" +
          std::to_string(::getuid());
  return dir + "/pray-paths.json";
}

std::vector<Tile> calibration_sample(int width, int height) {
  const std::vector<Tile> grid = regular_tiles(width, height, 8);
  std::vector<Tile> sample;
  for (const Tile& t : grid) {
    // tiles 3 and 4 of 0..7 in each direction: the central 2 x 2
    const bool mid_x = t.x0 >= width * 3 / 8 && t.x1 <= (width * 5 + 7) / 8;
    const bool mid_y = t.y0 >= height * 3 / 8 && t.y1 <= (height * 5 + 7) / 8;
    if (mid_x && mid_y && !t.empty()) sample.push_back(t);
  }
  if (sample.empty()) sample.push_back({0, 0, width, height});
  return sample;
}

// The race in its order (the cache, each candidate built and sampled, the
// rounds interleaved, the choice and its record): long because a candidate
// that fails at any step is left out with its reason, where it failed.
PathChoice choose_path(const FrameContext& ctx, int devices,
                       const std::vector<PathCandidate>& candidates, bool use_cache, int rounds) {
  PathChoice choice;
  choice.key = calibration_key(ctx, devices);
  const std::string cache_path = calibration_cache_path();
  const bool cache_usable = candidates.size() > 1 && usable_cache_folder(cache_path);
  bool damaged = false;
  nlohmann::json cache = cache_usable ? read_cache(cache_path, damaged) : nlohmann::json::object();
  if (damaged) {
    static std::once_flag warned;
    std::call_once(warned, [&] {
      log_warning("path cache " + cache_path +
                  ": damaged entries left out; rewritten after the race");
    });
  }
  if (use_cache && cache_usable && cache.contains(choice.key)) {
    const nlohmann::json& entry = cache[choice.key];
    const std::string chosen = entry.value("chosen", "");
    for (const auto& c : candidates) {
      if (c.name != chosen) continue;
      try {
        choice.backend = c.make();
      } catch (const BackendUnavailable&) {
        break;  // the machine changed under the cache: race again
      }
      choice.chosen = chosen;
      choice.source = "cached";
      if (entry.contains("rates"))
        for (const auto& r : entry["rates"])
          choice.rates.push_back(
              {r.value("name", ""), r.value("msteps_per_s", 0.0), r.value("ms", 0.0)});
      return choice;
    }
  }

  const auto t0 = Clock::now();
  std::vector<std::unique_ptr<Backend>> built;
  std::vector<const PathCandidate*> raced;
  std::exception_ptr first_error;
  for (const auto& c : candidates) {
    try {
      built.push_back(c.make());
      raced.push_back(&c);
    } catch (const BackendUnavailable& e) {
      if (!first_error) first_error = std::current_exception();
      choice.left_out.push_back(c.name + ": " + e.what());
    }
  }
  if (built.empty()) {
    if (first_error) std::rethrow_exception(first_error);
    throw std::logic_error("choose_path: no candidates");
  }
  size_t best = 0;
  if (built.size() > 1) {
    const std::vector<Tile> sample = calibration_sample(ctx.camera.width, ctx.camera.height);
    // Per candidate, the best timed run's time a render of the sample (the
    // candidates walk the same rays, so the shortest is the fastest even
    // where the sample has no step) and its rate.
    std::vector<double> best_ms(built.size(), 1e300), rate(built.size(), 0);
    for (auto& b : built) render_sample(*b, ctx, sample, 0);  // warm-up: buffers, first launches
    // Timed rounds, interleaved so that a burst of load on a shared machine
    // does not land on one candidate; while the two best are within 10% of
    // each other (noise can swap them), up to twice as many rounds.
    for (int r = 0; r < 2 * std::max(1, rounds); ++r) {
      for (size_t i = 0; i < built.size(); ++i) {
        const SampleRun run = render_sample(*built[i], ctx, sample, kMinTimedRunMs);
        best_ms[i] = std::min(best_ms[i], run.ms / run.renders);
        rate[i] = std::max(rate[i], run.ms > 0 ? double(run.steps) / run.ms / 1e3 : 0);
      }
      std::vector<double> sorted = best_ms;
      std::sort(sorted.begin(), sorted.end());
      if (r + 1 >= rounds && sorted[1] > 1.1 * sorted[0]) break;
    }
    for (size_t i = 0; i < built.size(); ++i) {
      choice.rates.push_back({raced[i]->name, rate[i], best_ms[i]});
      if (best_ms[i] < best_ms[best]) best = i;
    }
    choice.source = "measured";
  } else {
    choice.source = "only candidate";
  }
  choice.race_ms = ms_since(t0);
  choice.backend = std::move(built[best]);
  choice.chosen = raced[best]->name;
  if (built.size() > 1 && cache_usable) {
    nlohmann::json rates = nlohmann::json::array();
    for (const auto& r : choice.rates)
      rates.push_back({{"name", r.name}, {"msteps_per_s", r.msteps_per_s}, {"ms", r.ms}});
    cache[choice.key] = {{"chosen", choice.chosen}, {"rates", rates}};
    write_cache(cache_path, cache);
  }
  return choice;
}

}  // namespace pray
