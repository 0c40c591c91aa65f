// host/app/library.h — pray as a library: a built mesh kept between calls
// and its frames rendered one call at a time by renderer.h's Renderer (the
// CLI's setup and frame loop), for callers that render many views or
// settings of one mesh (the Python module).
// Owns: when a call needs a new Renderer (an option other than the view
// changed) and when it goes on with the last one (only the view changed:
// the backend, culled mesh and plan are kept, as the CLI's frames keep
// them); the stop request of the call in flight.  A frame is the image
// `pray render` writes for it, bit for bit.
#pragma once

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>

#include "app/render_options.h"
#include "io/image.h"
#include "mesh/mesh.h"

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
  // as the CLI's frame loop makes it.
  void change_mesh(const std::function<bool(TetMesh&)>& change);

  // Frame `frame` of the options' animation path (the fitted view turned to
  // rotate + frame x stride about y, or the camera orbited frame x stride
  // degrees about its view up), as `pray render` renders it.  Calls one
  // after another with the same options but for the view (rotate, camera,
  // stride, frame) go on from the last frame's backend and plan.  Throws
  // InputError for bad options, Cancelled after cancel().
  Image render(const RenderOptions& options, int frame);
  // From another thread: the render in flight stops at its next tile and
  // throws Cancelled (the next render starts over).
  void cancel();

  // How many times a render made the setup (backend, context, plan) anew.
  int setups() const;
  // stats.json of the last frame rendered (null before the first).
  nlohmann::json last_stats() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace pray
