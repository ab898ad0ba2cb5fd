#include "discovery.hpp"

#include <fastdds/dds/core/status/IncompatibleQosStatus.hpp>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/rtps/reader/ReaderDiscoveryInfo.h>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>

#include <algorithm>
#include <cstring>
#include <iterator>

namespace singularis::framework::rt {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

namespace {

template <class Guid>
std::array<std::uint8_t, 16> guidBytes(const Guid& g) {
  std::array<std::uint8_t, 16> b{};
  std::copy(std::begin(g.guidPrefix.value), std::end(g.guidPrefix.value), b.begin());
  std::copy(std::begin(g.entityId.value), std::end(g.entityId.value), b.begin() + 12);
  return b;
}

}  // namespace

const char* policyName(std::uint32_t id) {
  switch (id) {
    case fdds::RELIABILITY_QOS_POLICY_ID:
      return "RELIABILITY";
    case fdds::DURABILITY_QOS_POLICY_ID:
      return "DURABILITY";
    case fdds::DEADLINE_QOS_POLICY_ID:
      return "DEADLINE";
    case fdds::LIVELINESS_QOS_POLICY_ID:
      return "LIVELINESS";
    case fdds::OWNERSHIP_QOS_POLICY_ID:
      return "OWNERSHIP";
    case fdds::PARTITION_QOS_POLICY_ID:
      return "PARTITION";
    case fdds::HISTORY_QOS_POLICY_ID:
      return "HISTORY";
    case fdds::DATAREPRESENTATION_QOS_POLICY_ID:
      return "DATA_REPRESENTATION";
    case fdds::DESTINATIONORDER_QOS_POLICY_ID:
      return "DESTINATION_ORDER";
    case fdds::PRESENTATION_QOS_POLICY_ID:
      return "PRESENTATION";
    case fdds::TYPECONSISTENCYENFORCEMENT_QOS_POLICY_ID:
      return "TYPE_CONSISTENCY_ENFORCEMENT";
    default:
      return "another policy";
  }
}

void Discovery::on_participant_discovery(fdds::DomainParticipant*, rtps::ParticipantDiscoveryInfo&& info) {
  GuidPrefix p{};
  std::copy(std::begin(info.info.m_guid.guidPrefix.value), std::end(info.info.m_guid.guidPrefix.value), p.begin());
  const bool gone = info.status == rtps::ParticipantDiscoveryInfo::REMOVED_PARTICIPANT ||
                    info.status == rtps::ParticipantDiscoveryInfo::DROPPED_PARTICIPANT;
  std::lock_guard<std::mutex> lock(m_);
  auto it =
      std::find_if(participants_.begin(), participants_.end(), [&](const Participant& x) { return x.prefix == p; });
  if (gone) {
    if (it != participants_.end()) participants_.erase(it);
    return;
  }
  if (it == participants_.end()) it = participants_.insert(participants_.end(), Participant{p, {}});
  it->name = info.info.m_participantName.to_string();
}

namespace {

template <class Qos>
std::vector<std::int16_t> representationOf(const Qos& q) {
  std::vector<std::int16_t> v;
  for (const auto id : q.representation.m_value) v.push_back(static_cast<std::int16_t>(id));
  return v;
}

}  // namespace

std::string describeRepresentation(const std::vector<std::int16_t>& r) {
  if (r.empty()) return "XCDR1 (the default)";
  std::string s;
  bool xcdr1 = false;
  for (const std::int16_t id : r) {
    xcdr1 = xcdr1 || id == fdds::XCDR_DATA_REPRESENTATION;
    s += (s.empty() ? "" : ", ") + std::string(id == fdds::XCDR_DATA_REPRESENTATION    ? "XCDR1"
                                               : id == fdds::XCDR2_DATA_REPRESENTATION ? "XCDR2"
                                               : id == fdds::XML_DATA_REPRESENTATION   ? "XML"
                                                                                       : "id " + std::to_string(id));
  }
  return xcdr1 ? s : s + " only (Fast DDS 2.9 reads XCDR1 only)";
}

void Discovery::on_publisher_discovery(fdds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) {
  RemoteEndpoint e{guidBytes(info.info.guid()), info.info.topicName().to_string(), true, endpointQos(info.info.m_qos),
                   representationOf(info.info.m_qos)};
  record(std::move(e), info.status == rtps::WriterDiscoveryInfo::REMOVED_WRITER);
}

void Discovery::on_subscriber_discovery(fdds::DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) {
  RemoteEndpoint e{guidBytes(info.info.guid()), info.info.topicName().to_string(), false,
                   endpointQos(info.info.m_qos), representationOf(info.info.m_qos)};
  record(std::move(e), info.status == rtps::ReaderDiscoveryInfo::REMOVED_READER);
}

void Discovery::record(RemoteEndpoint&& e, bool removed) {
  std::lock_guard<std::mutex> lock(m_);
  auto it =
      std::find_if(endpoints_.begin(), endpoints_.end(), [&](const RemoteEndpoint& x) { return x.guid == e.guid; });
  if (removed) {
    if (it != endpoints_.end()) endpoints_.erase(it);
  } else if (it == endpoints_.end()) {
    endpoints_.push_back(std::move(e));
  } else {
    *it = std::move(e);
  }
}

void Discovery::on_offered_incompatible_qos(fdds::DataWriter*, const fdds::OfferedIncompatibleQosStatus&) {
  incompatible_.fetch_add(1, std::memory_order_relaxed);
}

void Discovery::on_requested_incompatible_qos(fdds::DataReader*, const fdds::RequestedIncompatibleQosStatus&) {
  incompatible_.fetch_add(1, std::memory_order_relaxed);
}

std::vector<RemoteEndpoint> Discovery::endpoints(const std::string& topic, bool writers) const {
  std::vector<RemoteEndpoint> v;
  std::lock_guard<std::mutex> lock(m_);
  for (const RemoteEndpoint& e : endpoints_)
    if (e.topic == topic && e.writer == writers) v.push_back(e);
  return v;
}

std::vector<std::string> Discovery::incompatibleWith(const std::string& topic, const EndpointQos& mine,
                                                    bool mine_writes) const {
  std::vector<std::string> v;
  for (const RemoteEndpoint& e : endpoints(topic, !mine_writes)) {
    const auto bad = mine_writes ? checkCompatibility(mine, e.qos) : checkCompatibility(e.qos, mine);
    if (bad.empty()) continue;
    std::string line = std::string(e.writer ? "writer" : "reader") + " of " + participant(e.guid.data()) +
                       (e.writer ? " offers " : " requests ") + describeMatching(e.qos) + ", this " +
                       (mine_writes ? "writer offers " : "reader requests ") + describeMatching(mine);
    for (const QosIncompatibility& b : bad) line += "; " + b.policy + ": " + b.detail;
    v.push_back(std::move(line));
  }
  return v;
}

std::vector<std::string> Discovery::describeEndpoints(const std::string& topic, bool writers) const {
  std::vector<std::string> v;
  for (const RemoteEndpoint& e : endpoints(topic, writers))
    v.push_back(participant(e.guid.data()) + (writers ? " offers " : " requests ") + describeMatching(e.qos) +
                ", data representation " + describeRepresentation(e.representation));
  return v;
}

std::string Discovery::participant(const std::uint8_t* prefix) const {
  const std::string guid = "(guid " + guidText(prefix, 12) + ")";
  std::lock_guard<std::mutex> lock(m_);
  for (const Participant& p : participants_)
    if (std::memcmp(p.prefix.data(), prefix, p.prefix.size()) == 0) return "participant '" + p.name + "' " + guid;
  return "participant " + guid + " (not discovered)";
}

bool Discovery::nameOf(const std::uint8_t* prefix, std::string& name) const {
  std::lock_guard<std::mutex> lock(m_);
  for (const Participant& p : participants_)
    if (std::memcmp(p.prefix.data(), prefix, p.prefix.size()) == 0) {
      name = p.name;
      return true;
    }
  return false;
}

}  // namespace singularis::framework::rt

namespace singularis::framework {
const char* qosPolicyName(std::uint32_t policy_id) { return rt::policyName(policy_id); }
}  // namespace singularis::framework
