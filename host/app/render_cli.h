// host/app/render_cli.h — the options of `pray render` as a command line:
// their CLI11 declarations (names, help) bound to RenderOptions, each value
// parsed as CLI11 reads it (choice tables, render_options.h's parsers), and
// what is read after the whole line (the camera, the accuracy options).
// main.cpp declares them on its `render` subcommand; the Python module
// writes its keyword arguments as the same options and parses them here,
// so both take the same names, values and defaults and fail with the same
// one-line messages.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "app/render_options.h"

namespace pray {

// Every option of `render` on `render`, in the order --help lists them
// (source, view, path, planning, accuracy, outputs), bound to `o` and, for
// the camera options read together afterwards, to `camera`.
void add_render_options(CLI::App* render, RenderOptions& o, CameraOptionText& camera);
// After the parse: one side alone of the image (a square), the camera read
// as a whole (the file first, then each option over it), the accuracy
// options' one knob (apply_tolerance), the watchdog flag, a time series'
// still camera unless --stride was given (hold_series_camera).
void finish_render_options(const CLI::App& render, const CameraOptionText& camera,
                           RenderOptions& o);

// The options of `pray render ARGS...` (ARGS without the program and
// subcommand names).  Throws InputError with the CLI's line for an unknown
// option, a value that does not parse or a missing --mesh/--scene.
RenderOptions parse_render_arguments(const std::vector<std::string>& args);

// The long names of every option of `pray render` ("--density", ...).
std::vector<std::string> render_option_names();

}  // namespace pray
