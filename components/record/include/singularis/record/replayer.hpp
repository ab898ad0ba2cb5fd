// Replaying a recording: republishes recorded topics on DDS, each sample as recorded (the same
// bytes), in each topic's delivery order (file order), with the original timing (log times) scaled by a rate factor, or as fast as
// possible, once or in a loop; whether readers are there or not (unless told to wait for them);
// the recorded types described on the type topic for the tools. Writers are reliable (KEEP_ALL) for topics recorded from reliable writers, so a
// component fed by a replay sees every sample; best effort otherwise.
#pragma once

#include "singularis/record/recorder.hpp"

#include <atomic>
#include <cstdint>
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <vector>

namespace singularis::record {

struct ReplayOptions {
  int domain = 0;
  // DDS Security for the participant (framework::securityProperties()); empty: none.
  std::vector<std::pair<std::string, std::string>> participant_properties;
  std::string input;  // the MCAP file
  // If set, counts every message written, as it is written (a progress line reads it).
  std::atomic<std::uint64_t>* sent = nullptr;
  TopicFilter filter;
  double rate = 1.0;        // 2: twice as fast; 0: as fast as possible
  int wait_readers = 0;     // before the first sample, wait until every writer has this many readers
  double wait_timeout = 10.0;  // s
  bool loop = false;        // play the file again and again until `stop`
  // Describe the recorded types (the channels' omgidl schemas) on the type topic, as a deployment
  // does (framework/type_advertisement.hpp).
  bool advertise_types = true;
  std::ostream* log = nullptr;
};

// The recording or the options do not allow the replay: a named topic not in the file, a channel
// without what a replay needs, a message too short to be CDR (singularis replay: exit 2). Other
// failures (DDS could not be set up, readers that do not acknowledge) are std::runtime_error.
class ReplayInputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct ReplayResult {
  std::vector<TopicCounts> sent;  // messages and bytes per topic
  double wall_seconds = 0.0;      // from the first sample to the last
  double recorded_seconds = 0.0;  // log time of the last sample minus the first (of the last pass)
  std::uint64_t passes = 0;       // times the file was played (more than 1 with loop)
};

// Throws before sending anything: mcap::Error (file unreadable), ReplayInputError (a topic of the
// filter not in the file, a channel a replay cannot use), std::runtime_error (readers that never
// matched, DDS set-up). `stop` (may be null) ends the replay early.
ReplayResult replay(const ReplayOptions& options, const std::atomic<bool>* stop = nullptr);

}  // namespace singularis::record
