// host/app/outputs.h — the files `pray render` writes, checked before any
// work and named per frame.
// Owns: the start-up refusal (exit 2, one line) of outputs that would
// overwrite an input or each other, of an image extension pray cannot
// write and of a bad frame-name pattern, before the first frame renders;
// the folder of each frame's expanded name.
#pragma once

#include <string>

#include "app/render_options.h"

namespace pray {

// Throws InputError naming the option when an output is refused: --out's
// extension or pattern, an output (a frame's image, --stats) that is an
// input (--mesh and its TetGen companion, a --tf file) or another output.
void check_outputs(const RenderOptions& o);

// Frame f's image name, its folder created (that of the expanded name: a
// pattern may number folders, out_%02d/f.png).
std::string frame_output(const RenderOptions& o, int f);

}  // namespace pray
