// host/app/main.cpp — the pray command line (SPEC.md): render, info, compare.
#include <CLI/CLI.hpp>
#include <iostream>

#include "app/commands.h"
#include "app/render_cli.h"
#include "util/error.h"
#include "util/log.h"

int main(int argc, char** argv) {
  using namespace pray;
  CLI::App app{"pray: parallel ray casting of unstructured tetrahedral meshes"};
  app.set_version_flag("--version", std::string("pray ") + PRAY_VERSION);
  app.require_subcommand(1);

  auto* render = app.add_subcommand("render", "render a mesh or a built-in scene");
  RenderCommandLine render_line(*render);

  std::string info_path, info_field;
  bool info_repair = false, info_list_fields = false;
  auto* info = app.add_subcommand("info", "mesh statistics as JSON");
  info->add_option("path", info_path, "mesh file, or scene:NAME[:RES]")->required();
  info->add_option("--field", info_field, "scalar field (point- or cell-data array name)");
  info->add_flag("--repair", info_repair, "apply --repair first");
  std::string info_tf;
  double info_density = 1.0;
  info->add_option("--tf", info_tf,
                   "also report what this transfer function lets --cull drop (preset or file)");
  info->add_option("--density", info_density, "extinction scale of --tf");
  info->add_flag("--list-fields", info_list_fields,
                 "one line per data array: point|cell NAME components min max");

  std::string cmp_a, cmp_b;
  auto* compare = app.add_subcommand("compare", "RMSE, max error, PSNR between two images");
  compare->add_option("a", cmp_a)->required();
  compare->add_option("b", cmp_b)->required();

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

  try {
    if (*render) return run_render(render_line.options());
    if (*info)
      return run_info(info_path, info_field, info_repair, info_tf, info_density, info_list_fields);
    if (*compare) return run_compare(cmp_a, cmp_b);
  } catch (const std::exception& e) {
    log_error(e.what());
    return exit_code_of(e);
  }
  return kExitFailure;
}
