// host/app/library.h — pray as a library: a built mesh kept between calls
// and its frames rendered through the steps of `pray render`
// (render_steps.h), for callers that render many views or settings of one
// mesh (the Python module).
// Owns: which of those steps a call takes again (everything when an option
// other than the view changed, only the camera otherwise) and the state
// kept between calls (backend, planner, buffers).  A frame is the image
// `pray render` writes for it, bit for bit.
#pragma once

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>

#include "app/render_options.h"
#include "io/image.h"
#include "mesh/mesh.h"
#include "util/cancel.h"

namespace pray {

class MeshRenderer {
 public:
  explicit MeshRenderer(TetMesh mesh);
  ~MeshRenderer();
  MeshRenderer(const MeshRenderer&) = delete;
  MeshRenderer& operator=(const MeshRenderer&) = delete;

  const TetMesh& mesh() const;
  // The mesh changed in place by `change`, which returns whether it was
  // built anew (a time series' next file: SeriesSource::load) or only got
  // new scalars (mesh.h replace_scalars); what depends on it is made again
  // as the CLI's frame loop makes it (the backend and plan are kept).
  void change_mesh(const std::function<bool(TetMesh&)>& change);

  // Frame `frame` of the options' animation path (the fitted view turned to
  // rotate + frame x stride about y, or the camera orbited frame x stride
  // degrees about its view up), as `pray render` renders it.  Calls one
  // after another with the same options but for the view (rotate, camera,
  // stride, frame) go on from the last frame's backend and plan, as the
  // CLI's frames do.  options.mesh_path or scene names the mesh in
  // messages.  Throws InputError for bad options, Cancelled when `cancel`
  // was raised (the next call starts over).
  Image render(const RenderOptions& options, int frame, const CancelFlag* cancel = nullptr);

  // How many times a render made the set-up (backend, context, plan) anew.
  int setups() const;

  // stats.json of the last frame rendered (config, mesh, frames[0], summary).
  nlohmann::json last_stats() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace pray
