// What DDS discovery tells a participant about a domain: the participants, and every writer and
// reader with its topic, type and main QoS (singularis topic list, and the type of a topic for
// topic echo and hz).
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace singularis::framework {
class DdsParticipant;
}

namespace singularis::cli {

struct DiscoveredEndpoint {
  std::string guid;         // "01.0f.aa....|0.0.1.3"
  std::string participant;  // the participant's name ("" until its announcement arrives)
  std::string participant_guid_prefix;
  std::string topic, dds_type;
  std::string reliability;  // RELIABLE | BEST_EFFORT
  std::string durability;   // VOLATILE | TRANSIENT_LOCAL | TRANSIENT | PERSISTENT
  // The other policies discovery announces (topic info): deadline and liveliness lease in s
  // ("infinite"), liveliness kind, ownership, the partitions.
  std::string deadline, liveliness, ownership;
  std::vector<std::string> partitions;
  // The data representations it announced ("XCDR1" when it announced none, the default) and
  // whether its topic is keyed (WITH_KEY): what else decides whether a reader can match it.
  std::vector<std::string> representations;
  bool keyed = false;
  bool writer = true;
};

struct DiscoveredTopic {
  std::string name;
  std::vector<std::string> dds_types;  // normally one
  std::vector<DiscoveredEndpoint> writers, readers;
};

// A participant of its own on `domain` (quick discovery) that collects what discovery announces,
// from construction until destruction. Built-in topics of DDS are not listed.
class TopicDiscovery {
 public:
  TopicDiscovery(int domain, const std::vector<std::pair<std::string, std::string>>& participant_properties);
  ~TopicDiscovery();
  TopicDiscovery(const TopicDiscovery&) = delete;
  TopicDiscovery& operator=(const TopicDiscovery&) = delete;

  // Every topic seen so far (endpoints since removed are not), by name.
  std::vector<DiscoveredTopic> topics() const;
  // The DDS type of the writers of `topic` ("" if no writer was seen), and whether every one of
  // them is reliable.
  std::string writerType(const std::string& topic, bool* reliable = nullptr) const;
  // Every writer of `topic` seen, one line each: "participant 'p' (guid 01.0f...) offers RELIABLE,
  // VOLATILE, deadline infinite, liveliness AUTOMATIC infinite, SHARED ownership, partitions
  // (default), NO_KEY, data representation XCDR2 only (Fast DDS 2.9 reads XCDR1 only)".
  std::vector<std::string> describeWriters(const std::string& topic) const;
  // How many writers of `topic` are seen, and how many of them offer XCDR1 (what Fast DDS 2.9
  // reads: it matches a writer offering only XCDR2 but never delivers its samples).
  std::pair<int, int> writersReadable(const std::string& topic) const;
  // The participant (to subscribe with it).
  framework::DdsParticipant& participant();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace singularis::cli
