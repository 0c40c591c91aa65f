// host/util/base64.h — base64 text (RFC 4648) into bytes, as VTK XML files
// hold their binary arrays.
//
// Owns: decoding one stream of base64 text that may be several encodings
// written back to back (VTK encodes an array's header and its data apart, so
// padding '=' can stand in the middle of the text), with whitespace ignored.
// Knows nothing of what the bytes mean.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace pray {

// Reads bytes out of base64 text in order, decoding only what is asked for.
class Base64Reader {
 public:
  explicit Base64Reader(std::string_view text) : text_(text) {}

  // Appends the next n decoded bytes to out.  False (out unchanged beyond
  // what was decoded) when the text ends first or holds a character that is
  // not base64; problem() then says which.
  bool read(size_t n, std::vector<unsigned char>& out);
  // At most how many bytes the text left could still hold (3 per 4 characters).
  uint64_t bytes_left_bound() const { return (uint64_t(text_.size() - pos_) / 4 + 1) * 3; }
  // Characters consumed so far.
  size_t position() const { return pos_; }
  const std::string& problem() const { return problem_; }

 private:
  // Decodes the next group of 4 characters into pending_; false at the end
  // or on a bad character.
  bool next_group();

  std::string_view text_;
  size_t pos_ = 0;
  unsigned char pending_[3] = {0, 0, 0};
  size_t pending_begin_ = 0, pending_end_ = 0;
  std::string problem_;
};

}  // namespace pray
