// host/mesh/load_off.cpp — tetrahedral .off, the classic HAVS / ME-Ray format:
//   [OFF]
//   nverts ntets
//   x y z [s]      (nverts lines; the scalar column on all of them or none)
//   a b c d        (ntets lines, 0-based vertex ids)
// with '#' comments and blank lines anywhere.
#include <cstdint>
#include <string>
#include <string_view>

#include "mesh/loaders.h"
#include "util/text_reader.h"

namespace pray {

using text::TextReader;

RawMesh load_off(const std::string& path) {
  return parse_off(path, text::read_whole_file(path));
}

RawMesh parse_off(const std::string& path, std::string_view bytes) {
  TextReader in(path, bytes, /*hash_comments=*/true);
  RawMesh raw;
  raw.source = path;

  constexpr size_t kMaxTokens = 6;  // more than any valid line has
  std::string_view tok[kMaxTokens];
  size_t n = 0;
  if (!in.next_record(tok, kMaxTokens, n))
    in.fail("empty file: expected the header 'nverts ntets'");
  size_t first = 0;
  if (text::equals_ignore_case(tok[0],
                               "OFF")) {  // optional keyword, alone or before the counts
    first = 1;
    if (n == 1) {
      if (!in.next_record(tok, kMaxTokens, n))
        in.fail("truncated: expected 'nverts ntets' after OFF");
      first = 0;
    }
  }
  if (n - first != 2)
    in.fail("expected the header 'nverts ntets', found " + std::to_string(n - first) + " fields");
  const int64_t nverts = in.count(tok[first], "vertex count");
  const int64_t ntets = in.count(tok[first + 1], "tetrahedron count");
  in.check_text_claim("header", uint64_t(nverts), 3, "vertices");
  in.check_text_claim("header", uint64_t(ntets), 4, "tetrahedra");
  if (nverts > INT32_MAX) in.fail("too many vertices for 32-bit ids: " + std::to_string(nverts));

  raw.xyz.reserve(3 * size_t(nverts));
  bool has_scalar = false;
  for (int64_t i = 0; i < nverts; ++i) {
    if (!in.next_record(tok, kMaxTokens, n))
      in.fail_truncated(uint64_t(nverts), uint64_t(i), "vertices");
    if (n != 3 && n != 4)
      in.fail("expected a vertex 'x y z [s]', found " + std::to_string(n) + " fields");
    if (i == 0) {
      has_scalar = n == 4;
      if (has_scalar) raw.scalar.reserve(size_t(nverts));
    } else if ((n == 4) != has_scalar) {
      in.fail(std::string("vertex has ") + (n == 4 ? "a" : "no") + " scalar column but the first " +
              "vertex has " + (has_scalar ? "one" : "none") + " (mixed scalar column)");
    }
    for (size_t k = 0; k < 3; ++k) raw.xyz.push_back(in.finite_float(tok[k], "coordinate"));
    if (has_scalar) raw.scalar.push_back(in.finite_float(tok[3], "scalar"));
  }
  if (has_scalar) raw.field = "scalar";

  raw.tets.reserve(4 * size_t(ntets));
  raw.tet_record.reserve(size_t(ntets));
  for (int64_t t = 0; t < ntets; ++t) {
    if (!in.next_record(tok, kMaxTokens, n))
      in.fail_truncated(uint64_t(ntets), uint64_t(t), "tetrahedra");
    if (n != 4) in.fail("expected a tetrahedron 'a b c d', found " + std::to_string(n) + " fields");
    for (size_t k = 0; k < 4; ++k) {
      const int64_t id = in.integer(tok[k], "vertex index");
      const std::string problem = text::index_problem(id, 0, nverts);
      if (!problem.empty()) in.fail(problem);
      raw.tets.push_back(int32_t(id));
    }
    raw.tet_record.push_back(in.line());
  }

  // Records after the last tetrahedron are an error, not a warning: they mean
  // the header's counts are wrong, and trusting them would drop part of the mesh.
  std::string_view extra;
  if (in.next_data_line(extra))
    in.fail("more records than the header's " + std::to_string(nverts) + " vertices and " +
            std::to_string(ntets) + " tetrahedra");
  return raw;
}

}  // namespace pray
