#include "topic_discovery.hpp"

#include "singularis/framework/participant.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/rtps/reader/ReaderDiscoveryInfo.h>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>

#include <algorithm>
#include <sstream>

namespace singularis::cli {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

namespace {

std::string text(const rtps::GuidPrefix_t& p) {
  std::ostringstream o;
  o << p;
  return o.str();
}
std::string text(const rtps::GUID_t& g) {
  std::ostringstream o;
  o << g;
  return o.str();
}

const char* durabilityName(fdds::DurabilityQosPolicyKind k) {
  switch (k) {
    case fdds::VOLATILE_DURABILITY_QOS: return "VOLATILE";
    case fdds::TRANSIENT_LOCAL_DURABILITY_QOS: return "TRANSIENT_LOCAL";
    case fdds::TRANSIENT_DURABILITY_QOS: return "TRANSIENT";
    case fdds::PERSISTENT_DURABILITY_QOS: return "PERSISTENT";
  }
  return "?";
}

std::string seconds(const eprosima::fastrtps::Duration_t& d) {
  if (d == eprosima::fastrtps::c_TimeInfinite) return "infinite";
  std::ostringstream o;
  o << d.to_ns() * 1e-9;
  return o.str();
}

template <class Qos>
void fillQos(DiscoveredEndpoint& e, const Qos& q) {
  e.reliability = q.m_reliability.kind == fdds::RELIABLE_RELIABILITY_QOS ? "RELIABLE" : "BEST_EFFORT";
  e.durability = durabilityName(q.m_durability.kind);
  e.deadline = seconds(q.m_deadline.period);
  const char* kind = q.m_liveliness.kind == fdds::AUTOMATIC_LIVELINESS_QOS               ? "AUTOMATIC"
                     : q.m_liveliness.kind == fdds::MANUAL_BY_PARTICIPANT_LIVELINESS_QOS ? "MANUAL_BY_PARTICIPANT"
                                                                                        : "MANUAL_BY_TOPIC";
  e.liveliness = std::string(kind) + " " + seconds(q.m_liveliness.lease_duration);
  e.ownership = q.m_ownership.kind == fdds::EXCLUSIVE_OWNERSHIP_QOS ? "EXCLUSIVE" : "SHARED";
  for (const auto& n : q.m_partition.names()) e.partitions.push_back(n);
  for (const auto id : q.representation.m_value)
    e.representations.push_back(id == fdds::XCDR_DATA_REPRESENTATION    ? "XCDR1"
                                : id == fdds::XCDR2_DATA_REPRESENTATION ? "XCDR2"
                                : id == fdds::XML_DATA_REPRESENTATION   ? "XML"
                                                                        : "id " + std::to_string(static_cast<int>(id)));
  if (e.representations.empty()) e.representations.push_back("XCDR1");
}

}  // namespace

struct TopicDiscovery::Impl : public fdds::DomainParticipantListener {
  mutable std::mutex mutex;
  std::map<std::string, std::string> participant_names;  // by GUID prefix
  std::map<std::string, DiscoveredEndpoint> endpoints;   // by GUID
  std::unique_ptr<framework::DdsParticipant> dds;
  std::string own_prefix;  // this program's participant: its own endpoints (a type catalog's reader) are not shown

  void on_participant_discovery(fdds::DomainParticipant*, rtps::ParticipantDiscoveryInfo&& info) override {
    const std::string prefix = text(info.info.m_guid.guidPrefix);
    std::lock_guard<std::mutex> lock(mutex);
    if (info.status == rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT ||
        info.status == rtps::ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT) {
      participant_names[prefix] = info.info.m_participantName.to_string();
      return;
    }
    participant_names.erase(prefix);
    for (auto it = endpoints.begin(); it != endpoints.end();)
      it = it->second.participant_guid_prefix == prefix ? endpoints.erase(it) : std::next(it);
  }

  void on_publisher_discovery(fdds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    DiscoveredEndpoint e;
    e.writer = true;
    e.guid = text(info.info.guid());
    e.participant_guid_prefix = text(info.info.guid().guidPrefix);
    e.topic = info.info.topicName().to_string();
    e.dds_type = info.info.typeName().to_string();
    e.keyed = info.info.topicKind() == rtps::WITH_KEY;
    fillQos(e, info.info.m_qos);
    update(e, info.status == rtps::WriterDiscoveryInfo::REMOVED_WRITER);
  }

  void on_subscriber_discovery(fdds::DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) override {
    DiscoveredEndpoint e;
    e.writer = false;
    e.guid = text(info.info.guid());
    e.participant_guid_prefix = text(info.info.guid().guidPrefix);
    e.topic = info.info.topicName().to_string();
    e.dds_type = info.info.typeName().to_string();
    e.keyed = info.info.topicKind() == rtps::WITH_KEY;
    fillQos(e, info.info.m_qos);
    update(e, info.status == rtps::ReaderDiscoveryInfo::REMOVED_READER);
  }

  void update(const DiscoveredEndpoint& e, bool removed) {
    std::lock_guard<std::mutex> lock(mutex);
    if (removed)
      endpoints.erase(e.guid);
    else
      endpoints[e.guid] = e;
  }
};

TopicDiscovery::TopicDiscovery(int domain, const std::vector<std::pair<std::string, std::string>>& properties)
    : impl_(std::make_unique<Impl>()) {
  framework::ParticipantOptions po;
  po.name = "singularis/topic";
  po.quick_discovery = true;
  po.listener = impl_.get();
  po.properties = properties;
  impl_->dds = std::make_unique<framework::DdsParticipant>(domain, po);
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->own_prefix = text(impl_->dds->get()->guid().guidPrefix);
}

TopicDiscovery::~TopicDiscovery() { impl_->dds.reset(); }

std::vector<DiscoveredTopic> TopicDiscovery::topics() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  std::map<std::string, DiscoveredTopic> by_name;
  for (const auto& [guid, e0] : impl_->endpoints) {
    if (e0.participant_guid_prefix == impl_->own_prefix) continue;
    DiscoveredEndpoint e = e0;
    auto p = impl_->participant_names.find(e.participant_guid_prefix);
    if (p != impl_->participant_names.end()) e.participant = p->second;
    DiscoveredTopic& t = by_name[e.topic];
    t.name = e.topic;
    if (std::find(t.dds_types.begin(), t.dds_types.end(), e.dds_type) == t.dds_types.end())
      t.dds_types.push_back(e.dds_type);
    (e.writer ? t.writers : t.readers).push_back(e);
  }
  std::vector<DiscoveredTopic> out;
  for (auto& [name, t] : by_name) out.push_back(std::move(t));
  return out;
}

std::string TopicDiscovery::writerType(const std::string& topic, bool* reliable) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  std::string type;
  if (reliable != nullptr) *reliable = true;
  for (const auto& [guid, e] : impl_->endpoints)
    if (e.writer && e.topic == topic && e.participant_guid_prefix != impl_->own_prefix) {
      type = e.dds_type;
      if (reliable != nullptr && e.reliability != "RELIABLE") *reliable = false;
    }
  return type;
}

std::vector<std::string> TopicDiscovery::describeWriters(const std::string& topic) const {
  std::vector<std::string> out;
  for (const DiscoveredTopic& t : topics()) {
    if (t.name != topic) continue;
    for (const DiscoveredEndpoint& w : t.writers) {
      std::string partitions;
      for (const std::string& n : w.partitions) partitions += (partitions.empty() ? "" : ", ") + n;
      std::string rep;
      bool xcdr1 = false;
      for (const std::string& r : w.representations) {
        rep += (rep.empty() ? "" : ", ") + r;
        xcdr1 = xcdr1 || r == "XCDR1";
      }
      out.push_back("participant '" + w.participant + "' (guid " + w.participant_guid_prefix + ") offers " +
                    w.reliability + ", " + w.durability + ", deadline " + w.deadline + ", liveliness " +
                    w.liveliness + ", " + w.ownership + " ownership, partitions " +
                    (partitions.empty() ? "(default)" : partitions) + ", " + (w.keyed ? "WITH_KEY" : "NO_KEY") +
                    " topic, type '" + w.dds_type + "', data representation " + rep +
                    (xcdr1 ? "" : " only (Fast DDS 2.9 reads XCDR1 only)"));
    }
  }
  return out;
}

std::pair<int, int> TopicDiscovery::writersReadable(const std::string& topic) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  int seen = 0, readable = 0;
  for (const auto& [guid, e] : impl_->endpoints) {
    if (!e.writer || e.topic != topic) continue;
    ++seen;
    if (std::find(e.representations.begin(), e.representations.end(), "XCDR1") != e.representations.end()) ++readable;
  }
  return {seen, readable};
}

framework::DdsParticipant& TopicDiscovery::participant() { return *impl_->dds; }

}  // namespace singularis::cli
