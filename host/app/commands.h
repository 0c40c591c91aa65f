// host/app/commands.h — the subcommands behind the CLI (main.cpp).
// Each returns the process exit code; errors are reported as one line.
#pragma once

#include <string>

#include "app/render_options.h"

namespace pray {

int run_render(RenderOptions options);
// With a transfer function (tf not empty), also the culling it allows.
// `list_fields`: one line per data array, as tools/convert.py --list-fields
// prints them ("point|cell NAME components min max"), instead of the JSON.
int run_info(const std::string& path, const std::string& field, bool repair,
             const std::string& tf = "", double density = 1.0, bool list_fields = false);
// `pray compare A B`: the differences as JSON; with thresholds, exit 0 when
// the images are within them, 1 when beyond; `diff` names an image of the
// differences (docs/cli.md).
struct CompareOptions {
  double max_rmse = -1, max_abs = -1;  // < 0: no threshold
  std::string diff;
};
int run_compare(const std::string& a, const std::string& b, const CompareOptions& options = {});

}  // namespace pray
