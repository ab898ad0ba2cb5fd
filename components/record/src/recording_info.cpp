#include "singularis/record/recording_info.hpp"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <iomanip>
#include <sstream>

namespace singularis::record {

std::optional<double> ChannelInfo::rate() const {
  if (messages < 2 || last_log_time <= first_log_time) return std::nullopt;
  return static_cast<double>(messages - 1) / (static_cast<double>(last_log_time - first_log_time) * 1e-9);
}

const mcap::Metadata* RecordingInfo::deployment() const {
  for (const mcap::Metadata& m : metadata)
    if (m.name == "singularis.deployment") return &m;
  return nullptr;
}

RecordingInfo summarizeRecording(mcap::Reader& reader) {
  RecordingInfo info;
  const mcap::ReadStatus& st = reader.status();
  info.file = reader.path();
  info.size = st.file_size;
  info.profile = reader.header().profile;
  info.library = reader.header().library;
  info.complete = st.complete() || st.summary_used;
  info.stop_reason = st.stop_reason;
  std::map<std::uint16_t, ChannelInfo> by_id;
  for (const auto& [id, c] : reader.channels()) {
    ChannelInfo& ci = by_id[id];
    ci.id = id;
    ci.topic = c.topic;
    ci.message_encoding = c.message_encoding;
    const auto s = reader.schemas().find(c.schema_id);
    if (s != reader.schemas().end()) {
      ci.schema_name = s->second.name;
      ci.schema_encoding = s->second.encoding;
    } else if (const auto t = c.metadata.find("dds_type"); t != c.metadata.end()) {
      ci.schema_name = t->second;  // a schemaless channel (a type the recorder could not learn): its DDS type
    }
  }
  reader.for_each_message(
      [&](const mcap::MessageView& v) {
        ChannelInfo& ci = by_id[v.message.channel_id];
        const std::uint64_t t = v.message.log_time;
        if (ci.messages == 0) ci.first_log_time = ci.last_log_time = t;
        ci.first_log_time = std::min(ci.first_log_time, t);
        ci.last_log_time = std::max(ci.last_log_time, t);
        if (info.messages == 0) info.start = info.end = t;
        info.start = std::min(info.start, t);
        info.end = std::max(info.end, t);
        ++ci.messages;
        ++info.messages;
      },
      mcap::ReadOrder::File);
  for (const mcap::ChunkIndex& c : reader.chunk_indexes()) ++info.chunks_by_compression[c.compression];
  info.attachments = reader.attachment_indexes();
  info.metadata = reader.metadata();
  for (const mcap::Metadata& m : info.metadata) {
    if (m.name != "singularis.recording") continue;
    const auto get = [&](const std::string& k) -> const std::string* {
      const auto it = m.metadata.find(k);
      return it == m.metadata.end() ? nullptr : &it->second;
    };
    if (const std::string* v = get("lost_total")) info.lost_total = std::stoull(*v);
    info.log_time = get("log_time") ? *get("log_time") : "receive";
    if (const std::string* v = get("log_time_epoch_ns")) info.log_time_epoch = std::stoull(*v);
    for (auto& [id, ci] : by_id)
      if (const std::string* v = get("lost/" + ci.topic)) ci.lost = std::stoull(*v);
  }
  bool recorded_by_us = false;
  for (const mcap::Metadata& m : info.metadata) recorded_by_us = recorded_by_us || m.name == "singularis.recording";
  if (!recorded_by_us) info.log_time = "unknown";
  for (auto& [id, ci] : by_id) info.channels.push_back(ci);
  return info;
}

namespace {

std::string utc(std::uint64_t ns) {
  const std::time_t s = static_cast<std::time_t>(ns / 1000000000ULL);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char frac[32];
  std::snprintf(frac, sizeof frac, ".%09lluZ", static_cast<unsigned long long>(ns % 1000000000ULL));
  return std::string(buf) + frac + " (" + std::to_string(ns) + ")";
}

std::string bytes(std::uint64_t n) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(1);
  if (n >= (1ULL << 20))
    o << static_cast<double>(n) / (1 << 20) << " MiB";
  else if (n >= 1024)
    o << static_cast<double>(n) / 1024 << " KiB";
  else
    o << n << " B";
  o << " (" << n << " bytes)";
  return o.str();
}

}  // namespace

std::string formatRecordingInfo(const RecordingInfo& info) {
  std::ostringstream o;
  auto row = [&](const char* key, const std::string& value) { o << std::left << std::setw(20) << key << value << "\n"; };
  row("File:", info.file);
  row("Size:", bytes(info.size));
  row("Library:", info.library.empty() ? "-" : info.library);
  if (!info.complete)
    row("Status:", "incomplete (no summary): " + (info.stop_reason.empty() ? std::string("cut") : info.stop_reason) +
                       " (singularis record --recover rewrites it)");
  {
    std::ostringstream d;
    d << std::fixed << std::setprecision(9) << static_cast<double>(info.duration()) * 1e-9 << " s";
    row("Duration:", d.str());
  }
  row("Start:", info.messages ? utc(info.start) : "-");
  row("End:", info.messages ? utc(info.end) : "-");
  row("Messages:", std::to_string(info.messages));
  {
    std::string c;
    for (const auto& [name, n] : info.chunks_by_compression)
      c += (c.empty() ? "" : ", ") + (name.empty() ? std::string("none") : name) + " (" + std::to_string(n) + " chunks)";
    row("Compression:", c.empty() ? "no chunks" : c);
  }
  {
    std::string lt = info.log_time;
    if (info.log_time == "sim" && info.log_time_epoch)
      lt += ": epoch + the samples' simulated time, epoch " + utc(*info.log_time_epoch);
    else if (info.log_time == "receive")
      lt += ": when the recorder received each sample";
    row("Log time:", lt);
  }
  if (const mcap::Metadata* d = info.deployment()) {
    const auto get = [&](const char* k) {
      const auto it = d->metadata.find(k);
      return it == d->metadata.end() ? std::string("-") : it->second;
    };
    row("Deployment:", get("name") + " (" + get("time_mode") + ", domain " + get("domain") + ", " + get("file") + ")");
    if (d->metadata.count("scenario")) row("Scenario:", get("scenario"));
  } else {
    row("Deployment:", "- (not recorded from a deployment)");
  }
  row("Lost samples:", info.lost_total ? std::to_string(*info.lost_total) : "- (not counted)");
  if (info.attachments.empty()) row("Attachments:", "none");
  for (std::size_t i = 0; i < info.attachments.size(); ++i) {
    const mcap::AttachmentIndex& a = info.attachments[i];
    row(i == 0 ? "Attachments:" : "", a.name + " | " + a.media_type + " | " + std::to_string(a.data_size) + " bytes");
  }
  {
    std::string names;
    for (const mcap::Metadata& m : info.metadata) names += (names.empty() ? "" : ", ") + m.name;
    row("Metadata:", names.empty() ? "none" : names);
  }
  row("Topic information:", info.channels.empty() ? "none" : "");
  for (const ChannelInfo& c : info.channels) {
    std::ostringstream t;
    t << "  Topic: " << c.topic << " | Type: " << (c.schema_name.empty() ? "-" : c.schema_name)
      << " | Encoding: " << c.message_encoding << "/" << (c.schema_encoding.empty() ? "-" : c.schema_encoding)
      << " | Count: " << c.messages << " | Rate: ";
    if (const auto r = c.rate())
      t << std::fixed << std::setprecision(3) << *r << " Hz";
    else
      t << "-";
    t << " | Lost: " << (c.lost ? std::to_string(*c.lost) : std::string("-"));
    o << t.str() << "\n";
  }
  return o.str();
}

}  // namespace singularis::record
