// host/screen/entry_depth.h — the depth at which a ray entered the mesh,
// from the face it entered by: the plane of that face at the pixel centre.
// Owns: face codes (FrameBuffers::entry, last_entry) turned back into depths
// from the mesh and camera alone, so that whoever holds a frame's entry faces
// (each leader for its own tiles) can measure where its rays started.
#pragma once

#include <cstdint>
#include <vector>

#include "mesh/mesh.h"
#include "view/camera.h"

namespace pray {

class EntryDepths {
 public:
  EntryDepths(const TetMesh& mesh, const Camera& camera);
  // The depth of face `code`'s plane at the centre of pixel (col, row) (an
  // edge-on face: its corners' mean), NaN for a code that names no face.
  float at(int32_t code, int col, int row) const;
  // The last face's corners on screen: neighbouring pixels mostly entered by
  // the same face, whose corners are then not looked up again (the same
  // values: the depths are the same bits).  One a thread.
  struct Face {
    int32_t code = -1;
    double x[3], y[3], z[3];
  };
  float at(int32_t code, int col, int row, Face& last) const;

 private:
  const TetMesh& mesh_;
  const Camera& camera_;
  std::vector<double> screen_;
};

}  // namespace pray
