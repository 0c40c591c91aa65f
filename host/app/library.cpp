#include "app/library.h"

#include <initializer_list>

#include "app/renderer.h"
#include "util/cancel.h"
#include "util/error.h"

namespace pray {
namespace {

// The options a Renderer is made for: all but the view and what only the
// CLI's outputs read.
nlohmann::json setup_key(const RenderOptions& o) {
  nlohmann::json key = o.config_json("");
  for (const char* view :
       {"rotate", "camera", "frames", "stride", "out", "half", "stats", "stats_tiles", "quiet"})
    key.erase(view);
  return key;
}

}  // namespace

struct MeshRenderer::State {
  explicit State(TetMesh mesh) : renderer(std::move(mesh)) {}
  Renderer renderer;
  bool set_up = false;  // for the options of `key`
  nlohmann::json key;
  CancelFlag cancel{false};
  std::vector<FrameStats> last;  // the last frame's, or none
  int setups = 0;
};

MeshRenderer::MeshRenderer(TetMesh mesh) : state_(std::make_unique<State>(std::move(mesh))) {
  state_->renderer.set_cancel(&state_->cancel);
}

MeshRenderer::~MeshRenderer() = default;

const TetMesh& MeshRenderer::mesh() const {
  return state_->renderer.mesh();
}

void MeshRenderer::change_mesh(const std::function<bool(TetMesh&)>& change) {
  State& st = *state_;
  bool built = true;
  try {
    built = change(st.renderer.mesh());
  } catch (...) {
    st.set_up = false;  // the mesh may be half changed: set up again
    throw;
  }
  if (st.set_up) st.renderer.mesh_changed(built);
}

Image MeshRenderer::render(const RenderOptions& options, int frame) {
  State& st = *state_;
  if (frame < 0 || frame >= 100000) throw InputError("frame: must lie in [0, 100000)");
  RenderOptions o = options;
  o.frames = 1;
  const nlohmann::json key = setup_key(o);
  st.cancel.store(false);
  Image image;
  try {
    if (!st.set_up || key != st.key) {
      st.set_up = false;
      st.last.clear();
      st.renderer.reset(o);
      st.key = key;
      st.set_up = true;
      ++st.setups;
    }
    st.renderer.set_view(o);
    st.last.assign(
        1, st.renderer.render_frame(
               frame, [&image](const Image& rendered, const FrameStats&) { image = rendered; }));
  } catch (...) {
    st.set_up = false;  // a frame that stopped half-way: the next one starts over
    st.last.clear();
    throw;
  }
  return image;
}

void MeshRenderer::cancel() {
  state_->cancel.store(true);
}

int MeshRenderer::setups() const {
  return state_->setups;
}

nlohmann::json MeshRenderer::last_stats() const {
  const State& st = *state_;
  if (st.last.empty()) return nullptr;
  return st.renderer.stats_json(st.last);
}

}  // namespace pray
