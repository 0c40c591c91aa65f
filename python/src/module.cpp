// python/src/module.cpp — pray._pray, the compiled half of the Python
// package: meshes built once and kept (app/library.h's MeshRenderer), their
// frames rendered through the CLI's steps into NumPy arrays, images written
// and read by io/image.h, and pray's errors as Python exceptions.  The
// keyword arguments of pray.render arrive here already written as `pray
// render` options (python/pray/_options.py) and are parsed by the CLI's own
// declarations (app/render_cli.h).
//
// A render runs on a thread of its own with the GIL released; the calling
// thread wakes every few milliseconds to let Python handle signals, and on
// Ctrl-C raises the render's cancel flag (util/cancel.h), waits for the
// backends to stop at their next tile and raises KeyboardInterrupt.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <limits>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "app/library.h"
#include "app/render_cli.h"
#include "app/render_setup.h"
#include "app/series_source.h"
#include "app/stats.h"
#include "io/image.h"
#include "mesh/load_arrays.h"
#include "mesh/series.h"
#include "render/backend.h"
#include "util/cancel.h"
#include "util/error.h"
#include "util/log.h"
#include "util/text_reader.h"

namespace py = pybind11;
using namespace pray;

namespace {

// How often the waiting thread lets Python run its signal handlers.
constexpr auto kSignalPoll = std::chrono::milliseconds(20);

// fn() on a thread of its own with the GIL released, Python's signal
// handlers run meanwhile; an exception they raise (KeyboardInterrupt)
// calls cancel(), waits for fn to return and is raised here.  fn's own
// exception is rethrown otherwise.
template <class Fn, class Cancel>
void run_interruptible(Fn&& fn, Cancel&& cancel) {
  std::mutex m;
  std::condition_variable cv;
  bool done = false, interrupted = false;
  std::exception_ptr error;
  {
    py::gil_scoped_release nogil;
    std::thread worker([&] {
      try {
        fn();
      } catch (...) {
        error = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(m);
      done = true;
      cv.notify_one();
    });
    std::unique_lock<std::mutex> lock(m);
    while (!done) {
      if (cv.wait_for(lock, kSignalPoll, [&] { return done; })) break;
      if (interrupted) continue;
      lock.unlock();
      {
        py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) interrupted = true;  // the exception stays set
      }
      if (interrupted) cancel();
      lock.lock();
    }
    lock.unlock();
    worker.join();
  }
  if (interrupted) throw py::error_already_set();
  if (error) std::rethrow_exception(error);
}

// An image as an (h, w, 4) float32 array that owns its pixels.
py::array_t<float> to_array(Image image) {
  auto* pixels = new std::vector<float>(std::move(image.rgba));
  py::capsule owner(pixels, [](void* p) { delete static_cast<std::vector<float>*>(p); });
  const auto h = py::ssize_t(image.height), w = py::ssize_t(image.width);
  return py::array_t<float>({h, w, py::ssize_t(4)},
                            {w * 4 * py::ssize_t(sizeof(float)), 4 * py::ssize_t(sizeof(float)),
                             py::ssize_t(sizeof(float))},
                            pixels->data(), owner);
}

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using IdArray = py::array_t<int64_t, py::array::c_style | py::array::forcecast>;

Image from_array(const FloatArray& a) {
  if (a.ndim() != 3 || (a.shape(2) != 4 && a.shape(2) != 3)) {
    std::string shape;
    for (py::ssize_t d = 0; d < a.ndim(); ++d)
      shape += (d ? ", " : "") + std::to_string(a.shape(d));
    throw InputError("image: an (h, w, 4) RGBA array (or (h, w, 3) RGB) is needed, not (" + shape +
                     ")");
  }
  Image image(int(a.shape(1)), int(a.shape(0)));
  const float* src = a.data();
  const size_t channels = size_t(a.shape(2)), pixels = size_t(image.width) * size_t(image.height);
  for (size_t p = 0; p < pixels; ++p)
    for (size_t c = 0; c < 4; ++c)
      image.rgba[4 * p + c] = c < channels ? src[channels * p + c] : 1.0f;
  return image;
}

// The options that build a mesh (render's --field, --cell-to-point,
// --range, --repair), parsed as the CLI parses them, with --mesh or --scene
// naming it.
RenderOptions mesh_options(const std::string& source_option, const std::string& source,
                           const std::vector<std::string>& build_args) {
  std::vector<std::string> args{source_option, source};
  args.insert(args.end(), build_args.begin(), build_args.end());
  return parse_render_arguments(args);
}

// A built mesh, kept for the renders of it.
class Mesh {
 public:
  Mesh(TetMesh mesh, std::string source_option, std::string source, RenderOptions built_with,
       BuildMap map, std::vector<int64_t> tet_cell)
      : renderer_(std::move(mesh)),
        source_option_(std::move(source_option)),
        source_(std::move(source)),
        built_with_(std::move(built_with)),
        map_(std::move(map)),
        tet_cell_(std::move(tet_cell)) {}

  // The frame `frame` of `pray render ARGS` for this mesh (the mesh's own
  // --mesh/--scene and build options go first: ARGS may not repeat them).
  py::array_t<float> render(const std::vector<std::string>& args, int frame) {
    std::vector<std::string> all{source_option_, source_};
    all.insert(all.end(), args.begin(), args.end());
    RenderOptions o = parse_render_arguments(all);
    o.field = built_with_.field;
    o.cell_to_point = built_with_.cell_to_point;
    o.has_range = built_with_.has_range;
    o.range_lo = built_with_.range_lo, o.range_hi = built_with_.range_hi;
    o.repair = built_with_.repair;
    Image image;
    run_interruptible(
        [&] {
          std::lock_guard<std::mutex> lock(busy_);
          set_log_quiet(o.quiet);
          image = renderer_.render(o, frame);
        },
        [&] { renderer_.cancel(); });
    return to_array(std::move(image));
  }

  // New values of the scalar for the same points (or cells), normalised
  // over `range` (or their own range): the mesh is not built again.
  void set_scalars(const DoubleArray& values, bool cells, const std::vector<std::string>& args) {
    const RenderOptions o = mesh_options(source_option_, source_, args);
    if (map_.vertex.empty() && !renderer_.mesh().vertices.empty())
      throw InputError(source_ + ": a time series' mesh takes its scalars from its files");
    RawMesh raw;
    raw.source = source_;
    raw.field = o.field.empty() ? built_with_.field : o.field;
    raw.xyz.resize(3 * map_.vertex.size());  // counts only: replace_scalars checks them
    const auto n = size_t(values.size());
    const double* v = values.data();
    auto finite = [&](double x, size_t i) {
      const std::string problem = text::float_problem(x, "scalar");
      if (!problem.empty())
        throw InputError(source_ + ": scalar value " + std::to_string(i) + ": " + problem);
      return float(x);
    };
    if (!cells) {
      if (n != map_.vertex.size())
        throw InputError(source_ + ": " + std::to_string(n) + " point values for " +
                         std::to_string(map_.vertex.size()) + " points");
      raw.scalar.resize(n);
      for (size_t i = 0; i < n; ++i) raw.scalar[i] = finite(v[i], i);
    } else {
      if (tet_cell_.empty() && map_.tet.size() > 0)
        throw InputError(source_ +
                         ": new cell values need a mesh made from arrays (pray.Mesh of NumPy "
                         "arrays, meshio, pyvista or VTK); a file's mesh takes point values");
      const size_t cells_count = tet_cell_.empty() ? 0 : size_t(cell_count_);
      if (n != cells_count)
        throw InputError(source_ + ": " + std::to_string(n) + " cell values for " +
                         std::to_string(cells_count) + " cells");
      raw.tets.resize(4 * tet_cell_.size());
      raw.cell_scalar.resize(tet_cell_.size());
      for (size_t t = 0; t < tet_cell_.size(); ++t)
        raw.cell_scalar[t] = finite(v[size_t(tet_cell_[t])], size_t(tet_cell_[t]));
    }
    if (cells && o.cell_to_point)
      throw InputError("--cell-to-point: not with new cell values; give point values");
    {
      py::gil_scoped_release nogil;
      std::lock_guard<std::mutex> lock(busy_);
      renderer_.change_mesh([&](TetMesh& mesh) {
        replace_scalars(mesh, map_, raw, build_options(o));
        return false;
      });
    }
    built_with_.field = raw.field;
    built_with_.has_range = o.has_range;
    built_with_.range_lo = o.range_lo, built_with_.range_hi = o.range_hi;
  }

  void set_cell_count(int64_t cells) { cell_count_ = cells; }

  // A time series' file i into this mesh (Series::load).
  void load_series_file(SeriesSource& series, size_t i) {
    py::gil_scoped_release nogil;
    std::lock_guard<std::mutex> lock(busy_);
    renderer_.change_mesh([&](TetMesh& mesh) { return series.load(i, mesh); });
    source_ = series.file(i).path;
  }

  py::dict info() const {
    struct Counts {
      std::string source, field;
      size_t vertices = 0, tets = 0, faces = 0;
      Bounds bounds;
      double lo = 0, hi = 0;
      bool cells = false;
      int setups = 0;
    } c;
    {
      py::gil_scoped_release nogil;  // a render of another thread may hold the mesh
      std::lock_guard<std::mutex> lock(busy_);
      const TetMesh& m = renderer_.mesh();
      c = {
          m.source, m.field,      m.vertices.size(), m.tets.size(),         m.external_faces.size(),
          m.bounds, m.scalar_min, m.scalar_max,      !m.tet_scalar.empty(), renderer_.setups()};
    }
    py::dict d;
    d["source"] = c.source;
    d["field"] = c.field;
    d["vertices"] = c.vertices;
    d["tets"] = c.tets;
    d["boundary_faces"] = c.faces;
    const auto& b = c.bounds;
    d["bounds"] = py::make_tuple(py::make_tuple(b.lo[0], b.lo[1], b.lo[2]),
                                 py::make_tuple(b.hi[0], b.hi[1], b.hi[2]));
    d["scalar_range"] = py::make_tuple(c.lo, c.hi);
    d["cell_data"] = c.cells;
    d["setups"] = c.setups;
    d["field_asked"] = built_with_.field;  // as --field named it ("velocity:y")
    d["range"] = built_with_.has_range
                     ? py::object(py::make_tuple(built_with_.range_lo, built_with_.range_hi))
                     : py::object(py::none());
    return d;
  }

  std::string last_stats() const {
    py::gil_scoped_release nogil;
    std::lock_guard<std::mutex> lock(busy_);
    return json_text(renderer_.last_stats(), -1);
  }

 private:
  MeshRenderer renderer_;
  std::string source_option_, source_;
  RenderOptions built_with_;
  BuildMap map_;
  std::vector<int64_t> tet_cell_;  // arrays: the source cell of each raw tetrahedron
  int64_t cell_count_ = 0;
  mutable std::mutex busy_;  // one render or change at a time
};

// A file or a built-in scene, loaded and built as `pray render` does.
std::unique_ptr<Mesh> load(const std::string& source_option, const std::string& source,
                           const std::vector<std::string>& build_args) {
  RenderOptions o = mesh_options(source_option, source, build_args);
  if (!o.mesh_path.empty() && is_mesh_series(o.mesh_path))
    throw InputError(o.mesh_path + ": a time series (a .pvd or a %d pattern): pray.series(" +
                     "path) gives its meshes one after another");
  TetMesh mesh;
  BuildMap map;
  {
    py::gil_scoped_release nogil;
    set_log_quiet(o.quiet);
    mesh = load_mesh(o, &map);
  }
  return std::make_unique<Mesh>(std::move(mesh), source_option, source, o, std::move(map),
                                std::vector<int64_t>{});
}

// A grid of arrays (VTK's layout), built as a file of it would be.
std::unique_ptr<Mesh> from_arrays(const std::string& label, const DoubleArray& points,
                                  const IdArray& connectivity, const IdArray& offsets,
                                  const IdArray& types, const py::list& point_arrays,
                                  const py::list& cell_arrays,
                                  const std::vector<std::string>& build_args) {
  RenderOptions o = mesh_options("--mesh", label, build_args);
  GridArrays g;
  g.source = label;
  if (points.ndim() != 2 || points.shape(1) != 3)
    throw InputError(label + ": points: an (n, 3) array is needed");
  g.points = points.data();
  g.point_count = size_t(points.shape(0));
  g.connectivity = connectivity.data();
  g.connectivity_size = size_t(connectivity.size());
  if (offsets.size() < 1)
    throw InputError(label + ": offsets: a cell count + 1 entries from 0 are needed");
  g.offsets = offsets.data();
  g.cell_count = size_t(offsets.size() - 1);
  if (size_t(types.size()) != g.cell_count)
    throw InputError(label + ": " + std::to_string(types.size()) + " cell types for " +
                     std::to_string(g.cell_count) + " cells");
  g.types = types.data();
  std::vector<DoubleArray> kept;  // alive until the RawMesh is made
  kept.reserve(point_arrays.size() + cell_arrays.size());
  for (const auto& [list, a] :
       {std::pair{&point_arrays, Association::Point}, std::pair{&cell_arrays, Association::Cell}}) {
    for (const py::handle item : *list) {
      const auto entry = item.cast<py::tuple>();  // (name, values or None)
      GridDataArray d;
      d.association = a;
      d.name = entry[0].cast<std::string>();
      if (entry[1].is_none()) {
        d.numeric = false;
        d.tuples = a == Association::Point ? g.point_count : g.cell_count;
      } else {
        kept.push_back(entry[1].cast<DoubleArray>());
        const DoubleArray& v = kept.back();
        d.values = v.data();
        d.tuples = v.ndim() == 0 ? 1 : size_t(v.shape(0));
        d.components = v.ndim() <= 1 ? 1 : int64_t(v.size() / std::max<py::ssize_t>(1, v.shape(0)));
      }
      g.arrays.push_back(std::move(d));
    }
  }
  TetMesh mesh;
  BuildMap map;
  std::vector<int64_t> tet_cell;
  {
    py::gil_scoped_release nogil;
    set_log_quiet(o.quiet);
    RawMesh raw = load_grid_arrays(g, field_request(o), &tet_cell);
    mesh = build_loaded(o, std::move(raw), &map);
  }
  auto m = std::make_unique<Mesh>(std::move(mesh), "--mesh", label, o, std::move(map),
                                  std::move(tet_cell));
  m->set_cell_count(int64_t(g.cell_count));
  return m;
}

// The files of a time series, a mesh each: the next file's mesh is the
// last one with new scalars when its points and cells are the same.
class Series {
 public:
  Series(const std::string& path, const std::vector<std::string>& build_args)
      : options_(mesh_options("--mesh", path, build_args)) {
    if (!is_mesh_series(path))
      throw InputError(path + ": not a time series (a .pvd, or a pattern with one %d or %0Nd)");
    py::gil_scoped_release nogil;
    set_log_quiet(options_.quiet);
    source_.emplace(options_);
  }
  size_t size() const { return source_->size(); }
  py::tuple file(size_t i) const {
    if (i >= size()) throw py::index_error("series file " + std::to_string(i));
    return py::make_tuple(source_->file(i).path, source_->file(i).time);
  }
  // File i's mesh (files in order, from 0): `into`, a mesh of this series
  // given its next file, or a new one.
  py::object load(size_t i, py::object into) {
    if (i >= size()) throw py::index_error("series file " + std::to_string(i));
    if (into.is_none()) {
      RenderOptions built = options_;
      const BuildOptions& b = source_->build_options();
      built.has_range = b.has_range;
      built.range_lo = b.range_lo, built.range_hi = b.range_hi;
      into = py::cast(std::make_unique<Mesh>(TetMesh{}, "--mesh", source_->file(i).path, built,
                                             BuildMap{}, std::vector<int64_t>{}));
    }
    into.cast<Mesh&>().load_series_file(*source_, i);
    return into;
  }

 private:
  RenderOptions options_;
  std::optional<SeriesSource> source_;
};

}  // namespace

PYBIND11_MODULE(_pray, m) {
  m.doc() = "pray's compiled core (the Python API is the pray package)";
  m.attr("version") = PRAY_VERSION;

  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const Cancelled& e) {
      PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
    }
  });

  py::class_<Mesh>(m, "Mesh")
      .def("render", &Mesh::render, py::arg("args"), py::arg("frame") = 0)
      .def("set_scalars", &Mesh::set_scalars, py::arg("values"), py::arg("cells"), py::arg("args"))
      .def("info", &Mesh::info)
      .def("last_stats", &Mesh::last_stats);
  m.def("load", &load, py::arg("source_option"), py::arg("source"), py::arg("args"));
  m.def("from_arrays", &from_arrays, py::arg("label"), py::arg("points"), py::arg("connectivity"),
        py::arg("offsets"), py::arg("types"), py::arg("point_arrays"), py::arg("cell_arrays"),
        py::arg("args"));
  py::class_<Series>(m, "Series")
      .def(py::init<const std::string&, const std::vector<std::string>&>(), py::arg("path"),
           py::arg("args"))
      .def("__len__", &Series::size)
      .def("file", &Series::file)
      .def("load", &Series::load, py::arg("index"), py::arg("into") = py::none());

  m.def("option_names", &render_option_names);
  m.def(
      "parse_options",
      [](const std::vector<std::string>& args) {
        return json_text(parse_render_arguments(args).config_json(""), -1);
      },
      "the config object of stats.json that `pray render ARGS` would run with (a JSON text)");
  m.def(
      "save",
      [](const FloatArray& a, const std::string& path, std::array<float, 3> background, bool half) {
        Image image = from_array(a);
        check_image_path(path);
        WriteOptions wo;
        wo.background = background;
        wo.half = half;
        py::gil_scoped_release nogil;
        write_image(path, image, wo);
      },
      py::arg("image"), py::arg("path"), py::arg("background"), py::arg("half"));
  m.def(
      "read_image",
      [](const std::string& path) {
        Image image;
        {
          py::gil_scoped_release nogil;
          image = read_image(path);
        }
        return to_array(std::move(image));
      },
      py::arg("path"));
  m.def("transfer_function_presets", &transfer_function_presets);
  m.def("opencl_platform", &opencl_platform_version);
}
