#include "render/calibration.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tiling/regular.h"
#include "util/log.h"
#include "util/parallel.h"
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

nlohmann::json read_cache(const std::string& path) {
  std::ifstream in(path);
  if (!in) return nlohmann::json::object();
  try {
    nlohmann::json j = nlohmann::json::parse(in);
    if (j.is_object()) return j;
  } catch (const std::exception&) {  // a damaged cache is rebuilt, never an error
  }
  return nlohmann::json::object();
}

// Through a temporary file renamed into place: concurrent ranks and runs
// never read half a file; the last writer wins.
void write_cache(const std::string& path, const nlohmann::json& j) {
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(tmp);
    if (!out) return;  // a cache that cannot be written only costs a race next time
    out << j.dump(1) << "\n";
    if (!out) {
      std::remove(tmp.c_str());
      return;
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) std::remove(tmp.c_str());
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
  else
    dir = std::filesystem::temp_directory_path().string();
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

PathChoice choose_path(const FrameContext& ctx, int devices,
                       const std::vector<PathCandidate>& candidates, bool use_cache, int rounds) {
  PathChoice choice;
  choice.key = calibration_key(ctx, devices);
  const std::string cache_path = calibration_cache_path();
  nlohmann::json cache = read_cache(cache_path);
  if (use_cache && candidates.size() > 1 && cache.contains(choice.key)) {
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
  if (built.size() > 1) {
    nlohmann::json rates = nlohmann::json::array();
    for (const auto& r : choice.rates)
      rates.push_back({{"name", r.name}, {"msteps_per_s", r.msteps_per_s}, {"ms", r.ms}});
    cache[choice.key] = {{"chosen", choice.chosen}, {"rates", rates}};
    write_cache(cache_path, cache);
  }
  return choice;
}

}  // namespace pray
