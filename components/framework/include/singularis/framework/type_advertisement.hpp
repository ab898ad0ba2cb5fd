// Types on the wire: every process of a deployment describes the topic types its participant uses
// on the topic "singularis/types" (msg::TypeDescription: the DDS type name, its size bound, its
// self-contained IDL text), before its first cycle, so that a program without a type's generated
// code or plugin (singularis record --all, topic echo, bridge) can still decode its samples: the
// reader side is record::TypeCatalog (components/record/type_catalog.hpp), which parses the text
// with components/cdr's omgidl parser, with size limits, and never runs anything it receives.
//
// The topic is reliable and transient-local with a history of kMaxAdvertisedTypes samples per
// writer (no key: each sample describes one type; a writer writes each type once), so a program
// that joins after the deployment started still receives every description. No data-sharing, and
// the history's memory is allocated per sample (a description is up to 64 KiB; a process has few).
//
// Not for a real-time thread: it creates a writer and writes from the thread that starts a
// process (or that loads a component into it).
#pragma once

#include "singularis/framework/topic_type.hpp"

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include <set>
#include <string>
#include <vector>

namespace eprosima::fastdds::dds {
class DataWriter;
}

namespace singularis::framework {

class DdsParticipant;

inline constexpr const char* kTypeTopic = "singularis/types";
// Descriptions one writer keeps for late joiners (types of one participant).
inline constexpr int kMaxAdvertisedTypes = 256;

// The type topic's writer and reader QoS (see the header comment), from `participant`'s defaults.
eprosima::fastdds::dds::DataWriterQos typeWriterQos(DdsParticipant& participant);
eprosima::fastdds::dds::DataReaderQos typeReaderQos(DdsParticipant& participant);

// The description of `type` as written by (deployment, process). False, with `why`, when the type
// cannot be described (no IDL text, a text or name longer than the IDL's bounds).
bool describeType(const TopicType& type, const std::string& deployment, const std::string& process,
                  msg::TypeDescription& out, std::string& why);

// One writer of the type topic on a participant; each type is written once.
class TypeAdvertiser {
 public:
  // Creates the writer. Throws DdsSetupError naming the participant's context.
  TypeAdvertiser(DdsParticipant& participant, std::string deployment, std::string process);
  TypeAdvertiser(const TypeAdvertiser&) = delete;
  TypeAdvertiser& operator=(const TypeAdvertiser&) = delete;

  // Writes the description of every type of `types` not written yet (the participant's types():
  // every type it registered). Returns one warning per type it could not describe or write.
  std::vector<std::string> advertise(const std::vector<const TopicType*>& types);
  // Types written so far.
  std::size_t written() const noexcept { return written_.size(); }

 private:
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  std::string deployment_, process_;
  std::set<std::string> written_, refused_;
};

}  // namespace singularis::framework
