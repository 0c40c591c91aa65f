// host/view/camera_file.h — ParaView's saved camera (.pvcc).
// Owns: reading the PVCameraConfiguration XML that ParaView's "Save Camera"
// writes (a RenderView proxy with the properties CameraPosition,
// CameraFocalPoint, CameraViewUp, CameraViewAngle, CameraParallelScale and
// CameraParallelProjection) into a camera request.  Must not know about
// options, meshes or screens.
#pragma once

#include <string>

#include "view/camera.h"

namespace pray {

// The camera of the .pvcc file `path`, every field set.  A file that is not
// XML, not a PVCameraConfiguration, or lacks one of the six properties or
// has one with the wrong number of elements or a value that is not a finite
// number throws InputError "<path>: line <n>: <problem>" (exit 2).
CameraRequest read_camera_file(const std::string& path);

}  // namespace pray
