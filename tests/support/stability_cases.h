// tests/support/stability_cases.h — where ray casters are known to fail:
// the cases of the stability suite (tests/kernel/stability_test.cpp) and of
// its report (tests/tools/stability_report.cpp, docs/accuracy.md).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "mesh/mesh.h"
#include "render/single_frame.h"

namespace pray::stability {

struct Case {
  std::string name;
  std::string what;  // the failure mode it provokes
  std::function<TetMesh()> mesh;
  ViewAngles angles;
  std::string tf = "rainbow";
  double density = 1;
  int size = 96;
  // An explicit camera (perspective views) instead of the fit at `angles`.
  bool has_camera = false;
  ViewCamera camera{};
};

std::vector<Case> cases();

// CAD-like parts with round dimensions and axis-aligned faces (millimetres):
// a box, an L-bracket, a plate with (staircase) bores and a notch, `cell`
// the grid spacing and x0 the left face: the faces lie on round decimal
// coordinates.  At
// axis-aligned views pixel centres lie exactly in their side faces.
enum class Part { Box, Bracket, Plate };
TetMesh cad_part(Part part, double cell, double x0);

// The silhouette cases: each part at the three axis-aligned views.
std::vector<Case> silhouette_cases();
// Case i's name as a GoogleTest parameter name (letters and digits, '_' for the rest).
std::string silhouette_case_name(size_t i);

// Renders the case with a backend and method; fills spec from the case.
FrameResult render_case(Backend& backend, const Case& c, const TetMesh& mesh, int integrator,
                        int traversal, Precision precision);

struct Error {
  double rmse = 0, max_abs = 0;
};
Error image_error(const Image& a, const Image& b);

}  // namespace pray::stability
