// host/render/reference/reference_integrator.h — the reference backend's
// integrator, independent of kernels/shared/integrate.h so that it can check
// it: every segment is cut at the transfer function's control points, so that
// on each piece colour and extinction are linear along the ray; the
// transmittance of a piece is then exact (exp of the trapezoid optical depth)
// and the emission
//     E = int_0^l c(u) a(u) exp(-tau(u)) du,  tau(u) = a0 u + (a1 - a0) u^2 / (2 l)
// is integrated by adaptive Gauss-Legendre (5 points) to 1e-12 absolute.
#pragma once

#include <array>

namespace pray {

struct ReferenceIntegrator {
  const float* tf;  // packed transfer function (tf.h layout), density applied
  int n;

  // Adds the segment (length len, scalar s0 -> s1) to premultiplied colour
  // rgb and transmittance t, front to back.
  void segment(double len, double s0, double s1, std::array<double, 3>& rgb, double& t) const;
};

}  // namespace pray
