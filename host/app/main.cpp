// host/app/main.cpp — the pray command line (docs/cli.md): render, info, compare.
// Every option of `pray render` is parsed as CLI11 reads it, into
// RenderOptions (render_cli.h: the options that name one of a few values
// through their choice table, the others through render_options.h's parsers).
#include <CLI/CLI.hpp>
#include <iostream>

#include "app/commands.h"
#include "app/render_cli.h"
#include "mesh/scenes.h"
#include "util/error.h"
#include "util/log.h"

namespace pray {
namespace {

struct InfoArguments {
  std::string path, mesh, scene, field, tf;
  bool repair = false, list_fields = false;
  double density = 1.0;
};

CLI::App* add_info_command(CLI::App& app, InfoArguments& a) {
  auto* info = app.add_subcommand("info", "mesh statistics as JSON");
  info->option_defaults()->always_capture_default();
  auto* source = info->add_option_group("source");
  source->add_option("path", a.path,
                     "anything render's --mesh reads (a file, a .pvd or 'run_%04d.vtu' series: "
                     "its files and the first one's mesh), or scene:NAME[:RES]");
  source->add_option("--mesh", a.mesh, "as render's --mesh");
  source->add_option("--scene", a.scene, "as render's --scene: cube:N, shell:N, post:N, demo");
  source->require_option(1);
  info->add_option("--field", a.field, "scalar field (point- or cell-data array name)");
  info->add_flag("--repair", a.repair, "apply --repair first");
  info->add_option("--tf", a.tf,
                   "also report what this transfer function lets --cull drop (preset or file)");
  info->add_option("--density", a.density, "extinction scale of --tf");
  info->add_flag("--list-fields", a.list_fields,
                 "one line per data array: point|cell NAME components min max");
  return info;
}

// What `info` reads: its path, --mesh or --scene (scene:NAME as render's
// NAME).
std::string info_source(const InfoArguments& a) {
  if (!a.mesh.empty()) return a.mesh;
  if (!a.scene.empty()) return "scene:" + scene_name(a.scene);
  return a.path;
}

struct CompareArguments {
  std::string a, b;
  CompareOptions options;
};

CLI::App* add_compare_command(CLI::App& app, CompareArguments& c) {
  auto* compare = app.add_subcommand(
      "compare",
      "RMSE, max error, PSNR between two images as JSON; with --max-rmse or --max-abs, exit 0 "
      "when within them, 1 when beyond");
  compare->add_option("a", c.a, "image (.exr, .png, .ppm)")->required();
  compare->add_option("b", c.b, "image of the same size")->required();
  compare->add_option("--max-rmse", c.options.max_rmse,
                      "largest RMSE (RGBA, over all pixels) counted as equal: beyond it, exit 1");
  compare->add_option("--max-abs", c.options.max_abs,
                      "largest difference of any channel of any pixel counted as equal: beyond "
                      "it, exit 1");
  compare->add_option("--diff", c.options.diff,
                      "write |A - B| as an image (.exr: per channel; .png/.ppm: scaled so the "
                      "largest difference is white)");
  return compare;
}

int run_compare_command(const CLI::App& compare, const CompareArguments& c) {
  if (compare.count("--max-rmse") && !(c.options.max_rmse >= 0))
    throw InputError("--max-rmse: must be >= 0");
  if (compare.count("--max-abs") && !(c.options.max_abs >= 0))
    throw InputError("--max-abs: must be >= 0");
  return run_compare(c.a, c.b, c.options);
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

  CompareArguments ca;
  auto* compare = add_compare_command(app, ca);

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
    if (*info)
      return run_info(info_source(ia), ia.field, ia.repair, ia.tf, ia.density, ia.list_fields);
    if (*compare) return run_compare_command(*compare, ca);
  } catch (const std::exception& e) {
    log_error(e.what());
    return exit_code_of(e);
  }
  return kExitFailure;
}
