// host/util/wire.h — little-endian byte writing and bounds-checked
// reading for the cluster's messages (plans, sub-images, results).  The
// layout never depends on the host; a short or malformed message throws
// std::runtime_error instead of reading past its end.
#pragma once

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace pray::wire {

class Writer {
 public:
  explicit Writer(std::vector<uint8_t>& out) : out_(out) {}
  void u8(uint8_t v) { out_.push_back(v); }
  void u16(uint16_t v) {
    out_.push_back(uint8_t(v));
    out_.push_back(uint8_t(v >> 8));
  }
  void u32(uint32_t v) {
    for (int k = 0; k < 4; ++k) out_.push_back(uint8_t(v >> (8 * k)));
  }
  void u64(uint64_t v) {
    for (int k = 0; k < 8; ++k) out_.push_back(uint8_t(v >> (8 * k)));
  }
  void i32(int32_t v) { u32(uint32_t(v)); }
  void i64(int64_t v) { u64(uint64_t(v)); }
  void f32(float f) {
    uint32_t v;
    std::memcpy(&v, &f, 4);
    u32(v);
  }
  void f64(double f) {
    uint64_t v;
    std::memcpy(&v, &f, 8);
    u64(v);
  }
  void str(const std::string& s) {
    u32(uint32_t(s.size()));
    out_.insert(out_.end(), s.begin(), s.end());
  }
  // An array of numbers: its count, then the values as the host holds
  // them, which is little-endian (checked: the layout stays the host's own).
  template <typename T>
  void array(const std::vector<T>& v) {
    static_assert(std::is_arithmetic_v<T> && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__);
    u64(v.size());
    const size_t at = out_.size();
    out_.resize(at + v.size() * sizeof(T));
    if (!v.empty()) std::memcpy(out_.data() + at, v.data(), v.size() * sizeof(T));
  }
  size_t size() const { return out_.size(); }
  std::vector<uint8_t>& bytes() { return out_; }

 private:
  std::vector<uint8_t>& out_;
};

class Reader {
 public:
  Reader(const uint8_t* data, size_t size, const char* what) : p_(data), n_(size), what_(what) {}
  uint8_t u8() { return *take(1); }
  uint16_t u16() {
    const uint8_t* p = take(2);
    return uint16_t(p[0] | p[1] << 8);
  }
  uint32_t u32() {
    const uint8_t* p = take(4);
    return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
  }
  uint64_t u64() {
    const uint64_t lo = u32();
    return lo | uint64_t(u32()) << 32;
  }
  int32_t i32() { return int32_t(u32()); }
  int64_t i64() { return int64_t(u64()); }
  float f32() {
    const uint32_t v = u32();
    float f;
    std::memcpy(&f, &v, 4);
    return f;
  }
  double f64() {
    const uint64_t v = u64();
    double f;
    std::memcpy(&f, &v, 8);
    return f;
  }
  std::string str() {
    const uint32_t n = u32();
    const uint8_t* p = take(n);
    return std::string(reinterpret_cast<const char*>(p), n);
  }
  // What Writer::array wrote; a count the rest cannot hold is refused
  // before anything is allocated.
  template <typename T>
  std::vector<T> array() {
    static_assert(std::is_arithmetic_v<T> && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__);
    const uint64_t n = u64();
    if (n > left() / sizeof(T)) fail("count past the end");
    std::vector<T> v(static_cast<size_t>(n));
    if (n) std::memcpy(v.data(), take(size_t(n) * sizeof(T)), size_t(n) * sizeof(T));
    return v;
  }
  // A count of records of at least `record_bytes` each: refused when the rest
  // of the message could not hold them (no allocation from a bad count).
  uint32_t count(size_t record_bytes) {
    const uint32_t n = u32();
    if (record_bytes > 0 && uint64_t(n) * record_bytes > left()) fail("count past the end");
    return n;
  }
  const uint8_t* take(size_t k) {
    if (k > n_ - at_) fail("message too short");
    const uint8_t* p = p_ + at_;
    at_ += k;
    return p;
  }
  size_t left() const { return n_ - at_; }
  size_t offset() const { return at_; }
  [[noreturn]] void fail(const std::string& why) const {
    throw std::runtime_error(std::string("bad ") + what_ + ": " + why + " at byte " +
                             std::to_string(at_));
  }

 private:
  const uint8_t* p_;
  size_t n_, at_ = 0;
  const char* what_;
};

}  // namespace pray::wire
