#include "singularis/record/recorder.hpp"

#include "singularis/mcap/writer.hpp"
#include "singularis/record/raw_reader.hpp"
#include "singularis/record/raw_type.hpp"
#include "singularis/record/sample_stamp.hpp"
#include "singularis/record/type_catalog.hpp"
#include "singularis/framework/participant.hpp"

#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fnmatch.h>

#include <atomic>
#include <chrono>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace singularis::record {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

bool TopicFilter::accepts(const std::string& topic) const {
  if (all) return true;
  for (const std::string& n : names)
    if (n == topic) return true;
  for (const std::string& p : patterns)
    if (fnmatch(p.c_str(), topic.c_str(), 0) == 0) return true;
  return false;
}

std::string TopicFilter::describe() const {
  if (all) return "all topics";
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  for (const std::string& p : patterns) s += (s.empty() ? "" : ", ") + p;
  return s;
}

namespace {

std::uint64_t toNs(const eprosima::fastrtps::rtps::Time_t& t) {
  return static_cast<std::uint64_t>(t.seconds()) * 1000000000ULL + t.nanosec();
}

// A sample taken before its topic's type was known (kept until it is, or the wait ends).
struct Held {
  std::vector<std::uint8_t> bytes;
  std::uint64_t log_time = 0, publish_time = 0;
};

struct Track {
  std::string topic, dds_type;
  bool reliable = true;
  fdds::DataReader* reader = nullptr;
  // The MCAP channel: opened when the type is known (its schema), or as a schemaless channel when
  // it could not be learned; until then the samples wait in `held`.
  bool open = false;
  std::uint16_t channel = 0;
  std::uint32_t sequence = 0;
  bool stamped = false;  // a Singularis type: the sample starts with a CycleStamp
  std::vector<Held> held;
  // The first sample of each writer seen while the type was not known: its sequence number and
  // stamp (whether the type is cycle-stamped is known once the type is).
  std::vector<std::pair<std::int64_t, std::uint64_t>> unresolved_firsts;
  std::map<eprosima::fastrtps::rtps::GUID_t, std::int64_t> last_seq;  // per writer
  TopicCounts counts;
};

// Bytes held in all, at most, while types are being learned: beyond, the topics are recorded raw.
constexpr std::size_t kMaxHeldBytes = 64u << 20;

}  // namespace

struct Recorder::Impl : public fdds::DomainParticipantListener {
  RecorderOptions opt;
  // Totals over every topic for progress(): written by the recorder thread, read by any.
  std::atomic<std::uint64_t> total_messages{0}, total_lost{0}, total_bytes{0};
  std::ostream& log;
  mcap::Writer file;
  std::unique_ptr<framework::DdsParticipant> dds;
  fdds::DomainParticipant* participant = nullptr;  // dds's
  fdds::Subscriber* subscriber = nullptr;
  std::map<std::string, std::unique_ptr<Track>> tracks;  // by topic
  std::unique_ptr<TypeCatalog> catalog;  // the types: opt.types and those learned on the wire
  std::size_t held_bytes = 0;
  std::set<std::string> registered_types;
  std::map<std::string, std::uint16_t> schemas;  // dds type -> schema id
  std::vector<std::string> problem_list;
  std::vector<std::string> raw_topics;  // recorded without a schema
  std::set<std::string> refused;  // topics already reported as not recordable

  fdds::WaitSet waitset;
  fdds::GuardCondition wake;
  std::thread thread;
  std::atomic<bool> stopping{false};
  bool started = false, stopped = false;

  mutable std::mutex mutex;  // guards `discovered`, `problem_list`, the counts copy
  std::vector<KnownTopic> discovered;

  explicit Impl(RecorderOptions o) : opt(std::move(o)), log(opt.log ? *opt.log : std::cerr) {}

  // Discovery thread: queue the topic; the recorder thread creates its reader.
  void on_publisher_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    const std::optional<KnownTopic> t = discoveredTopic(info, opt.filter);
    if (!t) return;
    {
      std::lock_guard<std::mutex> lock(mutex);
      discovered.push_back(*t);
    }
    wake.set_trigger_value(true);
  }

  // The first sample of a writer: on a topic of cycle-stamped samples, a first sample of a cycle
  // after 0 whose writer had written others before it (its sequence number) means the recorder
  // joined late: those samples are missed, counted as lost and reported with their cycles.
  void noticeLate(Track& t, const RawSample& sample, std::int64_t seq) {
    if (seq <= 1) return;
    SampleStamp stamp;
    const bool stamped = readSampleStamp(sample.bytes.data(), sample.bytes.size(), stamp) && stamp.cycle > 0;
    if (!t.open) {
      t.unresolved_firsts.emplace_back(seq, stamped ? stamp.cycle : 0);  // decided when the type is known
    } else if (t.counts.schemaless) {
      countLate(t, seq, 0);
    } else if (t.stamped && stamped) {
      countLate(t, seq, stamp.cycle);
    }
  }
  void countLate(Track& t, std::int64_t seq, std::uint64_t cycle) {
    const std::uint64_t missed = static_cast<std::uint64_t>(seq - 1);
    t.counts.late += missed;
    t.counts.lost += missed;
    total_lost.fetch_add(missed, std::memory_order_relaxed);
    if (t.counts.first_cycle == 0 || cycle < t.counts.first_cycle) t.counts.first_cycle = cycle;
  }

  void problem(const std::string& topic, const std::string& what) {
    if (!refused.insert(topic).second) return;
    const std::string p = "topic '" + topic + "': " + what;
    log << "singularis record: " << p << "\n";
    std::lock_guard<std::mutex> lock(mutex);
    problem_list.push_back(p);
  }

  // Creates the reader of a topic (recorder thread, or start() before the thread runs).
  void addTopic(const KnownTopic& t) {
    auto it = tracks.find(t.name);
    if (it != tracks.end()) {
      if (it->second->reliable && !t.reliable)
        problem(t.name + " (writer)", "a best-effort writer appeared on a topic recorded with a reliable reader: its "
                                      "samples are not recorded (record realtime and lockstep topics separately)");
      return;
    }
    // The reader at once, whether the type is known yet or not (a type learned on the wire comes
    // from the writer's participant at about the time of the writer): nothing is missed while it
    // is learned. Its payloads start at the type's bound and grow if needed.
    const framework::TopicType* type = nullptr;
    catalog->lookup(t.dds_type, type);  // (starts the type's learning wait)
    framework::TopicType raw;
    raw.dds_name = t.dds_type;
    raw.max_serialized_size = type != nullptr ? type->max_serialized_size : kUnboundedSampleSize;
    auto track = std::make_unique<Track>();
    track->topic = t.name;
    track->dds_type = t.dds_type;
    track->reliable = t.reliable;
    track->counts.topic = t.name;
    track->counts.dds_type = t.dds_type;
    fdds::TopicDescription* topic = rawTopic(*participant, t.name, raw);
    const fdds::DataReaderQos q = rawReaderQos(subscriber->get_default_datareader_qos(), t.reliable);
    track->reader = subscriber->create_datareader(topic, q, nullptr, fdds::StatusMask::none());
    if (track->reader == nullptr) throw std::runtime_error("Fast DDS could not create a reader on '" + t.name + "'");
    fdds::StatusCondition& c = track->reader->get_statuscondition();
    c.set_enabled_statuses(fdds::StatusMask::data_available());
    waitset.attach_condition(c);
    if (type != nullptr) openChannel(*track, type);
    std::lock_guard<std::mutex> lock(mutex);  // knownTopicsMatched() reads the map from another thread
    tracks.emplace(t.name, std::move(track));
  }

  // The track's channel: with the type's schema, or schemaless (type null: it could not be
  // learned; a warning says so and the run's exit status, recorder.raw()). Then the held samples.
  void openChannel(Track& t, const framework::TopicType* type) {
    std::uint16_t schema = 0;
    if (type != nullptr) {
      auto sc = schemas.find(t.dds_type);
      if (sc == schemas.end()) sc = schemas.emplace(t.dds_type, file.add_schema(t.dds_type, "omgidl", type->idl)).first;
      schema = sc->second;
      t.stamped = startsWithCycleStamp(type->idl, t.dds_type);
    } else {
      problem(t.topic, catalog->unknownReason(t.dds_type) + ": its samples are recorded raw (a schemaless channel)");
      std::lock_guard<std::mutex> lock(mutex);
      raw_topics.push_back(t.topic);
    }
    mcap::KeyValueMap md = {{"dds_type", t.dds_type}, {"reliability", t.reliable ? "RELIABLE" : "BEST_EFFORT"}};
    if (type != nullptr) md["max_serialized_size"] = std::to_string(type->max_serialized_size);
    t.channel = file.add_channel(schema, t.topic, "cdr", md);
    t.open = true;
    // (A type not learned: whether its samples start with a stamp is unknown, but what the
    // writer wrote before is missed all the same.)
    t.counts.schemaless = type == nullptr;
    for (const auto& [seq, cycle] : t.unresolved_firsts)
      if (type == nullptr)
        countLate(t, seq, 0);
      else if (t.stamped && cycle > 0)
        countLate(t, seq, cycle);
    t.unresolved_firsts.clear();
    for (Held& h : t.held) {
      held_bytes -= h.bytes.size();
      writeSample(t, h.bytes.data(), h.bytes.size(), h.log_time, h.publish_time);
    }
    t.held.clear();
    t.held.shrink_to_fit();
  }

  // Opens the channels of the tracks whose types are now known, or whose wait ended (`force`: at
  // the end of the recording, or when too much is held: every one still waiting, raw).
  void resolveTypes(bool force) {
    if (held_bytes > kMaxHeldBytes) force = true;
    for (auto& [name, t] : tracks) {
      if (t->open) continue;
      const framework::TopicType* type = nullptr;
      const TypeCatalog::Lookup l = catalog->lookup(t->dds_type, type);
      if (l == TypeCatalog::Lookup::kKnown) openChannel(*t, type);
      else if (l == TypeCatalog::Lookup::kUnknown || force) openChannel(*t, nullptr);
    }
  }

  void writeSample(Track& t, const std::uint8_t* data, std::size_t size, std::uint64_t log_time,
                   std::uint64_t publish_time) {
    SampleStamp stamp;
    if (opt.log_time == LogTime::kSim && t.stamped && readSampleStamp(data, size, stamp)) {
      publish_time = log_time;
      log_time = simLogTime(opt.log_time_epoch, stamp.time);
    }
    file.write(t.channel, t.sequence++, log_time, publish_time, data, size);
    if (opt.on_sample) opt.on_sample(file, t.topic, data, size, log_time, publish_time);
  }

  // Takes every sample every reader holds into the file, in batches (one lock of the reader's
  // history per batch, samples loaned, not copied). Returns the number taken.
  std::size_t takeAll(RawSample&) {
    std::size_t n = 0;
    for (auto& [name, t] : tracks) {
      while (true) {
        fdds::LoanableSequence<RawSample> data;
        fdds::SampleInfoSeq infos;
        if (t->reader->take(data, infos, 256) != ReturnCode_t::RETCODE_OK) break;
        for (fdds::LoanableCollection::size_type i = 0; i < infos.length(); ++i) {
          const fdds::SampleInfo& info = infos[i];
          if (!info.valid_data) continue;
          const RawSample& sample = data[i];
          ++n;
          const auto& guid = info.sample_identity.writer_guid();
          const std::int64_t seq = info.sample_identity.sequence_number().to64long();
          auto [it, fresh] = t->last_seq.emplace(guid, seq);
          if (fresh) {
            ++t->counts.writers;
            noticeLate(*t, sample, seq);
          } else {
            if (seq > it->second + 1) {
              t->counts.lost += static_cast<std::uint64_t>(seq - it->second - 1);
              total_lost.fetch_add(static_cast<std::uint64_t>(seq - it->second - 1), std::memory_order_relaxed);
            }
            it->second = seq;
          }
          const std::uint64_t log_time = toNs(info.reception_timestamp), publish_time = toNs(info.source_timestamp);
          if (t->open) {
            writeSample(*t, sample.bytes.data(), sample.bytes.size(), log_time, publish_time);
          } else {
            t->held.push_back({sample.bytes, log_time, publish_time});
            held_bytes += sample.bytes.size();
          }
          ++t->counts.messages;
          t->counts.bytes += sample.bytes.size();
          total_messages.fetch_add(1, std::memory_order_relaxed);
          total_bytes.fetch_add(sample.bytes.size(), std::memory_order_relaxed);
        }
        t->reader->return_loan(data, infos);
      }
    }
    return n;
  }

  void run() {
    RawSample sample;
    sample.bytes.reserve(1 << 16);
    fdds::ConditionSeq active;
    const eprosima::fastrtps::Duration_t timeout(0, 20000000u);
    try {
      while (!stopping.load()) {
        std::vector<KnownTopic> fresh;
        {
          std::lock_guard<std::mutex> lock(mutex);
          fresh.swap(discovered);
        }
        for (const KnownTopic& t : fresh) addTopic(t);
        wake.set_trigger_value(false);
        resolveTypes(false);
        if (takeAll(sample) == 0) waitset.wait(active, timeout);
      }
      // Samples of a run that has ended may still be arriving (Fast DDS's receive threads run
      // behind a busy recorder thread on a loaded machine): take until nothing has come for 25
      // quiet waits (500 ms), at most 3 s (a deployment that still runs never goes quiet). 1 s
      // runs of deploy --record on a loaded 2-core machine: without it 4 of 12 files missed the
      // last tens of samples of a topic, uncounted (the lost count sees gaps, not a missing end).
      wake.set_trigger_value(false);
      const auto drain_end = std::chrono::steady_clock::now() + std::chrono::seconds(3);
      for (int quiet = 0; quiet < 25 && std::chrono::steady_clock::now() < drain_end;) {
        if (takeAll(sample) > 0) {
          quiet = 0;
        } else {
          ++quiet;
          waitset.wait(active, timeout);
        }
      }
      resolveTypes(true);  // what still waits for its type goes into the file raw
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex);
      problem_list.push_back(std::string("recording stopped: ") + e.what());
      log << "singularis record: recording stopped: " << e.what() << "\n";
    }
  }
};

Recorder::Recorder(RecorderOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}

Recorder::~Recorder() {
  try {
    stop();
  } catch (const std::exception& e) {
    impl_->log << "singularis record: " << e.what() << "\n";
  }
}

void Recorder::start() {
  Impl& m = *impl_;
  if (m.started) return;
  mcap::WriterOptions wo;
  wo.profile = "";
  wo.library = "singularis record";
  wo.compression = m.opt.compression;
  wo.chunk_size = m.opt.chunk_size;
  m.file.open(m.opt.output, wo);
  for (const mcap::Metadata& md : m.opt.metadata) m.file.add_metadata(md.name, md.metadata);
  if (m.opt.on_open) {
    const std::uint64_t now = static_cast<std::uint64_t>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
    m.opt.on_open(m.file, m.opt.log_time == LogTime::kSim ? m.opt.log_time_epoch : now);
  }

  framework::ParticipantOptions po;
  po.name = "singularis/record";
  po.quick_discovery = true;
  po.listener = &m;
  po.properties = m.opt.participant_properties;
  m.dds = std::make_unique<framework::DdsParticipant>(m.opt.domain, po);
  m.participant = m.dds->get();
  m.subscriber = m.dds->subscriber();
  TypeCatalogOptions co;
  co.log = &m.log;
  co.who = "singularis record";
  co.learn_wait_s = m.opt.learn_wait_s;
  m.catalog = std::make_unique<TypeCatalog>(m.opt.types, co);
  if (m.opt.learn_types) m.catalog->learnFrom(*m.dds);
  m.waitset.attach_condition(m.wake);
  for (const KnownTopic& t : m.opt.known)
    if (m.opt.filter.accepts(t.name)) m.addTopic(t);
  m.started = true;
  m.thread = std::thread([&m] { m.run(); });
}

std::size_t Recorder::knownTopicsMatched() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  std::size_t n = 0;
  for (const KnownTopic& t : impl_->opt.known) {
    const auto it = impl_->tracks.find(t.name);
    if (it == impl_->tracks.end()) continue;
    fdds::SubscriptionMatchedStatus st;
    it->second->reader->get_subscription_matched_status(st);
    if (st.current_count > 0) ++n;
  }
  return n;
}

void Recorder::stop() {
  Impl& m = *impl_;
  if (!m.started || m.stopped) return;
  m.stopped = true;
  m.stopping.store(true);
  m.wake.set_trigger_value(true);
  if (m.thread.joinable()) m.thread.join();
  for (const std::string& p : m.catalog->problems()) m.problem_list.push_back(p);
  mcap::KeyValueMap md;
  std::uint64_t lost = 0;
  for (const auto& [name, t] : m.tracks) {
    md["lost/" + name] = std::to_string(t->counts.lost);
    if (t->counts.late > 0) md["late/" + name] = std::to_string(t->counts.late);
    md["messages/" + name] = std::to_string(t->counts.messages);
    lost += t->counts.lost;
  }
  md["lost_total"] = std::to_string(lost);
  md["filter"] = m.opt.filter.describe();
  md["log_time"] = m.opt.log_time == LogTime::kSim ? "sim" : "receive";
  if (m.opt.log_time == LogTime::kSim) md["log_time_epoch_ns"] = std::to_string(m.opt.log_time_epoch);
  for (std::size_t i = 0; i < m.problem_list.size(); ++i) md["problem/" + std::to_string(i)] = m.problem_list[i];
  m.file.add_metadata("singularis.recording", md);
  for (auto& [name, t] : m.tracks) {
    m.waitset.detach_condition(t->reader->get_statuscondition());
  }
  m.waitset.detach_condition(m.wake);
  m.catalog->stop();
  m.dds.reset();
  m.participant = nullptr;
  m.subscriber = nullptr;
  m.file.close();
}

Recorder::Progress Recorder::progress() const {
  return {impl_->total_messages.load(std::memory_order_relaxed), impl_->total_lost.load(std::memory_order_relaxed),
          impl_->total_bytes.load(std::memory_order_relaxed)};
}

std::vector<TopicCounts> Recorder::counts() const {
  std::vector<TopicCounts> v;
  if (!impl_->stopped) return v;  // the recorder thread owns them while running
  for (const auto& [name, t] : impl_->tracks) v.push_back(t->counts);
  return v;
}

std::vector<std::string> Recorder::rawTopics() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->raw_topics;
}

std::vector<LearnedType> Recorder::learnedTypes() const {
  return impl_->catalog ? impl_->catalog->learned() : std::vector<LearnedType>{};
}

std::vector<std::string> Recorder::problems() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->problem_list;
}

std::string formatLate(const std::vector<TopicCounts>& counts) {
  std::string s;
  for (const TopicCounts& c : counts)
    if (c.late > 0)
      s += std::string(s.empty() ? "" : "; ") + c.topic + ": " + std::to_string(c.late) +
           (c.schemaless ? std::string(" (its type is unknown: the cycles are not known)")
                         : " (its first sample recorded is of cycle " + std::to_string(c.first_cycle) + ")");
  if (s.empty()) return s;
  return "started late: samples written before the recorder's reader matched their writer are not in the file "
         "(counted as lost): " + s + ". Start the recorder first and the deployment with deploy --extra-readers 1 "
         "(or use deploy --record) to record a lockstep run from cycle 0";
}

std::string formatCounts(const std::vector<TopicCounts>& counts) {
  std::ostringstream o;
  o << std::left << std::setw(28) << "topic" << std::setw(36) << "type" << std::right << std::setw(10) << "messages"
    << std::setw(12) << "MB" << std::setw(8) << "lost" << std::setw(8) << "late" << std::setw(9) << "writers"
    << "\n";
  for (const TopicCounts& c : counts)
    o << std::left << std::setw(28) << c.topic << std::setw(36) << c.dds_type << std::right << std::setw(10)
      << c.messages << std::setw(12) << std::fixed << std::setprecision(3) << static_cast<double>(c.bytes) / 1e6
      << std::setw(8) << c.lost << std::setw(8) << c.late << std::setw(9) << c.writers << "\n";
  return o.str();
}

}  // namespace singularis::record
