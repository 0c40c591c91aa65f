// host/mesh/load_tetgen.cpp — TetGen .node + .ele (same stem):
//   .node: npoints [dim [nattr [nbound]]], then "id x y z [attr...] [marker]"
//   .ele:  ntets [nodes_per_tet [nattr]],  then "id n1 .. nk [attr...]"
// Node ids start at 0 or 1 (the first record decides) and the .ele file
// refers to them in that numbering.  The scalar is the first node attribute.
#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "mesh/loaders.h"
#include "util/text_reader.h"

namespace pray {
namespace {

using text::TextReader;

// Reads a header line of 1..max counts, defaulting the missing trailing ones.
std::vector<int64_t> read_header(TextReader& in, const std::vector<int64_t>& defaults,
                                 const char* layout) {
  std::string_view tok[8];
  size_t n = 0;
  if (!in.next_record(tok, 8, n))
    in.fail(std::string("empty file: expected the header '") + layout + "'");
  if (n > defaults.size())
    in.fail(std::string("expected the header '") + layout + "', found " + std::to_string(n) +
            " fields");
  std::vector<int64_t> counts = defaults;
  for (size_t i = 0; i < n; ++i) counts[i] = in.count(tok[i], "header count");
  return counts;
}

// The next record of exactly `fields` tokens; the first `keep` go into
// `tok`, the others are checked to be numbers (`rest`) but not kept: a header
// claiming a million attributes per node is not a million string_views per
// record (16 bytes each for 2 bytes of file: the parse grew 8x).
constexpr size_t kKeptFields = 5;
void read_record(TextReader& in, std::string_view* tok, int64_t fields, int64_t index,
                 int64_t expected, const char* noun, const char* rest) {
  std::string_view line;
  if (!in.next_data_line(line)) in.fail_truncated(uint64_t(expected), uint64_t(index), noun);
  const size_t n = text::split_tokens(line, tok, kKeptFields);
  if (int64_t(n) != fields)
    in.fail("expected " + std::to_string(fields) + " fields, found " + std::to_string(n));
  size_t i = 0, k = 0;
  while (true) {  // the fields after the kept ones
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r' ||
                               line[i] == '\f' || line[i] == '\v'))
      ++i;
    if (i == line.size()) break;
    const size_t start = i;
    while (i < line.size() && !(line[i] == ' ' || line[i] == '\t' || line[i] == '\r' ||
                                line[i] == '\f' || line[i] == '\v'))
      ++i;
    if (k++ >= kKeptFields) in.real(line.substr(start, i - start), rest);
  }
}

// Records after the last one are an error, not a warning: they mean the
// header's count is wrong, and trusting it would drop part of the mesh.
void expect_end(TextReader& in, int64_t count, const char* noun) {
  std::string_view extra;
  if (in.next_data_line(extra))
    in.fail("more records than the header's " + std::to_string(count) + " " + noun);
}

struct NodeFile {
  int64_t first_id = 0;
};

NodeFile read_nodes(const std::string& path, std::string_view bytes, RawMesh& raw) {
  TextReader in(path, bytes, /*hash_comments=*/true);
  const auto header = read_header(in, {0, 3, 0, 0}, "npoints dim nattr nbound");
  const int64_t npoints = header[0], dim = header[1], nattr = header[2], nbound = header[3];
  if (dim != 3)
    in.fail("only 3-dimensional nodes are supported, the header says " + std::to_string(dim));
  if (nbound > 1) in.fail("boundary marker count must be 0 or 1, found " + std::to_string(nbound));
  in.check_text_claim("header", uint64_t(nattr), 1, "attributes per node");
  const int64_t fields = 1 + 3 + nattr + nbound;
  in.check_text_claim("header", uint64_t(npoints), uint64_t(fields), "nodes");
  if (npoints > INT32_MAX) in.fail("too many nodes for 32-bit ids: " + std::to_string(npoints));

  std::string_view tok[kKeptFields];
  raw.xyz.reserve(3 * size_t(npoints));
  if (nattr > 0) raw.scalar.reserve(size_t(npoints));
  NodeFile nodes;
  for (int64_t i = 0; i < npoints; ++i) {
    read_record(in, tok, fields, i, npoints, "nodes", "attribute or marker");
    const int64_t id = in.integer(tok[0], "node id");
    if (i == 0) {
      if (id != 0 && id != 1) in.fail("first node id must be 0 or 1, found " + std::to_string(id));
      nodes.first_id = id;
    } else if (id != nodes.first_id + i) {
      in.fail("node id " + std::to_string(id) + " out of sequence, expected " +
              std::to_string(nodes.first_id + i));
    }
    for (size_t k = 1; k <= 3; ++k) raw.xyz.push_back(in.finite_float(tok[k], "coordinate"));
    // Further attributes and the marker are not used, but must be numbers
    // (read_record checked them).
    if (nattr > 0) raw.scalar.push_back(in.finite_float(tok[4], "attribute"));
    if (nattr == 0 && fields == 5) in.real(tok[4], "attribute or marker");
  }
  if (nattr > 0) raw.field = "attribute 1";
  expect_end(in, npoints, "nodes");
  return nodes;
}

void read_elements(const std::string& path, std::string_view bytes, const NodeFile& nodes,
                   RawMesh& raw) {
  TextReader in(path, bytes, /*hash_comments=*/true);
  const auto header = read_header(in, {0, 4, 0}, "ntets nodes_per_tet nattr");
  const int64_t ntets = header[0], nodes_per_tet = header[1], nattr = header[2];
  if (nodes_per_tet != 4 && nodes_per_tet != 10)
    in.fail("nodes per tetrahedron must be 4 or 10, found " + std::to_string(nodes_per_tet));
  in.check_text_claim("header", uint64_t(nattr), 1, "attributes per tetrahedron");
  const int64_t fields = 1 + nodes_per_tet + nattr;
  in.check_text_claim("header", uint64_t(ntets), uint64_t(fields), "tetrahedra");

  const auto nverts = static_cast<int64_t>(raw.vertex_count());
  std::string_view tok[kKeptFields];
  raw.tets.reserve(4 * size_t(ntets));
  raw.tet_record.reserve(size_t(ntets));
  for (int64_t t = 0; t < ntets; ++t) {
    read_record(in, tok, fields, t, ntets, "tetrahedra", "vertex index or attribute");
    in.integer(tok[0], "tetrahedron id");
    // A 10-node (quadratic) tetrahedron lists its corners first.
    for (size_t k = 1; k <= 4; ++k) {
      const int64_t id = in.integer(tok[k], "vertex index");
      const std::string problem = text::index_problem(id, nodes.first_id, nverts);
      if (!problem.empty()) in.fail(problem);
      raw.tets.push_back(int32_t(id - nodes.first_id));
    }
    raw.tet_record.push_back(in.line());
  }
  expect_end(in, ntets, "tetrahedra");
}

}  // namespace

std::array<std::string, 2> tetgen_files(const std::string& path) {
  namespace fs = std::filesystem;
  const std::string ext = text::lower_extension(path);
  if (ext != ".node" && ext != ".ele")
    throw InputError(path + ": expected a TetGen .node or .ele file");
  return {fs::path(path).replace_extension(".node").string(),
          fs::path(path).replace_extension(".ele").string()};
}

RawMesh load_tetgen(const std::string& path) {
  const auto [node_path, ele_path] = tetgen_files(path);
  const std::string node_bytes = text::read_whole_file(node_path);
  const std::string ele_bytes = text::read_whole_file(ele_path);
  return parse_tetgen(node_path, node_bytes, ele_path, ele_bytes);
}

RawMesh parse_tetgen(const std::string& node_path, std::string_view node_bytes,
                     const std::string& ele_path, std::string_view ele_bytes) {
  RawMesh raw;
  // Cell errors from build_mesh() name a line, and cell lines are in the .ele file.
  raw.source = ele_path;
  const NodeFile nodes = read_nodes(node_path, node_bytes, raw);
  read_elements(ele_path, ele_bytes, nodes, raw);
  return raw;
}

}  // namespace pray
