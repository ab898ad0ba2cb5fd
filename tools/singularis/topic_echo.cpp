// singularis topic echo and topic hz (see topic_command.cpp for list):
//
//   singularis topic echo TOPIC [--domain N] [--count K] [--wait S] [--deployment FILE.xml|--plugin LIB...]
//   singularis topic hz TOPIC [--domain N] [--window N] [--duration S] [--wait S] [--json] [--times FILE]
//                       [--deployment FILE.xml|--plugin LIB...]
//
// Both wait up to --wait S (default 5 s) for a writer of TOPIC (exit 1 if none appears), then
// subscribe with a raw reader (record::RawType; record::rawReaderQos best effort: volatile,
// data-sharing off, never making the deployment's writers wait, even a lockstep loop's).
// echo decodes each sample from its type's omgidl text (singularis::cdr, no generated code: the
// types of the framework, of the --plugin libraries and of the deployment's plugins, and, with no
// flag, the type the writer's deployment describes on singularis/types: record::TypeCatalog) and
// prints it as one JSON line, K samples (default: until Ctrl-C). hz takes the reception timestamps of
// the samples for --duration S (default: until Ctrl-C) and prints the rate and the inter-arrival
// period's mean, min, max and standard deviation over the last --window N periods (default
// 10000), as ros2 topic hz does, and the same from the writers' source timestamps; --times FILE
// writes every sample's reception and source timestamps (ns, CLOCK_REALTIME).
#include "args.hpp"
#include "output_path.hpp"
#include "stop_signals.hpp"
#include "commands.hpp"
#include "plugins.hpp"
#include "recording.hpp"
#include "topic_discovery.hpp"

#include "singularis/cdr/omgidl.hpp"
#include "singularis/framework/atomic_file.hpp"
#include "singularis/framework/participant.hpp"
#include "singularis/framework/qos.hpp"
#include "singularis/framework/registry.hpp"
#include "singularis/record/raw_reader.hpp"
#include "singularis/record/raw_type.hpp"
#include "singularis/record/type_catalog.hpp"

#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/core/status/IncompatibleQosStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <deque>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <thread>

namespace singularis::cli {
namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

std::int64_t toNs(const eprosima::fastrtps::rtps::Time_t& t) {
  return static_cast<std::int64_t>(t.seconds()) * 1000000000LL + t.nanosec();
}

// What echo and hz share: the options, the type catalog, the wait for a writer, the raw reader.
class RawTopicReader {
 public:
  RawTopicReader(const Args& args, const char* verb) : verb_(verb) {
    if (args.positional().size() != 1)
      throw UsageError(std::string("expected one topic: singularis topic ") + verb + " TOPIC [options]");
    topic_ = args.positional().front();
    if (args.has("deployment") && args.has("plugin")) throw UsageError("give --deployment or --plugin, not both");
    const std::optional<int> domain = domainOption(args);
    loadPlugins(registry_, args.getAll("plugin"));
    std::vector<std::pair<std::string, std::string>> security;
    if (args.has("deployment")) {
      const DeploymentTopics dt = deploymentTopics(args.get("deployment"), domain, registry_);
      domain_ = dt.domain;
      security = toolSecurity(args, "recorder", &dt.deployment);
    } else {
      domain_ = domain.value_or(0);
      security = toolSecurity(args, "recorder");
    }
    wait_ = 5.0;
    if (args.has("wait")) {
      wait_ = parseNumberIn(args.get("wait"), "wait", 0.0, 3600.0, "seconds");
    }
    discovery_ = std::make_unique<TopicDiscovery>(domain_, security);
    started_ = std::chrono::steady_clock::now();
  }

  // Waits for a writer of the topic; false (and says so) if none appeared within --wait.
  bool waitForWriter() {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_);
    for (;;) {
      dds_type_ = discovery_->writerType(topic_);
      if (!dds_type_.empty()) return true;
      if (stopRequested() || std::chrono::steady_clock::now() >= until) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    std::cerr << "singularis topic " << verb_ << ": no writer of topic '" << topic_ << "' on domain " << domain_
              << " within " << wait_ << " s (singularis topic list --domain " << domain_ << " shows the topics)\n";
    return false;
  }

  // The type: the catalog's, or learned on the wire (nullptr if it is not known).
  const framework::TopicType* type() const {
    for (const framework::TopicType* t : registry_.topicTypes())
      if (t->dds_name == dds_type_) return t;
    return catalog_ ? catalog_->find(dds_type_) : nullptr;
  }
  // The type: the catalog's, else the one described on singularis/types (a type catalog is made
  // only then: hz and a type of the catalog need none), waiting for its description until --wait
  // has passed since the start (nullptr if it did not come).
  const framework::TopicType* waitForType() {
    if (const framework::TopicType* t = type()) return t;
    if (!catalog_) {
      std::vector<framework::TopicType> known;
      for (const framework::TopicType* t : registry_.topicTypes()) known.push_back(*t);
      record::TypeCatalogOptions co;
      co.who = std::string("singularis topic ") + verb_;
      catalog_ = std::make_unique<record::TypeCatalog>(known, co);
      catalog_->learnFrom(discovery_->participant());
    }
    const double left = wait_ - std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
    return catalog_->waitFor(dds_type_, std::max(left, 0.5));
  }
  std::string unknownReason() const {
    return catalog_ ? catalog_->unknownReason(dds_type_) : "type '" + dds_type_ + "' is not known";
  }
  const std::string& ddsType() const { return dds_type_; }
  const std::string& topic() const { return topic_; }

  // Creates the reader; payloads sized from the catalog's bound (else `fallback_bound`).
  void subscribe(std::uint32_t fallback_bound) {
    framework::DdsParticipant& p = discovery_->participant();
    const framework::TopicType* t = type();
    framework::TopicType raw;
    raw.dds_name = dds_type_;
    raw.max_serialized_size = t != nullptr ? t->max_serialized_size : fallback_bound;
    // (rawTopic: the type topic itself is the catalog's already.)
    fdds::TopicDescription* topic = record::rawTopic(*p.get(), topic_, raw);
    fdds::Subscriber* sub = p.subscriber();
    // Best effort whatever the writers are: a live tool never makes the deployment's writers wait
    // (a reliable reader would pace a lockstep loop); a sample it misses is simply not printed.
    reader_ = sub->create_datareader(topic, record::rawReaderQos(sub->get_default_datareader_qos(), false), nullptr,
                                     fdds::StatusMask::none());
    if (reader_ == nullptr) throw std::runtime_error("Fast DDS could not create a reader on '" + topic_ + "'");
    reader_->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
    waitset_.attach_condition(reader_->get_statuscondition());
  }

  // Waits until the reader matched a writer of the topic (a writer was seen: normally within
  // milliseconds), until --wait has passed since the start and at least 2 s; false, saying why
  // (the incompatible QoS DDS found, every writer seen with what it offers, what this reader
  // requests), when none matched, or at once when no writer offers XCDR1: a writer that cannot be
  // read must not make the tool wait forever.
  bool waitForMatch() {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
    const double bound = std::round(10.0 * std::max(wait_, elapsed + 2.0)) / 10.0;  // s since the start
    const auto until = started_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                      std::chrono::duration<double>(bound));
    // A writer offering only XCDR2 matches (Fast DDS 2.9 does not compare representations) but
    // none of its samples is ever delivered: with no other writer there is nothing to wait for.
    if (const auto [seen, readable] = discovery_->writersReadable(topic_); seen > 0 && readable == 0) {
      std::string why;
      for (const std::string& w : discovery_->describeWriters(topic_)) why += "; writer seen: " + w;
      std::cerr << "singularis topic " << verb_ << ": no writer of topic '" << topic_ << "' (type '" << dds_type_
                << "') can be read: none offers the XCDR1 data representation, the only one Fast DDS 2.9 reads"
                << why << "\n";
      return false;
    }
    fdds::SubscriptionMatchedStatus st;
    for (;;) {
      reader_->get_subscription_matched_status(st);
      if (st.current_count > 0) return true;
      if (stopRequested() || std::chrono::steady_clock::now() >= until) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (stopRequested()) return false;
    std::string why;
    fdds::RequestedIncompatibleQosStatus q;
    if (reader_->get_requested_incompatible_qos_status(q) == ReturnCode_t::RETCODE_OK && q.total_count > 0)
      why += "; DDS found an incompatible " + std::string(framework::qosPolicyName(q.last_policy_id)) + " QoS";
    for (const std::string& w : discovery_->describeWriters(topic_)) why += "; writer seen: " + w;
    std::cerr << "singularis topic " << verb_ << ": no writer of topic '" << topic_ << "' (type '" << dds_type_
              << "') matched this tool's reader within " << bound << " s" << why
              << "; the reader requests BEST_EFFORT, VOLATILE, SHARED ownership, partitions (default), NO_KEY "
                 "topic, data representation XCDR1 (a writer must offer a compatible QoS in the default partition "
                 "and the XCDR1 representation, the only one Fast DDS 2.9 reads)\n";
    return false;
  }

  // Calls f(bytes, SampleInfo) for every sample until f returns false, Ctrl-C, or `until` passes.
  template <class F>
  void forEachSample(std::chrono::steady_clock::time_point until, F&& f) {
    fdds::ConditionSeq active;
    for (;;) {
      fdds::LoanableSequence<record::RawSample> data;
      fdds::SampleInfoSeq infos;
      while (reader_->take(data, infos, 256) == ReturnCode_t::RETCODE_OK) {
        bool more = true;
        for (fdds::LoanableCollection::size_type i = 0; i < infos.length() && more; ++i)
          if (infos[i].valid_data) more = f(data[i].bytes, infos[i]);
        reader_->return_loan(data, infos);
        if (!more) return;
      }
      if (stopRequested() || std::chrono::steady_clock::now() >= until) return;
      waitset_.wait(active, eprosima::fastrtps::Duration_t(0, 50000000u));
    }
  }

  ~RawTopicReader() {
    if (reader_ != nullptr) waitset_.detach_condition(reader_->get_statuscondition());
    if (catalog_) catalog_->stop();  // before the participant goes
  }

 private:
  const char* verb_;
  std::string topic_, dds_type_;
  int domain_ = 0;
  double wait_ = 5.0;

 public:
  // How long echo waits for the first sample once matched: --wait, at least 5 s.
  double waitSeconds() const { return std::max(wait_, 5.0); }

 private:
  framework::ComponentRegistry registry_;
  std::unique_ptr<TopicDiscovery> discovery_;
  std::unique_ptr<record::TypeCatalog> catalog_;
  std::chrono::steady_clock::time_point started_;
  fdds::DataReader* reader_ = nullptr;
  fdds::WaitSet waitset_;
};

}  // namespace

int runTopicEcho(int argc, char** argv) {
  const Args args(argc, argv, 3, verbSpec("topic echo"));
  std::uint64_t count = 0;
  if (args.has("count")) {
    count = static_cast<std::uint64_t>(parseInteger(args.get("count"), "count", 1, 1000000000000LL, "a sample count"));
  }
  installStopSignals();
  RawTopicReader r(args, "echo");
  if (!r.waitForWriter()) return 1;
  const framework::TopicType* type = r.waitForType();
  if (type == nullptr || type->idl.empty()) {
    std::cerr << "singularis topic echo: topic '" << r.topic() << "' cannot be decoded: " << r.unknownReason()
              << " (give --plugin LIB or --deployment FILE.xml)\n";
    return 1;
  }
  const cdr::Schema schema(type->idl);
  r.subscribe(0);
  if (!r.waitForMatch()) return 1;
  std::uint64_t printed = 0;
  std::string error;
  bool more = true;
  auto print = [&](const std::vector<std::uint8_t>& bytes, const fdds::SampleInfo&) {
    try {
      // One line per sample, flushed: a pipe (| jq, | head) sees each as it comes.
      std::cout << schema.decode(r.ddsType(), bytes.data(), bytes.size()).dump() << std::endl;
    } catch (const cdr::DecodeError& e) {
      error = e.what();
      return more = false;
    }
    ++printed;
    return more = count == 0 || printed < count;
  };
  // The first sample within --wait (at least 5 s) of the match (a writer that matched and never writes, or a run
  // that ended meanwhile, is named rather than waited for); then as long as it takes.
  r.forEachSample(std::chrono::steady_clock::now() +
                      std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                          std::chrono::duration<double>(r.waitSeconds())),
                  print);
  if (printed == 0 && error.empty() && !stopRequested()) {
    std::cerr << "singularis topic echo: the writers of '" << r.topic() << "' matched but sent no sample within "
              << r.waitSeconds() << " s (--wait, at least 5 s)\n";
    return 1;
  }
  if (more && error.empty()) r.forEachSample(std::chrono::steady_clock::time_point::max(), print);
  std::cout.flush();
  if (!error.empty()) {
    std::cerr << "singularis topic echo: a sample of '" << r.topic() << "' does not decode: " << error << "\n";
    return 1;
  }
  return 0;
}

int runTopicHz(int argc, char** argv) {
  const Args args(argc, argv, 3, verbSpec("topic hz"));
  std::size_t window = 10000;
  if (args.has("window")) {
    window = static_cast<std::size_t>(parseInteger(args.get("window"), "window", 1, 100000000, "periods"));
  }
  double duration = 0.0;
  if (args.has("duration")) {
    duration = parseNumberIn(args.get("duration"), "duration", 0.0, 86400.0, "seconds", true);
  }
  if (args.has("times")) checkNoOverwrite("--times", args.get("times"), args.has("overwrite"));
  checkOutputOptions(args, {"times"});
  installStopSignals();
  RawTopicReader r(args, "hz");
  if (!r.waitForWriter()) return 1;
  // Written beside the target and renamed at the end (no file left by a failed wait).
  std::optional<framework::AtomicOutputFile> times;
  if (args.has("times")) {
    times.emplace(args.get("times"), "--times");
    std::fputs("reception_ns,source_ns\n", times->stream());
  }
  r.subscribe(64 * 1024);
  if (!r.waitForMatch()) return 1;
  std::deque<double> reception, source;  // periods, s (the last `window`)
  std::int64_t last_rx = -1, last_src = -1;
  std::uint64_t samples = 0;
  const auto until = duration > 0.0 ? std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(duration))
                                    : std::chrono::steady_clock::time_point::max();
  auto push = [window](std::deque<double>& d, double v) {
    d.push_back(v);
    if (d.size() > window) d.pop_front();
  };
  r.forEachSample(until, [&](const std::vector<std::uint8_t>&, const fdds::SampleInfo& info) {
    const std::int64_t rx = toNs(info.reception_timestamp), src = toNs(info.source_timestamp);
    if (times) std::fprintf(times->stream(), "%lld,%lld\n", static_cast<long long>(rx), static_cast<long long>(src));
    if (last_rx >= 0) push(reception, static_cast<double>(rx - last_rx) * 1e-9);
    if (last_src >= 0) push(source, static_cast<double>(src - last_src) * 1e-9);
    last_rx = rx;
    last_src = src;
    ++samples;
    return std::chrono::steady_clock::now() < until;
  });
  auto stats = [](const std::deque<double>& d) {
    nlohmann::ordered_json j;
    if (d.empty()) return j;
    double sum = 0, mn = d.front(), mx = d.front();
    for (double v : d) {
      sum += v;
      mn = std::min(mn, v);
      mx = std::max(mx, v);
    }
    const double mean = sum / static_cast<double>(d.size());
    double var = 0;
    for (double v : d) var += (v - mean) * (v - mean);
    const double std = std::sqrt(var / static_cast<double>(d.size()));
    j["rate_hz"] = mean > 0 ? 1.0 / mean : 0.0;
    j["mean_s"] = mean;
    j["min_s"] = mn;
    j["max_s"] = mx;
    j["std_s"] = std;
    j["window"] = d.size();
    return j;
  };
  if (times) times->commit();
  nlohmann::ordered_json out = {{"topic", r.topic()}, {"type", r.ddsType()}, {"samples", samples},
                                {"reception", stats(reception)}, {"source", stats(source)}};
  if (args.has("json")) {
    std::cout << out.dump() << "\n";
  } else if (reception.empty()) {
    std::cout << r.topic() << ": " << samples << " sample" << (samples == 1 ? "" : "s") << ", no period to measure\n";
  } else {
    std::cout << std::fixed;
    for (const char* k : {"reception", "source"}) {
      const auto& s = out[k];
      std::cout << r.topic() << " (" << k << " times): average rate " << std::setprecision(3)
                << s["rate_hz"].get<double>() << " Hz, period mean " << std::setprecision(6)
                << s["mean_s"].get<double>() << " s, min " << s["min_s"].get<double>() << " s, max "
                << s["max_s"].get<double>() << " s, std dev " << s["std_s"].get<double>() << " s, window "
                << s["window"].get<std::size_t>() << "\n";
    }
  }
  return reception.empty() ? 1 : 0;
}

}  // namespace singularis::cli
