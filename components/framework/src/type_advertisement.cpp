#include "singularis/framework/type_advertisement.hpp"

#include "singularis/framework/participant.hpp"

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include <memory>

namespace singularis::framework {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

template <class Qos>
void typeTopicQos(Qos& q) {
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = kMaxAdvertisedTypes;
  q.resource_limits().max_samples = kMaxAdvertisedTypes;
  q.resource_limits().max_instances = 1;
  q.resource_limits().max_samples_per_instance = kMaxAdvertisedTypes;
  q.resource_limits().allocated_samples = 16;
  q.data_sharing().off();
  // A description is up to 64 KiB and most are a few: memory per sample as it comes.
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_RESERVE_MEMORY_MODE;
}

}  // namespace

fdds::DataWriterQos typeWriterQos(DdsParticipant& participant) {
  fdds::DataWriterQos q = participant.publisher()->get_default_datawriter_qos();
  typeTopicQos(q);
  // A reader that joins later is repaired at the next heartbeat: 100 ms rather than 3 s.
  q.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100000000u);
  return q;
}

fdds::DataReaderQos typeReaderQos(DdsParticipant& participant) {
  fdds::DataReaderQos q = participant.subscriber()->get_default_datareader_qos();
  typeTopicQos(q);
  // Many writers (every process of every deployment on the domain) may each hold up to the depth.
  q.resource_limits().max_samples = 16 * kMaxAdvertisedTypes;
  q.reliable_reader_qos().times.heartbeatResponseDelay = eprosima::fastrtps::Duration_t(0, 0);
  return q;
}

bool describeType(const TopicType& type, const std::string& deployment, const std::string& process,
                  msg::TypeDescription& out, std::string& why) {
  if (type.idl.empty()) {
    why = "it has no IDL text";
    return false;
  }
  if (type.idl.size() > msg::TYPE_IDL_LENGTH) {
    why = "its IDL text is " + std::to_string(type.idl.size()) + " bytes, more than the " +
          std::to_string(msg::TYPE_IDL_LENGTH) + " a TypeDescription holds";
    return false;
  }
  if (type.dds_name.empty() || type.dds_name.size() > msg::TYPE_NAME_LENGTH) {
    why = "its DDS name is empty or longer than " + std::to_string(msg::TYPE_NAME_LENGTH) + " bytes";
    return false;
  }
  out.stamp().cycle(0);
  out.stamp().time(0.0);
  out.type_name(type.dds_name);
  out.max_serialized_size(type.max_serialized_size);
  out.idl(type.idl);
  out.deployment(deployment.substr(0, msg::NAME_LENGTH));
  out.process(process.substr(0, msg::NAME_LENGTH));
  return true;
}

TypeAdvertiser::TypeAdvertiser(DdsParticipant& participant, std::string deployment, std::string process)
    : deployment_(std::move(deployment)), process_(std::move(process)) {
  fdds::Topic* topic = participant.topic(kTypeTopic, TopicTraits<msg::TypeDescription>::type());
  writer_ = participant.publisher()->create_datawriter(topic, typeWriterQos(participant), nullptr,
                                                       fdds::StatusMask::none());
  if (writer_ == nullptr)
    throw DdsSetupError("Fast DDS could not create the writer of the type topic '" + std::string(kTypeTopic) + "'");
}

std::vector<std::string> TypeAdvertiser::advertise(const std::vector<const TopicType*>& types) {
  std::vector<std::string> warnings;
  for (const TopicType* t : types) {
    if (t == nullptr || written_.count(t->dds_name) > 0 || refused_.count(t->dds_name) > 0) continue;
    auto sample = std::make_unique<msg::TypeDescription>();  // 64 KiB: not on the stack
    std::string why;
    bool ok = describeType(*t, deployment_, process_, *sample, why);
    if (ok && written_.size() >= static_cast<std::size_t>(kMaxAdvertisedTypes)) {
      ok = false;
      why = "the participant already advertises " + std::to_string(kMaxAdvertisedTypes) + " types";
    }
    if (ok) {
      try {
        ok = writer_->write(sample.get(), fdds::HANDLE_NIL) == ReturnCode_t::RETCODE_OK;
      } catch (const std::exception& e) {
        ok = false;
        why = std::string("Fast DDS threw: ") + e.what();
      }
      if (!ok && why.empty()) why = "Fast DDS refused to write its description";
    }
    if (ok) {
      written_.insert(t->dds_name);
    } else {
      refused_.insert(t->dds_name);
      warnings.push_back("type '" + t->dds_name + "' is not advertised on " + kTypeTopic + ": " + why +
                         " (programs without its plugin cannot decode its topics)");
    }
  }
  return warnings;
}

}  // namespace singularis::framework
