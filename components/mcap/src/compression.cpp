#include "compression.hpp"

#include <lz4frame.h>
#include <zstd.h>

#include <cstring>
#include <stdexcept>

namespace singularis::mcap::detail {

Compressor::Compressor(Compression compression, int level)
    : compression_(compression), level_(level) {
  if (compression_ == Compression::Lz4) {
    LZ4F_cctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createCompressionContext(&ctx, LZ4F_VERSION)))
      throw std::runtime_error("cannot create an LZ4 compression context");
    lz4_ = ctx;
  } else if (compression_ == Compression::Zstd) {
    zstd_ = ZSTD_createCCtx();
    if (zstd_ == nullptr) throw std::runtime_error("cannot create a zstd compression context");
    if (level_ == 0) level_ = 1;
  }
}

Compressor::~Compressor() {
  if (lz4_ != nullptr) LZ4F_freeCompressionContext(static_cast<LZ4F_cctx*>(lz4_));
  if (zstd_ != nullptr) ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(zstd_));
}

std::size_t Compressor::compress(const std::uint8_t* src, std::size_t size,
                                 std::vector<std::uint8_t>& out) {
  if (compression_ == Compression::Lz4) {
    LZ4F_preferences_t prefs;
    std::memset(&prefs, 0, sizeof prefs);
    prefs.frameInfo.blockSizeID = LZ4F_max4MB;
    prefs.frameInfo.blockMode = LZ4F_blockLinked;
    prefs.frameInfo.contentSize = size;
    prefs.compressionLevel = level_;
    const std::size_t bound = LZ4F_compressBound(size, &prefs) + LZ4F_HEADER_SIZE_MAX;
    if (out.size() < bound) out.resize(bound);
    auto* ctx = static_cast<LZ4F_cctx*>(lz4_);
    std::size_t pos = LZ4F_compressBegin(ctx, out.data(), out.size(), &prefs);
    if (LZ4F_isError(pos)) throw std::runtime_error(LZ4F_getErrorName(pos));
    std::size_t n = LZ4F_compressUpdate(ctx, out.data() + pos, out.size() - pos, src, size, nullptr);
    if (LZ4F_isError(n)) throw std::runtime_error(LZ4F_getErrorName(n));
    pos += n;
    n = LZ4F_compressEnd(ctx, out.data() + pos, out.size() - pos, nullptr);
    if (LZ4F_isError(n)) throw std::runtime_error(LZ4F_getErrorName(n));
    return pos + n;
  }
  if (compression_ == Compression::Zstd) {
    const std::size_t bound = ZSTD_compressBound(size);
    if (out.size() < bound) out.resize(bound);
    const std::size_t n = ZSTD_compressCCtx(static_cast<ZSTD_CCtx*>(zstd_), out.data(),
                                            out.size(), src, size, level_);
    if (ZSTD_isError(n)) throw std::runtime_error(ZSTD_getErrorName(n));
    return n;
  }
  if (out.size() < size) out.resize(size);
  if (size > 0) std::memcpy(out.data(), src, size);
  return size;
}

Decompressor::~Decompressor() {
  if (lz4_ != nullptr) LZ4F_freeDecompressionContext(static_cast<LZ4F_dctx*>(lz4_));
  if (zstd_ != nullptr) ZSTD_freeDCtx(static_cast<ZSTD_DCtx*>(zstd_));
}

std::string Decompressor::decompress(Compression compression, const std::uint8_t* src,
                                     std::size_t size, std::uint8_t* dst, std::size_t dst_size) {
  if (compression == Compression::None) {
    if (size != dst_size)
      return "uncompressed chunk holds " + std::to_string(size) + " bytes, uncompressed_size says " +
             std::to_string(dst_size);
    if (size > 0) std::memcpy(dst, src, size);
    return {};
  }
  if (compression == Compression::Zstd) {
    if (zstd_ == nullptr) zstd_ = ZSTD_createDCtx();
    if (zstd_ == nullptr) return "cannot create a zstd decompression context";
    const std::size_t n = ZSTD_decompressDCtx(static_cast<ZSTD_DCtx*>(zstd_), dst, dst_size, src, size);
    if (ZSTD_isError(n)) return std::string("zstd: ") + ZSTD_getErrorName(n);
    if (n != dst_size)
      return "zstd produced " + std::to_string(n) + " bytes, uncompressed_size says " +
             std::to_string(dst_size);
    return {};
  }
  if (lz4_ == nullptr) {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION)))
      return "cannot create an LZ4 decompression context";
    lz4_ = ctx;
  }
  auto* ctx = static_cast<LZ4F_dctx*>(lz4_);
  std::size_t in_pos = 0;
  std::size_t out_pos = 0;
  while (true) {
    std::size_t in_n = size - in_pos;
    std::size_t out_n = dst_size - out_pos;
    const std::size_t hint = LZ4F_decompress(ctx, dst + out_pos, &out_n, src + in_pos, &in_n, nullptr);
    if (LZ4F_isError(hint)) {
      LZ4F_resetDecompressionContext(ctx);
      return std::string("lz4: ") + LZ4F_getErrorName(hint);
    }
    in_pos += in_n;
    out_pos += out_n;
    if (hint == 0) break;  // frame complete
    if (in_n == 0 && out_n == 0) {
      LZ4F_resetDecompressionContext(ctx);
      return "lz4: frame ends early or output larger than uncompressed_size";
    }
  }
  if (out_pos != dst_size)
    return "lz4 produced " + std::to_string(out_pos) + " bytes, uncompressed_size says " +
           std::to_string(dst_size);
  if (in_pos != size) return "lz4: " + std::to_string(size - in_pos) + " bytes after the frame";
  return {};
}

}  // namespace singularis::mcap::detail
