// LZ4 frame and zstd (de)compression with contexts that are created once and reused (internal).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "singularis/mcap/types.hpp"

namespace singularis::mcap::detail {

class Compressor {
 public:
  Compressor(Compression compression, int level);
  ~Compressor();
  Compressor(const Compressor&) = delete;
  Compressor& operator=(const Compressor&) = delete;
  /// Compresses into `out` (grown only when too small; never shrunk); returns the size.
  /// Throws std::runtime_error on failure.
  std::size_t compress(const std::uint8_t* src, std::size_t size, std::vector<std::uint8_t>& out);

 private:
  Compression compression_;
  int level_;
  void* lz4_ = nullptr;   // LZ4F_cctx*
  void* zstd_ = nullptr;  // ZSTD_CCtx*
};

class Decompressor {
 public:
  Decompressor() = default;
  ~Decompressor();
  Decompressor(const Decompressor&) = delete;
  Decompressor& operator=(const Decompressor&) = delete;
  /// Decompresses exactly `dst_size` bytes; returns an empty string on success, else the reason.
  std::string decompress(Compression compression, const std::uint8_t* src, std::size_t size,
                         std::uint8_t* dst, std::size_t dst_size);

 private:
  void* lz4_ = nullptr;   // LZ4F_dctx*
  void* zstd_ = nullptr;  // ZSTD_DCtx*
};

}  // namespace singularis::mcap::detail
