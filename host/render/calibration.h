// host/render/calibration.h — the fastest rendering path on the machine pray
// runs on, found by measurement.
// Owns: the race of candidate paths (a backend with its variant and thread
// layout) on a sample of the first frame's tiles, and its cache, one entry
// per machine (CPU model, cores, OpenCL platform, pray build) and per frame
// options that select kernels or change their ranking (precision,
// integrator, traversal, devices, parallel or perspective, cell data),
// in a JSON file of the kernel cache directory.  The candidates render the
// same pixels (the kernels and the cpu backend share kernels/shared), so the
// race changes speed, never the image.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "render/backend.h"

namespace pray {

struct PathCandidate {
  std::string name;  // "cpu", "opencl-lanes", "opencl-ray"
  // Builds the backend; may throw BackendUnavailable (the candidate is left out).
  std::function<std::unique_ptr<Backend>()> make;
};

struct PathRate {
  std::string name;
  double msteps_per_s = 0;  // steps a second of the best timed run
  double ms = 0;            // a render of the sample, in the best timed run
};

struct PathChoice {
  std::unique_ptr<Backend> backend;   // the winner, built
  std::string chosen;                 // its candidate name
  std::string source;                 // "measured" (raced now) or "cached"
  std::vector<PathRate> rates;        // every candidate raced (from the cache when cached)
  std::vector<std::string> left_out;  // candidates that could not be built, with why
  double race_ms = 0;                 // wall time of building and racing (0 when cached)
  std::string key;                    // the cache key
};

// The frame options, the machine and the size of the work (pixels and
// tetrahedra, in classes a factor of 2 apart in image side and mesh
// resolution) a choice is valid for, as one line.
std::string calibration_key(const FrameContext& ctx, int devices);

// The cache file: $PRAY_CACHE_DIR, else $POCL_CACHE_DIR, else
// $XDG_CACHE_HOME/pray or ~/.cache/pray; "pray-paths.json" in it.
std::string calibration_cache_path();

// The sample of the first frame the race renders: the central 4 tiles of a
// regular 8 x 8 grid (a sixteenth of the pixels, where a fitted mesh is).
std::vector<Tile> calibration_sample(int width, int height);

// Chooses among `candidates` for frames like `ctx` (camera set: the first
// frame's): the cached winner when `use_cache` and the cache has this key,
// else races every candidate that builds on the sample (one untimed render,
// then `rounds` timed runs interleaved across candidates, up to 2 x rounds
// while the two best are within 10%; a timed run renders the sample until
// 20 ms have passed; the best run of each counts), writes
// the cache and returns the fastest by steps a second.
// With one candidate it is chosen without a race.  Throws the first
// candidate's BackendUnavailable when none builds.
PathChoice choose_path(const FrameContext& ctx, int devices,
                       const std::vector<PathCandidate>& candidates, bool use_cache,
                       int rounds = 2);

}  // namespace pray
