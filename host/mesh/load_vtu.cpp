// host/mesh/load_vtu.cpp — VTK XML unstructured grids: .vtu (one or more
// Piece elements of an UnstructuredGrid) and .pvtu (a PUnstructuredGrid
// naming .vtu pieces), into one RawMesh.
//
// A piece is NumberOfPoints / NumberOfCells, Points (3 components), Cells
// (connectivity, offsets: the end of each cell's ids, types), PointData and
// CellData; its arrays are decoded by VtuArray (every layout VTK writes).
// Cells become tetrahedra through CellSplitter (vtk_cells.h); the scalar is
// chosen by FieldChoice (field.h).  Several pieces are assembled into one
// mesh: their shared points are merged by the ids of the point array the
// file names as GlobalIds, else by equal coordinates; cells VTK marks as
// duplicates of another piece's (vtkGhostType) are left out.  A single
// piece keeps the file's numbering, so that a mesh saved as .vtk and as .vtu
// renders bitwise the same.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <unordered_map>

#include "mesh/loaders.h"
#include "mesh/vtk_cells.h"
#include "mesh/vtu_array.h"
#include "util/log.h"
#include "util/memory.h"
#include "util/text_reader.h"
#include "util/wire.h"
#include "util/xml_document.h"

namespace pray {
namespace {

// vtkDataSetAttributes::DUPLICATECELL: the cell belongs to another piece.
constexpr unsigned kDuplicateCell = 1;

// One piece, read.
struct VtuPiece {
  std::string path;  // its file, for messages
  std::vector<float> xyz;
  std::vector<int64_t> offsets;       // ncells + 1, from 0, into connectivity
  std::vector<int32_t> connectivity;  // piece-local point ids, checked in range
  std::vector<uint8_t> types;
  std::vector<uint8_t> duplicate;   // per cell: a ghost copy of another piece's cell (or empty)
  std::vector<int64_t> global_ids;  // per point: the file's GlobalIds (or empty)
  std::vector<float> values;        // the chosen array: per point or per cell (or empty)
  std::vector<ArrayInfo> arrays;    // every array's summary (FieldRequest::list_arrays)
};

// What the first piece of the first file decided, for every piece after it.
struct Decision {
  bool made = false;
  FieldChoice::Result field;  // name and association (values stay per piece)
};

int64_t count_attribute(const std::string& path, const xml::Element& e, const char* name) {
  const std::string* text = e.attribute(name);
  int64_t n = 0;
  if (!text || !text::parse_integer(*text, n) || n < 0)
    throw InputError(text::printable(path + ": line " + std::to_string(e.line) + ": " + e.name +
                                     " needs " + name + " >= 0" +
                                     (text ? ", found '" + *text + "'" : "")));
  return n;
}

int64_t components_of(const std::string& path, const xml::Element& e) {
  const std::string* text = e.attribute("NumberOfComponents");
  if (!text) return 1;
  int64_t n = 0;
  if (!text::parse_integer(*text, n) || n < 1 || n > 1024)
    throw InputError(text::printable(path + ": line " + std::to_string(e.line) +
                                     ": NumberOfComponents must be 1..1024, found '" + *text +
                                     "'"));
  return n;
}

std::string name_of(const xml::Element& e) {
  const std::string* n = e.attribute("Name");
  return n ? *n : "";
}

// The summary of a decoded array (finite values only).
ArrayInfo summary(Association a, const VtuArray& values, int64_t components) {
  ArrayInfo info;
  info.association = a;
  info.name = values.name();
  info.components = components;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  values.for_each([&](size_t, auto v) {
    const auto d = double(v);
    if (std::isfinite(d)) lo = std::min(lo, d), hi = std::max(hi, d);
  });
  info.min = lo <= hi ? lo : std::nan("");
  info.max = lo <= hi ? hi : std::nan("");
  return info;
}

class VtuFileReader {
 public:
  VtuFileReader(std::string path, std::string_view bytes, const FieldRequest& request,
                Decision& decision)
      : path_(std::move(path)), bytes_(bytes), request_(request), decision_(decision) {}

  void read(std::vector<VtuPiece>& out) {
    doc_ = xml::parse(path_, bytes_, "AppendedData");
    const xml::Element& root = doc_.root();
    if (root.name != "VTKFile") fail(root, "not a VTK XML file (the root element is not VTKFile)");
    const std::string* type = root.attribute("type");
    if (!type || *type != "UnstructuredGrid")
      fail(root, "VTKFile type '" + (type ? *type : std::string()) +
                     "' is not read: pray reads UnstructuredGrid (.vtu) and its .pvtu");
    enc_ = VtuEncoding::of(path_, bytes_, doc_);
    const xml::Element* grid = doc_.child(root, "UnstructuredGrid");
    if (!grid) fail(root, "no UnstructuredGrid element");
    const auto pieces = doc_.children(*grid, "Piece");
    if (pieces.empty()) fail(*grid, "no Piece element");
    for (const xml::Element* p : pieces) out.push_back(read_piece(*p));
  }

 private:
  [[noreturn]] void fail(const xml::Element& e, const std::string& problem) const {
    throw InputError(text::printable(path_ + ": line " + std::to_string(e.line) + ": " + problem));
  }

  // v resized to n values, checked against the memory left first.
  template <class T>
  void allocate(std::vector<T>& v, size_t n, const char* what) const {
    check_allocation(path_, std::string("keeping ") + what + " (" + std::to_string(n) + " values)",
                     saturating_bytes(double(n), double(sizeof(T))));
    v.resize(n);
  }

  VtuPiece read_piece(const xml::Element& piece) {
    VtuPiece p;
    p.path = path_;
    const int64_t npoints = count_attribute(path_, piece, "NumberOfPoints");
    const int64_t ncells = count_attribute(path_, piece, "NumberOfCells");
    if (npoints > INT32_MAX)
      fail(piece, "too many points for 32-bit ids: " + std::to_string(npoints));
    read_points(piece, npoints, p);
    read_cells(piece, npoints, ncells, p);
    read_data(piece, npoints, ncells, p);
    return p;
  }

  void read_points(const xml::Element& piece, int64_t npoints, VtuPiece& p) {
    const xml::Element* points = doc_.child(piece, "Points");
    if (!points) fail(piece, "no Points element");
    const xml::Element* array = doc_.child(*points, "DataArray");
    if (!array) fail(*points, "Points has no DataArray");
    if (components_of(path_, *array) != 3) fail(*array, "Points must have 3 components");
    const VtuArray xyz(enc_, doc_, *array, uint64_t(npoints) * 3);
    allocate(p.xyz, xyz.size(), "the points");
    xyz.for_each([&](size_t i, auto v) {
      const auto d = double(v);
      if (!(std::fabs(d) <= double(std::numeric_limits<float>::max())))
        xyz.fail_value(i, text::float_problem(d, "coordinate"));
      p.xyz[i] = float(v);
    });
  }

  // The Cells' DataArray named `name`.
  const xml::Element& cells_array(const xml::Element& cells, const char* name) const {
    for (const xml::Element* a : doc_.children(cells, "DataArray"))
      if (name_of(*a) == name) return *a;
    fail(cells, std::string("Cells has no DataArray named '") + name + "'");
  }

  void read_cells(const xml::Element& piece, int64_t npoints, int64_t ncells, VtuPiece& p) {
    const xml::Element* cells = doc_.child(piece, "Cells");
    if (!cells) fail(piece, "no Cells element");
    {
      const VtuArray offsets(enc_, doc_, cells_array(*cells, "offsets"), uint64_t(ncells));
      if (offsets.is_real()) offsets.fail("offsets must have an integer type");
      allocate(p.offsets, size_t(ncells) + 1, "the cells' offsets");
      p.offsets[0] = 0;
      for (size_t c = 0; c < size_t(ncells); ++c) {
        const int64_t end = offsets.integer(c);
        if (end < p.offsets[c])
          offsets.fail_value(c, "offsets must not decrease: " + std::to_string(end) + " after " +
                                    std::to_string(p.offsets[c]));
        p.offsets[c + 1] = end;
      }
    }
    // What decoding and splitting this piece will hold at once, now that its
    // sizes are known (a compressed file is far smaller than what it holds):
    // the connectivity decoded (8 B a value) and kept (4), the tetrahedra it
    // becomes (up to 12 B a value, hexahedra), the cells' offsets and types,
    // the points as read and kept.
    // (Small pieces cannot matter: the check reads /proc and the cgroups.)
    const uint64_t needed = saturating_add(saturating_bytes(double(p.offsets.back()), 24),
                                           saturating_add(saturating_bytes(double(ncells), 17),
                                                          saturating_bytes(double(npoints), 28)));
    if (needed > (uint64_t(64) << 20))
      check_memory(path_, "loading it", needed, available_memory());
    {
      const VtuArray ids(enc_, doc_, cells_array(*cells, "connectivity"),
                         uint64_t(p.offsets.back()));
      if (ids.is_real()) ids.fail("connectivity must have an integer type");
      allocate(p.connectivity, ids.size(), "the connectivity");
      bool bad = false;
      ids.for_each([&](size_t i, auto v) {
        if constexpr (std::is_integral_v<decltype(v)>) {
          if (v < 0 || uint64_t(v) >= uint64_t(npoints)) bad = true;
          p.connectivity[i] = int32_t(v);
        }
      });
      if (bad)  // find the first bad one again, for its message
        for (size_t i = 0; i < ids.size(); ++i) {
          const std::string problem = text::index_problem(ids.integer(i), 0, npoints);
          if (!problem.empty()) ids.fail_value(i, problem);
        }
    }
    const VtuArray types(enc_, doc_, cells_array(*cells, "types"), uint64_t(ncells));
    if (types.is_real()) types.fail("types must have an integer type");
    allocate(p.types, types.size(), "the cell types");
    for (size_t c = 0; c < types.size(); ++c) {
      const int64_t code = types.integer(c);
      const VtkCellType* t = find_vtk_cell_type(code);
      if (!t)
        types.fail_value(
            c, "cell " + std::to_string(c) + " has unknown VTK cell type " + std::to_string(code));
      p.types[c] = uint8_t(code);
    }
  }

  // PointData and CellData: the scalar, the ghost flags, the global ids,
  // and (for pray info) every array's range.  Long because it is one table
  // of the arrays a piece may name, each offered to its use in turn.
  void read_data(const xml::Element& piece, int64_t npoints, int64_t ncells, VtuPiece& p) {
    struct Offer {
      const xml::Element* e;
      Association a;
      int64_t tuples, components;
    };
    std::vector<Offer> arrays;
    const xml::Element* global_ids = nullptr;
    for (const Association a : {Association::Point, Association::Cell}) {
      const xml::Element* data =
          doc_.child(piece, a == Association::Point ? "PointData" : "CellData");
      if (!data) continue;
      const std::string* ids_name = data->attribute("GlobalIds");
      for (const xml::Element* e : doc_.children(*data, "DataArray")) {
        const std::string name = name_of(*e);
        const int64_t comps = components_of(path_, *e);
        if (name == "vtkGhostType" && a == Association::Cell) {
          const VtuArray ghost(enc_, doc_, *e, uint64_t(ncells));
          allocate(p.duplicate, ghost.size(), "the ghost flags");
          for (size_t c = 0; c < ghost.size(); ++c)
            p.duplicate[c] = (uint64_t(ghost.integer(c)) & kDuplicateCell) != 0;
          continue;
        }
        if (name == "vtkGhostType") continue;  // ghost points are merged like any other
        if (a == Association::Point && ids_name && *ids_name == name && comps == 1) global_ids = e;
        arrays.push_back({e, a, a == Association::Point ? npoints : ncells, comps});
      }
    }
    if (!decision_.made) {
      // The first piece decides, from the arrays' names, kinds and shapes.
      FieldChoice choice(request_.name);
      for (const Offer& o : arrays) {
        VtuType type;
        const std::string* t = o.e->attribute("type");
        const std::string why_not = !t || !parse_vtu_type(*t, type) ? "not numeric" : "";
        if (choice.offer(o.a, name_of(*o.e), why_not, o.components))
          choice.keep(o.a, name_of(*o.e), {});
      }
      decision_.field = choice.finish(path_);
      decision_.made = true;
    }
    bool taken = false;  // names may repeat (or be missing): the first usable one is the scalar
    for (const Offer& o : arrays) {
      VtuType numeric;
      const std::string* type_name = o.e->attribute("type");
      const bool chosen = !taken && decision_.field.found && decision_.field.association == o.a &&
                          decision_.field.name == name_of(*o.e) &&
                          o.components == decision_.field.components && type_name &&
                          parse_vtu_type(*type_name, numeric);
      taken = taken || chosen;
      const bool ids = o.e == global_ids;
      if (!chosen && !ids && !request_.list_arrays) continue;
      VtuType type;
      const std::string* t = o.e->attribute("type");
      if (!t || !parse_vtu_type(*t, type)) {
        if (request_.list_arrays)
          p.arrays.push_back({o.a, name_of(*o.e), o.components, false, std::nan(""), std::nan("")});
        continue;
      }
      const VtuArray values(enc_, doc_, *o.e, uint64_t(o.tuples) * uint64_t(o.components));
      if (request_.list_arrays) p.arrays.push_back(summary(o.a, values, o.components));
      if (chosen) {
        const auto n = size_t(o.components);
        std::vector<double> tuple(n);
        allocate(p.values, values.size() / n, "the scalar");
        values.for_each([&](size_t i, auto v) {
          const std::string problem = text::float_problem(double(v), "scalar");
          if (!problem.empty()) values.fail_value(i, problem);
          tuple[i % n] = double(v);
          if (i % n + 1 == n)
            p.values[i / n] =
                float(tuple_scalar(tuple.data(), o.components, decision_.field.component));
        });
      }
      if (ids) {
        if (values.is_real()) values.fail("global ids must have an integer type");
        allocate(p.global_ids, values.size(), "the global ids");
        for (size_t i = 0; i < values.size(); ++i) p.global_ids[i] = values.integer(i);
      }
    }
    if (decision_.field.found && p.values.empty() &&
        (decision_.field.association == Association::Point ? npoints : ncells) > 0)
      fail(piece, "this piece has no " +
                      std::string(association_name(decision_.field.association)) + "-data array '" +
                      decision_.field.name + "' (the first piece has)");
  }

  std::string path_;
  std::string_view bytes_;
  const FieldRequest& request_;
  Decision& decision_;
  xml::Document doc_;
  VtuEncoding enc_;
};

// Hash of a point's coordinates, bit for bit (pieces repeat shared points
// exactly).
struct PointKey {
  uint32_t b[3];
  bool operator==(const PointKey& o) const {
    return b[0] == o.b[0] && b[1] == o.b[1] && b[2] == o.b[2];
  }
};
struct PointKeyHash {
  size_t operator()(const PointKey& k) const {
    uint64_t h = 1469598103934665603ull;
    for (const uint32_t v : k.b) h = (h ^ v) * 1099511628211ull;
    return size_t(h);
  }
};

PointKey key_of(const float* p) {
  PointKey k{};
  for (int i = 0; i < 3; ++i) {
    const float v = p[i] == 0.0f ? 0.0f : p[i];  // -0 and +0 are one point
    std::memcpy(&k.b[i], &v, 4);
  }
  return k;
}

// The pieces into one RawMesh: the points merged across pieces (by global
// ids or equal coordinates), then the cells numbered across the pieces in
// order with their data.  Long because both passes share the piece-local to
// mesh id maps, kept together so that they stay in step.
RawMesh assemble(const std::string& source, std::vector<VtuPiece>& pieces, const Decision& decision,
                 const FieldRequest& request) {
  RawMesh raw;
  raw.source = source;
  // Points: piece-local ids to mesh ids.
  std::vector<std::vector<int32_t>> local_to_mesh(pieces.size());
  std::vector<float> point_values;
  const bool point_field = decision.field.found && decision.field.association == Association::Point;
  if (pieces.size() == 1) {
    raw.xyz = std::move(pieces[0].xyz);
    if (point_field) point_values = std::move(pieces[0].values);
  } else {
    // Merges the pieces' points by GlobalIds or by equal coordinates;
    // returns "" or, by ids, the first id two different points share.
    const auto merge = [&](bool by_ids) -> std::string {
      raw.xyz.clear();
      point_values.clear();
      std::unordered_map<int64_t, int32_t> by_id;
      std::unordered_map<PointKey, int32_t, PointKeyHash> by_xyz;
      for (size_t k = 0; k < pieces.size(); ++k) {
        const VtuPiece& p = pieces[k];
        const size_t n = p.xyz.size() / 3;
        local_to_mesh[k].resize(n);
        for (size_t i = 0; i < n; ++i) {
          const auto next = int32_t(raw.xyz.size() / 3);
          int32_t id = next;
          bool inserted = false;
          if (by_ids) {
            const auto r = by_id.emplace(p.global_ids[i], next);
            id = r.first->second, inserted = r.second;
            if (!inserted && !(key_of(&p.xyz[3 * i]) == key_of(&raw.xyz[3 * size_t(id)]))) {
              const auto point = [](const float* q) {
                return "(" + text::format_real(q[0]) + ", " + text::format_real(q[1]) + ", " +
                       text::format_real(q[2]) + ")";
              };
              return "GlobalId " + std::to_string(p.global_ids[i]) + " names " +
                     point(&raw.xyz[3 * size_t(id)]) + " and, in " + p.path + ", " +
                     point(&p.xyz[3 * i]);
            }
          } else {
            const auto r = by_xyz.emplace(key_of(&p.xyz[3 * i]), next);
            id = r.first->second, inserted = r.second;
          }
          if (inserted) {
            if (raw.xyz.size() / 3 >= size_t(INT32_MAX))
              throw InputError(source + ": too many points for 32-bit ids");
            raw.xyz.insert(raw.xyz.end(), &p.xyz[3 * i], &p.xyz[3 * i] + 3);
            if (point_field) point_values.push_back(p.values[i]);
          }
          local_to_mesh[k][i] = id;
        }
      }
      return "";
    };
    const bool by_ids = std::all_of(pieces.begin(), pieces.end(), [](const VtuPiece& p) {
      return !p.global_ids.empty() || p.xyz.empty();
    });
    // Ids that name two points would join cells that do not touch
    // (stretched geometry): the coordinates decide instead.
    const std::string conflict = by_ids ? merge(true) : merge(false);
    if (!conflict.empty()) {
      log_warning(text::printable(source + ": the pieces' GlobalIds conflict (" + conflict +
                                  "): their shared points are merged by equal coordinates "
                                  "instead"));
      merge(false);
    }
  }
  // Cells, numbered across the pieces in order (cell data follows them).
  size_t ncells = 0, ntets = 0;
  for (const VtuPiece& p : pieces)
    for (const uint8_t t : p.types) {
      ++ncells;
      ntets += CellSplitter::tets_of(find_vtk_cell_type(t)->shape);
    }
  check_allocation(source, "splitting its cells into " + std::to_string(ntets) + " tetrahedra",
                   saturating_bytes(double(ntets), 16));
  raw.tets.reserve(4 * ntets);
  CellSplitter split(raw);
  std::vector<float> cell_values;
  if (decision.field.found && !point_field) cell_values.reserve(ncells);
  int64_t cell = 0, duplicates = 0;
  std::vector<int32_t> ids;
  for (size_t k = 0; k < pieces.size(); ++k) {
    VtuPiece& p = pieces[k];
    for (size_t c = 0; c < p.types.size(); ++c, ++cell) {
      if (decision.field.found && !point_field) cell_values.push_back(p.values[c]);
      if (!p.duplicate.empty() && p.duplicate[c]) {
        ++duplicates;
        continue;
      }
      const auto begin = size_t(p.offsets[c]), end = size_t(p.offsets[c + 1]);
      ids.assign(p.connectivity.begin() + std::ptrdiff_t(begin),
                 p.connectivity.begin() + std::ptrdiff_t(end));
      if (pieces.size() > 1)
        for (int32_t& id : ids) id = local_to_mesh[k][size_t(id)];
      const std::string problem =
          split.add(*find_vtk_cell_type(p.types[c]), ids.data(), ids.size(), cell, -1);
      if (!problem.empty())
        throw InputError(text::printable(
            p.path + ": cell " + std::to_string(c) +
            (pieces.size() > 1 ? " of piece " + std::to_string(k) : "") + ": " + problem));
    }
    p = VtuPiece{};  // its memory back as soon as it is used
  }
  if (!request.quiet) split.warn(source);
  if (duplicates > 0)
    log_info(source + ": left out " + std::to_string(duplicates) +
             " ghost cells (vtkGhostType: copies of another piece's cells)");
  FieldChoice::Result field = decision.field;
  field.values = point_field ? std::move(point_values) : std::move(cell_values);
  set_field(raw, std::move(field), split.tet_cell(), request);
  return raw;
}

// The arrays' summaries over every piece, in the first piece's order.
std::vector<ArrayInfo> merged_summaries(const std::vector<VtuPiece>& pieces) {
  std::vector<ArrayInfo> out;
  for (const VtuPiece& p : pieces)
    for (const ArrayInfo& a : p.arrays) {
      auto it = std::find_if(out.begin(), out.end(), [&](const ArrayInfo& o) {
        return o.association == a.association && o.name == a.name;
      });
      if (it == out.end()) {
        out.push_back(a);
      } else if (!std::isnan(a.min)) {
        it->min = std::isnan(it->min) ? a.min : std::min(it->min, a.min);
        it->max = std::isnan(it->max) ? a.max : std::max(it->max, a.max);
      }
    }
  return out;
}

// The piece files a .pvtu names, relative to its folder.
std::vector<std::string> pvtu_sources(const std::string& path, std::string_view bytes) {
  const xml::Document doc = xml::parse(path, bytes);
  const xml::Element& root = doc.root();
  const auto fail = [&](const xml::Element& e, const std::string& problem) {
    throw InputError(text::printable(path + ": line " + std::to_string(e.line) + ": " + problem));
  };
  const std::string* type = root.attribute("type");
  if (root.name != "VTKFile" || !type || *type != "PUnstructuredGrid")
    fail(root, "not a parallel unstructured grid (VTKFile type PUnstructuredGrid)");
  const xml::Element* grid = doc.child(root, "PUnstructuredGrid");
  if (!grid) fail(root, "no PUnstructuredGrid element");
  std::vector<std::string> out;
  const auto folder = std::filesystem::path(path).parent_path();
  for (const xml::Element* piece : doc.children(*grid, "Piece")) {
    const std::string* source = piece->attribute("Source");
    if (!source || source->empty()) fail(*piece, "Piece has no Source file");
    if (text::lower_extension(*source) != ".vtu")
      fail(*piece, "Piece Source '" + *source + "' is not a .vtu file");
    out.push_back((folder / *source).string());
  }
  if (out.empty()) fail(*grid, "no Piece element");
  return out;
}

}  // namespace

std::vector<std::string> pvtu_piece_files(const std::string& path) {
  return pvtu_sources(path, text::read_whole_file(path));
}

RawMesh parse_vtu(const std::string& path, std::string_view bytes, const FieldRequest& request) {
  Decision decision;
  std::vector<VtuPiece> pieces;
  VtuFileReader(path, bytes, request, decision).read(pieces);
  std::vector<ArrayInfo> arrays = merged_summaries(pieces);
  RawMesh raw = assemble(path, pieces, decision, request);
  raw.arrays = std::move(arrays);
  return raw;
}

RawMesh load_vtu(const std::string& path, const FieldRequest& request) {
  return parse_vtu(path, text::read_whole_file(path), request);
}

namespace {

// A share's bytes (read_pvtu_share): the .pvtu's piece-file count, the
// reader's decision, then each piece with the index of its file.
void put_array_info(wire::Writer& w, const ArrayInfo& a) {
  w.u8(uint8_t(a.association));
  w.str(a.name);
  w.i64(a.components);
  w.u8(a.numeric ? 1 : 0);
  w.f64(a.min);
  w.f64(a.max);
}

ArrayInfo get_array_info(wire::Reader& r) {
  ArrayInfo a;
  a.association = r.u8() ? Association::Cell : Association::Point;
  a.name = r.str();
  a.components = r.i64();
  a.numeric = r.u8() != 0;
  a.min = r.f64();
  a.max = r.f64();
  return a;
}

}  // namespace

std::vector<uint8_t> read_pvtu_share(const std::string& path, const FieldRequest& request, int rank,
                                     int ranks) {
  const std::vector<std::string> sources = pvtu_sources(path, text::read_whole_file(path));
  Decision decision;
  std::vector<VtuPiece> pieces;
  std::vector<uint32_t> file_of;
  for (size_t k = size_t(std::max(rank, 0)); k < sources.size(); k += size_t(std::max(ranks, 1))) {
    const std::string bytes = text::read_whole_file(sources[k]);
    VtuFileReader(sources[k], bytes, request, decision).read(pieces);
    file_of.resize(pieces.size(), uint32_t(k));
  }
  std::vector<uint8_t> out;
  wire::Writer w(out);
  w.u32(uint32_t(sources.size()));
  w.u8(decision.made ? 1 : 0);
  w.u8(decision.field.found ? 1 : 0);
  w.u8(uint8_t(decision.field.association));
  w.str(decision.field.name);
  w.str(decision.field.label);
  w.i64(decision.field.components);
  w.i64(decision.field.component);
  w.str(decision.field.note);
  w.u32(uint32_t(pieces.size()));
  for (size_t i = 0; i < pieces.size(); ++i) {
    const VtuPiece& p = pieces[i];
    w.u32(file_of[i]);
    w.str(p.path);
    w.array(p.xyz);
    w.array(p.offsets);
    w.array(p.connectivity);
    w.array(p.types);
    w.array(p.duplicate);
    w.array(p.global_ids);
    w.array(p.values);
    w.u32(uint32_t(p.arrays.size()));
    for (const ArrayInfo& a : p.arrays) put_array_info(w, a);
  }
  return out;
}

RawMesh assemble_pvtu_shares(const std::string& path,
                             const std::vector<std::vector<uint8_t>>& shares,
                             const FieldRequest& request) {
  struct Held {
    uint32_t file;
    size_t order;
    VtuPiece piece;
  };
  std::vector<Held> held;
  Decision decision;
  std::vector<Decision> decisions;
  uint32_t first_file = UINT32_MAX;
  uint32_t files = 0;
  for (size_t s = 0; s < shares.size(); ++s) {
    wire::Reader r(shares[s].data(), shares[s].size(), "pvtu share");
    const uint32_t n_files = r.u32();
    if (s > 0 && n_files != files) r.fail("another piece count");
    files = n_files;
    Decision d;
    d.made = r.u8() != 0;
    d.field.found = r.u8() != 0;
    d.field.association = r.u8() ? Association::Cell : Association::Point;
    d.field.name = r.str();
    d.field.label = r.str();
    d.field.components = r.i64();
    d.field.component = int(r.i64());
    if (d.field.components < 1 || d.field.component < kWholeScalar ||
        d.field.component >= d.field.components)
      r.fail("a field component out of range");
    d.field.note = r.str();
    const uint32_t n = r.count(4);
    for (uint32_t i = 0; i < n; ++i) {
      Held h;
      h.file = r.u32();
      if (h.file >= files) r.fail("a piece file out of range");
      h.order = held.size();
      h.piece.path = r.str();
      h.piece.xyz = r.array<float>();
      h.piece.offsets = r.array<int64_t>();
      h.piece.connectivity = r.array<int32_t>();
      h.piece.types = r.array<uint8_t>();
      h.piece.duplicate = r.array<uint8_t>();
      h.piece.global_ids = r.array<int64_t>();
      h.piece.values = r.array<float>();
      const uint32_t arrays = r.count(8);
      for (uint32_t a = 0; a < arrays; ++a) h.piece.arrays.push_back(get_array_info(r));
      // the decision of the share that read the first piece file
      if (h.file < first_file) first_file = h.file, decision = d;
      held.push_back(std::move(h));
    }
    if (r.left() != 0) r.fail("trailing bytes");
    if (d.made) decisions.push_back(d);
  }
  if (held.empty()) throw InputError(path + ": no Piece element");
  // Each share decided from its own first piece: they must agree.
  for (const Decision& d : decisions)
    if (d.field.found != decision.field.found || d.field.name != decision.field.name ||
        d.field.association != decision.field.association)
      throw InputError(path + ": its pieces disagree on the scalar ('" + decision.field.name +
                       "' and '" + d.field.name + "')");
  std::stable_sort(held.begin(), held.end(), [](const Held& a, const Held& b) {
    return a.file != b.file ? a.file < b.file : a.order < b.order;
  });
  std::vector<VtuPiece> pieces;
  pieces.reserve(held.size());
  for (Held& h : held) pieces.push_back(std::move(h.piece));
  std::vector<ArrayInfo> arrays = merged_summaries(pieces);
  RawMesh raw = assemble(path, pieces, decision, request);
  raw.arrays = std::move(arrays);
  return raw;
}

RawMesh load_pvtu(const std::string& path, const FieldRequest& request) {
  const std::vector<std::string> sources = pvtu_sources(path, text::read_whole_file(path));
  Decision decision;
  std::vector<VtuPiece> pieces;
  for (const std::string& source : sources) {
    const std::string bytes = text::read_whole_file(source);
    VtuFileReader(source, bytes, request, decision).read(pieces);
  }
  std::vector<ArrayInfo> arrays = merged_summaries(pieces);
  RawMesh raw = assemble(path, pieces, decision, request);
  raw.arrays = std::move(arrays);
  return raw;
}

}  // namespace pray
