// Little-endian fixed-width fields, the one byte order of every .gbsp lump (the container, the
// entity, visibility and models lumps): a writer that appends fields to a byte vector or to
// any output with append(data, size), a bounds-checked reader over a span that reports a read
// past the end as a status instead of reading it, and the string table the container and the
// entity lump lay out their strings from.
#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "gbsp/geom/vec.h"

namespace gbsp {

// Appends fields to an `Output`, a type with `void append(const uint8_t* data, size_t size)`.
template <typename Output>
class BasicByteWriter {
 public:
  template <typename... Args>
  explicit BasicByteWriter(Args&&... args) : output_(std::forward<Args>(args)...) {}

  void u8(uint8_t v) { output_.append(&v, 1); }
  void u32(uint32_t v) { put<4>(v); }
  void i32(int32_t v) { put<4>(static_cast<uint32_t>(v)); }
  void u64(uint64_t v) { put<8>(v); }
  // The double's bits as they are (-0.0 stays -0.0).
  void f64(double v) { put<8>(std::bit_cast<uint64_t>(v)); }
  // -0.0 written as +0.0: the two compare equal, so equal trees give equal bytes.
  void f64Canonical(double v) { f64(v == 0.0 ? 0.0 : v); }
  void vec3Canonical(const Vec3& v) {
    f64Canonical(v.x);
    f64Canonical(v.y);
    f64Canonical(v.z);
  }
  void bytes(std::span<const uint8_t> data) {
    if (!data.empty()) output_.append(data.data(), data.size());
  }
  // The characters alone, no length and no terminator.
  void chars(std::string_view text) { bytes({reinterpret_cast<const uint8_t*>(text.data()), text.size()}); }
  void zeros(size_t count) {
    static constexpr uint8_t kZeros[64] = {};
    for (; count > sizeof kZeros; count -= sizeof kZeros) output_.append(kZeros, sizeof kZeros);
    output_.append(kZeros, count);
  }

  Output& output() { return output_; }
  const Output& output() const { return output_; }

 private:
  template <size_t N, typename T>
  void put(T v) {
    uint8_t b[N];
    for (size_t i = 0; i < N; ++i) b[i] = static_cast<uint8_t>(v >> (8 * i));
    output_.append(b, N);
  }

  Output output_;
};

struct ByteVectorOutput {
  std::vector<uint8_t> bytes;
  void append(const uint8_t* data, size_t size) { bytes.insert(bytes.end(), data, data + size); }
};

// A writer into a byte vector it owns.
class ByteWriter : public BasicByteWriter<ByteVectorOutput> {
 public:
  std::vector<uint8_t>& buffer() { return output().bytes; }
  const std::vector<uint8_t>& buffer() const { return output().bytes; }
  size_t size() const { return output().bytes.size(); }
  std::vector<uint8_t> take() { return std::move(output().bytes); }
};

// Reads fields in order from a span. A read that would run past the end reads nothing,
// returns zero and marks the reader failed; every later read fails too, so a decoder may read
// a whole record and check ok() once. error() says where the first short read was.
class ByteReader {
 public:
  explicit ByteReader(std::span<const uint8_t> bytes, size_t offset = 0) : bytes_(bytes), size_(bytes.size()) {
    if (offset > bytes.size()) {
      fail(0);
    } else {
      offset_ = offset;
    }
  }

  uint8_t u8() { return get<uint8_t, 1>(); }
  uint32_t u32() { return get<uint32_t, 4>(); }
  int32_t i32() { return static_cast<int32_t>(u32()); }
  uint64_t u64() { return get<uint64_t, 8>(); }
  double f64() { return std::bit_cast<double>(u64()); }
  Vec3 vec3() {
    const double x = f64(), y = f64();
    return {x, y, f64()};
  }
  // The next `count` bytes (empty, and the reader failed, when fewer are left).
  std::span<const uint8_t> bytes(size_t count) {
    if (count > bytes_.size() - offset_) {
      fail(count);
      return {};
    }
    offset_ += count;
    return bytes_.subspan(offset_ - count, count);
  }
  void skip(size_t count) { bytes(count); }
  // Continues at `offset` (failed when past the end).
  void seek(size_t offset) {
    if (!ok()) return;
    if (offset > bytes_.size()) {
      fail(0);
      return;
    }
    offset_ = offset;
  }

  bool ok() const { return failedAt_ == kNotFailed; }
  // Where the next read starts (after a failure: where the short read was).
  size_t offset() const { return offset_; }
  // Bytes left to read (none after a failure).
  size_t remaining() const { return bytes_.size() - offset_; }
  size_t size() const { return size_; }
  // "truncated at offset N (a read of K bytes, M left)" after a short read, else empty.
  std::string error() const {
    if (ok()) return {};
    return "truncated at offset " + std::to_string(failedAt_) + " (a read of " + std::to_string(failedSize_) +
           " bytes, " + std::to_string(size_ - std::min(failedAt_, size_)) + " left)";
  }

 private:
  static constexpr size_t kNotFailed = ~size_t(0);
  // The first failure is kept; the span then ends where reading stopped, so every later read
  // fails by the one bounds check each read makes.
  void fail(size_t count) {
    if (!ok()) return;
    failedAt_ = offset_;
    failedSize_ = count;
    bytes_ = bytes_.first(std::min(offset_, bytes_.size()));
  }
  template <typename T, size_t N>
  T get() {
    if (N > bytes_.size() - offset_) [[unlikely]] {
      fail(N);
      return 0;
    }
    const uint8_t* p = bytes_.data() + offset_;
    offset_ += N;
    T v = 0;
    if constexpr (std::endian::native == std::endian::little) {
      std::memcpy(&v, p, N);
    } else {
      for (size_t i = 0; i < N; ++i) v |= T(p[i]) << (8 * i);
    }
    return v;
  }

  std::span<const uint8_t> bytes_;
  size_t size_ = 0;
  size_t offset_ = 0;
  size_t failedAt_ = kNotFailed;
  size_t failedSize_ = 0;
};

// Strings stored once each, numbered in the order they are first added. The container's
// string lump lays them out each followed by a NUL and refers to one by its byte offset; the
// entity lump lays them out bare behind a table of offsets and refers to one by its number.
class StringTable {
 public:
  // The string's number (the same for the same text).
  uint32_t intern(std::string_view text) {
    auto [it, added] = index_.try_emplace(std::string(text), static_cast<uint32_t>(strings_.size()));
    if (added) {
      starts_.push_back(bareBytes_);
      bareBytes_ += static_cast<uint32_t>(text.size());
      strings_.emplace_back(text);
    }
    return it->second;
  }
  const std::vector<std::string>& strings() const { return strings_; }
  size_t size() const { return strings_.size(); }

  // Where string `index` starts when the strings are laid out one after another, each
  // followed by a NUL when `terminated`.
  uint32_t offsetOf(uint32_t index, bool terminated) const { return starts_[index] + (terminated ? index : 0u); }
  // The size of that layout.
  uint32_t byteSize(bool terminated) const {
    return bareBytes_ + (terminated ? static_cast<uint32_t>(strings_.size()) : 0u);
  }
  template <typename Output>
  void write(BasicByteWriter<Output>& out, bool terminated) const {
    for (const std::string& s : strings_) {
      out.chars(s);
      if (terminated) out.u8(0);
    }
  }

 private:
  std::unordered_map<std::string, uint32_t> index_;
  std::vector<std::string> strings_;
  std::vector<uint32_t> starts_;  // per string, its start without terminators
  uint32_t bareBytes_ = 0;
};

// The NUL-terminated string at `offset` of `bytes`; false when the offset is outside or no
// NUL follows it.
inline bool readTerminatedString(std::span<const uint8_t> bytes, uint64_t offset, std::string& out) {
  if (offset >= bytes.size()) return false;
  const uint8_t* begin = bytes.data() + offset;
  const void* end = std::memchr(begin, 0, bytes.size() - size_t(offset));
  if (!end) return false;
  out.assign(reinterpret_cast<const char*>(begin), static_cast<const uint8_t*>(end) - begin);
  return true;
}

}  // namespace gbsp
