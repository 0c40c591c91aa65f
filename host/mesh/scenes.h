// host/mesh/scenes.h — built-in scenes, generated in C++ with no download.
// Owns: geometry and scalar fields of cube:N, shell:N, post:N and demo.
//   cube:N   [-1,1]^3, N^3 cells, 6 tets each (Kuhn split): at axis-aligned
//            views many pixel centres fall exactly on vertices and edges.
//   shell:N  thick spherical shell (r 0.5..1) with a hole along z:
//            non-convex, rays leave and re-enter the mesh.
//   post:N   a box with a thin cylindrical post (a hole along y) and the
//            potential-flow speed around it as the scalar.
//   demo     the default scene of tools/demo.sh (shell:48).
#pragma once

#include <string>

#include "mesh/mesh.h"

namespace pray {

// Parses NAME[:RES] (or scene:NAME[:RES]); throws InputError for an unknown
// name or bad resolution.
RawMesh make_scene(const std::string& spec);

// The scene of "scene:NAME[:RES]" or "NAME[:RES]": `pray info scene:cube:8`
// and `--scene cube:8` (render and info) name the same scene.
std::string scene_name(const std::string& spec);

}  // namespace pray
