// host/mesh/vtu_array.h — one DataArray of a VTK XML file, decoded into its
// values, in every layout vtkXMLWriter writes: format="ascii" (text),
// "binary" (base64 in the element) and "appended" (in the file's
// AppendedData, raw bytes or base64), each binary form with a UInt32 or
// UInt64 header and with or without vtkZLibDataCompressor blocks, in either
// byte order.
//
// Owns: the file-wide encoding (VtuEncoding, from the VTKFile element and
// AppendedData), the value types (Int8 .. Float64), the headers and blocks
// with every size they claim checked against the bytes that can back it
// before anything is allocated (a compressed block cannot expand beyond
// deflate's ratio) and every buffer checked against the memory left
// (check_allocation), and typed access to the values.  Errors are InputErrors
// "<path>: line <n>: DataArray '<name>': <problem>".  Knows nothing of
// meshes: which array means what is load_vtu.cpp's.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "util/xml_document.h"

namespace pray {

enum class VtuType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32, Float64 };

// How the arrays of one file are stored (attributes of VTKFile, AppendedData).
struct VtuEncoding {
  std::string path;         // for messages
  std::string_view bytes;   // the whole file
  bool big_endian = false;  // byte_order="BigEndian"
  size_t header_bytes = 4;  // header_type UInt32 (VTK's default) or UInt64
  bool compressed = false;  // compressor="vtkZLibDataCompressor"
  // AppendedData: where its data starts (after the '_'), and how.
  bool has_appended = false;
  bool appended_base64 = false;
  size_t appended_begin = 0;

  // Reads VTKFile's attributes and finds the appended data (doc was parsed
  // up to the start of AppendedData).  Throws on a compressor or header
  // type pray does not read.
  static VtuEncoding of(const std::string& path, std::string_view bytes, const xml::Document& doc);
};

// The values of one DataArray, in their file type (host byte order).
class VtuArray {
 public:
  // Decodes `e` expecting exactly `values` values (tuples x components, as
  // the piece's counts say).
  VtuArray(const VtuEncoding& enc, const xml::Document& doc, const xml::Element& e,
           uint64_t values);
  // Not copied: the values may point into the object's own storage.
  VtuArray(const VtuArray&) = delete;
  VtuArray& operator=(const VtuArray&) = delete;

  VtuType type() const { return type_; }
  bool is_real() const { return type_ == VtuType::Float32 || type_ == VtuType::Float64; }
  size_t size() const { return count_; }
  const std::string& name() const { return name_; }

  // Value i as a double / as an integer (reals: only when is_real() is false).
  double real(size_t i) const;
  int64_t integer(size_t i) const;

  // Calls fn(i, value) for every value, with value in its own C++ type (the
  // type switch once per array, not per value).
  template <class Fn>
  void for_each(Fn&& fn) const;

  // Throws "<path>: line <n>: DataArray '<name>': <problem>" (the element's
  // line, or the line of value i in an ascii array).
  [[noreturn]] void fail(const std::string& problem) const;
  [[noreturn]] void fail_value(size_t i, const std::string& problem) const;

 private:
  template <class T>
  T at(size_t i) const {
    T v;
    std::memcpy(&v, data_ + i * sizeof(T), sizeof(T));
    return v;
  }
  // check_allocation of `bytes` about to be allocated for the values.
  void reserve(uint64_t bytes, uint64_t values) const;
  void read_ascii(uint64_t values);
  void read_binary(const VtuEncoding& enc, const xml::Element& e, std::string_view inline_text,
                   uint64_t values);

  std::string path_, name_;
  int64_t line_ = 0;
  VtuType type_ = VtuType::Float32;
  size_t count_ = 0;
  std::vector<unsigned char> storage_;   // decoded bytes (or ascii values)
  const unsigned char* data_ = nullptr;  // storage_ or, raw and uncompressed, the file
  std::string joined_text_;  // the element's text around child elements, when it has some
  std::string_view text_;    // ascii: the values' text (for the line of a value in messages)
  int64_t text_line_ = 0;    // the line it starts on
};

template <class Fn>
void VtuArray::for_each(Fn&& fn) const {
  const auto run = [&](auto zero) {
    using T = decltype(zero);
    for (size_t i = 0; i < count_; ++i) fn(i, at<T>(i));
  };
  switch (type_) {
    case VtuType::Int8:
      return run(int8_t{});
    case VtuType::UInt8:
      return run(uint8_t{});
    case VtuType::Int16:
      return run(int16_t{});
    case VtuType::UInt16:
      return run(uint16_t{});
    case VtuType::Int32:
      return run(int32_t{});
    case VtuType::UInt32:
      return run(uint32_t{});
    case VtuType::Int64:
      return run(int64_t{});
    case VtuType::UInt64:
      return run(uint64_t{});
    case VtuType::Float32:
      return run(float{});
    case VtuType::Float64:
      return run(double{});
  }
}

// The DataArray's type attribute as a VtuType; false for a type that holds
// no numbers (String) or that VTK does not define.
bool parse_vtu_type(std::string_view name, VtuType& type);

}  // namespace pray
