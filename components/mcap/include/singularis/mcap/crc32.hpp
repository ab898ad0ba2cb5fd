// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, init and final xor 0xFFFFFFFF), the
// checksum MCAP uses for chunks, the data section and the summary: zlib's crc32 (src/crc32.cpp).
#pragma once

#include <cstddef>
#include <cstdint>

namespace singularis::mcap {

/// CRC of `size` bytes continuing from `previous` (the CRC of the bytes before them, 0 to
/// start): crc32(b, nb, crc32(a, na)) == crc32 of a followed by b.
std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t previous = 0) noexcept;

/// Running CRC for data that arrives in pieces.
class Crc32 {
 public:
  void update(const void* data, std::size_t size) noexcept { value_ = crc32(data, size, value_); }
  std::uint32_t value() const noexcept { return value_; }
  void reset() noexcept { value_ = 0; }

 private:
  std::uint32_t value_ = 0;
};

}  // namespace singularis::mcap
