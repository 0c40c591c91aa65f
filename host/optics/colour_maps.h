// host/optics/colour_maps.h — colour maps as ParaView defines them: control
// points (x, r, g, b) interpolated in a colour space.
//
// Owns: ParaView's presets (their data in colour_map_data.cpp, generated from
// ParaView's preset list by tools/paraview_colour_maps.py), the lookup of a
// preset by a forgiving name ("Cool to Warm", "cool-to-warm", "CoolToWarm",
// "viridis" for "Viridis (matplotlib)"), and the interpolation of
// vtkColorTransferFunction in each colour space it offers: RGB, HSV (no hue
// wrap, ParaView's default), CIE L*a*b* (sRGB, D65) and Diverging
// (Moreland's Msh space, with a white midpoint between distinct saturated
// ends).  Turning a map into a transfer function is transfer_function.h's.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace pray {

enum class ColourSpace { Rgb, Hsv, Lab, Diverging };

using Rgb = std::array<double, 3>;

// A preset as ParaView's list holds it: `count` points of 4 doubles (x, r,
// g, b), x non-decreasing over any range (ParaView rescales it to the data).
struct ColourMapData {
  const char* name;
  ColourSpace space;
  const double* points;
  int count;
};
extern const ColourMapData kParaViewColourMaps[];
extern const int kParaViewColourMapCount;

// A colour map: points sorted by x, interpolated in `space`; constant beyond
// its ends (VTK's clamping).  Two points may share an x: a step, the second
// colour from x on.
struct ColourMap {
  std::string name;
  ColourSpace space = ColourSpace::Rgb;
  std::vector<std::array<double, 4>> points;  // x, r, g, b

  Rgb at(double x) const;
  // The same map with x rescaled from [points.front x, points.back x] to [lo, hi].
  ColourMap rescaled(double lo, double hi) const;
};

// The colour between rgb0 (t = 0) and rgb1 (t = 1) as vtkColorTransferFunction
// interpolates it in `space`.
Rgb interpolate_colour(ColourSpace space, double t, const Rgb& rgb0, const Rgb& rgb1);

// "cooltowarm": the name lowercased with everything but letters and digits
// left out, the key names are matched by.
std::string colour_map_key(const std::string& name);

// ParaView's preset of that name (colour_map_key equal, with or without a
// trailing "(matplotlib)"; "blackbody" for "Black-Body Radiation",
// "coolwarm" for "Cool to Warm", "greyscale"/"grayscale"), x over [0, 1];
// nullptr when there is none.
const ColourMapData* find_paraview_colour_map(const std::string& name);
ColourMap colour_map_of(const ColourMapData& data);

// ParaView's name of each preset, in the list's order.
std::vector<std::string> paraview_colour_map_names();

// "RGB", "HSV", "Lab" or "Diverging" (ParaView's ColorSpace); parsing is
// case-insensitive, "CIELAB" and "Lab/CIEDE2000" read as Lab; false for any other.
const char* colour_space_name(ColourSpace space);
bool parse_colour_space(const std::string& text, ColourSpace& space);

}  // namespace pray
