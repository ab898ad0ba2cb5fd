// MCAP's CRC-32 is zlib's (IEEE 802.3, reflected polynomial 0xEDB88320, init and final xor
// 0xFFFFFFFF): the checksum is computed by zlib (Debian's zlib1g-dev), not by code of our own.
#include "singularis/mcap/crc32.hpp"

#include <zlib.h>

namespace singularis::mcap {

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t previous) noexcept {
  // crc32_z takes a z_size_t length (no 4 GiB limit); zlib's running CRC starts from 0, as ours.
  return static_cast<std::uint32_t>(::crc32_z(previous, static_cast<const Bytef*>(data), size));
}

}  // namespace singularis::mcap
