// The independent end of the topic pub test (test_wire_types.py): a plain Fast DDS program with
// the fastddsgen-generated JointTorqueCommand, no Singularis library, that reads a topic
// (reliable, transient-local, as a tool's reader would) and prints every sample it takes as one
// line of its members, decoded by the generated code:
//
//   plain_torque_reader DOMAIN TOPIC COUNT
//
// Prints "ready" once its reader exists, then one line per sample
// ("cycle C dof D tau t0 .. t11 source S law L replan E M"), and exits 0 after COUNT samples, or
// 2 after 60 s without them.
#include "singularis/msg/JointTorqueCommandPubSubTypes.h"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

namespace fdds = eprosima::fastdds::dds;

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: plain_torque_reader DOMAIN TOPIC COUNT\n");
    return 2;
  }
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos pq = fdds::PARTICIPANT_QOS_DEFAULT;
  pq.name("plain_torque_reader");
  fdds::DomainParticipant* part = factory->create_participant(std::atoi(argv[1]), pq);
  if (part == nullptr) return 2;
  fdds::TypeSupport type(new singularis::msg::JointTorqueCommandPubSubType());
  type.register_type(part);
  fdds::Topic* topic = part->create_topic(argv[2], type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  q.data_sharing().off();
  fdds::DataReader* reader =
      topic == nullptr ? nullptr : part->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT)->create_datareader(topic, q);
  if (reader == nullptr) return 2;
  std::printf("ready\n");
  std::fflush(stdout);
  const long want = std::atol(argv[3]);
  long got = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (got < want && std::chrono::steady_clock::now() < until) {
    singularis::msg::JointTorqueCommand c;
    fdds::SampleInfo info;
    if (reader->take_next_sample(&c, &info) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    if (!info.valid_data) continue;
    std::printf("cycle %llu dof %u tau", static_cast<unsigned long long>(c.stamp().cycle()), c.dof());
    for (double t : c.tau()) std::printf(" %.17g", t);
    std::printf(" source %s law %s replan %d %.17g\n", c.source().c_str(), c.law().c_str(), c.replan().enabled() ? 1 : 0,
                c.replan().max_speed());
    std::fflush(stdout);
    ++got;
  }
  part->delete_contained_entities();
  factory->delete_participant(part);
  return got == want ? 0 : 2;
}
