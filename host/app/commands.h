// host/app/commands.h — the subcommands behind the CLI (main.cpp).
// Each returns the process exit code; errors are reported as one line.
#pragma once

#include <string>

#include "app/render_options.h"

namespace pray {

int run_render(RenderOptions options);
int run_info(const std::string& path, const std::string& field, bool repair);
int run_compare(const std::string& a, const std::string& b);

}  // namespace pray
