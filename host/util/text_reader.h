// host/util/text_reader.h — input files read as text: the whole file in
// memory, read as lines, whitespace-separated tokens or raw bytes, with the
// position kept for one-line error messages (the mesh loaders, transfer
// function files).
//
// Owns: reading a file in one go, full-token number parsing (no atof), the
// "<path>: line <n>: <problem>" message format, and the checks that keep a
// header's claimed counts from driving allocations the file cannot back.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace pray::text {

// The file's bytes, read in one go.  Throws InputError "<path>: cannot open: ...",
// or "<path>: <n> bytes, more than <max_bytes> ..." for a larger file (sized
// before anything is allocated for it).
std::string read_whole_file(const std::string& path, uint64_t max_bytes = UINT64_MAX);

// Whole-token parsers: false unless all of `token` is one number.  Integers
// are decimal with an optional sign; reals accept what std::from_chars does
// (including "nan" and "inf") plus a leading '+'.
bool parse_integer(std::string_view token, int64_t& value);
bool parse_real(std::string_view token, double& value);

// Why `value` cannot be stored as a finite float ("NaN coordinate",
// "infinite scalar", ...), or "" when it can.
std::string float_problem(double value, const char* what);
// A double for messages, 9 significant digits ("1e+300", "0.5").
std::string format_real(double value);
// "vertex index 99 out of range [0, 40)", or "" when first <= id < first + count.
std::string index_problem(int64_t id, int64_t first, int64_t count);

bool equals_ignore_case(std::string_view a, std::string_view b);

// `text` with control bytes (and DEL) written as \xNN: an error line that
// quotes a hostile file stays one line and cannot drive the terminal.  The
// C1 controls (U+0080..U+009F: CSI, OSC, ... which terminals obey in UTF-8
// as C2 9B, C2 9D) and bytes that are not UTF-8 (a lone 0x9B is CSI to an
// 8-bit terminal) are written as \xNN per byte too; other UTF-8 passes.
std::string printable(std::string_view text);

// `text` as valid UTF-8: sequences that are not UTF-8 are written as \xNN
// per byte, the rest is kept (control characters too).  JSON strings must be
// UTF-8: a VTK array name or a path with a byte 0xFF made the JSON writer
// throw instead of writing stats.json or `pray info`.
std::string valid_utf8(std::string_view text);

// The length of the UTF-8 sequence at text[at] (1..4) and its code point,
// or 0 when the bytes there are not one (overlong, a surrogate, past
// U+10FFFF, cut off).
size_t utf8_sequence(std::string_view text, size_t at, uint32_t& code_point);

// The file name's extension in lower case, with its dot (".vtk"), or "".
std::string lower_extension(const std::string& path);

// Splits a line into whitespace-separated tokens.  Returns how many tokens
// the line has (which may exceed `max`; only the first `max` are stored).
size_t split_tokens(std::string_view line, std::string_view* out, size_t max);

// A cursor over a file's bytes.  Positions are reported as line numbers
// until the first binary read, and as byte offsets after it (line numbers
// are meaningless once binary data has been passed).
class TextReader {
 public:
  // `hash_comments`: '#' starts a comment that runs to the end of the line.
  TextReader(std::string path, std::string_view data, bool hash_comments);

  const std::string& path() const { return path_; }
  size_t bytes_left() const { return data_.size() - pos_; }
  bool at_end() const { return pos_ >= data_.size(); }

  // The next line with anything but whitespace and comments on it, trimmed
  // (it may be the rest of a line whose start was read as tokens).  False at
  // the end of the file.
  bool next_data_line(std::string_view& line);
  // The next data line split into tokens (see split_tokens); false at the end.
  bool next_record(std::string_view* tokens, size_t max, size_t& count);
  // The rest of the current line as is (the newline is consumed, not
  // returned); false at the end of the file.
  bool next_raw_line(std::string_view& line);
  // The next whitespace-separated token; empty at the end of the file.
  std::string_view next_token();
  // Exactly n bytes, or nullptr when fewer are left (nothing is consumed).
  const unsigned char* take_bytes(size_t n);

  // Token conversions that fail at the current location: "<what> is not a
  // number: 'abc'", "<what> is not an integer: '1.5'", "NaN <what>", ...
  double real(std::string_view token, const char* what) const;
  int64_t integer(std::string_view token, const char* what) const;
  int64_t count(std::string_view token, const char* what) const;  // >= 0
  float finite_float(std::string_view token, const char* what) const;

  // Where the last line or token started: "line 12" or "byte 3400".
  std::string location() const;
  int64_t line() const { return item_line_; }

  // A saved position, for looking ahead.
  struct Mark {
    size_t pos;
    int64_t line;
    size_t item_pos;
    int64_t item_line;
  };
  Mark mark() const { return {pos_, line_, item_pos_, item_line_}; }
  void reset(const Mark& m);

  // Throws InputError "<path>: <location>: <problem>".
  [[noreturn]] void fail(const std::string& problem) const;
  // fail("truncated: expected <expected> <noun>, found <found>").
  [[noreturn]] void fail_truncated(uint64_t expected, uint64_t found,
                                   const std::string& noun) const;
  // Refuse a header's count before allocating for it: throws "<who> claims
  // <count> <noun> but the file has only <n> bytes left" unless `count`
  // records of `numbers_each` text numbers (at least 2 bytes each, but the
  // last) or of `bytes_each` binary bytes fit in what is left.
  void check_text_claim(const std::string& who, uint64_t count, uint64_t numbers_each,
                        const std::string& noun) const;
  void check_binary_claim(const std::string& who, uint64_t count, uint64_t bytes_each,
                          const std::string& noun) const;

 private:
  void check_claim(const std::string& who, uint64_t count, uint64_t bytes_each, uint64_t slack,
                   const std::string& noun) const;
  bool is_comment_start(char c) const { return hash_comments_ && c == '#'; }

  std::string path_;
  std::string_view data_;
  bool hash_comments_;
  bool binary_seen_ = false;
  size_t pos_ = 0;
  int64_t line_ = 1;       // line number at pos_
  size_t item_pos_ = 0;    // start of the last line or token returned
  int64_t item_line_ = 1;  // its line number
};

}  // namespace pray::text
