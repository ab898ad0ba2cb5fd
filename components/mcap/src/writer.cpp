#include "singularis/mcap/writer.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "compression.hpp"
#include "singularis/mcap/crc32.hpp"
#include "wire.hpp"

namespace singularis::mcap {

using detail::Out;

namespace {

// The file at `path` opened for writing, truncated only once fstat says it is a regular file: a
// device node, a FIFO or a directory given as the output is refused unchanged (opened without
// O_TRUNC, without blocking, never as a controlling terminal).
std::FILE* openRegularFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | O_NOCTTY | O_NONBLOCK, 0666);
  if (fd < 0) throw Error(path, 0, std::string("cannot create the file: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    const char* kind = S_ISDIR(st.st_mode)   ? "a directory"
                       : S_ISCHR(st.st_mode) ? "a character device"
                       : S_ISBLK(st.st_mode) ? "a block device"
                       : S_ISFIFO(st.st_mode) ? "a FIFO"
                                              : "not a regular file";
    throw Error(path, 0, std::string("is ") + kind + " (a recording is written only to a regular file)");
  }
  std::FILE* f = nullptr;
  if (::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK) != 0 || ::ftruncate(fd, 0) != 0 ||
      (f = ::fdopen(fd, "wb")) == nullptr) {
    const int err = errno;
    ::close(fd);
    throw Error(path, 0, std::string("cannot write the file: ") + std::strerror(err));
  }
  return f;
}

}  // namespace

Writer::Writer() = default;

Writer::Writer(const std::string& path, const WriterOptions& options) { open(path, options); }

Writer::~Writer() {
  try {
    close();
  } catch (...) {
    // Destructors must not throw; close() explicitly to see the error.
  }
}

void Writer::fail(const std::string& what) const { throw Error(path_, offset_, what); }

void Writer::require_open(const char* call) const {
  if (file_ == nullptr)
    throw Error(path_.empty() ? "<mcap writer>" : path_, offset_,
                std::string(call) + "() called on a writer that is not open");
}

void Writer::reset_state() {
  offset_ = 0;
  data_crc_ = 0;
  chunk_.clear();
  chunk_start_time_ = chunk_end_time_ = 0;
  chunk_has_messages_ = false;
  chunk_message_index_.clear();
  chunk_index_unsorted_.clear();
  chunk_channels_.clear();
  schemas_.clear();
  channels_.assign(1, Channel{});
  channel_known_.assign(1, 0);
  channel_counts_.assign(1, 0);
  chunk_message_index_.resize(1);
  chunk_index_unsorted_.assign(1, 0);
  next_schema_id_ = 1;
  next_channel_id_ = 1;
  chunk_indexes_.clear();
  metadata_indexes_.clear();
  attachment_indexes_.clear();
  stats_ = Statistics{};
}

void Writer::open(const std::string& path, const WriterOptions& options) {
  if (file_ != nullptr) fail("open(\"" + path + "\") called on a writer that is already open");
  path_ = path;
  options_ = options;
  reset_state();
  if (options_.chunk_size == 0) options_.chunk_size = 1;
  compressor_ = std::make_unique<detail::Compressor>(
      options_.use_chunks ? options_.compression : Compression::None, options_.compression_level);
  file_ = openRegularFile(path);
  if (options_.file_buffer_size > 0) {
    file_buffer_.resize(options_.file_buffer_size);
    std::setvbuf(file_, file_buffer_.data(), _IOFBF, file_buffer_.size());
  }
  if (options_.use_chunks) {
    chunk_.reserve(std::size_t(std::min<std::uint64_t>(options_.chunk_size, 64u << 20)) + 4096);
  }
  write_bytes(kMagic, kMagicSize);
  scratch_.clear();
  Out o(scratch_);
  const std::size_t at = o.begin_record(Opcode::Header);
  o.str(options_.profile);
  o.str(options_.library);
  o.end_record(at);
  write_bytes(scratch_.data(), scratch_.size());
  if (std::fflush(file_) != 0) fail(std::string("flush failed: ") + std::strerror(errno));
}

void Writer::write_bytes(const void* data, std::size_t size) {
  if (size == 0) return;
  if (std::fwrite(data, 1, size, file_) != size)
    fail("write of " + std::to_string(size) + " bytes failed: " + std::strerror(errno));
  if (options_.compute_crcs) data_crc_ = crc32(data, size, data_crc_);
  offset_ += size;
}

void Writer::write_record_to_output(const std::vector<std::uint8_t>& record) {
  if (options_.use_chunks) {
    chunk_.insert(chunk_.end(), record.begin(), record.end());
  } else {
    write_bytes(record.data(), record.size());
  }
}

std::uint16_t Writer::add_schema(std::string_view name, std::string_view encoding,
                                 std::string_view data) {
  Schema s;
  s.name = std::string(name);
  s.encoding = std::string(encoding);
  s.data = std::string(data);
  return add_schema(s);
}

std::uint16_t Writer::add_schema(const Schema& schema) {
  require_open("add_schema");
  std::uint16_t id = schema.id;
  if (id == 0) {
    while (schemas_.count(next_schema_id_) != 0) ++next_schema_id_;
    if (next_schema_id_ == 0) fail("add_schema: all 65535 schema ids are used");
    id = next_schema_id_++;
  } else if (auto it = schemas_.find(id); it != schemas_.end()) {
    const Schema& old = it->second;
    if (old.name == schema.name && old.encoding == schema.encoding && old.data == schema.data)
      return id;
    fail("add_schema: schema id " + std::to_string(id) + " is already used by '" + old.name +
         "', cannot register '" + schema.name + "' under it");
  }
  Schema& s = schemas_[id];
  s = schema;
  s.id = id;
  scratch_.clear();
  Out o(scratch_);
  const std::size_t at = o.begin_record(Opcode::Schema);
  o.u16(id);
  o.str(s.name);
  o.str(s.encoding);
  o.str(s.data);  // uint32 length-prefixed bytes: same layout as a String
  o.end_record(at);
  write_record_to_output(scratch_);
  stats_.schema_count = std::uint16_t(schemas_.size());
  return id;
}

std::uint16_t Writer::add_channel(std::uint16_t schema_id, std::string_view topic,
                                  std::string_view message_encoding, const KeyValueMap& metadata) {
  Channel c;
  c.schema_id = schema_id;
  c.topic = std::string(topic);
  c.message_encoding = std::string(message_encoding);
  c.metadata = metadata;
  return add_channel(c);
}

std::uint16_t Writer::add_channel(const Channel& channel) {
  require_open("add_channel");
  if (channel.schema_id != 0 && schemas_.count(channel.schema_id) == 0)
    fail("add_channel('" + channel.topic + "'): schema id " + std::to_string(channel.schema_id) +
         " is not registered (add_schema first)");
  std::uint16_t id = channel.id;
  auto known = [this](std::uint16_t i) { return i < channel_known_.size() && channel_known_[i]; };
  if (id == 0) {
    while (next_channel_id_ != 0 && known(next_channel_id_)) ++next_channel_id_;
    if (next_channel_id_ == 0) fail("add_channel: all 65535 channel ids are used");
    id = next_channel_id_++;
  } else if (known(id)) {
    const Channel& old = channels_[id];
    if (old.schema_id == channel.schema_id && old.topic == channel.topic &&
        old.message_encoding == channel.message_encoding && old.metadata == channel.metadata)
      return id;
    fail("add_channel: channel id " + std::to_string(id) + " is already used by topic '" +
         old.topic + "', cannot register '" + channel.topic + "' under it");
  }
  if (id >= channels_.size()) {
    channels_.resize(std::size_t(id) + 1);
    channel_known_.resize(std::size_t(id) + 1, 0);
    channel_counts_.resize(std::size_t(id) + 1, 0);
    chunk_message_index_.resize(std::size_t(id) + 1);
    chunk_index_unsorted_.resize(std::size_t(id) + 1, 0);
  }
  channels_[id] = channel;
  channels_[id].id = id;
  channel_known_[id] = 1;
  ++stats_.channel_count;
  chunk_channels_.reserve(stats_.channel_count);
  scratch_.clear();
  Out o(scratch_);
  const std::size_t at = o.begin_record(Opcode::Channel);
  o.u16(id);
  o.u16(channel.schema_id);
  o.str(channel.topic);
  o.str(channel.message_encoding);
  o.string_map(channel.metadata);
  o.end_record(at);
  write_record_to_output(scratch_);
  return id;
}

void Writer::write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                   std::uint64_t publish_time, const void* data, std::size_t size) {
  require_open("write");
  if (channel_id >= channel_known_.size() || !channel_known_[channel_id])
    fail("write: channel id " + std::to_string(channel_id) + " is not registered");
  constexpr std::size_t kFixed = 2 + 4 + 8 + 8;
  std::uint8_t* p;
  std::size_t record_at = 0;
  if (options_.use_chunks) {
    record_at = chunk_.size();
    chunk_.resize(record_at + kRecordPrefixSize + kFixed + size);
    p = chunk_.data() + record_at;
  } else {
    scratch_.resize(kRecordPrefixSize + kFixed);
    p = scratch_.data();
  }
  p[0] = std::uint8_t(Opcode::Message);
  detail::put_u64(p + 1, kFixed + size);
  detail::put_u16(p + 9, channel_id);
  detail::put_u32(p + 11, sequence);
  detail::put_u64(p + 15, log_time);
  detail::put_u64(p + 23, publish_time);
  if (options_.use_chunks) {
    if (size > 0) std::memcpy(p + 31, data, size);
    auto& index = chunk_message_index_[channel_id];
    if (index.empty()) {
      chunk_channels_.push_back(channel_id);
    } else if (log_time < index.back().first) {
      chunk_index_unsorted_[channel_id] = 1;
    }
    index.emplace_back(log_time, std::uint64_t(record_at));
    if (!chunk_has_messages_) {
      chunk_start_time_ = chunk_end_time_ = log_time;
      chunk_has_messages_ = true;
    } else {
      chunk_start_time_ = std::min(chunk_start_time_, log_time);
      chunk_end_time_ = std::max(chunk_end_time_, log_time);
    }
  } else {
    write_bytes(p, kRecordPrefixSize + kFixed);
    write_bytes(data, size);
  }
  if (stats_.message_count == 0) {
    stats_.message_start_time = stats_.message_end_time = log_time;
  } else {
    stats_.message_start_time = std::min(stats_.message_start_time, log_time);
    stats_.message_end_time = std::max(stats_.message_end_time, log_time);
  }
  ++stats_.message_count;
  ++channel_counts_[channel_id];
  if (options_.use_chunks && chunk_.size() >= options_.chunk_size) close_chunk();
}

void Writer::add_metadata(std::string_view name, const KeyValueMap& metadata) {
  require_open("add_metadata");
  scratch_.clear();
  Out o(scratch_);
  const std::size_t at = o.begin_record(Opcode::Metadata);
  o.str(name);
  o.string_map(metadata);
  o.end_record(at);
  MetadataIndex index;
  index.offset = offset_;
  index.length = scratch_.size();
  index.name = std::string(name);
  write_bytes(scratch_.data(), scratch_.size());
  metadata_indexes_.push_back(std::move(index));
  ++stats_.metadata_count;
  if (std::fflush(file_) != 0) fail(std::string("flush failed: ") + std::strerror(errno));
}

void Writer::add_attachment(const Attachment& a) {
  require_open("add_attachment");
  if (options_.use_chunks) close_chunk();  // attachments never go inside a chunk
  scratch_.clear();
  Out o(scratch_);
  const std::size_t at = o.begin_record(Opcode::Attachment);
  o.u64(a.log_time);
  o.u64(a.create_time);
  o.str(a.name);
  o.str(a.media_type);
  o.u64(a.data.size());
  o.raw(a.data.data(), a.data.size());
  // The CRC covers every field before it: log_time through data.
  const std::uint32_t crc = options_.compute_crcs ? crc32(scratch_.data() + at + 8, scratch_.size() - at - 8) : 0;
  o.u32(crc);
  o.end_record(at);
  AttachmentIndex index;
  index.offset = offset_;
  index.length = scratch_.size();
  index.log_time = a.log_time;
  index.create_time = a.create_time;
  index.data_size = a.data.size();
  index.name = a.name;
  index.media_type = a.media_type;
  write_bytes(scratch_.data(), scratch_.size());
  attachment_indexes_.push_back(std::move(index));
  ++stats_.attachment_count;
  if (std::fflush(file_) != 0) fail(std::string("flush failed: ") + std::strerror(errno));
}

void Writer::flush() {
  require_open("flush");
  if (options_.use_chunks) close_chunk();
  if (std::fflush(file_) != 0) fail(std::string("flush failed: ") + std::strerror(errno));
}

void Writer::close_chunk() {
  if (chunk_.empty()) return;
  const std::uint32_t crc = options_.compute_crcs ? crc32(chunk_.data(), chunk_.size()) : 0;
  const std::uint8_t* records = chunk_.data();
  std::size_t records_size = chunk_.size();
  if (options_.compression != Compression::None) {
    try {
      records_size = compressor_->compress(chunk_.data(), chunk_.size(), compressed_);
    } catch (const std::exception& e) {
      fail(std::string("compressing a chunk with ") +
           std::string(compression_name(options_.compression)) + " failed: " + e.what());
    }
    records = compressed_.data();
  }
  const std::uint64_t start = chunk_has_messages_ ? chunk_start_time_ : 0;
  const std::uint64_t end = chunk_has_messages_ ? chunk_end_time_ : 0;

  scratch_.clear();
  Out o(scratch_);
  const std::size_t at = o.begin_record(Opcode::Chunk);
  o.u64(start);
  o.u64(end);
  o.u64(chunk_.size());
  o.u32(crc);
  o.str(compression_name(options_.compression));
  o.u64(records_size);
  detail::put_u64(scratch_.data() + at, scratch_.size() - at - 8 + records_size);

  ChunkIndex ci;
  ci.message_start_time = start;
  ci.message_end_time = end;
  ci.chunk_start_offset = offset_;
  write_bytes(scratch_.data(), scratch_.size());
  write_bytes(records, records_size);
  ci.chunk_length = offset_ - ci.chunk_start_offset;

  const std::uint64_t index_start = offset_;
  std::sort(chunk_channels_.begin(), chunk_channels_.end());
  for (std::uint16_t channel_id : chunk_channels_) {
    auto& index = chunk_message_index_[channel_id];
    if (!options_.write_message_indexes) continue;
    if (chunk_index_unsorted_[channel_id]) std::stable_sort(index.begin(), index.end());
    scratch_.clear();
    Out mi(scratch_);
    const std::size_t len_at = mi.begin_record(Opcode::MessageIndex);
    mi.u16(channel_id);
    mi.u32(std::uint32_t(index.size() * 16));
    for (const auto& [log_time, offset] : index) {
      mi.u64(log_time);
      mi.u64(offset);
    }
    mi.end_record(len_at);
    ci.message_index_offsets[channel_id] = offset_;
    write_bytes(scratch_.data(), scratch_.size());
  }
  ci.message_index_length = offset_ - index_start;
  ci.compression = std::string(compression_name(options_.compression));
  ci.compressed_size = records_size;
  ci.uncompressed_size = chunk_.size();
  chunk_indexes_.push_back(std::move(ci));
  ++stats_.chunk_count;
  if (std::fflush(file_) != 0) fail(std::string("flush failed: ") + std::strerror(errno));

  chunk_.clear();
  for (std::uint16_t channel_id : chunk_channels_) {
    chunk_message_index_[channel_id].clear();
    chunk_index_unsorted_[channel_id] = 0;
  }
  chunk_channels_.clear();
  chunk_has_messages_ = false;
}

void Writer::close() {
  if (file_ == nullptr) return;
  try {
    if (options_.use_chunks) close_chunk();
    // DataEnd carries the CRC of every byte before it.
    const std::uint32_t data_crc = options_.compute_crcs ? data_crc_ : 0;
    scratch_.clear();
    Out de(scratch_);
    const std::size_t de_at = de.begin_record(Opcode::DataEnd);
    de.u32(data_crc);
    de.end_record(de_at);
    write_bytes(scratch_.data(), scratch_.size());

    // From here data_crc_ accumulates the summary CRC: summary start .. footer's
    // summary_offset_start field.
    data_crc_ = 0;
    std::uint64_t summary_start = 0;
    std::uint64_t summary_offset_start = 0;
    if (options_.write_summary) {
      summary_start = offset_;
      std::vector<SummaryOffset> groups;
      auto group = [&](Opcode op, auto&& body) {
        const std::uint64_t begin = offset_;
        body();
        if (offset_ != begin) groups.push_back({std::uint8_t(op), begin, offset_ - begin});
      };
      auto emit = [&]() { write_bytes(scratch_.data(), scratch_.size()); };
      group(Opcode::Schema, [&] {
        for (const auto& [id, s] : schemas_) {
          scratch_.clear();
          Out o(scratch_);
          const std::size_t at = o.begin_record(Opcode::Schema);
          o.u16(id);
          o.str(s.name);
          o.str(s.encoding);
          o.str(s.data);
          o.end_record(at);
          emit();
        }
      });
      group(Opcode::Channel, [&] {
        for (std::size_t id = 1; id < channels_.size(); ++id) {
          if (!channel_known_[id]) continue;
          const Channel& c = channels_[id];
          scratch_.clear();
          Out o(scratch_);
          const std::size_t at = o.begin_record(Opcode::Channel);
          o.u16(c.id);
          o.u16(c.schema_id);
          o.str(c.topic);
          o.str(c.message_encoding);
          o.string_map(c.metadata);
          o.end_record(at);
          emit();
        }
      });
      group(Opcode::Statistics, [&] {
        stats_.channel_message_counts.clear();
        for (std::size_t id = 1; id < channels_.size(); ++id)
          if (channel_known_[id]) stats_.channel_message_counts[std::uint16_t(id)] = channel_counts_[id];
        scratch_.clear();
        Out o(scratch_);
        const std::size_t at = o.begin_record(Opcode::Statistics);
        o.u64(stats_.message_count);
        o.u16(stats_.schema_count);
        o.u32(stats_.channel_count);
        o.u32(stats_.attachment_count);
        o.u32(stats_.metadata_count);
        o.u32(stats_.chunk_count);
        o.u64(stats_.message_start_time);
        o.u64(stats_.message_end_time);
        o.u16_u64_map(stats_.channel_message_counts);
        o.end_record(at);
        emit();
      });
      group(Opcode::ChunkIndex, [&] {
        for (const ChunkIndex& ci : chunk_indexes_) {
          scratch_.clear();
          Out o(scratch_);
          const std::size_t at = o.begin_record(Opcode::ChunkIndex);
          o.u64(ci.message_start_time);
          o.u64(ci.message_end_time);
          o.u64(ci.chunk_start_offset);
          o.u64(ci.chunk_length);
          o.u16_u64_map(ci.message_index_offsets);
          o.u64(ci.message_index_length);
          o.str(ci.compression);
          o.u64(ci.compressed_size);
          o.u64(ci.uncompressed_size);
          o.end_record(at);
          emit();
        }
      });
      group(Opcode::AttachmentIndex, [&] {
        for (const AttachmentIndex& ai : attachment_indexes_) {
          scratch_.clear();
          Out o(scratch_);
          const std::size_t at = o.begin_record(Opcode::AttachmentIndex);
          o.u64(ai.offset);
          o.u64(ai.length);
          o.u64(ai.log_time);
          o.u64(ai.create_time);
          o.u64(ai.data_size);
          o.str(ai.name);
          o.str(ai.media_type);
          o.end_record(at);
          emit();
        }
      });
      group(Opcode::MetadataIndex, [&] {
        for (const MetadataIndex& mi : metadata_indexes_) {
          scratch_.clear();
          Out o(scratch_);
          const std::size_t at = o.begin_record(Opcode::MetadataIndex);
          o.u64(mi.offset);
          o.u64(mi.length);
          o.str(mi.name);
          o.end_record(at);
          emit();
        }
      });
      summary_offset_start = offset_;
      for (const SummaryOffset& g : groups) {
        scratch_.clear();
        Out o(scratch_);
        const std::size_t at = o.begin_record(Opcode::SummaryOffset);
        o.u8(g.group_opcode);
        o.u64(g.group_start);
        o.u64(g.group_length);
        o.end_record(at);
        emit();
      }
    } else {
      stats_.channel_message_counts.clear();
      for (std::size_t id = 1; id < channels_.size(); ++id)
        if (channel_known_[id]) stats_.channel_message_counts[std::uint16_t(id)] = channel_counts_[id];
    }
    scratch_.clear();
    Out f(scratch_);
    f.u8(std::uint8_t(Opcode::Footer));
    f.u64(20);
    f.u64(summary_start);
    f.u64(summary_offset_start);
    write_bytes(scratch_.data(), scratch_.size());
    const std::uint32_t summary_crc = options_.compute_crcs ? data_crc_ : 0;
    scratch_.clear();
    Out tail(scratch_);
    tail.u32(summary_crc);
    tail.raw(kMagic, kMagicSize);
    write_bytes(scratch_.data(), scratch_.size());
    if (std::fflush(file_) != 0) fail(std::string("flush failed: ") + std::strerror(errno));
  } catch (...) {
    std::fclose(file_);
    file_ = nullptr;
    throw;
  }
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (rc != 0) fail(std::string("close failed: ") + std::strerror(errno));
}

}  // namespace singularis::mcap
