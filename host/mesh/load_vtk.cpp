// host/mesh/load_vtk.cpp — VTK legacy .vtk, DATASET UNSTRUCTURED_GRID, ASCII
// or BINARY (big-endian), in both cell layouts real tools write:
//   4.2: CELLS n size, then n records "count id id ...";
//   5.1: CELLS n+1 m, then "OFFSETS type" (n+1 values) and "CONNECTIVITY type" (m values).
// Keyword lines are read as lines (their arguments are on the same line, as
// every writer does it); ASCII values as whitespace-separated tokens; binary
// values as raw bytes right after their keyword line's newline.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "mesh/loaders.h"
#include "mesh/vtk_cells.h"
#include "util/log.h"
#include "util/memory.h"
#include "util/text_reader.h"

namespace pray {
namespace {

using text::equals_ignore_case;
using text::TextReader;

// --- value types --------------------------------------------------------------------------

enum class Kind { kSigned, kUnsigned, kReal, kBit, kString };

struct VtkType {
  const char* name;
  Kind kind;
  size_t bytes;  // per value in BINARY files (bits are packed)
};

constexpr VtkType kInt32{"int", Kind::kSigned, 4};
constexpr VtkType kUInt8{"unsigned_char", Kind::kUnsigned, 1};
constexpr VtkType kFloat32{"float", Kind::kReal, 4};

constexpr VtkType kTypes[] = {
    {"bit", Kind::kBit, 0},
    {"char", Kind::kSigned, 1},
    {"signed_char", Kind::kSigned, 1},
    {"unsigned_char", Kind::kUnsigned, 1},
    {"short", Kind::kSigned, 2},
    {"unsigned_short", Kind::kUnsigned, 2},
    {"int", Kind::kSigned, 4},
    {"unsigned_int", Kind::kUnsigned, 4},
    {"long", Kind::kSigned, 8},  // as VTK writes them on LP64 systems
    {"unsigned_long", Kind::kUnsigned, 8},
    {"vtkIdType", Kind::kSigned, 4},  // the legacy writer stores ids as 32-bit int
    {"vtktypeint32", Kind::kSigned, 4},
    {"vtktypeuint32", Kind::kUnsigned, 4},
    {"vtktypeint64", Kind::kSigned, 8},
    {"vtktypeuint64", Kind::kUnsigned, 8},
    {"float", Kind::kReal, 4},
    {"double", Kind::kReal, 8},
    {"string", Kind::kString, 0},
    {"utf8_string", Kind::kString, 0},
    {"variant", Kind::kString, 0},
};

bool is_integer_kind(Kind k) {
  return k == Kind::kSigned || k == Kind::kUnsigned;
}
bool is_numeric_kind(Kind k) {
  return is_integer_kind(k) || k == Kind::kReal;
}

uint64_t load_big_endian(const unsigned char* p, size_t bytes) {
  uint64_t v = 0;
  for (size_t i = 0; i < bytes; ++i) v = (v << 8) | p[i];
  return v;
}

// Sign-extends the low `bytes` bytes of v.
int64_t sign_extend(uint64_t v, size_t bytes) {
  const unsigned shift = unsigned(64 - 8 * bytes);
  return static_cast<int64_t>(v << shift) >> shift;
}

// --- names --------------------------------------------------------------------------------

// VTK >= 8 percent-encodes unusual characters in array names ("my%20field").
std::string decode_name(std::string_view encoded) {
  std::string name;
  name.reserve(encoded.size());
  const auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  for (size_t i = 0; i < encoded.size(); ++i) {
    if (encoded[i] == '%' && i + 2 < encoded.size() && hex(encoded[i + 1]) >= 0 &&
        hex(encoded[i + 2]) >= 0) {
      name.push_back(char(hex(encoded[i + 1]) * 16 + hex(encoded[i + 2])));
      i += 2;
    } else {
      name.push_back(encoded[i]);
    }
  }
  return name;
}

// Keywords that start a section: met while reading an array's values, they
// mean the array is shorter than its header said.
bool is_section_keyword(std::string_view token) {
  // clang-format off
  static constexpr const char* kKeywords[] = {
      "DATASET", "POINTS", "CELLS", "OFFSETS", "CONNECTIVITY", "CELL_TYPES", "POINT_DATA",
      "CELL_DATA", "FIELD", "METADATA", "SCALARS", "VECTORS", "NORMALS", "TENSORS", "TENSORS6",
      "TEXTURE_COORDINATES", "COLOR_SCALARS", "LOOKUP_TABLE", "GLOBAL_IDS", "PEDIGREE_IDS"};
  // clang-format on
  for (const char* k : kKeywords)
    if (equals_ignore_case(token, k)) return true;
  return false;
}

// --- one array's values -------------------------------------------------------------------

// Reads the `records x per_record` values of one array: ASCII tokens or
// big-endian binary.  The count is checked against the bytes left before
// anything is read or allocated; a binary block is taken whole up front, so
// every later read is in bounds.
class ArrayValues {
 public:
  ArrayValues(TextReader& in, bool binary, std::string section, const VtkType& type,
              uint64_t records, uint64_t per_record, const char* noun)
      : in_(in),
        binary_(binary),
        section_(std::move(section)),
        type_(type),
        per_record_(per_record) {
    if (type_.kind == Kind::kString)
      in_.fail(section_ + ": arrays of type '" + type_.name + "' are not supported");
    if (per_record_ > in_.bytes_left() + 1)
      in_.fail(section_ + " claims " + std::to_string(per_record_) + " components but the file " +
               "has only " + std::to_string(in_.bytes_left()) + " bytes left");
    if (!binary_) {
      in_.check_text_claim(section_, records, per_record_, noun);
    } else if (type_.kind == Kind::kBit) {  // 8 values per byte
      const uint64_t max_bits = 8 * uint64_t(in_.bytes_left());
      if (per_record_ != 0 && records > max_bits / per_record_)
        in_.check_binary_claim(section_, records, per_record_, noun);  // fails, with the message
    } else {
      in_.check_binary_claim(section_, records, per_record_ * type_.bytes, noun);
    }
    count_ = records * per_record_;
    if (binary_)
      data_ = in_.take_bytes(type_.kind == Kind::kBit ? size_t((count_ + 7) / 8)
                                                      : size_t(count_ * type_.bytes));
  }

  uint64_t count() const { return count_; }
  uint64_t remaining() const { return count_ - next_; }

  double real(const char* what) {
    if (!binary_) return in_.real(next_token(), what);
    const unsigned char* p = next_binary();
    if (type_.kind == Kind::kReal) {
      const uint64_t bits = load_big_endian(p, type_.bytes);
      if (type_.bytes == 4) {
        float f;
        const auto b32 = static_cast<uint32_t>(bits);
        std::memcpy(&f, &b32, 4);
        return f;
      }
      double d;
      std::memcpy(&d, &bits, 8);
      return d;
    }
    return double(integer(p));
  }

  int64_t integer(const char* what) {
    if (!is_integer_kind(type_.kind) && type_.kind != Kind::kBit)
      fail(std::string(what) + " must have an integer type, not '" + type_.name + "'");
    if (!binary_) return in_.integer(next_token(), what);
    return integer(next_binary());
  }

  void skip_all() {
    if (binary_) {
      next_ = count_;
      return;
    }
    while (next_ < count_) next_token();
  }

  // "<path>: line <n>: <problem>" (ASCII) or "<path>: <section> record <i>:
  // <problem>", the record being that of the last value read ...
  [[noreturn]] void fail(const std::string& problem) const {
    fail_record(next_ == 0 ? 0 : (next_ - 1) / (per_record_ ? per_record_ : 1), problem);
  }
  // ... or one the caller counts (the cells of a 4.2 CELLS array).
  [[noreturn]] void fail_record(uint64_t record, const std::string& problem) const {
    if (!binary_) in_.fail(problem);
    throw InputError(text::printable(in_.path() + ": " + section_ + " record " +
                                     std::to_string(record) + ": " + problem));
  }

 private:
  // The ASCII token of the next value, refusing to run past the array or into
  // the next section.
  std::string_view next_token() {
    check_not_past_end();
    const std::string_view token = in_.next_token();
    if (token.empty())
      in_.fail("truncated: unexpected end of file in " + section_ + " (expected " +
               std::to_string(count_) + " values, found " + std::to_string(next_) + ")");
    const bool starts_with_letter = (token[0] | 0x20) >= 'a' && (token[0] | 0x20) <= 'z';
    // Only nan and inf start with a letter among numbers, and they are no keywords.
    if (starts_with_letter && is_section_keyword(token))
      in_.fail("truncated: " + section_ + " ends after " + std::to_string(next_) + " of " +
               std::to_string(count_) + " values, at '" + std::string(token) + "'");
    ++next_;
    return token;
  }

  const unsigned char* next_binary() {
    check_not_past_end();
    if (type_.kind == Kind::kBit) {
      // Bits are packed most significant first; hand out one byte holding 0 or 1.
      const bool bit = (data_[next_ / 8] >> (7 - next_ % 8)) & 1;
      ++next_;
      return bit ? &kOne : &kZero;
    }
    return data_ + type_.bytes * next_++;
  }

  int64_t integer(const unsigned char* p) const {
    if (type_.kind == Kind::kBit) return *p;
    const uint64_t bits = load_big_endian(p, type_.bytes);
    if (type_.kind == Kind::kSigned) return sign_extend(bits, type_.bytes);
    if (bits > uint64_t(INT64_MAX)) fail("value " + std::to_string(bits) + " is too large");
    return int64_t(bits);
  }

  void check_not_past_end() const {
    if (next_ >= count_)
      fail(section_ + " has more values than its header's " + std::to_string(count_));
  }

  static constexpr unsigned char kZero = 0, kOne = 1;
  TextReader& in_;
  bool binary_;
  std::string section_;
  VtkType type_;
  uint64_t per_record_;
  uint64_t count_ = 0;
  uint64_t next_ = 0;
  const unsigned char* data_ = nullptr;
};

// --- the file -----------------------------------------------------------------------------

class VtkReader {
 public:
  VtkReader(const std::string& path, std::string_view bytes, const FieldRequest& field)
      : in_(path, bytes, /*hash_comments=*/false), request_(field), choice_(field.name) {
    raw_.source = path;
  }

  RawMesh read() {
    read_header();
    while (next_keyword_line()) dispatch();
    CellSplitter split(raw_);
    assemble(split);
    FieldChoice::Result field = choice_.finish(in_.path());
    if (field.found && field.association == Association::Cell &&
        field.values.size() != cell_types_.size())
      throw InputError(text::printable(in_.path() + ": CELL_DATA array " + field.name + " has " +
                                       std::to_string(field.values.size()) +
                                       " tuples but CELLS has " +
                                       std::to_string(cell_types_.size()) + " cells"));
    set_field(raw_, std::move(field), split.tet_cell(), request_);
    return std::move(raw_);
  }

 private:
  enum class Context { kDataset, kPointData, kCellData };
  static constexpr size_t kMaxTokens = 8;

  bool keyword_is(const char* keyword) const { return equals_ignore_case(tok_[0], keyword); }

  void expect_fields(size_t min, size_t max, const char* layout) const {
    if (ntok_ < min || ntok_ > max)
      in_.fail(std::string("expected '") + layout + "', found " + std::to_string(ntok_) +
               " fields");
  }

  VtkType type_arg(std::string_view name) const {
    for (const auto& t : kTypes)
      if (equals_ignore_case(name, t.name)) return t;
    in_.fail("unknown data type '" + std::string(name) + "'");
  }

  // A count from a keyword line.  Counts are not capped here: the arrays they
  // size check them against the bytes left first.
  int64_t count_arg(size_t i, const char* what) const { return in_.count(tok_[i], what); }

  void read_header() {
    std::string_view line;
    if (!in_.next_raw_line(line)) in_.fail("empty file: not a VTK legacy file");
    if (line.substr(0, 22) != "# vtk DataFile Version")
      in_.fail("not a VTK legacy file (expected '# vtk DataFile Version x.x')");
    if (!in_.next_raw_line(line)) in_.fail("truncated: the header ends after line 1");
    if (!in_.next_data_line(line)) in_.fail("truncated: expected ASCII or BINARY");
    if (equals_ignore_case(line, "BINARY")) {
      binary_ = true;
    } else if (!equals_ignore_case(line, "ASCII")) {
      in_.fail("expected ASCII or BINARY, found '" + std::string(line) + "'");
    }
    if (!next_keyword_line()) in_.fail("truncated: expected DATASET UNSTRUCTURED_GRID");
    if (!keyword_is("DATASET")) in_.fail("expected DATASET, found '" + std::string(tok_[0]) + "'");
    expect_fields(2, 2, "DATASET type");
    if (!equals_ignore_case(tok_[1], "UNSTRUCTURED_GRID"))
      in_.fail("DATASET " + std::string(tok_[1]) +
               " is not supported: pray reads UNSTRUCTURED_GRID (convert with tools/convert.py)");
  }

  // The next keyword line, split into tok_; METADATA blocks (array
  // information and component names, up to a blank line) are skipped.
  bool next_keyword_line() {
    while (true) {
      std::string_view line;
      if (!in_.next_data_line(line)) return false;
      ntok_ = text::split_tokens(line, tok_.data(), kMaxTokens);
      if (!keyword_is("METADATA")) return true;
      skip_metadata_block();
    }
  }

  // The lines after METADATA, up to a blank one or the end of the file.
  void skip_metadata_block() {
    std::string_view line;
    while (in_.next_raw_line(line))
      if (line.find_first_not_of(" \t") == std::string_view::npos) return;
  }

  void dispatch() {
    if (keyword_is("POINTS")) return read_points();
    if (keyword_is("CELLS")) return read_cells();
    if (keyword_is("CELL_TYPES")) return read_cell_types();
    if (keyword_is("POINT_DATA") || keyword_is("CELL_DATA")) {
      expect_fields(2, 2, "POINT_DATA|CELL_DATA n");
      context_ = keyword_is("POINT_DATA") ? Context::kPointData : Context::kCellData;
      context_count_ = count_arg(1, "tuple count");
      if (context_ == Context::kPointData) {
        point_data_count_ = context_count_;
        check_point_data_count();
      }
      return;
    }
    if (keyword_is("FIELD")) return read_field();
    if (context_ != Context::kDataset && read_attribute()) return;
    if (keyword_is("FACES") || keyword_is("FACE_OFFSETS"))
      in_.fail("polyhedron cells (VTK type 42) are not supported");
    double number = 0;
    if (text::parse_real(tok_[0], number))
      in_.fail("unexpected value '" + std::string(tok_[0]) +
               "' where a keyword was expected (more values than the header's count?)");
    in_.fail("unknown keyword '" + std::string(tok_[0]) + "'");
  }

  void read_points() {
    expect_fields(3, 3, "POINTS n type");
    if (npoints_ >= 0) in_.fail("a second POINTS section");
    npoints_ = count_arg(1, "point count");
    const VtkType type = type_arg(tok_[2]);
    if (!is_numeric_kind(type.kind))
      in_.fail("POINTS must be numbers, not '" + std::string(type.name) + "'");
    ArrayValues values(in_, binary_, "POINTS", type, uint64_t(npoints_), 3, "points");
    if (npoints_ > INT32_MAX)
      in_.fail("too many points for 32-bit ids: " + std::to_string(npoints_));
    raw_.xyz.reserve(values.count());
    for (uint64_t i = 0; i < values.count(); ++i) {
      const double v = values.real("coordinate");
      const std::string problem = text::float_problem(v, "coordinate");
      if (!problem.empty()) values.fail(problem);
      raw_.xyz.push_back(float(v));
    }
  }

  // A vertex id as stored in the cell arrays: in range when the points are
  // known (they come first in every writer's output), else just 32-bit.
  // `record` names it in binary messages.
  int32_t vertex_id(ArrayValues& values, uint64_t record) {
    const int64_t id = values.integer("vertex index");
    const std::string problem = text::index_problem(id, 0, npoints_ >= 0 ? npoints_ : INT32_MAX);
    if (!problem.empty()) values.fail_record(record, problem);
    return int32_t(id);
  }

  void read_cells() {
    expect_fields(3, 3, "CELLS n size");
    if (have_cells_) in_.fail("a second CELLS section");
    have_cells_ = true;
    const int64_t first = count_arg(1, "cell count"), second = count_arg(2, "cell size");
    // offsets, record lines and types per cell, an id per value (either layout); a
    // count the file cannot hold is refused below, with the claim check's message
    if (uint64_t(first) <= in_.bytes_left() && uint64_t(second) <= in_.bytes_left())
      check_parse_memory(in_.path(), "reading its cells",
                         held_bytes() + 17 * uint64_t(first) + 4 * uint64_t(second));
    // The 5.1 layout announces itself with an OFFSETS line right after CELLS.
    const TextReader::Mark before = in_.mark();
    std::string_view line, word;
    if (in_.next_data_line(line) && text::split_tokens(line, &word, 1) > 0 &&
        equals_ignore_case(word, "OFFSETS")) {
      ntok_ = text::split_tokens(line, tok_.data(), kMaxTokens);
      read_cells_51(first, second);
    } else {
      in_.reset(before);
      read_cells_42(first, second);
    }
  }

  // CELLS n size: n records "k id1 .. idk", size values in all.
  void read_cells_42(int64_t ncells, int64_t size) {
    if (ncells > size)
      in_.fail("CELLS claims " + std::to_string(ncells) + " cells in only " + std::to_string(size) +
               " values");
    ArrayValues values(in_, binary_, "CELLS", kInt32, uint64_t(size), 1, "values");
    offsets_.reserve(size_t(ncells) + 1);
    connectivity_.reserve(size_t(size - ncells));
    offsets_.push_back(0);
    for (int64_t c = 0; c < ncells; ++c) {
      const int64_t k = values.integer("cell size");
      if (k < 0 || uint64_t(k) > values.remaining())
        values.fail_record(uint64_t(c), "cell " + std::to_string(c) + " claims " +
                                            std::to_string(k) + " vertices; CELLS has " +
                                            std::to_string(values.remaining()) + " values left");
      if (!binary_) cell_lines_.push_back(in_.line());
      for (int64_t j = 0; j < k; ++j) connectivity_.push_back(vertex_id(values, uint64_t(c)));
      offsets_.push_back(int64_t(connectivity_.size()));
    }
    if (values.remaining() != 0)
      values.fail("CELLS size " + std::to_string(size) + " is larger than its " +
                  std::to_string(ncells) + " cells need (" +
                  std::to_string(uint64_t(size) - values.remaining()) + " values)");
  }

  // CELLS n+1 m, then OFFSETS (n+1 values) and CONNECTIVITY (m values).
  void read_cells_51(int64_t noffsets, int64_t nconnectivity) {
    expect_fields(2, 2, "OFFSETS type");
    {
      const VtkType type = type_arg(tok_[1]);
      ArrayValues values(in_, binary_, "OFFSETS", type, uint64_t(noffsets), 1, "offsets");
      offsets_.reserve(size_t(noffsets));
      for (int64_t i = 0; i < noffsets; ++i) {
        const int64_t offset = values.integer("offset");
        if (i == 0 && offset != 0)
          values.fail("the first offset must be 0, found " + std::to_string(offset));
        if (i > 0 && offset < offsets_.back())
          values.fail("offsets must not decrease: " + std::to_string(offset) + " after " +
                      std::to_string(offsets_.back()));
        if (i == noffsets - 1 && offset != nconnectivity)
          values.fail("the last offset " + std::to_string(offset) +
                      " does not match the connectivity size " + std::to_string(nconnectivity));
        offsets_.push_back(offset);
      }
    }
    if (offsets_.empty()) offsets_.push_back(0);  // "CELLS 0 0": no cells
    if (!next_keyword_line() || !keyword_is("CONNECTIVITY"))
      in_.fail("expected CONNECTIVITY after OFFSETS");
    expect_fields(2, 2, "CONNECTIVITY type");
    const VtkType type = type_arg(tok_[1]);
    ArrayValues values(in_, binary_, "CONNECTIVITY", type, uint64_t(nconnectivity), 1,
                       "vertex ids");
    const size_t ncells = offsets_.size() - 1;
    connectivity_.reserve(size_t(nconnectivity));
    if (!binary_) cell_lines_.reserve(ncells);
    for (int64_t j = 0; j < nconnectivity; ++j) {
      connectivity_.push_back(vertex_id(values, uint64_t(j)));
      // A cell's record line is that of its first vertex id.
      while (!binary_ && cell_lines_.size() < ncells && offsets_[cell_lines_.size()] == j)
        cell_lines_.push_back(in_.line());
    }
    while (!binary_ && cell_lines_.size() < ncells) cell_lines_.push_back(in_.line());
  }

  void read_cell_types() {
    expect_fields(2, 2, "CELL_TYPES n");
    if (!have_cells_) in_.fail("CELL_TYPES before CELLS");
    if (have_types_) in_.fail("a second CELL_TYPES section");
    have_types_ = true;
    const int64_t n = count_arg(1, "cell count");
    const auto ncells = int64_t(offsets_.size() - 1);
    if (n != ncells)
      in_.fail("CELL_TYPES has " + std::to_string(n) + " cells but CELLS has " +
               std::to_string(ncells));
    ArrayValues values(in_, binary_, "CELL_TYPES", kInt32, uint64_t(n), 1, "cells");
    cell_types_.reserve(size_t(n));
    for (int64_t c = 0; c < n; ++c) {
      const int64_t code = values.integer("cell type");
      const VtkCellType* type = find_vtk_cell_type(code);
      if (!type)
        values.fail("cell " + std::to_string(c) + " has unknown VTK cell type " +
                    std::to_string(code));
      if (type->shape == CellShape::Unsupported)
        values.fail("cell " + std::to_string(c) + " has VTK type " + std::to_string(code) + " (" +
                    type->name +
                    "), which pray does not read: tetrahedra, hexahedra, voxels, wedges and "
                    "pyramids (and their quadratic forms); split it into tetrahedra first");
      cell_types_.push_back(uint8_t(code));
    }
  }

  // One point- or cell-data attribute (SCALARS, VECTORS, ...).  False if the
  // keyword is not one.
  bool read_attribute() {
    const int64_t n = context_count_;
    if (keyword_is("SCALARS")) {
      expect_fields(3, 4, "SCALARS name type [components]");
      const int64_t components = ntok_ == 4 ? count_arg(3, "component count") : 1;
      const std::string name = decode_name(tok_[1]);
      const VtkType type = type_arg(tok_[2]);
      skip_lookup_table_line();
      read_array("SCALARS " + name, name, type, n, components);
    } else if (keyword_is("VECTORS") || keyword_is("NORMALS") || keyword_is("TENSORS") ||
               keyword_is("TENSORS6")) {
      expect_fields(3, 3, "VECTORS|NORMALS|TENSORS name type");
      const int64_t components = keyword_is("TENSORS") ? 9 : keyword_is("TENSORS6") ? 6 : 3;
      const std::string name = decode_name(tok_[1]);
      read_array(std::string(tok_[0]) + " " + name, name, type_arg(tok_[2]), n, components);
    } else if (keyword_is("TEXTURE_COORDINATES")) {
      expect_fields(4, 4, "TEXTURE_COORDINATES name dim type");
      const std::string name = decode_name(tok_[1]);
      read_array("TEXTURE_COORDINATES " + name, name, type_arg(tok_[3]), n,
                 count_arg(2, "dimension"), "texture coordinates");
    } else if (keyword_is("GLOBAL_IDS") || keyword_is("PEDIGREE_IDS")) {
      expect_fields(3, 3, "GLOBAL_IDS|PEDIGREE_IDS name type");
      const std::string name = decode_name(tok_[1]);
      read_array(std::string(tok_[0]) + " " + name, name, type_arg(tok_[2]), n, 1, "ids");
    } else if (keyword_is("COLOR_SCALARS") || keyword_is("LOOKUP_TABLE")) {
      // Colours are bytes in BINARY files and floats in ASCII ones.
      expect_fields(3, 3, "COLOR_SCALARS name n | LOOKUP_TABLE name size");
      const bool lut = keyword_is("LOOKUP_TABLE");
      const int64_t second = count_arg(2, lut ? "table size" : "component count");
      skip_array(std::string(tok_[0]) + " " + decode_name(tok_[1]), binary_ ? kUInt8 : kFloat32,
                 lut ? second : n, lut ? 4 : second);
    } else {
      return false;
    }
    return true;
  }

  // The "LOOKUP_TABLE name" line after SCALARS (VTK requires it; we accept
  // its absence).
  void skip_lookup_table_line() {
    const TextReader::Mark before = in_.mark();
    std::string_view line, tok[3];
    if (in_.next_data_line(line) && text::split_tokens(line, tok, 3) == 2 &&
        equals_ignore_case(tok[0], "LOOKUP_TABLE"))
      return;
    in_.reset(before);
  }

  // FIELD name n, then n arrays "name components tuples type" + values.
  void read_field() {
    expect_fields(3, 3, "FIELD name n");
    const int64_t narrays = count_arg(2, "array count");
    for (int64_t a = 0; a < narrays; ++a) {
      if (!next_keyword_line()) in_.fail_truncated(uint64_t(narrays), uint64_t(a), "FIELD arrays");
      if (keyword_is("NULL_ARRAY")) continue;
      expect_fields(4, 4, "name components tuples type");
      const std::string name = decode_name(tok_[0]);
      const int64_t components = count_arg(1, "component count");
      const int64_t tuples = count_arg(2, "tuple count");
      read_array("array " + name, name, type_arg(tok_[3]), tuples, components);
    }
  }

  // A data array: read if it is (so far) the chosen point- or cell-data
  // array, otherwise skipped (or, for pray info, summarised).
  // `kind_of_data`, when given, rules it out as a scalar.
  void read_array(const std::string& section, const std::string& name, const VtkType& type,
                  int64_t tuples, int64_t components, const char* kind_of_data = "") {
    std::string why_not = kind_of_data;
    if (why_not.empty() && !is_numeric_kind(type.kind)) why_not = "not numeric";
    const Association a = context_ == Context::kPointData ? Association::Point : Association::Cell;
    if (context_ == Context::kDataset || !choice_.offer(a, name, why_not, components))
      return skip_array(section, type, tuples, components, name);
    if (tuples != context_count_)
      in_.fail(section + " has " + std::to_string(tuples) + " tuples but " +
               (a == Association::Point ? "POINT_DATA" : "CELL_DATA") + " has " +
               std::to_string(context_count_));
    ArrayValues values(in_, binary_, section, type, uint64_t(tuples), uint64_t(components),
                       "values");
    ArrayInfo info{a, name, components, true, std::nan(""), std::nan("")};
    std::vector<float> kept;
    kept.reserve(size_t(tuples));
    std::vector<double> tuple(static_cast<size_t>(components), 0.0);
    for (int64_t i = 0; i < tuples; ++i) {
      for (auto& v : tuple) {
        v = values.real("scalar");
        const std::string problem = text::float_problem(v, "scalar");
        if (!problem.empty()) values.fail(problem);
        include(info, v);
      }
      kept.push_back(float(tuple_scalar(tuple.data(), components, choice_.component())));
    }
    if (request_.list_arrays) raw_.arrays.push_back(info);
    choice_.keep(a, name, std::move(kept));
  }

  // Skips an array's values; for pray info (FieldRequest::list_arrays) reads
  // them into its summary.
  void skip_array(const std::string& section, const VtkType& type, int64_t tuples,
                  int64_t components, const std::string& name = "") {
    ArrayValues values(in_, binary_, section, type, uint64_t(tuples), uint64_t(components),
                       "tuples");
    if (!request_.list_arrays || name.empty() || context_ == Context::kDataset)
      return values.skip_all();
    ArrayInfo info{context_ == Context::kPointData ? Association::Point : Association::Cell,
                   name,
                   components,
                   is_numeric_kind(type.kind) || type.kind == Kind::kBit,
                   std::nan(""),
                   std::nan("")};
    if (!info.numeric) {
      values.skip_all();
    } else {
      for (uint64_t i = 0; i < values.count(); ++i) include(info, values.real("value"));
    }
    raw_.arrays.push_back(info);
  }

  static void include(ArrayInfo& info, double v) {
    if (!std::isfinite(v)) return;
    info.min = std::isnan(info.min) ? v : std::min(info.min, v);
    info.max = std::isnan(info.max) ? v : std::max(info.max, v);
  }

  // Once both are known (at POINT_DATA, or at the end if POINTS comes later).
  void check_point_data_count() const {
    if (point_data_count_ >= 0 && npoints_ >= 0 && point_data_count_ != npoints_)
      in_.fail("POINT_DATA has " + std::to_string(point_data_count_) + " tuples but POINTS has " +
               std::to_string(npoints_) + " points");
  }

  // "<path>: line <n>: cell <c>: ..." (ASCII) or "<path>: CELLS record <c>: ...".
  [[noreturn]] void fail_cell(size_t cell, const std::string& problem) const {
    const std::string where =
        binary_ ? "CELLS record " + std::to_string(cell)
                : "line " + std::to_string(cell_lines_[cell]) + ": cell " + std::to_string(cell);
    throw InputError(text::printable(in_.path() + ": " + where + ": " + problem));
  }

  // Cells into tetrahedra, once everything is read.
  void assemble(CellSplitter& split) {
    if (npoints_ < 0) throw InputError(in_.path() + ": no POINTS section");
    if (!have_cells_) throw InputError(in_.path() + ": no CELLS section");
    if (!have_types_) throw InputError(in_.path() + ": no CELL_TYPES section");
    check_point_data_count();
    size_t ntets = 0;
    for (const uint8_t type : cell_types_)
      ntets += CellSplitter::tets_of(find_vtk_cell_type(type)->shape);
    check_parse_memory(in_.path(), "splitting its cells into tetrahedra",
                       saturating_add(held_bytes(), saturating_bytes(double(ntets), 24)));
    raw_.tets.reserve(4 * ntets);
    if (!binary_) raw_.tet_record.reserve(ntets);

    for (size_t c = 0; c < cell_types_.size(); ++c) {
      const size_t begin = size_t(offsets_[c]), size = size_t(offsets_[c + 1]) - begin;
      for (size_t k = 0; k < size; ++k) {
        const std::string problem = text::index_problem(connectivity_[begin + k], 0, npoints_);
        if (!problem.empty()) fail_cell(c, problem);
      }
      const std::string problem =
          split.add(*find_vtk_cell_type(cell_types_[c]), connectivity_.data() + begin, size,
                    int64_t(c), binary_ ? -1 : cell_lines_[c]);
      if (!problem.empty()) fail_cell(c, problem);
    }
    if (!request_.quiet) split.warn(in_.path());
  }

  // What the parse holds so far, for the memory checks.
  uint64_t held_bytes() const {
    return 4 * (raw_.xyz.capacity() + raw_.scalar.capacity() + connectivity_.capacity()) +
           8 * (offsets_.capacity() + cell_lines_.capacity()) + cell_types_.capacity();
  }

  TextReader in_;
  bool binary_ = false;
  std::array<std::string_view, kMaxTokens> tok_{};
  size_t ntok_ = 0;
  RawMesh raw_;
  const FieldRequest& request_;
  FieldChoice choice_;
  Context context_ = Context::kDataset;
  int64_t context_count_ = 0;
  int64_t point_data_count_ = -1;
  int64_t npoints_ = -1;
  bool have_cells_ = false, have_types_ = false;
  std::vector<int64_t> offsets_;       // ncells + 1, into connectivity_
  std::vector<int32_t> connectivity_;  // vertex ids of all cells
  std::vector<int64_t> cell_lines_;    // ASCII only: line of each cell's record
  std::vector<uint8_t> cell_types_;
};

}  // namespace

RawMesh load_vtk(const std::string& path, const std::string& field) {
  FieldRequest request;
  request.name = field;
  return load_vtk(path, request);
}

RawMesh load_vtk(const std::string& path, const FieldRequest& field) {
  return parse_vtk(path, text::read_whole_file(path), field);
}

RawMesh parse_vtk(const std::string& path, std::string_view bytes, const std::string& field) {
  FieldRequest request;
  request.name = field;
  return parse_vtk(path, bytes, request);
}

RawMesh parse_vtk(const std::string& path, std::string_view bytes, const FieldRequest& field) {
  return VtkReader(path, bytes, field).read();
}

}  // namespace pray
