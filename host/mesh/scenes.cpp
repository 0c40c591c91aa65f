#include "mesh/scenes.h"

#include <cmath>
#include <functional>

namespace pray {
namespace {

constexpr double kPi = 3.14159265358979323846;

int parse_resolution(const std::string& spec, const std::string& tail, int fallback) {
  if (tail.empty()) return fallback;
  size_t used = 0;
  int n = 0;
  try {
    n = std::stoi(tail, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != tail.size() || n < 1 || n > 1024)
    throw InputError("scene " + spec + ": resolution must be an integer in [1, 1024]");
  return n;
}

// Structured grid of hexahedra: ni x nj x nk cells, vertex (i,j,k) at
// position(i,j,k); `wrap_k` joins the last layer in k to the first.
RawMesh structured(const std::string& name, int ni, int nj, int nk, bool wrap_k,
                   const std::function<std::array<double, 3>(int, int, int)>& position,
                   const std::function<double(double, double, double)>& field) {
  RawMesh m;
  m.spatially_ordered = true;  // row by row, layer by layer
  m.source = "scene " + name;
  m.field = "f";
  const int vk = wrap_k ? nk : nk + 1;
  auto id = [&](int i, int j, int k) {
    return int32_t(i + (ni + 1) * (j + (nj + 1) * (wrap_k ? k % nk : k)));
  };
  m.xyz.reserve(size_t(ni + 1) * size_t(nj + 1) * size_t(vk) * 3);
  for (int k = 0; k < vk; ++k)
    for (int j = 0; j <= nj; ++j)
      for (int i = 0; i <= ni; ++i) {
        const auto p = position(i, j, k);
        m.add_vertex(float(p[0]), float(p[1]), float(p[2]), float(field(p[0], p[1], p[2])));
      }
  m.tets.reserve(size_t(ni) * size_t(nj) * size_t(nk) * 24);
  for (int k = 0; k < nk; ++k)
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i < ni; ++i)
        m.add_hexahedron({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k),
                          id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1),
                          id(i, j + 1, k + 1)});
  return m;
}

RawMesh cube(const std::string& spec, int n) {
  // Three soft blobs: smooth, asymmetric, with structure at every scale.
  auto field = [](double x, double y, double z) {
    auto blob = [](double dx, double dy, double dz, double s) {
      return std::exp(-(dx * dx + dy * dy + dz * dz) / (s * s));
    };
    return blob(x - 0.35, y - 0.25, z, 0.45) + 0.8 * blob(x + 0.4, y + 0.3, z - 0.2, 0.35) +
           0.6 * blob(x + 0.1, y - 0.55, z + 0.45, 0.3) + 0.1 * (x + 1);
  };
  return structured(
      spec, n, n, n, false,
      [n](int i, int j, int k) {
        return std::array<double, 3>{-1 + 2.0 * i / n, -1 + 2.0 * j / n, -1 + 2.0 * k / n};
      },
      field);
}

RawMesh shell(const std::string& spec, int n) {
  const int nr = std::max(2, n / 4), nt = std::max(4, n / 2), np = std::max(8, n);
  const double r_in = 0.5, r_out = 1.0, theta0 = 0.3;
  auto field = [](double x, double y, double z) {
    const double r = std::sqrt(x * x + y * y + z * z);
    const double phi = std::atan2(y, x);
    return 0.5 + 0.3 * std::cos(3 * phi + 2 * z) * (1 - z * z / (r * r)) + 0.4 * (r - 0.75);
  };
  return structured(
      spec, nr, nt, np, true,
      [=](int i, int j, int k) {
        const double r = r_in + (r_out - r_in) * i / nr;
        const double th = theta0 + (kPi - 2 * theta0) * j / nt;
        const double ph = 2 * kPi * k / np;
        return std::array<double, 3>{r * std::sin(th) * std::cos(ph),
                                     r * std::sin(th) * std::sin(ph), r * std::cos(th)};
      },
      field);
}

RawMesh post(const std::string& spec, int n) {
  const int nr = std::max(2, n / 2), np = std::max(8, 2 * n), ny = std::max(1, n);
  const double r0 = 0.15;
  // O-grid in the x-z plane from the post (radius r0) to the box [-1,1]^2,
  // cells graded towards the post; (i, j, k) = (radial, along y, angle).
  auto position = [=](int i, int j, int k) {
    const double ph = 2 * kPi * k / np;
    const double c = std::cos(ph), s = std::sin(ph);
    const double box = 1.0 / std::max(std::fabs(c), std::fabs(s));
    const double t = std::pow(double(i) / nr, 1.4);
    const double rad = r0 + t * (box - r0);
    return std::array<double, 3>{rad * c, -1 + 2.0 * j / ny, rad * s};
  };
  // Speed of potential flow past a cylinder (free stream along x) plus a
  // meandering wake downstream (a von Karman street's look), modulated along
  // the post: thin features at every scale.
  auto field = [r0](double x, double y, double z) {
    const double r2 = x * x + z * z, q = r0 * r0 / r2;
    const double cos2 = (x * x - z * z) / r2;
    const double speed = std::sqrt(std::max(0.0, 1 - 2 * q * cos2 + q * q));
    double wake = 0;
    if (x > 0) {
      const double width = 0.01 + 0.04 * x;
      const double centre = 0.12 * std::sin(7 * x - 2 * y) * std::min(1.0, 3 * x);
      wake = 1.2 * std::exp(-(z - centre) * (z - centre) / width) * std::exp(-0.6 * x);
    }
    return (0.6 * speed + wake) * (0.85 + 0.15 * std::cos(kPi * y / 2));
  };
  return structured(spec, nr, ny, np, true, position, field);
}

}  // namespace

std::string scene_name(const std::string& spec) {
  return spec.rfind("scene:", 0) == 0 ? spec.substr(6) : spec;
}

RawMesh make_scene(const std::string& given) {
  const std::string spec = scene_name(given);
  const auto colon = spec.find(':');
  const std::string name = spec.substr(0, colon);
  const std::string tail = colon == std::string::npos ? "" : spec.substr(colon + 1);
  if (name == "cube") return cube(spec, parse_resolution(spec, tail, 32));
  if (name == "shell") return shell(spec, parse_resolution(spec, tail, 32));
  if (name == "post") return post(spec, parse_resolution(spec, tail, 32));
  if (name == "demo") {
    if (!tail.empty()) throw InputError("scene demo takes no resolution");
    RawMesh m = shell("shell:48", 48);
    m.source = "scene demo";
    return m;
  }
  throw InputError("unknown scene '" + name + "' (cube:N, shell:N, post:N, demo)");
}

}  // namespace pray
