// host/app/outputs.h — the files `pray render` writes, checked before any
// work and named per frame.
// Owns: the start-up refusal (exit 2, one line) of outputs that would
// overwrite an input (every file the render reads: mesh_input_files of
// --mesh, --tf, --camera) or each other, that are not something pray may
// write (a folder, a block device) or whose folder cannot be made or
// written, of an image extension pray cannot write and of a bad frame-name
// pattern; the folder of each frame's expanded name.
#pragma once

#include <string>

#include "app/render_options.h"

namespace pray {

// Throws InputError naming the option when an output is refused: --out's
// extension or pattern, an output (a frame's image, --stats) that is an
// input or another output, that is a folder or a block device, or that
// cannot be created ("m.vtu is not a folder", "Permission denied").
void check_outputs(const RenderOptions& o);

// Frame f's image name, its folder created (that of the expanded name: a
// pattern may number folders, out_%02d/f.png).
std::string frame_output(const RenderOptions& o, int f);

}  // namespace pray
