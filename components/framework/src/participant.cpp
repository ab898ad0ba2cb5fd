#include "singularis/framework/participant.hpp"

#include "singularis/framework/topic_type.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/UDPv6TransportDescriptor.h>
#include <ifaddrs.h>
#include <limits.h>
#include <linux/if_packet.h>
#include <net/if.h>
#include <stdlib.h>

#include <algorithm>
#include <array>
#include <vector>

namespace singularis::framework {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

bool loadProfileFile(const std::string& path) {
  char buf[PATH_MAX];
  const std::string name = ::realpath(path.c_str(), buf) ? std::string(buf) : path;
  return fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(name) == ReturnCode_t::RETCODE_OK;
}

DdsParticipant::DdsParticipant(int domain, const ParticipantOptions& o) : context_(o.context) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos q = factory->get_default_participant_qos();
  if (!o.profile.empty() && factory->get_participant_qos_from_profile(o.profile, q) != ReturnCode_t::RETCODE_OK)
    throw DdsSetupError(where("participant profile '" + o.profile + "' not found"));
  if (o.profile.empty() && o.quick_discovery) {
    auto& disc = q.wire_protocol().builtin.discovery_config;
    disc.initial_announcements.count = 5;
    disc.initial_announcements.period = eprosima::fastrtps::Duration_t(0, 20000000u);
    disc.leaseDuration = eprosima::fastrtps::Duration_t(10, 0);
    disc.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(2, 0);
  }
  if (!o.name.empty()) q.name(o.name.c_str());
  for (const auto& [name, value] : o.properties) q.properties().properties().emplace_back(name, value);
  if (o.udp_only) {
    using eprosima::fastdds::rtps::TransportDescriptorInterface;
    auto& t = q.transport();
    std::vector<std::shared_ptr<TransportDescriptorInterface>> udp;
    if (!t.use_builtin_transports)
      for (const auto& d : t.user_transports)
        if (std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(d) ||
            std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv6TransportDescriptor>(d))
          udp.push_back(d);
    if (udp.empty()) udp.push_back(std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
    t.use_builtin_transports = false;
    t.user_transports = std::move(udp);
  }
  participant_ = o.listener != nullptr
                     ? factory->create_participant(static_cast<fdds::DomainId_t>(domain), q, o.listener,
                                                   o.incompatible_qos ? fdds::StatusMask::offered_incompatible_qos() <<
                                                                            fdds::StatusMask::requested_incompatible_qos()
                                                                      : fdds::StatusMask::none())
                     : factory->create_participant(static_cast<fdds::DomainId_t>(domain), q);
  if (participant_ == nullptr)
    throw DdsSetupError(where("Fast DDS could not create a participant on domain " + std::to_string(domain) +
                              (o.profile.empty() ? std::string() : " with profile '" + o.profile + "'") +
                              (o.properties.empty() ? std::string() : " (its security files were refused)")));
}

DdsParticipant::~DdsParticipant() { reset(); }

void DdsParticipant::reset() {
  topics_.clear();
  types_.clear();
  publisher_ = nullptr;
  subscriber_ = nullptr;
  if (participant_ == nullptr) return;
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  participant_ = nullptr;
}

std::string DdsParticipant::where(const std::string& what) const {
  return context_.empty() ? what : context_ + ": " + what;
}

fdds::Publisher* DdsParticipant::publisher() {
  if (publisher_ == nullptr && participant_ != nullptr) {
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    if (publisher_ == nullptr) throw DdsSetupError(where("Fast DDS could not create a publisher"));
  }
  return publisher_;
}

fdds::Subscriber* DdsParticipant::subscriber() {
  if (subscriber_ == nullptr && participant_ != nullptr) {
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (subscriber_ == nullptr) throw DdsSetupError(where("Fast DDS could not create a subscriber"));
  }
  return subscriber_;
}

fdds::Topic* DdsParticipant::topic(const std::string& name, const TopicType& type) {
  const auto it = topics_.find(name);
  if (it != topics_.end()) return it->second;
  if (participant_->find_type(type.dds_name).empty()) {
    if (type.make_support == nullptr)
      throw DdsSetupError(where("topic type " + type.dds_name +
                                " was described from a plugin's manifest, not loaded: it has no type support"));
    fdds::TypeSupport support(type.make_support());
    if (support.register_type(participant_) != ReturnCode_t::RETCODE_OK)
      throw DdsSetupError(where("Fast DDS refused to register type " + type.dds_name));
    types_.push_back(&type);
  }
  fdds::Topic* t = participant_->create_topic(name, type.dds_name, fdds::TOPIC_QOS_DEFAULT);
  if (t == nullptr)
    throw DdsSetupError(where("Fast DDS could not create topic '" + name + "' of type " + type.dds_name));
  topics_[name] = t;
  return t;
}

std::uint16_t dataSharingDomain(const std::string& deployment_name) {
  // FNV-1a over the name and this network namespace's MAC addresses (sorted: their order is not
  // the kernel's promise).
  std::vector<std::array<unsigned char, 6>> macs;
  ifaddrs* list = nullptr;
  if (::getifaddrs(&list) == 0) {
    for (const ifaddrs* a = list; a != nullptr; a = a->ifa_next) {
      if (a->ifa_addr == nullptr || a->ifa_addr->sa_family != AF_PACKET) continue;
      const auto* ll = reinterpret_cast<const sockaddr_ll*>(a->ifa_addr);
      std::array<unsigned char, 6> m{};
      std::copy(ll->sll_addr, ll->sll_addr + std::min<std::size_t>(ll->sll_halen, m.size()), m.begin());
      macs.push_back(m);
    }
    ::freeifaddrs(list);
  }
  std::sort(macs.begin(), macs.end());
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&h](unsigned char c) {
    h ^= c;
    h *= 1099511628211ULL;
  };
  for (char c : deployment_name) mix(static_cast<unsigned char>(c));
  mix(0);
  for (const auto& m : macs)
    for (unsigned char c : m) mix(c);
  return static_cast<std::uint16_t>((h >> 48) ^ (h >> 32) ^ (h >> 16) ^ h);
}

fdds::DataWriterQos serviceWriterQos(DdsParticipant& participant) {
  fdds::DataWriterQos q = participant.publisher()->get_default_datawriter_qos();
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 32;
  q.data_sharing().off();
  // A sample a reader missed (it had not matched this writer yet) is repaired at the next
  // heartbeat: 20 ms rather than Fast DDS's 3 s.
  q.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 20000000u);
  return q;
}

fdds::DataReaderQos serviceReaderQos(DdsParticipant& participant) {
  fdds::DataReaderQos q = participant.subscriber()->get_default_datareader_qos();
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 32;
  q.data_sharing().off();
  return q;
}

}  // namespace singularis::framework
