// Helpers for the MCAP tests. Everything here is written from the spec independently of the
// library: a bitwise CRC-32, little-endian readers and a top-level record walker.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

namespace mcap_test {

using Bytes = std::vector<std::uint8_t>;

/// Bit-at-a-time CRC-32 (IEEE, reflected 0xEDB88320): the textbook definition.
inline std::uint32_t reference_crc32(const std::uint8_t* p, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

inline std::uint16_t le16(const Bytes& b, std::size_t at) {
  if (at + 2 > b.size()) throw std::out_of_range("le16");
  return std::uint16_t(b[at] | (b[at + 1] << 8));
}
inline std::uint32_t le32(const Bytes& b, std::size_t at) {
  if (at + 4 > b.size()) throw std::out_of_range("le32");
  return std::uint32_t(b[at]) | (std::uint32_t(b[at + 1]) << 8) | (std::uint32_t(b[at + 2]) << 16) |
         (std::uint32_t(b[at + 3]) << 24);
}
inline std::uint64_t le64(const Bytes& b, std::size_t at) {
  if (at + 8 > b.size()) throw std::out_of_range("le64");
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | b[at + std::size_t(i)];
  return v;
}

/// Appends little-endian values (to build expected bytes by hand).
struct Builder {
  Bytes b;
  Builder& u8(std::uint8_t v) { b.push_back(v); return *this; }
  Builder& u16(std::uint16_t v) { for (int i = 0; i < 2; ++i) b.push_back(std::uint8_t(v >> (8 * i))); return *this; }
  Builder& u32(std::uint32_t v) { for (int i = 0; i < 4; ++i) b.push_back(std::uint8_t(v >> (8 * i))); return *this; }
  Builder& u64(std::uint64_t v) { for (int i = 0; i < 8; ++i) b.push_back(std::uint8_t(v >> (8 * i))); return *this; }
  Builder& str(const std::string& s) { u32(std::uint32_t(s.size())); b.insert(b.end(), s.begin(), s.end()); return *this; }
  Builder& raw(const Bytes& r) { b.insert(b.end(), r.begin(), r.end()); return *this; }
};

struct TopRecord {
  std::uint64_t offset;
  std::uint8_t opcode;
  std::uint64_t length;  // content length
  std::uint64_t end() const { return offset + 9 + length; }
};

/// Top-level records from offset 8 while they fit in the file (stops at the first that does not).
inline std::vector<TopRecord> walk_records(const Bytes& file, std::uint64_t from = 8,
                                           std::uint64_t to = UINT64_MAX) {
  std::vector<TopRecord> out;
  std::uint64_t pos = from;
  const std::uint64_t limit = std::min<std::uint64_t>(to, file.size());
  while (pos + 9 <= limit) {
    const std::uint64_t len = le64(file, std::size_t(pos + 1));
    if (len > limit - pos - 9) break;
    out.push_back({pos, file[std::size_t(pos)], len});
    pos += 9 + len;
  }
  return out;
}

inline Bytes read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  return Bytes(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

inline void write_file(const std::string& path, const Bytes& bytes, std::size_t n = SIZE_MAX) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            std::streamsize(std::min(n, bytes.size())));
  if (!out) throw std::runtime_error("cannot write " + path);
}

/// A fresh directory under $TMPDIR (or /tmp), removed with everything in it on destruction.
struct TempDir {
  std::string path;
  TempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string tmpl = std::string(base ? base : "/tmp") + "/singularis-mcap-XXXXXX";
    if (mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return path + "/" + name; }
};

}  // namespace mcap_test
