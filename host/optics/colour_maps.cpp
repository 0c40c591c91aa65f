#include "optics/colour_maps.h"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace pray {
namespace {

constexpr double kPi = 3.14159265358979323846;

// sRGB (D65, 2 degree observer) to CIE XYZ and L*a*b*, and back, with the
// constants of vtkMath's RGBToXYZ, XYZToLab, LabToXYZ and XYZToRGB.
constexpr double kWhiteX = 0.9505, kWhiteY = 1.0, kWhiteZ = 1.089;

double linear_of_srgb(double c) {
  return c > 0.04045 ? std::pow((c + 0.055) / 1.055, 2.4) : c / 12.92;
}
double srgb_of_linear(double c) {
  return c > 0.0031308 ? 1.055 * std::pow(c, 1 / 2.4) - 0.055 : 12.92 * c;
}
double lab_f(double t) {
  return t > 0.008856 ? std::cbrt(t) : 7.787 * t + 16.0 / 116.0;
}
double lab_f_inverse(double t) {
  const double t3 = t * t * t;
  return t3 > 0.008856 ? t3 : (t - 16.0 / 116.0) / 7.787;
}

std::array<double, 3> lab_of_rgb(const Rgb& c) {
  const double r = linear_of_srgb(c[0]), g = linear_of_srgb(c[1]), b = linear_of_srgb(c[2]);
  const double x = r * 0.4124 + g * 0.3576 + b * 0.1805;
  const double y = r * 0.2126 + g * 0.7152 + b * 0.0722;
  const double z = r * 0.0193 + g * 0.1192 + b * 0.9505;
  const double fx = lab_f(x / kWhiteX), fy = lab_f(y / kWhiteY), fz = lab_f(z / kWhiteZ);
  return {116 * fy - 16, 500 * (fx - fy), 200 * (fy - fz)};
}

Rgb rgb_of_lab(const std::array<double, 3>& lab) {
  const double fy = (lab[0] + 16) / 116, fx = lab[1] / 500 + fy, fz = fy - lab[2] / 200;
  const double x = kWhiteX * lab_f_inverse(fx), y = kWhiteY * lab_f_inverse(fy),
               z = kWhiteZ * lab_f_inverse(fz);
  Rgb c{srgb_of_linear(x * 3.2406 + y * -1.5372 + z * -0.4986),
        srgb_of_linear(x * -0.9689 + y * 1.8758 + z * 0.0415),
        srgb_of_linear(x * 0.0557 + y * -0.2040 + z * 1.0570)};
  // Out of gamut: scaled down into it, then clipped at 0 (vtkMath::XYZToRGB).
  const double top = std::max({c[0], c[1], c[2]});
  for (double& v : c) {
    if (top > 1) v /= top;
    v = std::max(v, 0.0);
  }
  return c;
}

// Moreland's Msh space ("Diverging Color Maps for Scientific Visualization",
// 2009): polar L*a*b*, M the magnitude, s the saturation angle, h the hue.
std::array<double, 3> msh_of_lab(const std::array<double, 3>& lab) {
  const double m = std::sqrt(lab[0] * lab[0] + lab[1] * lab[1] + lab[2] * lab[2]);
  const double s = m > 0.001 ? std::acos(lab[0] / m) : 0.0;
  const double h = s > 0.001 ? std::atan2(lab[2], lab[1]) : 0.0;
  return {m, s, h};
}
std::array<double, 3> lab_of_msh(const std::array<double, 3>& msh) {
  return {msh[0] * std::cos(msh[1]), msh[0] * std::sin(msh[1]) * std::cos(msh[2]),
          msh[0] * std::sin(msh[1]) * std::sin(msh[2])};
}
double angle_between(double a, double b) {
  double d = std::fabs(a - b);
  while (d >= 2 * kPi) d -= 2 * kPi;
  return d > kPi ? 2 * kPi - d : d;
}
// The hue an unsaturated colour of magnitude m takes beside the saturated
// `msh`, so that the hue does not spin on the way (Moreland, eq. 3).
double adjusted_hue(const std::array<double, 3>& msh, double m) {
  if (msh[0] >= m - 0.1) return msh[2];
  const double spin = msh[1] * std::sqrt(m * m - msh[0] * msh[0]) / (msh[0] * std::sin(msh[1]));
  return msh[2] > -0.3 * kPi ? msh[2] + spin : msh[2] - spin;
}

Rgb diverging(double t, const Rgb& rgb0, const Rgb& rgb1) {
  std::array<double, 3> a = msh_of_lab(lab_of_rgb(rgb0)), b = msh_of_lab(lab_of_rgb(rgb1));
  // Distinct saturated ends: white (M at least 88) between them.
  if (a[1] > 0.05 && b[1] > 0.05 && angle_between(a[2], b[2]) > 0.33 * kPi) {
    const double mid = std::max({a[0], b[0], 88.0});
    if (t < 0.5) {
      b = {mid, 0.0, 0.0};
      t = 2 * t;
    } else {
      a = {mid, 0.0, 0.0};
      t = 2 * t - 1;
    }
  }
  if (a[1] < 0.05 && b[1] > 0.05)
    a[2] = adjusted_hue(b, a[0]);
  else if (b[1] < 0.05 && a[1] > 0.05)
    b[2] = adjusted_hue(a, b[0]);
  std::array<double, 3> msh;
  for (int k = 0; k < 3; ++k) msh[size_t(k)] = (1 - t) * a[size_t(k)] + t * b[size_t(k)];
  return rgb_of_lab(lab_of_msh(msh));
}

std::array<double, 3> hsv_of_rgb(const Rgb& c) {
  const double hi = std::max({c[0], c[1], c[2]}), lo = std::min({c[0], c[1], c[2]});
  const double s = hi > 0 ? (hi - lo) / hi : 0.0;
  double h = 0;
  if (s > 0) {
    const double d = hi - lo;
    if (c[0] == hi)
      h = (c[1] - c[2]) / d / 6;
    else if (c[1] == hi)
      h = 1.0 / 3 + (c[2] - c[0]) / d / 6;
    else
      h = 2.0 / 3 + (c[0] - c[1]) / d / 6;
    if (h < 0) h += 1;
  }
  return {h, s, hi};
}

Rgb rgb_of_hsv(const std::array<double, 3>& hsv) {
  const double h = hsv[0] * 6, s = hsv[1], v = hsv[2];
  const int sector = std::min(5, std::max(0, int(std::floor(h))));
  const double f = h - sector, p = v * (1 - s), q = v * (1 - s * f), u = v * (1 - s * (1 - f));
  switch (sector) {
    case 0:
      return {v, u, p};
    case 1:
      return {q, v, p};
    case 2:
      return {p, v, u};
    case 3:
      return {p, q, v};
    case 4:
      return {u, p, v};
    default:
      return {v, p, q};
  }
}

}  // namespace

Rgb interpolate_colour(ColourSpace space, double t, const Rgb& rgb0, const Rgb& rgb1) {
  switch (space) {
    case ColourSpace::Rgb:
      break;
    case ColourSpace::Hsv: {
      const auto a = hsv_of_rgb(rgb0), b = hsv_of_rgb(rgb1);
      std::array<double, 3> hsv;
      for (size_t k = 0; k < 3; ++k) hsv[k] = (1 - t) * a[k] + t * b[k];
      return rgb_of_hsv(hsv);
    }
    case ColourSpace::Lab: {
      const auto a = lab_of_rgb(rgb0), b = lab_of_rgb(rgb1);
      std::array<double, 3> lab;
      for (size_t k = 0; k < 3; ++k) lab[k] = (1 - t) * a[k] + t * b[k];
      return rgb_of_lab(lab);
    }
    case ColourSpace::Diverging:
      return diverging(t, rgb0, rgb1);
  }
  Rgb c;
  for (size_t k = 0; k < 3; ++k) c[k] = (1 - t) * rgb0[k] + t * rgb1[k];
  return c;
}

Rgb ColourMap::at(double x) const {
  const auto colour = [](const std::array<double, 4>& p) { return Rgb{p[1], p[2], p[3]}; };
  if (points.empty()) return {0, 0, 0};
  // As vtkColorTransferFunction: the piece ending at or after x, so that x on
  // a control point is its piece's end (t = 1, through the colour space).
  const auto hi =
      std::lower_bound(points.begin(), points.end(), x,
                       [](const std::array<double, 4>& p, double v) { return p[0] < v; });
  if (hi == points.begin() || !(x == x)) return colour(points.front());
  if (hi == points.end()) return colour(points.back());
  // Two points at one x (a step, as in "Cool to Warm (Extended)"): the
  // second from x on.
  if (hi + 1 != points.end() && (*hi)[0] == x && (*(hi + 1))[0] == x) {
    const auto step = hi + 1;
    if (step + 1 == points.end()) return colour(*step);
    return interpolate_colour(space, 0.0, colour(*step), colour(*(step + 1)));
  }
  const auto& p1 = *hi;
  const auto& p0 = *(hi - 1);
  const double t = (x - p0[0]) / (p1[0] - p0[0]);
  return interpolate_colour(space, t, colour(p0), colour(p1));
}

ColourMap ColourMap::rescaled(double lo, double hi) const {
  ColourMap m = *this;
  if (points.empty()) return m;
  const double from = points.front()[0], width = points.back()[0] - from;
  for (auto& p : m.points)
    p[0] = width > 0 ? lo + (p[0] - from) / width * (hi - lo) : lo + (hi - lo) / 2;
  return m;
}

std::string colour_map_key(const std::string& name) {
  std::string key;
  for (const char c : name)
    if (std::isalnum(static_cast<unsigned char>(c)))
      key += char(std::tolower(static_cast<unsigned char>(c)));
  return key;
}

const ColourMapData* find_paraview_colour_map(const std::string& name) {
  std::string key = colour_map_key(name);
  static const struct {
    const char* alias;
    const char* key;
  } kAliases[] = {{"blackbody", "blackbodyradiation"},
                  {"coolwarm", "cooltowarm"},
                  {"warmcool", "warmtocool"},
                  {"greyscale", "grayscale"},
                  {"xray", "xray"}};
  for (const auto& a : kAliases)
    if (key == a.alias) key = a.key;
  for (int i = 0; i < kParaViewColourMapCount; ++i) {
    const std::string k = colour_map_key(kParaViewColourMaps[i].name);
    const std::string suffix = "matplotlib";
    const bool short_form = k.size() > suffix.size() &&
                            k.compare(k.size() - suffix.size(), suffix.size(), suffix) == 0 &&
                            key == k.substr(0, k.size() - suffix.size());
    if (key == k || short_form) return &kParaViewColourMaps[i];
  }
  return nullptr;
}

ColourMap colour_map_of(const ColourMapData& data) {
  ColourMap m;
  m.name = data.name;
  m.space = data.space;
  for (int i = 0; i < data.count; ++i) {
    const double* p = data.points + 4 * i;
    m.points.push_back({p[0], p[1], p[2], p[3]});
  }
  return m.rescaled(0.0, 1.0);
}

std::vector<std::string> paraview_colour_map_names() {
  std::vector<std::string> names;
  for (int i = 0; i < kParaViewColourMapCount; ++i) names.emplace_back(kParaViewColourMaps[i].name);
  return names;
}

const char* colour_space_name(ColourSpace space) {
  switch (space) {
    case ColourSpace::Rgb:
      return "RGB";
    case ColourSpace::Hsv:
      return "HSV";
    case ColourSpace::Lab:
      return "Lab";
    case ColourSpace::Diverging:
      return "Diverging";
  }
  return "?";
}

bool parse_colour_space(const std::string& text, ColourSpace& space) {
  const std::string key = colour_map_key(text);
  if (key == "rgb")
    space = ColourSpace::Rgb;
  else if (key == "hsv")
    space = ColourSpace::Hsv;
  else if (key == "lab" || key == "cielab" || key == "labciede2000")
    space = ColourSpace::Lab;
  else if (key == "diverging")
    space = ColourSpace::Diverging;
  else
    return false;
  return true;
}

}  // namespace pray
