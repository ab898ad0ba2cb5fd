#include "singularis/record/replayer.hpp"

#include "singularis/framework/participant.hpp"
#include "singularis/framework/type_advertisement.hpp"
#include "singularis/mcap/reader.hpp"
#include "singularis/record/raw_type.hpp"

#include <algorithm>
#include <cstdlib>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <time.h>

#include <chrono>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <thread>
#include <utility>

namespace singularis::record {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

std::int64_t monotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

struct Out {
  // A RawType writer under the recorded type's DDS name: it sends the recorded bytes (encapsulation
  // and CDR payload) as they are, so any recorded type replays without its generated code, and a
  // reader of the generated type matches it and decodes them (tests/record and tests/plugin_types
  // check both end to end).
  fdds::DataWriter* writer = nullptr;
  RawSample sample;
  bool reliable = true;
  int since_ack = 0;
  TopicCounts counts;
};

}  // namespace

ReplayResult replay(const ReplayOptions& o, const std::atomic<bool>* stop) {
  std::ostream& log = o.log ? *o.log : std::cerr;
  mcap::Reader reader(o.input);
  if (!reader.status().complete() && !reader.status().stop_reason.empty())
    log << "singularis replay: " << o.input << ": incomplete file (" << reader.status().stop_reason
        << "); replaying what can be read\n";
  // Which channels, and check that every named topic is in the file.
  std::map<std::uint16_t, const mcap::Channel*> chosen;
  std::set<std::string> topics_in_file;
  for (const auto& [id, ch] : reader.channels()) {
    topics_in_file.insert(ch.topic);
    if (o.filter.accepts(ch.topic)) chosen[id] = &ch;
  }
  for (const std::string& n : o.filter.names)
    if (!topics_in_file.count(n)) {
      std::string all;
      for (const std::string& t : topics_in_file) all += (all.empty() ? "" : ", ") + t;
      throw ReplayInputError(o.input + ": no topic '" + n + "' in the recording (its topics: " + all + ")");
    }
  if (chosen.empty()) throw ReplayInputError(o.input + ": no recorded topic matches " + o.filter.describe());

  framework::ParticipantOptions po;
  po.name = "singularis/replay";
  po.quick_discovery = true;
  po.properties = o.participant_properties;
  framework::DdsParticipant dds(o.domain, po);  // deleted, with every entity, at the end of the replay
  fdds::DomainParticipant* participant = dds.get();
  fdds::Publisher* publisher = dds.publisher();
  // The size bound of each type: as recorded (channel metadata "max_serialized_size"), else (a file
  // of an older recorder) the largest recorded message of its channels.
  std::map<std::string, std::uint32_t> bounds;  // by DDS type
  std::map<std::uint16_t, std::string> type_of;  // by channel
  bool scan = false;
  for (const auto& [id, ch] : chosen) {
    auto t = ch->metadata.find("dds_type");
    const std::string dds_type = t != ch->metadata.end() ? t->second : reader.schemas().at(ch->schema_id).name;
    if (dds_type.empty()) throw ReplayInputError(o.input + ": topic '" + ch->topic + "': no DDS type name recorded");
    type_of[id] = dds_type;
    std::uint32_t& bound = bounds[dds_type];
    const auto b = ch->metadata.find("max_serialized_size");
    if (b != ch->metadata.end()) {
      char* end = nullptr;
      const unsigned long v = std::strtoul(b->second.c_str(), &end, 10);
      if (end == b->second.c_str() || *end != '\0' || v < 4 || v > 0xFFFFFFFFul)
        throw ReplayInputError(o.input + ": topic '" + ch->topic + "': channel metadata max_serialized_size '" +
                                 b->second + "' is not a size in bytes");
      bound = std::max(bound, static_cast<std::uint32_t>(v));
    } else {
      scan = true;
    }
  }
  if (scan)
    reader.for_each_message(
        [&](const mcap::MessageView& v) {
          auto it = type_of.find(v.message.channel_id);
          if (it == type_of.end()) return;
          std::uint32_t& bound = bounds[it->second];
          bound = std::max(bound, static_cast<std::uint32_t>(v.message.data_size));
        },
        mcap::ReadOrder::File);
  std::map<std::uint16_t, Out> outs;
  std::set<std::string> types;
  // The recorded schemas are described on the type topic, as a deployment's processes describe
  // theirs: a tool without the plugin decodes the replayed topics too. (Best effort: a keystore
  // whose replayer may not write the type topic, or a schemaless channel, only costs that.)
  std::vector<framework::TopicType> described;
  for (const auto& [id, ch] : chosen) {
    const std::string& dds_type = type_of.at(id);
    if (types.insert(dds_type).second) {
      fdds::TypeSupport support(new RawType(dds_type, std::max<std::uint32_t>(bounds.at(dds_type), 4)));
      if (support.register_type(participant) != ReturnCode_t::RETCODE_OK)
        throw std::runtime_error("Fast DDS could not register type '" + dds_type + "'");
    }
    fdds::Topic* topic = participant->create_topic(ch->topic, dds_type, fdds::TOPIC_QOS_DEFAULT);
    fdds::DataWriterQos q = publisher->get_default_datawriter_qos();
    const auto r = ch->metadata.find("reliability");
    const bool reliable = r == ch->metadata.end() || r->second == "RELIABLE";
    q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
    q.data_sharing().off();
    q.reliability().kind = reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
    q.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(10, 0);
    q.history().kind = reliable ? fdds::KEEP_ALL_HISTORY_QOS : fdds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = 1024;
    q.resource_limits().max_samples = 1024;
    q.resource_limits().max_instances = 1;
    q.resource_limits().max_samples_per_instance = 1024;
    q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    // Acknowledgements come back after heartbeats: ask for them often, so that the flow control
    // below waits milliseconds, not the default 3 s.
    q.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 5000000u);
    const auto sc = reader.schemas().find(ch->schema_id);
    if (o.advertise_types && sc != reader.schemas().end() && sc->second.encoding == "omgidl") {
      framework::TopicType d;
      d.dds_name = dds_type;
      d.max_serialized_size = bounds.at(dds_type);
      d.idl = sc->second.data;
      described.push_back(std::move(d));
    }
    Out out;
    out.reliable = reliable;
    out.sample.bytes.reserve(bounds.at(dds_type));
    out.writer = publisher->create_datawriter(topic, q);
    if (out.writer == nullptr) throw std::runtime_error("Fast DDS could not create a writer on '" + ch->topic + "'");
    out.counts.topic = ch->topic;
    out.counts.dds_type = dds_type;
    outs[id] = std::move(out);  // (moved: the reserved bytes stay)
  }
  std::unique_ptr<framework::TypeAdvertiser> advertiser;  // (its writer is dds's: it lives with it)
  if (!described.empty()) {
    try {
      advertiser = std::make_unique<framework::TypeAdvertiser>(dds, "replay", o.input.substr(0, 63));
      std::vector<const framework::TopicType*> list;
      for (const framework::TopicType& d : described) list.push_back(&d);
      for (const std::string& w : advertiser->advertise(list)) log << "singularis replay: warning: " << w << "\n";
    } catch (const framework::DdsSetupError& e) {
      log << "singularis replay: warning: the recorded types are not described on " << framework::kTypeTopic << ": "
          << e.what() << "\n";
    }
  }
  // Wait for the readers, so that the first samples are not sent into the void (only when asked:
  // by default a replay plays whether anyone listens or not, as rosbag2's does).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.wait_timeout);
  for (auto& [id, out] : outs) {
    while (o.wait_readers > 0) {
      fdds::PublicationMatchedStatus st;
      out.writer->get_publication_matched_status(st);
      if (st.current_count >= o.wait_readers) break;
      if (std::chrono::steady_clock::now() > deadline)
        throw std::runtime_error("topic '" + out.counts.topic + "': " + std::to_string(st.current_count) + " of " +
                                 std::to_string(o.wait_readers) + " readers matched within " +
                                 std::to_string(o.wait_timeout) + " s (domain " + std::to_string(o.domain) + ")");
      if (stop && stop->load()) return {};
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }

  ReplayResult result;
  std::int64_t wall0 = 0, loop_wall0 = 0;
  std::uint64_t log0 = 0, log_last = 0;
  bool first = true;
  for (bool again = true; again; again = o.loop && !(stop && stop->load())) {
  // Each pass of a --loop starts its timing again (the file's first message at once).
  bool pass_first = true;
  reader.for_each_message(
      [&](const mcap::MessageView& v) {
        if (stop && stop->load()) return;
        auto it = outs.find(v.message.channel_id);
        if (it == outs.end()) return;
        if (pass_first) {
          pass_first = false;
          loop_wall0 = monotonicNs();
          if (first) wall0 = loop_wall0;
          first = false;
          log0 = log_last = v.message.log_time;
          ++result.passes;
        }
        // File order is each topic's delivery order (a reliable reader delivers in sequence order,
        // while a repaired sample's reception time, the log time, can be later than its
        // successor's): time by the largest log time so far, so the clock never runs back.
        log_last = std::max(log_last, v.message.log_time);
        if (o.rate > 0.0) {
          const auto offset = static_cast<std::int64_t>(static_cast<double>(log_last - log0) / o.rate);
          const std::int64_t target = loop_wall0 + offset;
          timespec ts{static_cast<time_t>(target / 1000000000LL), static_cast<long>(target % 1000000000LL)};
          while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
          }
        }
        if (v.message.data_size < 4)
          throw ReplayInputError(o.input + ": topic '" + it->second.counts.topic + "': message " +
                                   std::to_string(it->second.counts.messages) + " has " +
                                   std::to_string(v.message.data_size) + " bytes, not a CDR encapsulation and payload");
        it->second.sample.bytes.assign(v.message.data, v.message.data + v.message.data_size);
        // Flow control: Fast DDS 2.9 (Debian's build) fails a write on a full KEEP_ALL history
        // instead of blocking; never get more than 128 samples ahead of the readers (a
        // lockstep_observer reader holds 1024).
        if (it->second.reliable && ++it->second.since_ack >= 128) {
          it->second.since_ack = 0;
          if (it->second.writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(30, 0)) !=
              ReturnCode_t::RETCODE_OK)
            throw std::runtime_error("topic '" + it->second.counts.topic + "': the readers did not acknowledge within 30 s");
        }
        const ReturnCode_t rc = it->second.writer->write(&it->second.sample, fdds::HANDLE_NIL);
        if (rc != ReturnCode_t::RETCODE_OK)
          throw std::runtime_error("topic '" + it->second.counts.topic + "': write " +
                                   std::to_string(it->second.counts.messages) + " failed (Fast DDS return code " +
                                   std::to_string(rc()) + ")");
        ++it->second.counts.messages;
        if (o.sent != nullptr) o.sent->fetch_add(1, std::memory_order_relaxed);
        it->second.counts.bytes += v.message.data_size;
      },
      mcap::ReadOrder::File);
  if (pass_first) break;  // nothing chosen was in the file: no pass to repeat
  }
  // Reliable writers: wait until every reader has every sample before the participant goes.
  for (auto& [id, out] : outs) {
    out.writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0));
    result.sent.push_back(out.counts);
  }
  result.wall_seconds = first ? 0.0 : static_cast<double>(monotonicNs() - wall0) * 1e-9;
  result.recorded_seconds = static_cast<double>(log_last - log0) * 1e-9;
  return result;
}

}  // namespace singularis::record
