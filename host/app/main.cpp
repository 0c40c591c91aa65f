// host/app/main.cpp — the pray command line (README.md): render, info, compare.
// Every option of `pray render` is parsed as CLI11 reads it, into
// RenderOptions (render_cli.h: the options that name one of a few values
// through their choice table, the others through render_options.h's parsers).
#include <CLI/CLI.hpp>
#include <iostream>

#include "app/commands.h"
#include "app/render_cli.h"
#include "util/error.h"
#include "util/log.h"

namespace pray {
namespace {

struct InfoArguments {
  std::string path, field, tf;
  bool repair = false, list_fields = false;
  double density = 1.0;
};

CLI::App* add_info_command(CLI::App& app, InfoArguments& a) {
  auto* info = app.add_subcommand("info", "mesh statistics as JSON");
  info->add_option("path", a.path, "mesh file, or scene:NAME[:RES]")->required();
  info->add_option("--field", a.field, "scalar field (point- or cell-data array name)");
  info->add_flag("--repair", a.repair, "apply --repair first");
  info->add_option("--tf", a.tf,
                   "also report what this transfer function lets --cull drop (preset or file)");
  info->add_option("--density", a.density, "extinction scale of --tf");
  info->add_flag("--list-fields", a.list_fields,
                 "one line per data array: point|cell NAME components min max");
  return info;
}

}  // namespace
}  // namespace pray

int main(int argc, char** argv) {
  using namespace pray;
  CLI::App app{"pray: parallel ray casting of unstructured tetrahedral meshes"};
  app.set_version_flag("--version", std::string("pray ") + PRAY_VERSION);
  app.require_subcommand(1);

  RenderOptions ro;
  CameraOptionText camera;
  auto* render = app.add_subcommand("render", "render a mesh or a built-in scene");
  add_render_options(render, ro, camera);

  InfoArguments ia;
  auto* info = add_info_command(app, ia);

  std::string cmp_a, cmp_b;
  auto* compare = app.add_subcommand("compare", "RMSE, max error, PSNR between two images");
  compare->add_option("a", cmp_a)->required();
  compare->add_option("b", cmp_b)->required();

  try {
    try {
      app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
      return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
      return app.exit(e);
    } catch (const CLI::ParseError& e) {
      log_error(e.what());
      return kExitBadInput;
    }
    if (*render) {
      finish_render_options(*render, camera, ro);
      return run_render(ro);
    }
    if (*info) return run_info(ia.path, ia.field, ia.repair, ia.tf, ia.density, ia.list_fields);
    if (*compare) return run_compare(cmp_a, cmp_b);
  } catch (const std::exception& e) {
    log_error(e.what());
    return exit_code_of(e);
  }
  return kExitFailure;
}
