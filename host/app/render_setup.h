// host/app/render_setup.h — what a rank holds before its first frame: the
// mesh as loaded, the tets the frames walk, the transfer function, the frame
// context every frame shares, the backend and how it was chosen.
// Owns: loading a mesh as the options name it (a file or a scene, its memory
// checked before each step), the culling (--cull), the camera of a frame
// (the fit at --rotate, or the explicit vtkCamera, orbited by --stride), the
// choice of the backend (--backend, --variant: render/calibration.h's race
// on the first frame's view), a time series' next mesh.  The frame loop
// (frame_loop.h) reads it; the CLI, the cluster start-up and a library
// caller (renderer.h) fill it.
#pragma once

#include <memory>
#include <optional>

#include "app/render_options.h"
#include "app/series_source.h"
#include "app/stats.h"
#include "io/legend.h"
#include "mesh/loaders.h"
#include "optics/transfer_function.h"
#include "render/backend.h"
#include "render/calibration.h"
#include "render/frame_context.h"

namespace pray {

// Pointers of ctx and base point into the struct itself: it stays where it
// was made (no copies, no moves).
struct RenderSetup {
  RenderSetup() = default;
  RenderSetup(const RenderSetup&) = delete;
  RenderSetup& operator=(const RenderSetup&) = delete;

  TetMesh mesh;    // as loaded
  TetMesh walked;  // the tets the transfer function can see (--cull on), else empty
  CullReport cull;
  TransferFunction tf;
  std::unique_ptr<Backend> backend;
  PathChoice path;  // how the backend was chosen (its rates when raced); backend moved out
  // Frame 0's context (its camera and walked mesh set): what the race ran
  // on, and what every frame's context starts from.
  FrameContext ctx;
  const TetMesh* base = nullptr;  // what frames walk (walked or mesh) before a near plane
  TetMesh clipped;                // frame 0's part beyond the near plane (render/frame_context.h)
  ViewCamera view;                // with a camera (--camera*): frame 0's, resolved for the mesh
  double opacity_unit = 1;        // --opacity-unit-distance, or the first mesh's default
  std::optional<Legend> legend;   // --legend: the first mesh's field, range and colours
  double load_ms = 0;
  bool share_series_meshes = false;  // cluster: ranks that cannot read a time series get its meshes
};

FieldRequest field_request(const RenderOptions& o);
// What --repair and --range ask of build_mesh.
BuildOptions build_options(const RenderOptions& o);
// The mesh of a loaded file or scene, refusing first what cannot fit in
// memory; `map`, when given, gets build_mesh's numbering (replace_scalars).
TetMesh build_loaded(const RenderOptions& o, RawMesh raw, BuildMap* map = nullptr);
// Loads and builds --mesh or --scene, refusing before each step what cannot
// fit in memory (host/util/memory.h; load_mesh_file checks the file and its
// parse).
TetMesh load_mesh(const RenderOptions& o, BuildMap* map = nullptr);

// Transfer function, frame context, culling, camera and backend for
// setup.mesh (the backend raced on the first frame's view).
void prepare(const RenderOptions& o, RenderSetup& setup);
// Refuses (InputError) a frame whose buffers and devices' working sets for
// this mesh and backend cannot fit in memory.
void check_frame_memory(const RenderOptions& o, const RenderSetup& setup);

// Frame f's camera: the fit at --rotate plus f strides about y (eq. 3.4), or
// the explicit camera orbited f strides about its view up.  `view`, when
// given, gets the latter's vtkCamera.
Camera frame_camera(const RenderOptions& o, const RenderSetup& setup, int f,
                    ViewCamera* view = nullptr);

// --mesh run.pvd or 'run_%04d.vtu': the files, a frame each (o.frames
// becomes their number), and the series' range.
void open_series(RenderOptions& o, std::optional<SeriesSource>& series);
// After setup.mesh changed (a time series' next file): a new context when
// its geometry is new (`built`), the walked tets again either way (the
// culling tests the scalars); setup.ctx.mesh and setup.base what frames walk.
void remake_context(const RenderOptions& o, RenderSetup& setup, bool built);
// Frame f's mesh of a time series (frame 0's is loaded with the setup): a
// new context when its geometry is new; what stats.json says of it.
SeriesFrameStats next_series_mesh(const RenderOptions& o, RenderSetup& setup, SeriesSource& series,
                                  int f);

}  // namespace pray
