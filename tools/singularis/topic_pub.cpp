// singularis topic pub TOPIC VALUE: writes samples of a topic (like ros2 topic pub), VALUE the
// members in YAML or JSON ('{dof: 6, tau: [1, 2, 3]}'; --file FILE instead). The type is the one
// the topic's endpoints have (discovery), or --type; its IDL text comes from the type catalog (the
// framework's, --plugin's, --deployment's) or from singularis/types (record::TypeCatalog). The
// value is encoded from the IDL text by components/cdr (checked: members, ranges, bounds, finite
// numbers; members left out are zero) and written by a raw writer as a generated writer would.
//
// QoS: reliable and transient-local, with the deadline, liveliness lease, ownership and
// partitions the topic's readers ask for (the smallest deadline and lease among them), so that it
// matches every reader. It waits for --wait-for-readers N readers (default 1; 0: no wait) within
// --wait S (default 5), writes --count K samples (default 1) at --rate HZ (default 10), each with
// stamp.cycle one more than the last with --stamp, waits for their acknowledgements and exits.
// It also describes the type on singularis/types, as a deployment does. A deployment's inputs
// still refuse samples from writers outside it (framework README, "Who may write") unless the
// topic is external.
//
// Exit status: 0 written; 1 no reader, no type, DDS; 2 bad command line or a value that does not
// fit the type (one line naming the member).
#include "args.hpp"
#include "commands.hpp"
#include "plugins.hpp"
#include "recording.hpp"
#include "stop_signals.hpp"
#include "topic_discovery.hpp"

#include "singularis/cdr/omgidl.hpp"
#include "singularis/framework/participant.hpp"
#include "singularis/framework/registry.hpp"
#include "singularis/framework/type_advertisement.hpp"
#include "singularis/record/raw_reader.hpp"
#include "singularis/record/raw_type.hpp"
#include "singularis/record/type_catalog.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <thread>

namespace singularis::cli {

namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

// A YAML document as JSON: mappings, sequences, and scalars as what they spell (null, true/false,
// an integer, a number, else a string; a quoted scalar is always a string).
nlohmann::json toJson(const YAML::Node& n, int depth = 0) {
  if (depth > 64) throw UsageError("VALUE: nested deeper than 64 levels");
  switch (n.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined: return nullptr;
    case YAML::NodeType::Sequence: {
      nlohmann::json a = nlohmann::json::array();
      for (const YAML::Node& e : n) a.push_back(toJson(e, depth + 1));
      return a;
    }
    case YAML::NodeType::Map: {
      nlohmann::json o = nlohmann::json::object();
      for (const auto& kv : n) o[kv.first.as<std::string>()] = toJson(kv.second, depth + 1);
      return o;
    }
    case YAML::NodeType::Scalar: break;
  }
  const std::string s = n.Scalar();
  if (n.Tag() == "!") return s;  // quoted
  if (s == "~" || s == "null" || s == "Null" || s == "NULL") return nullptr;
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  if (!s.empty()) {
    char* end = nullptr;
    errno = 0;
    const long long i = std::strtoll(s.c_str(), &end, 10);
    if (errno == 0 && end == s.c_str() + s.size()) return i;
    errno = 0;
    const unsigned long long u = std::strtoull(s.c_str(), &end, 10);
    if (errno == 0 && end == s.c_str() + s.size() && s[0] != '-') return u;
    if (s == ".nan" || s == ".NaN" || s == ".inf" || s == "-.inf" || s == ".Inf" || s == "-.Inf")
      return s.find("nan") != std::string::npos || s.find("NaN") != std::string::npos
                 ? std::numeric_limits<double>::quiet_NaN()
                 : (s[0] == '-' ? -1.0 : 1.0) * std::numeric_limits<double>::infinity();
    const double d = std::strtod(s.c_str(), &end);
    if (end == s.c_str() + s.size()) return d;
  }
  return s;
}

nlohmann::json parseValue(const std::string& text, const std::string& where) {
  try {
    return toJson(YAML::Load(text));  // JSON is YAML (flow style)
  } catch (const YAML::Exception& e) {
    throw UsageError(where + ": not YAML or JSON: line " + std::to_string(e.mark.line + 1) + ", column " +
                     std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
}

double secondsOf(const std::string& s) { return s == "infinite" || s.empty() ? -1.0 : std::strtod(s.c_str(), nullptr); }

eprosima::fastrtps::Duration_t duration(double s) {
  const auto sec = static_cast<std::int32_t>(std::floor(s));
  return eprosima::fastrtps::Duration_t(sec, static_cast<std::uint32_t>((s - sec) * 1e9));
}

}  // namespace

int runTopicPub(int argc, char** argv) {
  const Args args(argc, argv, 3, verbSpec("topic pub"));
  const auto& pos = args.positional();
  if (pos.empty() || pos.size() > 2 || (pos.size() == 2) == args.has("file"))
    throw UsageError("expected a topic and a value: singularis topic pub TOPIC VALUE [options] (or TOPIC --file FILE)");
  const std::string topic = pos[0];
  std::string text, where = "VALUE";
  if (args.has("file")) {
    std::ifstream in(args.get("file"));
    if (!in) throw UsageError("--file: cannot read '" + args.get("file") + "'");
    std::ostringstream ss;
    ss << in.rdbuf();
    text = ss.str();
    where = args.get("file");
    if (text.size() > (1u << 20)) throw UsageError("--file " + where + ": more than 1 MiB");
  } else {
    text = pos[1];
  }
  const nlohmann::json value = parseValue(text, where);
  if (!value.is_object() && !value.is_null()) throw UsageError(where + ": expected a mapping of the members, got " + text);
  auto count_of = [&](const char* option, double fallback, double lo, double hi, bool integer) {
    if (!args.has(option)) return fallback;
    const double v = parseNumber(args.get(option), option);
    if (!(v >= lo && v <= hi) || (integer && v != std::floor(v)))
      throw UsageError(std::string("--") + option + ": expected " + (integer ? "an integer" : "a number") + " in [" +
                       std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  };
  const auto count = static_cast<std::uint64_t>(count_of("count", 1, 1, 1e9, true));
  const double rate = count_of("rate", 10.0, 1e-3, 1e4, false);
  const int readers = static_cast<int>(count_of("wait-for-readers", 1, 0, 1000, true));
  const double wait = count_of("wait", 5.0, 0.0, 3600.0, false);
  if (args.has("deployment") && args.has("plugin")) throw UsageError("give --deployment or --plugin, not both");

  framework::ComponentRegistry registry;
  loadPlugins(registry, args.getAll("plugin"));
  std::optional<int> domain = domainOption(args);
  std::vector<std::pair<std::string, std::string>> security;
  if (args.has("deployment")) {
    const DeploymentTopics dt = deploymentTopics(args.get("deployment"), domain, registry);
    domain = dt.domain;
    security = toolSecurity(args, "replayer", &dt.deployment);
  } else {
    security = toolSecurity(args, "replayer");
  }
  installStopSignals();
  TopicDiscovery discovery(domain.value_or(0), security);
  framework::DdsParticipant& dds = discovery.participant();
  std::vector<framework::TopicType> known;
  for (const framework::TopicType* t : registry.topicTypes()) known.push_back(*t);
  record::TypeCatalogOptions co;
  co.who = "singularis topic pub";
  record::TypeCatalog catalog(known, co);
  catalog.learnFrom(dds);
  struct StopCatalog {
    record::TypeCatalog& c;
    ~StopCatalog() { c.stop(); }
  } stop_catalog{catalog};
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait);
  auto left = [&] { return std::max(0.0, std::chrono::duration<double>(until - std::chrono::steady_clock::now()).count()); };

  // The type: --type (a DDS or a short name of the catalog, or a DDS name learned), else the one
  // the topic's endpoints have.
  std::string dds_type;
  if (args.has("type")) {
    dds_type = args.get("type");
    for (const framework::TopicType* t : registry.topicTypes())
      if (t->name == dds_type) dds_type = t->dds_name;
  } else {
    while (dds_type.empty()) {
      for (const DiscoveredTopic& t : discovery.topics())
        if (t.name == topic && !t.dds_types.empty()) dds_type = t.dds_types.front();
      if (!dds_type.empty() || left() <= 0.0 || stopRequested()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (dds_type.empty()) {
      std::cerr << "singularis topic pub: no writer or reader of topic '" << topic << "' on domain " << domain.value_or(0)
                << " within " << wait << " s to take its type from: give --type TYPE\n";
      return 1;
    }
  }
  const framework::TopicType* type = catalog.waitFor(dds_type, left());
  if (type == nullptr) {
    std::cerr << "singularis topic pub: topic '" << topic << "': " << catalog.unknownReason(dds_type)
              << " (give --plugin LIB or --deployment FILE.xml)\n";
    return 1;
  }
  const cdr::Schema schema(type->idl);
  nlohmann::json sample = value.is_null() ? nlohmann::json::object() : value;
  std::vector<std::uint8_t> bytes;
  try {
    bytes = schema.encode(dds_type, sample);
  } catch (const cdr::EncodeError& e) {
    throw UsageError(where + ": " + e.what());
  }

  // QoS that every reader of the topic accepts.
  fdds::DataWriterQos q = dds.publisher()->get_default_datawriter_qos();
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 16;
  q.data_sharing().off();
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  q.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 20000000u);
  double deadline = -1, lease = -1;
  bool exclusive = false;
  std::vector<std::string> partitions;
  for (const DiscoveredTopic& t : discovery.topics())
    if (t.name == topic)
      for (const DiscoveredEndpoint& r : t.readers) {
        const double d = secondsOf(r.deadline), l = secondsOf(r.liveliness.substr(r.liveliness.find(' ') + 1));
        if (d > 0 && (deadline < 0 || d < deadline)) deadline = d;
        if (l > 0 && (lease < 0 || l < lease)) lease = l;
        exclusive = exclusive || r.ownership == "EXCLUSIVE";
        for (const std::string& p : r.partitions) partitions.push_back(p);
      }
  if (deadline > 0) q.deadline().period = duration(deadline);
  if (lease > 0) {
    q.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
    q.liveliness().lease_duration = duration(lease);
    q.liveliness().announcement_period = duration(lease / 2);
  }
  if (exclusive) q.ownership().kind = fdds::EXCLUSIVE_OWNERSHIP_QOS;
  fdds::PublisherQos pq = fdds::PUBLISHER_QOS_DEFAULT;
  for (const std::string& p : partitions) pq.partition().push_back(p.c_str());
  fdds::Publisher* publisher = partitions.empty() ? dds.publisher() : dds.get()->create_publisher(pq);
  if (publisher == nullptr) throw std::runtime_error("Fast DDS could not create a publisher");
  framework::TopicType raw;
  raw.dds_name = dds_type;
  raw.max_serialized_size = std::max<std::uint32_t>(type->max_serialized_size, static_cast<std::uint32_t>(bytes.size()));
  std::set<std::string> registered;
  record::registerRawType(*dds.get(), raw, registered);
  fdds::Topic* t = dds.get()->create_topic(topic, dds_type, fdds::TOPIC_QOS_DEFAULT);
  if (t == nullptr) throw std::runtime_error("Fast DDS could not create topic '" + topic + "'");
  fdds::DataWriter* writer = publisher->create_datawriter(t, q, nullptr, fdds::StatusMask::none());
  if (writer == nullptr)
    throw std::runtime_error("Fast DDS could not create a writer of topic '" + topic + "' (with DDS Security: the "
                             "identity may not write it)");
  try {  // described for the tools, as a deployment describes its types (best effort)
    framework::TypeAdvertiser advertiser(dds, "topic pub", "singularis topic pub");
    for (const std::string& w : advertiser.advertise({type})) std::cerr << "singularis topic pub: warning: " << w << "\n";
  } catch (const framework::DdsSetupError&) {
  }

  fdds::PublicationMatchedStatus st;
  while (readers > 0) {
    writer->get_publication_matched_status(st);
    if (st.current_count >= readers) break;
    if (left() <= 0.0 || stopRequested()) {
      std::cerr << "singularis topic pub: " << st.current_count << " of " << readers << " reader"
                << (readers == 1 ? "" : "s") << " of topic '" << topic << "' matched within " << wait
                << " s (domain " << domain.value_or(0) << "; --wait-for-readers 0 writes anyway)\n";
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  // A reader that matched our writer may not have matched it on its side yet: a moment more.
  if (readers > 0) std::this_thread::sleep_for(std::chrono::milliseconds(200));
  std::uint64_t first_cycle = 0;
  if (args.has("stamp") && sample.contains("stamp") && sample["stamp"].contains("cycle"))
    first_cycle = sample["stamp"]["cycle"].get<std::uint64_t>();
  const auto period = std::chrono::duration<double>(1.0 / rate);
  auto next = std::chrono::steady_clock::now();
  std::uint64_t written = 0;
  record::RawSample raw_sample;
  for (std::uint64_t k = 0; k < count && !stopRequested(); ++k) {
    if (args.has("stamp") && k > 0) {
      sample["stamp"]["cycle"] = first_cycle + k;
      bytes = schema.encode(dds_type, sample);
    }
    raw_sample.bytes = bytes;
    if (writer->write(&raw_sample, fdds::HANDLE_NIL) != ReturnCode_t::RETCODE_OK) {
      std::cerr << "singularis topic pub: Fast DDS refused to write sample " << k + 1 << " of topic '" << topic << "'\n";
      return 1;
    }
    ++written;
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    if (k + 1 < count) std::this_thread::sleep_until(next);
  }
  writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));
  writer->get_publication_matched_status(st);
  std::cout << "singularis topic pub: wrote " << written << " sample" << (written == 1 ? "" : "s") << " of " << dds_type
            << " to '" << topic << "' (" << st.current_count << " reader" << (st.current_count == 1 ? "" : "s") << ")\n";
  return 0;
}

}  // namespace singularis::cli
