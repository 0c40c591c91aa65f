// host/app/render_cli.h — the options of `pray render` as a command line:
// their CLI11 declarations (names, help) and the RenderOptions they parse
// into.  main.cpp declares them on its `render` subcommand; the Python
// module writes its keyword arguments as the same options and parses them
// through the same declarations, so both take the same names, values and
// defaults and fail with the same one-line messages.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "app/render_options.h"

namespace pray {

class RenderCommandLine {
 public:
  // Declares every option of `render` on `command`, bound to this object
  // (which must outlive the parse and stay where it is).
  explicit RenderCommandLine(CLI::App& command);
  RenderCommandLine(const RenderCommandLine&) = delete;
  RenderCommandLine& operator=(const RenderCommandLine&) = delete;

  // After `command` was parsed: the options, with the values that the
  // command line gives as text parsed (parse_*, the choice tables) and the
  // accuracy options applied (apply_tolerance).  Throws InputError.
  RenderOptions options() const;

 private:
  CLI::App& command_;
  RenderOptions ro_;
  std::string size_, rotate_ = "0,0,0", background_ = "0,0,0", backend_ = "auto",
                     precision_ = "float", tiles_ = "adaptive", assign_ = "makespan",
                     projection_ = "quadtree", cost_ = "steps", device_weights_ = "equal",
                     integrator_ = "auto", traversal_ = "watertight", range_, cull_ = "on",
                     variant_ = "auto", estimate_ = "warp";
  double tolerance_ = 1e-3;
  CameraOptionText camera_;
};

// The options of `pray render ARGS...` (ARGS without the program and
// subcommand names).  Throws InputError with the CLI's line for an unknown
// option, a value that does not parse or a missing --mesh/--scene.
RenderOptions parse_render_arguments(const std::vector<std::string>& args);

// The long names of every option of `pray render` ("--density", ...).
std::vector<std::string> render_option_names();

}  // namespace pray
