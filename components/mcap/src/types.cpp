#include "singularis/mcap/types.hpp"

#include <cstdio>

namespace singularis::mcap {

Error::Error(std::string file, std::uint64_t offset, const std::string& message)
    : std::runtime_error(file + ": offset " + std::to_string(offset) + ": " + message),
      file_(std::move(file)),
      offset_(offset),
      detail_(message) {}

std::string opcode_name(std::uint8_t opcode) {
  static const char* const kNames[] = {
      nullptr,        "Header",  "Footer",       "Schema",      "Channel",
      "Message",      "Chunk",   "MessageIndex", "ChunkIndex",  "Attachment",
      "AttachmentIndex", "Statistics", "Metadata", "MetadataIndex", "SummaryOffset",
      "DataEnd"};
  char hex[8];
  std::snprintf(hex, sizeof hex, "0x%02X", opcode);
  if (opcode >= 0x01 && opcode <= 0x0F) return std::string(kNames[opcode]) + " (" + hex + ")";
  if (opcode >= 0x80) return std::string("private record (") + hex + ")";
  return std::string("unknown record (") + hex + ")";
}

std::string_view compression_name(Compression compression) {
  switch (compression) {
    case Compression::Lz4:
      return "lz4";
    case Compression::Zstd:
      return "zstd";
    case Compression::None:
      break;
  }
  return "";
}

bool parse_compression(std::string_view name, Compression& out) {
  if (name.empty()) {
    out = Compression::None;
  } else if (name == "lz4") {
    out = Compression::Lz4;
  } else if (name == "zstd") {
    out = Compression::Zstd;
  } else {
    return false;
  }
  return true;
}

}  // namespace singularis::mcap
