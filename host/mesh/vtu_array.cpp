#include "mesh/vtu_array.h"

#include <algorithm>
#include <limits>

#include "util/base64.h"
#include "util/error.h"
#include "util/inflate.h"
#include "util/memory.h"
#include "util/text_reader.h"

namespace pray {
namespace {

struct TypeName {
  const char* name;
  VtuType type;
  size_t bytes;
};

constexpr TypeName kTypes[] = {
    {"Int8", VtuType::Int8, 1},
    {"UInt8", VtuType::UInt8, 1},
    {"Int16", VtuType::Int16, 2},
    {"UInt16", VtuType::UInt16, 2},
    {"Int32", VtuType::Int32, 4},
    {"UInt32", VtuType::UInt32, 4},
    {"Int64", VtuType::Int64, 8},
    {"UInt64", VtuType::UInt64, 8},
    {"Float32", VtuType::Float32, 4},
    {"Float64", VtuType::Float64, 8},
    // Names of VTK's early XML files.
    {"Char", VtuType::Int8, 1},
    {"UnsignedChar", VtuType::UInt8, 1},
    {"Short", VtuType::Int16, 2},
    {"UnsignedShort", VtuType::UInt16, 2},
    {"Int", VtuType::Int32, 4},
    {"UnsignedInt", VtuType::UInt32, 4},
    {"Long", VtuType::Int64, 8},
    {"UnsignedLong", VtuType::UInt64, 8},
    {"Float", VtuType::Float32, 4},
    {"Double", VtuType::Float64, 8},
};

size_t type_bytes(VtuType t) {
  for (const auto& n : kTypes)
    if (n.type == t) return n.bytes;
  return 0;
}

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

// The bytes of a binary array, from the file (raw appended data) or from
// base64 text (inline, or base64 appended data), in order.
class ByteSource {
 public:
  ByteSource(std::string_view raw) : raw_(raw) {}                // NOLINT
  ByteSource(Base64Reader b64) : b64_(b64), is_base64_(true) {}  // NOLINT

  // At most how many bytes are left.
  uint64_t left_bound() const { return is_base64_ ? b64_.bytes_left_bound() : raw_.size() - pos_; }
  // The next n bytes (in the file, or decoded into scratch); nullptr when
  // fewer are left, problem() then says why.
  const unsigned char* take(size_t n, std::vector<unsigned char>& scratch) {
    if (!is_base64_) {
      if (n > raw_.size() - pos_) {
        problem_ = "truncated: the appended data ends after " + std::to_string(raw_.size() - pos_) +
                   " of " + std::to_string(n) + " bytes";
        return nullptr;
      }
      const auto* p = reinterpret_cast<const unsigned char*>(raw_.data() + pos_);
      pos_ += n;
      return p;
    }
    scratch.clear();
    scratch.reserve(n);
    if (!b64_.read(n, scratch)) {
      problem_ = b64_.problem();
      return nullptr;
    }
    return scratch.data();
  }
  const std::string& problem() const { return problem_; }
  // Whether take() decodes into scratch (base64) rather than pointing into the file.
  bool decodes() const { return is_base64_; }

 private:
  std::string_view raw_;
  size_t pos_ = 0;
  Base64Reader b64_{std::string_view{}};
  bool is_base64_ = false;
  std::string problem_;
};

uint64_t load_uint(const unsigned char* p, size_t bytes, bool big_endian) {
  uint64_t v = 0;
  for (size_t i = 0; i < bytes; ++i)
    v |= uint64_t(p[big_endian ? i : bytes - 1 - i]) << (8 * (bytes - 1 - i));
  return v;
}

}  // namespace

bool parse_vtu_type(std::string_view name, VtuType& type) {
  for (const auto& n : kTypes)
    if (name == n.name) {
      type = n.type;
      return true;
    }
  return false;
}

VtuEncoding VtuEncoding::of(const std::string& path, std::string_view bytes,
                            const xml::Document& doc) {
  VtuEncoding enc;
  enc.path = path;
  enc.bytes = bytes;
  const xml::Element& root = doc.root();
  const auto fail = [&](const std::string& problem) {
    throw InputError(
        text::printable(path + ": line " + std::to_string(root.line) + ": " + problem));
  };
  if (const std::string* order = root.attribute("byte_order")) {
    if (*order == "BigEndian")
      enc.big_endian = true;
    else if (*order != "LittleEndian")
      fail("byte_order '" + *order + "' is neither LittleEndian nor BigEndian");
  }
  if (const std::string* header = root.attribute("header_type")) {
    if (*header == "UInt64")
      enc.header_bytes = 8;
    else if (*header != "UInt32")
      fail("header_type '" + *header + "' is neither UInt32 nor UInt64");
  }
  if (const std::string* compressor = root.attribute("compressor")) {
    if (*compressor == "vtkZLibDataCompressor")
      enc.compressed = true;
    else if (!compressor->empty())
      fail("compressor '" + *compressor +
           "' is not read: pray reads vtkZLibDataCompressor or no compression (ParaView: "
           "save with Data Mode appended and Compressor zlib)");
  }
  if (doc.stopped) {  // the parse stopped at <AppendedData ...>
    const xml::Element& appended = doc.elements.back();
    const std::string* encoding = appended.attribute("encoding");
    if (!encoding || (*encoding != "raw" && *encoding != "base64"))
      throw InputError(text::printable(path + ": line " + std::to_string(appended.line) +
                                       ": AppendedData encoding must be raw or base64"));
    enc.has_appended = true;
    enc.appended_base64 = *encoding == "base64";
    size_t at = doc.stop_offset;
    while (at < bytes.size() && is_space(bytes[at])) ++at;
    if (at >= bytes.size() || bytes[at] != '_')
      throw InputError(path + ": line " + std::to_string(appended.line) +
                       ": AppendedData does not start with '_'");
    enc.appended_begin = at + 1;
  }
  return enc;
}

VtuArray::VtuArray(const VtuEncoding& enc, const xml::Document& doc, const xml::Element& e,
                   uint64_t values)
    : path_(enc.path), line_(e.line) {
  if (const std::string* n = e.attribute("Name")) name_ = *n;
  const std::string* type = e.attribute("type");
  if (!type) fail("no type attribute");
  if (!parse_vtu_type(*type, type_)) fail("type '" + *type + "' holds no numbers pray reads");
  const std::string* format = e.attribute("format");
  const std::string fmt = format ? *format : "ascii";
  // The element's text without its child elements (VTK writes
  // InformationKey elements after the values): in place, or copied
  // together when there are children.
  std::string_view inline_text = enc.bytes.substr(e.content_begin, e.content_end - e.content_begin);
  if (!e.children.empty()) {
    size_t at = e.content_begin;
    for (const size_t c : e.children) {
      const xml::Element& child = doc.elements[c];
      joined_text_.append(enc.bytes.substr(at, child.start_offset - at));
      at = child.end_offset;
    }
    joined_text_.append(enc.bytes.substr(at, e.content_end > at ? e.content_end - at : 0));
    inline_text = joined_text_;
  }
  if (fmt == "ascii") {
    text_ = inline_text;
    text_line_ = e.content_line;
    read_ascii(values);
  } else if (fmt == "binary" || fmt == "appended") {
    read_binary(enc, e, fmt == "binary" ? inline_text : std::string_view{}, values);
  } else {
    fail("format '" + fmt + "' is not ascii, binary or appended");
  }
}

void VtuArray::read_ascii(uint64_t values) {
  // n numbers need at least 2n - 1 bytes: a digit each, a separator between.
  if (values > 0 && values - 1 > text_.size() / 2)
    fail("claims " + std::to_string(values) + " values but its text has only " +
         std::to_string(text_.size()) + " bytes");
  const bool real = is_real();
  type_ = real ? VtuType::Float64 : VtuType::Int64;
  reserve(values * 8, values);
  storage_.resize(size_t(values) * 8);
  data_ = storage_.data();
  count_ = size_t(values);
  size_t pos = 0, i = 0;
  for (;; ++i) {
    while (pos < text_.size() && is_space(text_[pos])) ++pos;
    if (pos >= text_.size()) break;
    size_t end = pos;
    while (end < text_.size() && !is_space(text_[end])) ++end;
    const std::string_view token = text_.substr(pos, end - pos);
    pos = end;
    if (i >= count_) {
      count_ = i + 1;  // for fail_value's line
      fail_value(i, "more values than the " + std::to_string(values) + " the piece's counts need");
    }
    if (real) {
      double v = 0;
      if (!text::parse_real(token, v))
        fail_value(i, "value is not a number: '" + std::string(token.substr(0, 40)) + "'");
      std::memcpy(storage_.data() + 8 * i, &v, 8);
    } else {
      int64_t v = 0;
      if (!text::parse_integer(token, v))
        fail_value(i, "value is not an integer: '" + std::string(token.substr(0, 40)) + "'");
      std::memcpy(storage_.data() + 8 * i, &v, 8);
    }
  }
  if (i < count_)
    fail("truncated: " + std::to_string(i) + " of " + std::to_string(values) + " values");
}

// Long because it is the binary layouts in one place (inline base64 or
// appended raw, with or without the compressed-block header, each checked
// against the values asked for before anything is allocated).
void VtuArray::read_binary(const VtuEncoding& enc, const xml::Element& e,
                           std::string_view inline_text, uint64_t values) {
  const size_t each = type_bytes(type_);
  if (values > std::numeric_limits<uint64_t>::max() / 8)
    fail("claims " + std::to_string(values) + " values, more than a file can hold");
  const uint64_t want = values * each;
  ByteSource src = inline_text.data() ? ByteSource(Base64Reader(inline_text)) : ByteSource("");
  if (!inline_text.data()) {
    if (!enc.has_appended) fail("format is appended but the file has no AppendedData");
    const std::string* offset_text = e.attribute("offset");
    int64_t offset = 0;
    if (!offset_text || !text::parse_integer(*offset_text, offset) || offset < 0)
      fail("appended data needs an offset >= 0");
    const std::string_view data = enc.bytes.substr(enc.appended_begin);
    if (uint64_t(offset) > data.size())
      fail("offset " + std::to_string(offset) + " is past the end of the appended data (" +
           std::to_string(data.size()) + " bytes)");
    const std::string_view from = data.substr(size_t(offset));
    src = enc.appended_base64 ? ByteSource(Base64Reader(from)) : ByteSource(from);
  }
  std::vector<unsigned char> scratch;
  const size_t hb = enc.header_bytes;
  const auto header_value = [&](const char* what) {
    const unsigned char* p = src.take(hb, scratch);
    if (!p) fail(std::string("truncated: no ") + what + " (" + src.problem() + ")");
    return load_uint(p, hb, enc.big_endian);
  };
  count_ = size_t(values);
  if (!enc.compressed) {
    const uint64_t nbytes = header_value("byte count");
    if (nbytes != want)
      fail("its header says " + std::to_string(nbytes) + " bytes, the piece's counts need " +
           std::to_string(want) + " (" + std::to_string(values) + " values of " +
           std::to_string(each) + " bytes)");
    if (want > src.left_bound())
      fail("claims " + std::to_string(want) + " bytes but the file has only " +
           std::to_string(src.left_bound()) + " left");
    if (src.decodes()) reserve(want, values);  // base64: decoded into scratch
    const unsigned char* p = src.take(size_t(want), scratch);
    if (!p) fail(src.problem());
    if (p == scratch.data()) {
      storage_.swap(scratch);
      data_ = storage_.data();
    } else {
      data_ = p;  // raw appended data, used in place
    }
  } else {
    // vtkZLibDataCompressor: [blocks][block size][last block's size][compressed size of
    // each block], then the blocks.
    const uint64_t blocks = header_value("block count");
    const uint64_t block_size = header_value("block size");
    const uint64_t last_size = header_value("last block size");
    if (blocks > src.left_bound() / hb)
      fail("claims " + std::to_string(blocks) + " compressed blocks but the file has only " +
           std::to_string(src.left_bound()) + " bytes left");
    std::vector<uint64_t> sizes(static_cast<size_t>(blocks));
    uint64_t total_in = 0;
    for (auto& s : sizes) {
      s = header_value("compressed block size");
      total_in = std::min<uint64_t>(total_in + s, std::numeric_limits<uint64_t>::max() / 2);
    }
    if (last_size > block_size) fail("its last block is larger than its block size");
    uint64_t total_out = 0;  // (blocks - 1) full blocks and the last, UINT64_MAX past it
    if (blocks > 0 &&
        (__builtin_mul_overflow(blocks - 1, block_size, &total_out) ||
         __builtin_add_overflow(total_out, last_size ? last_size : block_size, &total_out)))
      total_out = std::numeric_limits<uint64_t>::max();
    if (total_out != want)
      fail("its blocks hold " + std::to_string(total_out) + " bytes, the piece's counts need " +
           std::to_string(want) + " (" + std::to_string(values) + " values of " +
           std::to_string(each) + " bytes)");
    if (total_in > src.left_bound())
      fail("claims " + std::to_string(total_in) + " compressed bytes but the file has only " +
           std::to_string(src.left_bound()) + " left");
    // Every block within deflate's ratio before the output is allocated: the
    // output is then bounded by the file's size.
    for (size_t b = 0; b < sizes.size(); ++b) {
      const uint64_t out = b + 1 == sizes.size() && last_size ? last_size : block_size;
      if (out > inflate_bound(sizes[b]))
        fail("block " + std::to_string(b) + " claims " + std::to_string(out) + " bytes from " +
             std::to_string(sizes[b]) + " compressed ones, more than zlib can give");
    }
    // The output, and base64's decoded input, checked against the memory
    // left before either is allocated; inflation then writes only into the
    // output and stops at its end.
    reserve(saturating_add(want, src.decodes() ? total_in : 0), values);
    const unsigned char* in = src.take(size_t(total_in), scratch);
    if (!in) fail(src.problem());
    storage_.resize(size_t(want));
    uint64_t in_at = 0, out_at = 0;
    for (size_t b = 0; b < sizes.size(); ++b) {
      const uint64_t out = b + 1 == sizes.size() && last_size ? last_size : block_size;
      const std::string problem =
          inflate_block(in + in_at, size_t(sizes[b]), storage_.data() + out_at, size_t(out));
      if (!problem.empty()) fail("compressed block " + std::to_string(b) + ": " + problem);
      in_at += sizes[b];
      out_at += out;
    }
    data_ = storage_.data();
  }
  if (enc.big_endian && each > 1) {
    if (data_ != storage_.data()) {
      reserve(want, values);
      storage_.assign(data_, data_ + want);
      data_ = storage_.data();
    }
    for (size_t i = 0; i < count_; ++i)
      std::reverse(storage_.data() + i * each, storage_.data() + (i + 1) * each);
  }
}

double VtuArray::real(size_t i) const {
  switch (type_) {
    case VtuType::Float32:
      return double(at<float>(i));
    case VtuType::Float64:
      return at<double>(i);
    default:
      return double(integer(i));
  }
}

int64_t VtuArray::integer(size_t i) const {
  switch (type_) {
    case VtuType::Int8:
      return at<int8_t>(i);
    case VtuType::UInt8:
      return at<uint8_t>(i);
    case VtuType::Int16:
      return at<int16_t>(i);
    case VtuType::UInt16:
      return at<uint16_t>(i);
    case VtuType::Int32:
      return at<int32_t>(i);
    case VtuType::UInt32:
      return at<uint32_t>(i);
    case VtuType::Int64:
      return at<int64_t>(i);
    case VtuType::UInt64: {
      const uint64_t v = at<uint64_t>(i);
      if (v > uint64_t(std::numeric_limits<int64_t>::max()))
        fail_value(i, "value " + std::to_string(v) + " is too large");
      return int64_t(v);
    }
    default:
      fail("must have an integer type");
  }
}

void VtuArray::reserve(uint64_t bytes, uint64_t values) const {
  check_allocation(path_,
                   "decoding DataArray '" + name_ + "' (line " + std::to_string(line_) + ", " +
                       std::to_string(values) + " values)",
                   bytes);
}

void VtuArray::fail(const std::string& problem) const {
  throw InputError(text::printable(path_ + ": line " + std::to_string(line_) + ": DataArray '" +
                                   name_ + "': " + problem));
}

void VtuArray::fail_value(size_t i, const std::string& problem) const {
  if (text_.data() == nullptr) fail("value " + std::to_string(i) + ": " + problem);
  // ascii: the line of value i, counted again (only on the way out).
  int64_t line = text_line_;
  size_t pos = 0;
  for (size_t k = 0;; ++k) {
    while (pos < text_.size() && is_space(text_[pos])) line += text_[pos++] == '\n';
    if (k == i || pos >= text_.size()) break;
    while (pos < text_.size() && !is_space(text_[pos])) ++pos;
  }
  throw InputError(text::printable(path_ + ": line " + std::to_string(line) + ": DataArray '" +
                                   name_ + "': " + problem));
}

}  // namespace pray
