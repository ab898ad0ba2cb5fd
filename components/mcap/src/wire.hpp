// Little-endian serialization helpers shared by the writer and the reader (internal).
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "singularis/mcap/types.hpp"

namespace singularis::mcap::detail {

inline void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = std::uint8_t(v);
  p[1] = std::uint8_t(v >> 8);
}
inline void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = std::uint8_t(v >> (8 * i));
}
inline void put_u64(std::uint8_t* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = std::uint8_t(v >> (8 * i));
}
inline std::uint16_t get_u16(const std::uint8_t* p) {
  return std::uint16_t(p[0] | (std::uint16_t(p[1]) << 8));
}
inline std::uint32_t get_u32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) |
         (std::uint32_t(p[3]) << 24);
}
inline std::uint64_t get_u64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

/// Appends fields to a byte vector.
class Out {
 public:
  explicit Out(std::vector<std::uint8_t>& buffer) : b_(buffer) {}
  void u8(std::uint8_t v) { b_.push_back(v); }
  void u16(std::uint16_t v) { put_u16(grow(2), v); }
  void u32(std::uint32_t v) { put_u32(grow(4), v); }
  void u64(std::uint64_t v) { put_u64(grow(8), v); }
  void raw(const void* data, std::size_t size) {
    if (size > 0) std::memcpy(grow(size), data, size);
  }
  void str(std::string_view s) {
    u32(std::uint32_t(s.size()));
    raw(s.data(), s.size());
  }
  void string_map(const KeyValueMap& m) {
    const std::size_t at = begin_u32_length();
    for (const auto& [k, v] : m) {
      str(k);
      str(v);
    }
    end_u32_length(at);
  }
  void u16_u64_map(const std::map<std::uint16_t, std::uint64_t>& m) {
    u32(std::uint32_t(m.size() * 10));
    for (const auto& [k, v] : m) {
      u16(k);
      u64(v);
    }
  }
  /// Writes the opcode and a placeholder length; returns the position of the length.
  std::size_t begin_record(Opcode op) {
    u8(std::uint8_t(op));
    const std::size_t at = b_.size();
    u64(0);
    return at;
  }
  void end_record(std::size_t length_at) {
    put_u64(b_.data() + length_at, std::uint64_t(b_.size() - length_at - 8));
  }
  std::size_t begin_u32_length() {
    const std::size_t at = b_.size();
    u32(0);
    return at;
  }
  void end_u32_length(std::size_t at) {
    put_u32(b_.data() + at, std::uint32_t(b_.size() - at - 4));
  }

 private:
  std::uint8_t* grow(std::size_t n) {
    const std::size_t old = b_.size();
    b_.resize(old + n);
    return b_.data() + old;
  }
  std::vector<std::uint8_t>& b_;
};

/// Bounds-checked reader over one record's content. Errors name the file, an offset and the
/// field: with `absolute`, the offset is `base` + position (a file offset); otherwise `base`
/// is reported and the position is given in the text (records inside a decompressed chunk).
class In {
 public:
  In(const std::uint8_t* data, std::size_t size, const std::string& file, std::uint64_t base,
     std::string context, bool absolute = true)
      : p_(data), n_(size), file_(file), base_(base), context_(std::move(context)),
        absolute_(absolute) {}

  std::uint8_t u8(const char* field) { return *take(1, field); }
  std::uint16_t u16(const char* field) { return get_u16(take(2, field)); }
  std::uint32_t u32(const char* field) { return get_u32(take(4, field)); }
  std::uint64_t u64(const char* field) { return get_u64(take(8, field)); }
  std::string str(const char* field) {
    const std::uint32_t len = u32(field);
    const std::uint8_t* s = take(len, field);
    return std::string(reinterpret_cast<const char*>(s), len);
  }
  KeyValueMap string_map(const char* field) {
    const std::uint32_t len = u32(field);
    In sub(take(len, field), len, file_, absolute_ ? base_ + pos_ - len : base_,
           context_ + " field '" + field + "'", absolute_);
    KeyValueMap m;
    while (sub.remaining() > 0) {
      std::string k = sub.str("key");
      m[std::move(k)] = sub.str("value");
    }
    return m;
  }
  std::map<std::uint16_t, std::uint64_t> u16_u64_map(const char* field) {
    const std::uint32_t len = u32(field);
    In sub(take(len, field), len, file_, absolute_ ? base_ + pos_ - len : base_,
           context_ + " field '" + field + "'", absolute_);
    std::map<std::uint16_t, std::uint64_t> m;
    while (sub.remaining() > 0) {
      const std::uint16_t k = sub.u16("key");
      m[k] = sub.u64("value");
    }
    return m;
  }
  const std::uint8_t* take(std::uint64_t n, const char* field) {
    if (n > n_ - pos_) {
      std::string what = context_ + ": expected " + std::to_string(n) + " bytes for field '" +
                         field + "', only " + std::to_string(n_ - pos_) + " left in the record";
      if (!absolute_) what += " (at uncompressed offset " + std::to_string(pos_) + ")";
      throw Error(file_, absolute_ ? base_ + pos_ : base_, what);
    }
    const std::uint8_t* at = p_ + pos_;
    pos_ += std::size_t(n);
    return at;
  }
  std::size_t remaining() const { return n_ - pos_; }
  std::size_t pos() const { return pos_; }

 private:
  const std::uint8_t* p_;
  std::size_t n_;
  std::size_t pos_ = 0;
  const std::string& file_;
  std::uint64_t base_;
  std::string context_;
  bool absolute_;
};

}  // namespace singularis::mcap::detail
