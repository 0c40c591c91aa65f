// host/mesh/series.h — a time series of mesh files: a VTK collection
// (.pvd: DataSet elements with a timestep and a file) or a printf pattern
// of numbered files ('run_%04d.vtu').
//
// Owns: which files a series names and in what order (.pvd: by timestep,
// the file order breaking ties; a pattern: by the number, every file of
// its folder that matches), relative paths resolved against the .pvd's
// folder, and the refusals (a .pvd with several parts per timestep, a
// pattern that matches nothing).  Loading the files is the loaders'.
#pragma once

#include <string>
#include <vector>

namespace pray {

struct SeriesFile {
  std::string path;
  double time = 0;  // the .pvd's timestep, or the file's number for a pattern
};

// True for a path that names a series: a .pvd, or one '%d' / '%0Nd'.
bool is_mesh_series(const std::string& path);

// The files of the series, in order (at least one).  Throws InputError.
std::vector<SeriesFile> list_mesh_series(const std::string& path);

}  // namespace pray
