#include "util/text_reader.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>

#include "util/error.h"

namespace pray::text {
namespace {

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}

std::string_view trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && is_space(s[b])) ++b;
  while (e > b && is_space(s[e - 1])) --e;
  return s.substr(b, e - b);
}

// Closes a file descriptor on every way out of read_whole_file.
struct FdCloser {
  int fd;
  ~FdCloser() { ::close(fd); }
};

}  // namespace

std::string read_whole_file(const std::string& path, uint64_t max_bytes) {
  // O_NONBLOCK: opening a FIFO must not wait for a writer (it is refused below).
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) throw InputError(path + ": cannot open: " + std::strerror(errno));
  FdCloser closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw InputError(path + ": cannot stat: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw InputError(path + ": not a regular file");
  if (uint64_t(st.st_size) > max_bytes)
    throw InputError(path + ": " + std::to_string(st.st_size) + " bytes, more than the " +
                     std::to_string(max_bytes) + " such a file can need");
  std::string bytes(static_cast<size_t>(st.st_size), '\0');
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t got = ::read(fd, bytes.data() + done, bytes.size() - done);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) throw InputError(path + ": cannot read: " + std::strerror(errno));
    if (got == 0) break;  // the file shrank while we read it
    done += static_cast<size_t>(got);
  }
  bytes.resize(done);
  return bytes;
}

bool parse_integer(std::string_view token, int64_t& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty() || token.front() == '+') return false;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  return ec == std::errc() && end == token.data() + token.size();
}

bool parse_real(std::string_view token, double& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty() || token.front() == '+') return false;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  return ec == std::errc() && end == token.data() + token.size();
}

std::string float_problem(double value, const char* what) {
  if (std::isnan(value)) return std::string("NaN ") + what;
  if (std::isinf(value)) return std::string("infinite ") + what;
  if (std::fabs(value) > double(std::numeric_limits<float>::max()))
    return std::string(what) + " " + format_real(value) + " is out of float range";
  return "";
}

std::string format_real(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", value);
  return text;
}

std::string index_problem(int64_t id, int64_t first, int64_t count) {
  if (id >= first && id - first < count) return "";
  return "vertex index " + std::to_string(id) + " out of range [" + std::to_string(first) + ", " +
         std::to_string(first + count) + ")";
}

bool equals_ignore_case(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    const auto lower = [](char c) { return c >= 'A' && c <= 'Z' ? char(c - 'A' + 'a') : c; };
    if (lower(a[i]) != lower(b[i])) return false;
  }
  return true;
}

size_t utf8_sequence(std::string_view text, size_t at, uint32_t& cp) {
  const auto byte = [&](size_t i) { return static_cast<unsigned char>(text[i]); };
  const unsigned char b0 = byte(at);
  if (b0 < 0x80) {
    cp = b0;
    return 1;
  }
  size_t n = 0;
  uint32_t lo = 0;  // smallest code point of that length (no overlong forms)
  if (b0 >= 0xc2 && b0 <= 0xdf) {
    n = 2, lo = 0x80, cp = b0 & 0x1fu;
  } else if (b0 >= 0xe0 && b0 <= 0xef) {
    n = 3, lo = 0x800, cp = b0 & 0x0fu;
  } else if (b0 >= 0xf0 && b0 <= 0xf4) {
    n = 4, lo = 0x10000, cp = b0 & 0x07u;
  } else {
    return 0;
  }
  if (text.size() - at < n) return 0;
  for (size_t k = 1; k < n; ++k) {
    const unsigned char b = byte(at + k);
    if ((b & 0xc0) != 0x80) return 0;
    cp = cp << 6 | (b & 0x3fu);
  }
  if (cp < lo || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return 0;
  return n;
}

namespace {

void append_hex(std::string& out, unsigned char u) {
  char hex[5];
  std::snprintf(hex, sizeof hex, "\\x%02x", u);
  out += hex;
}

}  // namespace

std::string printable(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size();) {
    uint32_t cp = 0;
    const size_t n = utf8_sequence(text, i, cp);
    const bool control = cp < 0x20 || cp == 0x7f || (cp >= 0x80 && cp <= 0x9f);
    if (n > 0 && !control) {
      out.append(text.substr(i, n));
      i += n;
    } else {
      for (size_t k = 0; k < std::max<size_t>(n, 1); ++k)
        append_hex(out, static_cast<unsigned char>(text[i + k]));
      i += std::max<size_t>(n, 1);
    }
  }
  return out;
}

std::string valid_utf8(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size();) {
    uint32_t cp = 0;
    const size_t n = utf8_sequence(text, i, cp);
    if (n > 0) {
      out.append(text.substr(i, n));
      i += n;
    } else {
      append_hex(out, static_cast<unsigned char>(text[i++]));
    }
  }
  return out;
}

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext)
    if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
  return ext;
}

size_t split_tokens(std::string_view line, std::string_view* out, size_t max) {
  size_t count = 0, i = 0;
  while (true) {
    while (i < line.size() && is_space(line[i])) ++i;
    if (i == line.size()) return count;
    const size_t start = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (count < max) out[count] = line.substr(start, i - start);
    ++count;
  }
}

TextReader::TextReader(std::string path, std::string_view data, bool hash_comments)
    : path_(std::move(path)), data_(data), hash_comments_(hash_comments) {}

bool TextReader::next_raw_line(std::string_view& line) {
  if (at_end()) return false;
  item_pos_ = pos_;
  item_line_ = line_;
  const void* nl = std::memchr(data_.data() + pos_, '\n', data_.size() - pos_);
  const size_t end = nl ? size_t(static_cast<const char*>(nl) - data_.data()) : data_.size();
  line = data_.substr(pos_, end - pos_);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  pos_ = nl ? end + 1 : end;
  if (nl) ++line_;
  return true;
}

bool TextReader::next_data_line(std::string_view& line) {
  std::string_view raw;
  while (next_raw_line(raw)) {
    if (hash_comments_) raw = raw.substr(0, raw.find('#'));
    line = trim(raw);
    if (!line.empty()) return true;
  }
  return false;
}

bool TextReader::next_record(std::string_view* tokens, size_t max, size_t& count) {
  std::string_view line;
  if (!next_data_line(line)) return false;
  count = split_tokens(line, tokens, max);
  return true;
}

std::string_view TextReader::next_token() {
  while (pos_ < data_.size()) {
    const char c = data_[pos_];
    if (c == '\n') {
      ++line_;
      ++pos_;
    } else if (is_space(c)) {
      ++pos_;
    } else if (is_comment_start(c)) {
      const void* nl = std::memchr(data_.data() + pos_, '\n', data_.size() - pos_);
      pos_ = nl ? size_t(static_cast<const char*>(nl) - data_.data()) : data_.size();
    } else {
      break;
    }
  }
  item_pos_ = pos_;
  item_line_ = line_;
  const size_t start = pos_;
  while (pos_ < data_.size() && !is_space(data_[pos_]) && !is_comment_start(data_[pos_])) ++pos_;
  return data_.substr(start, pos_ - start);
}

const unsigned char* TextReader::take_bytes(size_t n) {
  if (n > bytes_left()) return nullptr;
  binary_seen_ = true;
  item_pos_ = pos_;
  const auto* p = reinterpret_cast<const unsigned char*>(data_.data() + pos_);
  pos_ += n;
  return p;
}

double TextReader::real(std::string_view token, const char* what) const {
  double value = 0;
  if (!parse_real(token, value))
    fail(std::string(what) + " is not a number: '" + std::string(token) + "'");
  return value;
}

int64_t TextReader::integer(std::string_view token, const char* what) const {
  int64_t value = 0;
  if (!parse_integer(token, value))
    fail(std::string(what) + " is not an integer: '" + std::string(token) + "'");
  return value;
}

int64_t TextReader::count(std::string_view token, const char* what) const {
  const int64_t value = integer(token, what);
  if (value < 0) fail(std::string(what) + " is negative: " + std::to_string(value));
  return value;
}

float TextReader::finite_float(std::string_view token, const char* what) const {
  const double value = real(token, what);
  const std::string problem = float_problem(value, what);
  if (!problem.empty()) fail(problem);
  return static_cast<float>(value);
}

std::string TextReader::location() const {
  return binary_seen_ ? "byte " + std::to_string(item_pos_) : "line " + std::to_string(item_line_);
}

void TextReader::reset(const Mark& m) {
  pos_ = m.pos;
  line_ = m.line;
  item_pos_ = m.item_pos;
  item_line_ = m.item_line;
}

void TextReader::fail(const std::string& problem) const {
  throw InputError(printable(path_ + ": " + location() + ": " + problem));
}

void TextReader::fail_truncated(uint64_t expected, uint64_t found, const std::string& noun) const {
  fail("truncated: expected " + std::to_string(expected) + " " + noun + ", found " +
       std::to_string(found));
}

void TextReader::check_claim(const std::string& who, uint64_t count, uint64_t bytes_each,
                             uint64_t slack, const std::string& noun) const {
  const uint64_t left = bytes_left();
  if (bytes_each != 0 && count > (left + slack) / bytes_each)
    fail(who + " claims " + std::to_string(count) + " " + noun + " but the file has only " +
         std::to_string(left) + " bytes left");
}

// n text numbers need 2n - 1 bytes: a digit each, a separator between them.
void TextReader::check_text_claim(const std::string& who, uint64_t count, uint64_t numbers_each,
                                  const std::string& noun) const {
  check_claim(who, count, 2 * numbers_each, 1, noun);
}

void TextReader::check_binary_claim(const std::string& who, uint64_t count, uint64_t bytes_each,
                                    const std::string& noun) const {
  check_claim(who, count, bytes_each, 0, noun);
}

}  // namespace pray::text
