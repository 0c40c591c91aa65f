#include "util/base64.h"

namespace pray {
namespace {

// The value of a base64 digit, -1 for padding, -2 for whitespace, -3 else.
int digit(unsigned char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  if (c == '=') return -1;
  if (c == ' ' || c == '\n' || c == '\r' || c == '\t') return -2;
  return -3;
}

}  // namespace

bool Base64Reader::next_group() {
  int d[4];
  int got = 0;
  while (got < 4) {
    if (pos_ >= text_.size()) {
      if (got != 0) problem_ = "base64 text ends inside a group of 4 characters";
      return false;
    }
    const unsigned char c = static_cast<unsigned char>(text_[pos_++]);
    const int v = digit(c);
    if (v == -2) continue;
    if (v == -3) {
      problem_ = "character " + std::to_string(int(c)) + " is not base64";
      return false;
    }
    d[got++] = v;
  }
  // Padding may only end a group: "xx==" holds 1 byte, "xxx=" 2.
  if (d[0] < 0 || d[1] < 0 || (d[2] < 0 && d[3] >= 0)) {
    problem_ = "misplaced base64 padding '='";
    return false;
  }
  const uint32_t bits = (uint32_t(d[0]) << 18) | (uint32_t(d[1]) << 12) |
                        (uint32_t(d[2] < 0 ? 0 : d[2]) << 6) | uint32_t(d[3] < 0 ? 0 : d[3]);
  pending_[0] = static_cast<unsigned char>(bits >> 16);
  pending_[1] = static_cast<unsigned char>(bits >> 8);
  pending_[2] = static_cast<unsigned char>(bits);
  pending_begin_ = 0;
  pending_end_ = d[2] < 0 ? 1 : (d[3] < 0 ? 2 : 3);
  return true;
}

bool Base64Reader::read(size_t n, std::vector<unsigned char>& out) {
  while (n > 0) {
    if (pending_begin_ == pending_end_) {
      // The common case, 4 plain characters at a time, without the checks
      // of next_group (it takes over at whitespace, padding and errors).
      while (n >= 3 && pos_ + 4 <= text_.size()) {
        const auto* p = reinterpret_cast<const unsigned char*>(text_.data() + pos_);
        const int a = digit(p[0]), b = digit(p[1]), c = digit(p[2]), e = digit(p[3]);
        if ((a | b | c | e) < 0) break;
        const uint32_t bits =
            (uint32_t(a) << 18) | (uint32_t(b) << 12) | (uint32_t(c) << 6) | uint32_t(e);
        out.push_back(static_cast<unsigned char>(bits >> 16));
        out.push_back(static_cast<unsigned char>(bits >> 8));
        out.push_back(static_cast<unsigned char>(bits));
        pos_ += 4;
        n -= 3;
      }
      if (n == 0) break;
      if (!next_group()) {
        if (problem_.empty()) problem_ = "base64 text ends early";
        return false;
      }
    }
    while (n > 0 && pending_begin_ < pending_end_) {
      out.push_back(pending_[pending_begin_++]);
      --n;
    }
  }
  return true;
}

}  // namespace pray
