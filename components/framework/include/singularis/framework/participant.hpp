// A DDS DomainParticipant created the one way every Singularis program creates it: the runtime
// (one per process of a deployment), the service clients (singularis switch), the recorder and
// replayer, the benchmarks. Creation is checked and a failure throws one message naming what was
// asked for (domain, profile); the destructor deletes every contained entity
// (delete_contained_entities), then the participant.
//
// Also the QoS of the framework's request/reply services (switch and load requests and replies:
// reliable, volatile, keep last 32, no data-sharing, 20 ms heartbeats), written once for the
// services and their clients.
//
// Not for a real-time thread: it creates and deletes DDS entities.
#pragma once

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace eprosima::fastdds::dds {
class DomainParticipant;
class DomainParticipantListener;
class Publisher;
class Subscriber;
class Topic;
}  // namespace eprosima::fastdds::dds

namespace singularis::framework {

struct TopicType;

// A participant that could not be created (or a publisher, subscriber, type or topic of it).
class DdsSetupError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ParticipantOptions {
  std::string name;     // the participant's name, as DDS tools show it
  std::string profile;  // a participant profile of the loaded profile files; "": Fast DDS's defaults
  // Without a profile: 5 initial announcements 20 ms apart and a 10 s lease (the figures of the
  // deployments' singularis_participant profile), so that a tool discovers a deployment at once.
  bool quick_discovery = false;
  // Called by DDS threads for the participant's discovery events, and for the statuses of
  // `incompatible_qos` of its writers and readers (which have no listener of their own).
  eprosima::fastdds::dds::DomainParticipantListener* listener = nullptr;
  // The listener also hears on_offered_incompatible_qos and on_requested_incompatible_qos (else
  // StatusMask::none(): discovery only).
  bool incompatible_qos = false;
  // UDPv4 only: the profile's UDP transports, or Fast DDS's default UDPv4 one, without shared
  // memory. For traffic that must not wait on another process (the processes' supervision): a
  // process killed inside a shared-memory operation can hold its lock, and Fast DDS 2.9 then
  // blocks a sender for its 1 s interprocess lock timeout, or throws from it.
  bool udp_only = false;
  // Participant properties added to the profile's (the dds.sec.* of DDS Security:
  // securityProperties() of singularis/framework/security.hpp).
  std::vector<std::pair<std::string, std::string>> properties;
  // What every error message starts with ("deploy.xml:12:3: process 'control'"); "": nothing.
  std::string context;
};

// Loads a Fast DDS XML profile file under its canonical path (Fast DDS caches files by name and
// refuses a second load of the same profiles under another name). False if Fast DDS refuses it.
bool loadProfileFile(const std::string& path);

class DdsParticipant {
 public:
  // Throws DdsSetupError: "<context>: Fast DDS could not create a participant on domain N" (or
  // "participant profile 'p' not found").
  DdsParticipant(int domain, const ParticipantOptions& options);
  ~DdsParticipant();
  DdsParticipant(const DdsParticipant&) = delete;
  DdsParticipant& operator=(const DdsParticipant&) = delete;

  eprosima::fastdds::dds::DomainParticipant* get() const noexcept { return participant_; }
  // The participant's one publisher and one subscriber, created on first use (checked).
  eprosima::fastdds::dds::Publisher* publisher();
  eprosima::fastdds::dds::Subscriber* subscriber();
  // The topic `name` of `type`, registering the type and creating the topic on first use.
  eprosima::fastdds::dds::Topic* topic(const std::string& name, const TopicType& type);
  // Every type registered through topic(), in registration order (what the participant advertises
  // on the type topic: type_advertisement.hpp).
  const std::vector<const TopicType*>& types() const noexcept { return types_; }

  // Deletes every contained entity, then the participant (the destructor calls it). Idempotent.
  void reset();

 private:
  std::string where(const std::string& what) const;

  std::string context_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::vector<const TopicType*> types_;
};

// The data-sharing domain of a deployment's writers and readers (Fast DDS's DataSharingQosPolicy
// domain id): a hash of the deployment's name and of this host's network interfaces (their MAC
// addresses, as Fast DDS's own default id: processes of one host and network namespace share it,
// hosts and namespaces do not). A writer or reader outside the deployment keeps its default domain
// and so never shares memory with the deployment's endpoints: it reaches them through a transport.
// (A foreign data-sharing writer flooding a reader's pool at 10 kHz crashed the reading process in
// Fast DDS 2.9.1's DataSharingListener::process_new_data, and one that disappears has made that
// listener spin: docs/security.md, "Floods".) A tool that reads a deployment's topics by its file
// (the recorder) may use it too.
std::uint16_t dataSharingDomain(const std::string& deployment_name);

// The request/reply services' QoS (see the header comment), from the defaults of `participant`'s
// publisher or subscriber.
eprosima::fastdds::dds::DataWriterQos serviceWriterQos(DdsParticipant& participant);
eprosima::fastdds::dds::DataReaderQos serviceReaderQos(DdsParticipant& participant);

}  // namespace singularis::framework
