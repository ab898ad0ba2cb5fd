// QoS profiles: the deployment names Fast DDS XML profiles (standard Fast DDS profile files, no
// QoS syntax of our own); this is how the validator finds them and checks that a writer and a
// reader bound to one topic would match.
#pragma once

#include "singularis/framework/diagnostics.hpp"

#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace eprosima::fastdds::dds {
class WriterQos;
class ReaderQos;
}  // namespace eprosima::fastdds::dds

namespace singularis::framework {

// The matching-relevant QoS of a writer or reader profile, as Fast DDS parsed it.
struct EndpointQos {
  enum class Reliability { kBestEffort, kReliable };
  enum class Durability { kVolatile, kTransientLocal, kTransient, kPersistent };
  enum class Liveliness { kAutomatic, kManualByParticipant, kManualByTopic };
  enum class Ownership { kShared, kExclusive };
  enum class History { kKeepLast, kKeepAll };
  enum class DataSharing { kAutomatic, kOn, kOff };

  Reliability reliability = Reliability::kBestEffort;
  Durability durability = Durability::kVolatile;
  double deadline = std::numeric_limits<double>::infinity();  // s
  Liveliness liveliness = Liveliness::kAutomatic;
  double lease_duration = std::numeric_limits<double>::infinity();  // s
  Ownership ownership = Ownership::kShared;
  std::vector<std::string> partitions;
  History history = History::kKeepLast;
  int depth = 1;
  DataSharing data_sharing = DataSharing::kAutomatic;
  bool preallocated_memory = true;  // history memory policy PREALLOCATED(_WITH_REALLOC)
};

const char* toString(EndpointQos::Reliability v);  // "BEST_EFFORT", "RELIABLE"
const char* toString(EndpointQos::Durability v);
const char* toString(EndpointQos::Liveliness v);
const char* toString(EndpointQos::Ownership v);

// Why a writer and a reader with these QoS would not match, one entry per policy (the DDS
// request/offered rules): policy is "reliability", "durability", "deadline", "liveliness",
// "ownership" or "partition"; detail says what each side has. Empty: they match.
struct QosIncompatibility {
  std::string policy;
  std::string detail;
};
std::vector<QosIncompatibility> checkCompatibility(const EndpointQos& writer, const EndpointQos& reader);

// The matching-relevant policies of a QoS as DDS announces it (a remote endpoint's discovery data,
// or DataWriterQos::get_writerqos() of a local one); history and memory keep their defaults.
EndpointQos endpointQos(const eprosima::fastdds::dds::WriterQos& q);
EndpointQos endpointQos(const eprosima::fastdds::dds::ReaderQos& q);
// "RELIABLE, TRANSIENT_LOCAL, deadline inf, AUTOMATIC liveliness (lease inf), SHARED ownership,
// partitions (none)": what a foreign endpoint must offer or request to match.
std::string describeMatching(const EndpointQos& q);
// The name of a DDS QoS policy id ("RELIABILITY", "DATA_REPRESENTATION", ...) as an incompatible
// QoS status reports it.
const char* qosPolicyName(std::uint32_t policy_id);

class QosProfiles {
 public:
  enum class Kind { kParticipant, kWriter, kReader, kTopic };
  struct Profile {
    std::string name;
    Kind kind;
    SourceLocation where;  // the element that defines it
  };

  // Reads a Fast DDS XML profile file: checks that it is well-formed (errors with line and
  // column), indexes its profiles, then loads it into Fast DDS
  // (DomainParticipantFactory::load_XML_profiles_file). Fast DDS rejects a whole file for one bad
  // profile and says so without a line; the diagnostic then carries what Fast DDS logged, located
  // at the offending element when it names one. `display` is the path to print, `from` where
  // the deployment names the file. Loading a file again does nothing.
  bool load(const std::string& path, const std::string& display, const SourceLocation& from, Diagnostics& diag);

  const Profile* find(std::string_view name, Kind kind) const;
  // The profile's QoS as Fast DDS will apply it; false if Fast DDS does not know the profile.
  bool writerQos(const std::string& name, EndpointQos& out) const;
  bool readerQos(const std::string& name, EndpointQos& out) const;
  bool hasParticipantProfile(const std::string& name) const;
  // Display paths of the files loaded.
  const std::vector<std::string>& files() const { return display_; }
  // The profile names of one kind, sorted.
  std::vector<std::string> names(Kind kind) const;

 private:
  std::vector<Profile> profiles_;
  std::vector<std::string> loaded_;  // absolute paths
  std::vector<std::string> display_;
};

const char* toString(QosProfiles::Kind kind);  // "participant", "data_writer", "data_reader", "topic"

}  // namespace singularis::framework
