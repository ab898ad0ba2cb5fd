#include "singularis/record/raw_reader.hpp"

#include "singularis/framework/type_advertisement.hpp"
#include "singularis/record/raw_type.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <stdexcept>

namespace singularis::record {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

std::optional<KnownTopic> discoveredTopic(const eprosima::fastrtps::rtps::WriterDiscoveryInfo& info,
                                          const TopicFilter& filter) {
  if (info.status != eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) return std::nullopt;
  KnownTopic t;
  t.name = info.info.topicName().to_string();
  t.dds_type = info.info.typeName().to_string();
  t.reliable = info.info.m_qos.m_reliability.kind == fdds::RELIABLE_RELIABILITY_QOS;
  // The type topic is the tools' own (TypeCatalog reads it): what it says is in every channel's
  // schema, so it is neither recorded nor served.
  if (t.name == framework::kTypeTopic) return std::nullopt;
  if (!filter.accepts(t.name)) return std::nullopt;
  return t;
}

const framework::TopicType* findTopicType(const std::vector<framework::TopicType>& types, const std::string& dds_name) {
  for (const framework::TopicType& c : types)
    if (c.dds_name == dds_name) return &c;
  return nullptr;
}

std::string notInCatalog(const std::string& dds_type, const std::string& who) {
  return "type '" + dds_type + "' is not in the " + who + "'s type catalog (the framework's types and those of the " +
         "plugins it was given): it cannot describe it, so it is not " + (who == "recorder" ? "recorded" : "served");
}

void registerRawType(fdds::DomainParticipant& participant, const framework::TopicType& type,
                     std::set<std::string>& registered) {
  if (!registered.insert(type.dds_name).second) return;
  if (const fdds::TypeSupport there = participant.find_type(type.dds_name); !there.empty()) {
    if (dynamic_cast<const RawType*>(there.get()) != nullptr) return;
    throw std::runtime_error("type '" + type.dds_name + "' is registered with the participant as its generated type: " +
                             "it cannot be read as raw samples too");
  }
  fdds::TypeSupport support(new RawType(type.dds_name, type.max_serialized_size));
  if (support.register_type(&participant) != ReturnCode_t::RETCODE_OK)
    throw std::runtime_error("Fast DDS could not register type '" + type.dds_name + "'");
}

fdds::TopicDescription* rawTopic(fdds::DomainParticipant& participant, const std::string& name,
                                 const framework::TopicType& type) {
  if (fdds::TopicDescription* t = participant.lookup_topicdescription(name)) {
    if (t->get_type_name() != type.dds_name)
      throw std::runtime_error("topic '" + name + "' is read as type " + t->get_type_name() + " already, not " +
                               type.dds_name);
    return t;
  }
  std::set<std::string> once;
  registerRawType(participant, type, once);
  fdds::Topic* t = participant.create_topic(name, type.dds_name, fdds::TOPIC_QOS_DEFAULT);
  if (t == nullptr) throw std::runtime_error("Fast DDS could not create topic '" + name + "'");
  return t;
}

fdds::DataReaderQos rawReaderQos(fdds::DataReaderQos q, bool reliable) {
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  // Data-sharing off: the raw type is not bounded to Fast DDS, and even a bounded type's
  // data-sharing reader got only ~500 msg/s from a flow-controlled reliable writer in a trial
  // (components/record/README.md); the writers reach us through SHM or UDP.
  q.data_sharing().off();
  q.resource_limits().max_instances = 1;
  if (reliable) {
    q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  } else {
    q.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
    q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = 4096;
  }
  q.resource_limits().max_samples = 4096;
  q.resource_limits().max_samples_per_instance = 4096;
  q.resource_limits().allocated_samples = 256;
  // Acknowledge a heartbeat at once (5 ms by default): a flow-controlled writer (lockstep, a
  // replay) waits for these acknowledgements, so their delay is the subscriber's pace.
  q.reliable_reader_qos().times.heartbeatResponseDelay = eprosima::fastrtps::Duration_t(0, 0);
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  return q;
}

}  // namespace singularis::record
