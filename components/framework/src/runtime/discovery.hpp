// What the process's participant knows of the others on its domain now, for the diagnostics
// of endpoints that do not match: each remote participant's name and GUID prefix, each remote
// writer and reader (topic, GUID, the QoS it announced), and how many incompatible-QoS events DDS
// has raised on this participant's writers and readers.
//
// Threads: Fast DDS's discovery and event threads call the listener; they only copy what they are
// given into the tables under a mutex (never taken by a component thread) or bump an atomic
// counter. The thread that waits for matching (and Runtime::wait later) reads copies of the
// tables. Nothing here runs in a control cycle.
#pragma once

#include "singularis/framework/qos.hpp"
#include "trust.hpp"

#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include <array>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

namespace singularis::framework::rt {

struct RemoteEndpoint {
  std::array<std::uint8_t, 16> guid{};
  std::string topic;
  bool writer = false;  // a DataWriter (else a DataReader)
  EndpointQos qos;
  // The data representations it announced (DDS ids: 0 XCDR1, 1 XML, 2 XCDR2; empty: the default,
  // XCDR1). Fast DDS 2.9 reads and writes XCDR1 only.
  std::vector<std::int16_t> representation;
};

// "XCDR1", "XCDR2 only", "XCDR1, XCDR2" of an announced representation list.
std::string describeRepresentation(const std::vector<std::int16_t>& representation);

class Discovery final : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;
  void on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant*,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override;
  void on_offered_incompatible_qos(eprosima::fastdds::dds::DataWriter*,
                                   const eprosima::fastdds::dds::OfferedIncompatibleQosStatus&) override;
  void on_requested_incompatible_qos(eprosima::fastdds::dds::DataReader*,
                                     const eprosima::fastdds::dds::RequestedIncompatibleQosStatus&) override;

  // The remote writers (writers = true) or readers of `topic` seen so far (a copy).
  std::vector<RemoteEndpoint> endpoints(const std::string& topic, bool writers) const;
  // "participant 'name' (guid 01.0f.…)" of the participant with this GUID prefix ("participant
  // (guid …), not discovered" if unknown).
  std::string participant(const std::uint8_t* prefix) const;
  // The name the participant with this GUID prefix announced (false if not discovered).
  bool nameOf(const std::uint8_t* prefix, std::string& name) const;
  // Every remote endpoint of `topic` of the other kind whose QoS would not match `mine` (this
  // participant's writer when `mine_writes`), one line each: "writer of participant 'rig' (guid
  // 01.0f.…) offers BEST_EFFORT, VOLATILE, …: reliability: the reader requests RELIABLE but the
  // writer offers BEST_EFFORT".
  std::vector<std::string> incompatibleWith(const std::string& topic, const EndpointQos& mine, bool mine_writes) const;
  // Every remote writer (writers = true) or reader of `topic`, one line each: "participant 'rig'
  // (guid 01.0f.…) offers RELIABLE, VOLATILE, …, data representation XCDR2 only".
  std::vector<std::string> describeEndpoints(const std::string& topic, bool writers) const;
  // How many incompatible-QoS events DDS has raised so far (any endpoint of the participant).
  std::uint64_t incompatibleEvents() const noexcept { return incompatible_.load(std::memory_order_relaxed); }

 private:
  // Adds, updates or (removed) forgets a remote endpoint: the tables hold what is on the domain now.
  void record(RemoteEndpoint&& e, bool removed);

  struct Participant {
    GuidPrefix prefix{};
    std::string name;
  };
  mutable std::mutex m_;
  std::vector<Participant> participants_;
  std::vector<RemoteEndpoint> endpoints_;
  std::atomic<std::uint64_t> incompatible_{0};
};

// DDS's name of a policy of an incompatible-QoS status: "RELIABILITY", "DURABILITY", "DEADLINE",
// "HISTORY", "DATA_REPRESENTATION", ...
const char* policyName(std::uint32_t policy_id);

}  // namespace singularis::framework::rt
