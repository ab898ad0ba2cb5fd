// Recording DDS traffic to MCAP (singularis record, singularis deploy --record).
//
// Types: a topic's type is the catalog's (RecorderOptions::types) or, with learn_types (the
// default), the one the writer's deployment advertises on singularis/types (record::TypeCatalog,
// type_catalog.hpp). The reader of a discovered topic is created at once; its samples wait in
// memory (64 MiB at most in all) until the type is known, then go to a channel with the type's
// schema; a type not learned within learn_wait_s is recorded raw, in a schemaless channel
// (rawTopics(), a warning: singularis record then exits 1).
//
// Lost: per writer, the gaps in its sequence numbers, and on topics of cycle-stamped samples the
// samples it wrote before the first one recorded (first sample of a cycle after 0 with a sequence
// number after 1: the recorder joined late; TopicCounts::late, formatLate()); on a topic recorded
// raw, whatever its writer wrote before the first sample recorded.
//
// The recorder has its own participant. For every topic it records it creates one DataReader of
// the RawType (the sample exactly as DDS delivered it), and writes each sample as an MCAP Message:
// log time = the reception timestamp, publish time = the writer's source timestamp, the payload
// with its encapsulation header; the channel carries the DDS type name and the type's size bound,
// and the schema is the self-contained IDL text of the type (omgidl). The recorder records the
// types of its catalog (RecorderOptions::types: a registry's types, the framework's built-in ones
// and those of the deployment's plugins); a topic of another type is reported, not recorded. Topics are found two ways: declared up front
// (a deployment's topics, so that the readers exist and match before the first cycle), and
// discovered (every writer the participant discovers on a topic the filter accepts, at any time).
//
// Reader QoS follows the writers: RELIABLE and KEEP_ALL when the writer is reliable (a lockstep
// loop then waits for the recorder instead of losing samples), BEST_EFFORT with a deep history
// when it is best effort (a realtime loop never waits for the recorder). Samples lost anyway are
// found from the writers' sequence numbers and counted per topic, printed at the end and written
// into the file's metadata ("singularis.recording").
//
// Threads: discovery callbacks only queue the new topic; one recorder thread creates readers,
// waits on all of them with a WaitSet, takes every sample and writes the file.
#pragma once

#include "singularis/framework/topic_type.hpp"
#include "singularis/mcap/types.hpp"
#include "singularis/mcap/writer.hpp"
#include "singularis/record/type_catalog.hpp"

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

namespace singularis::record {

struct TopicFilter {
  bool all = true;
  std::vector<std::string> names;     // exact topic names
  std::vector<std::string> patterns;  // shell globs (fnmatch), e.g. "joint_*"
  bool accepts(const std::string& topic) const;
  // "all", or the names and patterns: for messages.
  std::string describe() const;
};

// A topic to subscribe from the start.
struct KnownTopic {
  std::string name;
  std::string dds_type;  // e.g. "singularis::msg::JointState"
  bool reliable = true;  // the writers' reliability
};

// Which clock a message's log time follows. kReceive (the default): the reception timestamp, with
// publish time = the writer's source timestamp. kSim: a fixed epoch (log_time_epoch, ns) plus the
// time of the sample's CycleStamp (every Singularis sample starts with one; in a lockstep
// deployment it is the simulated time k dt), so that a viewer's timeline is simulated time; publish
// time is then the reception timestamp. A sample too short to hold a stamp keeps the reception time.
enum class LogTime { kReceive, kSim };

struct RecorderOptions {
  int domain = 0;
  // DDS Security for the participant (framework::securityProperties()); empty: none.
  std::vector<std::pair<std::string, std::string>> participant_properties;
  std::string output;  // the MCAP file
  TopicFilter filter;
  std::vector<KnownTopic> known;
  // The types it can record: their DDS names, IDL texts and size bounds (copies of a registry's
  // topicTypes(): framework::builtinTopicTypes() plus the plugins').
  std::vector<framework::TopicType> types;
  // Learn the types of other topics from the type topic (see above), waiting this long for each.
  bool learn_types = true;
  double learn_wait_s = 5.0;
  mcap::Compression compression = mcap::Compression::Zstd;
  std::size_t chunk_size = 1024 * 1024;
  // Metadata records written at the start (e.g. the deployment that is recorded).
  std::vector<mcap::Metadata> metadata;
  std::ostream* log = nullptr;  // warnings (default std::cerr)
  LogTime log_time = LogTime::kReceive;
  std::uint64_t log_time_epoch = 0;  // ns since the Unix epoch (kSim)
  // Channels the recorder adds beside the DDS topics (recorder thread). on_open: once, after the
  // metadata, with the log time of the file's start (kSim: the epoch; else now). on_sample: after
  // each recorded sample, with its topic, bytes (encapsulation + CDR), log and publish times.
  // An exception stops the recording (reported like a file error).
  std::function<void(mcap::Writer&, std::uint64_t log_time)> on_open;
  std::function<void(mcap::Writer&, const std::string& topic, const std::uint8_t* data, std::size_t size,
                     std::uint64_t log_time, std::uint64_t publish_time)>
      on_sample;
};

struct TopicCounts {
  std::string topic, dds_type;
  std::uint64_t messages = 0, bytes = 0, lost = 0;
  // Of `lost`: samples written before the first one recorded of their writer (the recorder
  // started late), and the first cycle recorded then.
  std::uint64_t late = 0, first_cycle = 0;
  bool schemaless = false;  // recorded raw: its type could not be learned
  std::uint64_t writers = 0;  // distinct writers seen
};

class Recorder {
 public:
  explicit Recorder(RecorderOptions options);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // Opens the file, creates the participant and the readers of the known topics, starts the
  // recorder thread. Throws std::runtime_error (file, DDS) with a message naming what failed.
  void start();
  // Readers of known topics that have matched at least one writer / all known topics.
  std::size_t knownTopicsMatched() const;
  // Takes what the readers still hold, writes the per-topic counts as metadata, completes the file
  // (summary, footer). Idempotent.
  void stop();

  std::vector<TopicCounts> counts() const;
  // Totals over every topic so far, while recording too (for a progress line).
  struct Progress {
    std::uint64_t messages = 0, lost = 0, bytes = 0;
  };
  Progress progress() const;
  // Topics seen but not recorded, or recorded raw, with why; refused type descriptions.
  std::vector<std::string> problems() const;
  // Topics recorded in a schemaless channel (their type could not be learned).
  std::vector<std::string> rawTopics() const;
  // The types learned on the wire (not of the catalog).
  std::vector<LearnedType> learnedTypes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The counts as an aligned text table.
std::string formatCounts(const std::vector<TopicCounts>& counts);
// "started late: ..." naming the topics with late samples and their first cycles; "" if none.
std::string formatLate(const std::vector<TopicCounts>& counts);

}  // namespace singularis::record
