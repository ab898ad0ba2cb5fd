// Reader construction (open, map, magic and Footer checks), fail() and the summary section
// (read_summary). The data-section scan, message iteration and record access are in reader_*.cpp.
#include "singularis/mcap/reader.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "compression.hpp"
#include "reader_detail.hpp"
#include "singularis/mcap/crc32.hpp"
#include "wire.hpp"

namespace singularis::mcap {

using detail::get_u32;
using detail::get_u64;
using detail::hex32;
using detail::In;
using detail::parse_channel;
using detail::parse_schema;
using detail::record_at;

namespace {

std::string hex_bytes(const std::uint8_t* p, std::size_t n) {
  std::string s;
  char buf[4];
  for (std::size_t i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, i ? " %02X" : "%02X", p[i]);
    s += buf;
  }
  return s;
}

}  // namespace

Reader::Reader(const std::string& path, const ReadOptions& options)
    : path_(path), options_(options), decompressor_(std::make_unique<detail::Decompressor>()) {
  // Without blocking on a FIFO or becoming a terminal: only a regular file is read.
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd_ < 0) throw Error(path_, 0, std::string("cannot open the file: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0) {
    const int err = errno;
    ::close(fd_);
    throw Error(path_, 0, std::string("cannot stat the file: ") + std::strerror(err));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd_);
    throw Error(path_, 0, S_ISDIR(st.st_mode) ? "a directory, not a recording" : "not a regular file (a device, a FIFO or a socket), not a recording");
  }
  size_ = std::uint64_t(st.st_size);
  if (size_ > 0) {
    void* m = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd_, 0);
    if (m == MAP_FAILED) {
      const int err = errno;
      ::close(fd_);
      throw Error(path_, 0, std::string("cannot map the file: ") + std::strerror(err));
    }
    data_ = static_cast<const std::uint8_t*>(m);
  }
  try {
    status_.file_size = size_;
    if (size_ < kMagicSize || std::memcmp(data_, kMagic, kMagicSize) != 0) {
      fail(0, "not an MCAP file: expected the magic 89 4D 43 41 50 30 0D 0A, found " +
                  (size_ == 0 ? std::string("an empty file")
                              : hex_bytes(data_, std::size_t(std::min<std::uint64_t>(size_, 8)))));
    }
    const std::uint64_t footer_at = size_ >= 2 * kMagicSize + kFooterRecordSize
                                        ? size_ - kMagicSize - kFooterRecordSize
                                        : 0;
    if (footer_at >= kMagicSize &&
        std::memcmp(data_ + size_ - kMagicSize, kMagic, kMagicSize) == 0 &&
        data_[footer_at] == std::uint8_t(Opcode::Footer) && get_u64(data_ + footer_at + 1) == 20) {
      Footer f;
      f.summary_start = get_u64(data_ + footer_at + 9);
      f.summary_offset_start = get_u64(data_ + footer_at + 17);
      f.summary_crc = get_u32(data_ + footer_at + 25);
      footer_ = f;
      status_.footer_found = true;
    }
    if (footer_ && footer_->summary_start != 0 && !options_.ignore_summary) {
      read_summary();
    } else {
      scan_data_section();
    }
  } catch (...) {
    if (data_ != nullptr) ::munmap(const_cast<std::uint8_t*>(data_), size_);
    ::close(fd_);
    throw;
  }
}

Reader::~Reader() {
  if (data_ != nullptr) ::munmap(const_cast<std::uint8_t*>(data_), size_);
  if (fd_ >= 0) ::close(fd_);
}

void Reader::fail(std::uint64_t offset, const std::string& what) const {
  throw Error(path_, offset, what);
}

void Reader::read_summary() {
  const Footer& f = *footer_;
  const std::uint64_t footer_at = size_ - kMagicSize - kFooterRecordSize;
  if (f.summary_start < kMagicSize || f.summary_start > footer_at)
    fail(footer_at, "Footer summary_start " + std::to_string(f.summary_start) +
                        " is outside the file (expected between 8 and " +
                        std::to_string(footer_at) + ")");
  if (f.summary_offset_start != 0 &&
      (f.summary_offset_start < f.summary_start || f.summary_offset_start > footer_at))
    fail(footer_at, "Footer summary_offset_start " + std::to_string(f.summary_offset_start) +
                        " is outside the summary (expected between " +
                        std::to_string(f.summary_start) + " and " + std::to_string(footer_at) + ")");
  if (options_.verify_crcs && f.summary_crc != 0) {
    const std::uint32_t crc = crc32(data_ + f.summary_start, footer_at + 25 - f.summary_start);
    if (crc != f.summary_crc)
      fail(f.summary_start, "summary CRC mismatch: Footer says " + hex32(f.summary_crc) +
                                ", bytes from summary start to the Footer's summary_crc give " +
                                hex32(crc));
  }
  // Header.
  if (size_ < kMagicSize + kRecordPrefixSize || data_[kMagicSize] != std::uint8_t(Opcode::Header))
    fail(kMagicSize, "expected the Header record (opcode 0x01) right after the magic");
  {
    const std::uint64_t len = get_u64(data_ + kMagicSize + 1);
    if (len > f.summary_start - kMagicSize - kRecordPrefixSize)
      fail(kMagicSize, "Header record length " + std::to_string(len) + " runs past the data section");
    In in(data_ + kMagicSize + kRecordPrefixSize, std::size_t(len), path_,
          kMagicSize + kRecordPrefixSize, record_at(0x01, kMagicSize));
    header_.profile = in.str("profile");
    header_.library = in.str("library");
  }
  const std::uint64_t records_end = f.summary_offset_start != 0 ? f.summary_offset_start : footer_at;
  auto walk = [&](std::uint64_t begin, std::uint64_t end, auto&& on_record) {
    std::uint64_t pos = begin;
    while (pos < end) {
      if (end - pos < kRecordPrefixSize)
        fail(pos, "truncated record prefix in the summary (" + std::to_string(end - pos) +
                      " bytes before offset " + std::to_string(end) + ")");
      const std::uint8_t op = data_[pos];
      const std::uint64_t len = get_u64(data_ + pos + 1);
      if (len > end - pos - kRecordPrefixSize)
        fail(pos, record_at(op, pos) + ": content length " + std::to_string(len) +
                      " runs past the end of its summary section at " + std::to_string(end));
      In in(data_ + pos + kRecordPrefixSize, std::size_t(len), path_, pos + kRecordPrefixSize,
            record_at(op, pos));
      on_record(op, in, pos);
      pos += kRecordPrefixSize + len;
    }
  };
  walk(f.summary_start, records_end, [&](std::uint8_t op, In& in, std::uint64_t rec) {
    switch (Opcode(op)) {
      case Opcode::Schema: {
        Schema s = parse_schema(in);
        if (s.id != 0) schemas_[s.id] = std::move(s);
        break;
      }
      case Opcode::Channel: {
        Channel c = parse_channel(in);
        channels_[c.id] = std::move(c);
        break;
      }
      case Opcode::Statistics: {
        Statistics& s = statistics_;
        s.message_count = in.u64("message_count");
        s.schema_count = in.u16("schema_count");
        s.channel_count = in.u32("channel_count");
        s.attachment_count = in.u32("attachment_count");
        s.metadata_count = in.u32("metadata_count");
        s.chunk_count = in.u32("chunk_count");
        s.message_start_time = in.u64("message_start_time");
        s.message_end_time = in.u64("message_end_time");
        s.channel_message_counts = in.u16_u64_map("channel_message_counts");
        has_statistics_record_ = true;
        break;
      }
      case Opcode::ChunkIndex: {
        ChunkIndex ci;
        ci.message_start_time = in.u64("message_start_time");
        ci.message_end_time = in.u64("message_end_time");
        ci.chunk_start_offset = in.u64("chunk_start_offset");
        ci.chunk_length = in.u64("chunk_length");
        ci.message_index_offsets = in.u16_u64_map("message_index_offsets");
        ci.message_index_length = in.u64("message_index_length");
        ci.compression = in.str("compression");
        ci.compressed_size = in.u64("compressed_size");
        ci.uncompressed_size = in.u64("uncompressed_size");
        if (ci.chunk_start_offset < kMagicSize || ci.chunk_length < kRecordPrefixSize ||
            ci.chunk_start_offset > f.summary_start ||
            ci.chunk_length > f.summary_start - ci.chunk_start_offset)
          fail(rec, "Chunk Index points at a chunk [" + std::to_string(ci.chunk_start_offset) +
                             ", +" + std::to_string(ci.chunk_length) +
                             ") outside the data section");
        chunk_indexes_.push_back(std::move(ci));
        break;
      }
      case Opcode::MetadataIndex: {
        MetadataIndex mi;
        mi.offset = in.u64("offset");
        mi.length = in.u64("length");
        mi.name = in.str("name");
        metadata_indexes_.push_back(std::move(mi));
        break;
      }
      case Opcode::AttachmentIndex: {
        AttachmentIndex ai;
        ai.offset = in.u64("offset");
        ai.length = in.u64("length");
        ai.log_time = in.u64("log_time");
        ai.create_time = in.u64("create_time");
        ai.data_size = in.u64("data_size");
        ai.name = in.str("name");
        ai.media_type = in.str("media_type");
        attachment_indexes_.push_back(std::move(ai));
        break;
      }
      default:
        break;  // private and future records
    }
  });
  if (f.summary_offset_start != 0) {
    walk(f.summary_offset_start, footer_at, [&](std::uint8_t op, In& in, std::uint64_t) {
      if (op != std::uint8_t(Opcode::SummaryOffset)) return;
      SummaryOffset so;
      so.group_opcode = in.u8("group_opcode");
      so.group_start = in.u64("group_start");
      so.group_length = in.u64("group_length");
      summary_offsets_.push_back(so);
    });
  }
  std::sort(chunk_indexes_.begin(), chunk_indexes_.end(),
            [](const ChunkIndex& a, const ChunkIndex& b) {
              return a.chunk_start_offset < b.chunk_start_offset;
            });
  // DataEnd is the last data-section record; it has a fixed 4-byte content in spec v0.
  const std::uint64_t de = f.summary_start >= kMagicSize + 13 ? f.summary_start - 13 : 0;
  if (de >= kMagicSize && data_[de] == std::uint8_t(Opcode::DataEnd) && get_u64(data_ + de + 1) == 4) {
    data_end_offset_ = de;
    data_end_crc_ = get_u32(data_ + de + 9);
    status_.data_end_found = true;
  }
  if (!has_statistics_record_) {
    statistics_.schema_count = std::uint16_t(schemas_.size());
    statistics_.channel_count = std::uint32_t(channels_.size());
    statistics_.chunk_count = std::uint32_t(chunk_indexes_.size());
    statistics_.metadata_count = std::uint32_t(metadata_indexes_.size());
    statistics_.attachment_count = std::uint32_t(attachment_indexes_.size());
  }
  status_.summary_used = true;
  status_.end_offset = f.summary_start;
}

}  // namespace singularis::mcap
