// tests/support/vtu_fixture.h — VTK XML .vtu text written by the tests, in
// every layout vtkXMLUnstructuredGridWriter writes (ascii; binary base64;
// appended raw or base64; UInt32 or UInt64 headers; zlib blocks or none;
// either byte order), so that loader tests and hostile cases need no files
// but the few VTK itself wrote (datasets/samples).  Also boxes of unit cubes
// as hexahedra, wedges, pyramids or a mix, with a linear field.
#pragma once

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

namespace pray::test {

struct VtuLayout {
  std::string format = "appended";  // ascii | binary | appended
  bool base64 = false;              // appended: encoding="base64" (else raw)
  bool zlib = false;                // compressor="vtkZLibDataCompressor"
  bool header64 = true;             // header_type UInt64 (else UInt32)
  bool big_endian = false;
  size_t block_size = 64;  // uncompressed bytes per zlib block (VTK: 32768; small: many blocks)
};

struct VtuData {
  std::string name, type = "Float32";  // Int8 .. Float64
  int components = 1;
  std::vector<double> values;
};

struct VtuGrid {
  std::vector<double> points;                  // 3 per point
  std::vector<int64_t> connectivity, offsets;  // offsets: the end of each cell's ids
  std::vector<int> types;
  std::vector<VtuData> point_data, cell_data;
  std::string points_type = "Float32", ids_type = "Int64";
};

inline std::string base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const size_t n = std::min<size_t>(3, bytes.size() - i);
    uint32_t v = 0;
    for (size_t k2 = 0; k2 < 3; ++k2)
      v = (v << 8) | (k2 < n ? static_cast<unsigned char>(bytes[i + k2]) : 0u);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += n > 1 ? k[(v >> 6) & 63] : '=';
    out += n > 2 ? k[v & 63] : '=';
  }
  return out;
}

// The values as bytes of `type` in the layout's byte order.
inline std::string typed_bytes(const std::string& type, const std::vector<double>& values,
                               bool big_endian) {
  std::string out;
  const auto put = [&](const void* p, size_t n) {
    std::string b(static_cast<const char*>(p), n);
    if (big_endian) std::reverse(b.begin(), b.end());
    out += b;
  };
  for (const double v : values) {
    if (type == "Float32") {
      const auto f = float(v);
      put(&f, 4);
    } else if (type == "Float64") {
      put(&v, 8);
    } else if (type == "Int32") {
      const auto i = int32_t(v);
      put(&i, 4);
    } else if (type == "Int64") {
      const auto i = int64_t(v);
      put(&i, 8);
    } else if (type == "UInt8") {
      const auto i = uint8_t(v);
      put(&i, 1);
    } else if (type == "UInt64") {
      const auto i = uint64_t(v);
      put(&i, 8);
    } else {  // Int16
      const auto i = int16_t(v);
      put(&i, 2);
    }
  }
  return out;
}

inline std::string header_int(uint64_t v, const VtuLayout& l) {
  return typed_bytes(l.header64 ? "UInt64" : "Int32", {double(v)}, l.big_endian);
}

// One array's binary block: header + data, or the zlib header + blocks.
// `parts` gets the header and the data apart (VTK base64-encodes them apart).
inline std::vector<std::string> binary_parts(const std::string& data, const VtuLayout& l) {
  if (!l.zlib) return {header_int(data.size(), l), data};
  std::string header, blocks;
  const size_t n = data.empty() ? 0 : (data.size() + l.block_size - 1) / l.block_size;
  header +=
      header_int(n, l) + header_int(l.block_size, l) + header_int(data.size() % l.block_size, l);
  for (size_t b = 0; b < n; ++b) {
    const std::string in = data.substr(b * l.block_size, l.block_size);
    uLongf size = compressBound(uLong(in.size()));
    std::string out(size, '\0');
    compress2(reinterpret_cast<Bytef*>(out.data()), &size,
              reinterpret_cast<const Bytef*>(in.data()), uLong(in.size()), 6);
    out.resize(size);
    header += header_int(size, l);
    blocks += out;
  }
  return {header, blocks};
}

// A whole .vtu file.
inline std::string vtu_text(const VtuGrid& g, const VtuLayout& l) {
  std::ostringstream xml;
  std::string appended;
  const auto array = [&](const std::string& name, const std::string& type, int components,
                         const std::vector<double>& values) {
    xml << "<DataArray type=\"" << type << "\" Name=\"" << name << "\" NumberOfComponents=\""
        << components << "\" format=\"" << l.format << "\"";
    if (l.format == "ascii") {
      xml << ">\n";
      for (const double v : values) xml << v << " ";
      xml << "\n</DataArray>\n";
      return;
    }
    const auto parts = binary_parts(typed_bytes(type, values, l.big_endian), l);
    if (l.format == "binary") {
      xml << ">\n" << base64(parts[0]) << base64(parts[1]) << "\n</DataArray>\n";
      return;
    }
    xml << " offset=\"" << appended.size() << "\"/>\n";
    appended += l.base64 ? base64(parts[0]) + base64(parts[1]) : parts[0] + parts[1];
  };
  xml << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\""
      << (l.big_endian ? "BigEndian" : "LittleEndian") << "\" header_type=\""
      << (l.header64 ? "UInt64" : "UInt32") << "\""
      << (l.zlib ? " compressor=\"vtkZLibDataCompressor\"" : "") << ">\n<UnstructuredGrid>\n"
      << "<Piece NumberOfPoints=\"" << g.points.size() / 3 << "\" NumberOfCells=\""
      << g.types.size() << "\">\n<PointData>\n";
  for (const auto& a : g.point_data) array(a.name, a.type, a.components, a.values);
  xml << "</PointData>\n<CellData>\n";
  for (const auto& a : g.cell_data) array(a.name, a.type, a.components, a.values);
  xml << "</CellData>\n<Points>\n";
  array("Points", g.points_type, 3, g.points);
  xml << "</Points>\n<Cells>\n";
  array("connectivity", g.ids_type, 1, {g.connectivity.begin(), g.connectivity.end()});
  array("offsets", g.ids_type, 1, {g.offsets.begin(), g.offsets.end()});
  array("types", "UInt8", 1, {g.types.begin(), g.types.end()});
  xml << "</Cells>\n</Piece>\n</UnstructuredGrid>\n";
  if (l.format == "appended")
    xml << "<AppendedData encoding=\"" << (l.base64 ? "base64" : "raw") << "\">\n   _" << appended
        << "\n</AppendedData>\n";
  xml << "</VTKFile>\n";
  return xml.str();
}

// The same grid as legacy VTK 4.2 ASCII.
inline std::string legacy_vtk_text(const VtuGrid& g) {
  std::ostringstream out;
  out << "# vtk DataFile Version 4.2\nfixture\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS "
      << g.points.size() / 3 << " double\n";
  for (const double v : g.points) out << v << " ";
  out << "\nCELLS " << g.types.size() << " " << g.types.size() + g.connectivity.size() << "\n";
  int64_t begin = 0;
  for (const int64_t end : g.offsets) {
    out << end - begin;
    for (int64_t i = begin; i < end; ++i) out << " " << g.connectivity[size_t(i)];
    out << "\n";
    begin = end;
  }
  out << "CELL_TYPES " << g.types.size() << "\n";
  for (const int t : g.types) out << t << "\n";
  for (const auto* data : {&g.point_data, &g.cell_data}) {
    if (data->empty()) continue;
    out << (data == &g.point_data ? "POINT_DATA " : "CELL_DATA ")
        << (data == &g.point_data ? g.points.size() / 3 : g.types.size()) << "\n";
    for (const auto& a : *data) {
      out << "SCALARS " << a.name << " double " << a.components << "\nLOOKUP_TABLE default\n";
      for (const double v : a.values) out << v << " ";
      out << "\n";
    }
  }
  return out.str();
}

// One tetrahedron (the unit corner) with the point array `array` = 0 1 2 3.
inline VtuGrid one_tet_grid(const std::string& array = "s") {
  VtuGrid g;
  g.points = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  g.connectivity = {0, 1, 2, 3};
  g.offsets = {4};
  g.types = {10};
  g.point_data = {{array, "Float32", 1, {0, 1, 2, 3}}};
  return g;
}

enum class BoxCells { Hexahedra, Wedges, Pyramids, Mixed };

// An n x n x n box of unit cubes on the lattice id = i + (n+1) j + (n+1)^2 k,
// each cube a hexahedron, two wedges (its xy diagonal through its lowest
// corner), six pyramids around an extra centre point, or (Mixed) the three
// in turn; point data "f" = x + 2y + 3z (linear: every split interpolates
// it exactly) and cell data "id" (the cell index).  Every quadrilateral
// between cubes is cut along the diagonal through its lowest corner, which
// is also the smallest id: the splits conform.
inline VtuGrid box_grid(int n, BoxCells kind) {
  VtuGrid g;
  const auto id = [&](int i, int j, int k) { return int64_t(i + (n + 1) * (j + (n + 1) * k)); };
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i)
        g.points.insert(g.points.end(), {double(i), double(j), double(k)});
  const auto cell = [&](int type, std::vector<int64_t> ids) {
    g.connectivity.insert(g.connectivity.end(), ids.begin(), ids.end());
    g.offsets.push_back(int64_t(g.connectivity.size()));
    g.types.push_back(type);
  };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const int64_t c[8] = {
            id(i, j, k),     id(i + 1, j, k),     id(i + 1, j + 1, k),     id(i, j + 1, k),
            id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)};
        BoxCells here = kind;
        if (kind == BoxCells::Mixed)
          here = (i + j + k) % 3 == 0
                     ? BoxCells::Hexahedra
                     : ((i + j + k) % 3 == 1 ? BoxCells::Wedges : BoxCells::Pyramids);
        if (here == BoxCells::Hexahedra) {
          cell(12, {c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]});
        } else if (here == BoxCells::Wedges) {
          cell(13, {c[0], c[1], c[2], c[4], c[5], c[6]});
          cell(13, {c[0], c[2], c[3], c[4], c[6], c[7]});
        } else {
          const auto centre = int64_t(g.points.size() / 3);
          g.points.insert(g.points.end(), {i + 0.5, j + 0.5, k + 0.5});
          cell(14, {c[0], c[1], c[2], c[3], centre});  // bottom
          cell(14, {c[4], c[5], c[6], c[7], centre});  // top
          cell(14, {c[0], c[1], c[5], c[4], centre});  // y = j
          cell(14, {c[3], c[2], c[6], c[7], centre});  // y = j + 1
          cell(14, {c[0], c[3], c[7], c[4], centre});  // x = i
          cell(14, {c[1], c[2], c[6], c[5], centre});  // x = i + 1
        }
      }
  VtuData f{"f", "Float64", 1, {}};
  for (size_t p = 0; p < g.points.size(); p += 3)
    f.values.push_back(g.points[p] + 2 * g.points[p + 1] + 3 * g.points[p + 2]);
  g.point_data.push_back(f);
  VtuData ids{"id", "Int32", 1, {}};
  for (size_t c = 0; c < g.types.size(); ++c) ids.values.push_back(double(c));
  g.cell_data.push_back(ids);
  return g;
}

}  // namespace pray::test
