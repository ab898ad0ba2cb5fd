// singularis topic list|echo|hz: the topics of a DDS domain as discovery sees them, the samples
// of one decoded as JSON lines, and their rate (like ros2 topic list -t -v, echo, hz).
//
//   singularis topic list [--domain N] [--wait S] [--json]
//
// list: joins the domain with a participant of its own, listens to discovery for --wait S (default
// 2 s), then prints every topic with its type, its writers and readers (count, and per endpoint
// the participant's name, the endpoint's GUID, reliability and durability; DDS discovery does not
// announce the history kind). DDS's built-in topics are not listed.
#include "args.hpp"
#include "commands.hpp"
#include "topic_discovery.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <iostream>
#include <string>
#include <thread>

namespace singularis::cli {
namespace {

double parseWait(const Args& args, double fallback) {
  if (!args.has("wait")) return fallback;
  return parseNumberIn(args.get("wait"), "wait", 0.0, 3600.0, "seconds");
}

void sleepFor(double seconds) { std::this_thread::sleep_for(std::chrono::duration<double>(seconds)); }

nlohmann::json endpointJson(const DiscoveredEndpoint& e) {
  return {{"participant", e.participant},
          {"guid", e.guid},
          {"reliability", e.reliability},
          {"durability", e.durability}};
}

std::string joinTypes(const std::vector<std::string>& types) {
  std::string s;
  for (const std::string& t : types) s += (s.empty() ? "" : ", ") + t;
  return s;
}

int runList(int argc, char** argv) {
  const Args args(argc, argv, 3, verbSpec("topic list"));
  if (!args.positional().empty()) throw UsageError("unexpected argument '" + args.positional().front() + "'");
  const int domain = domainOption(args).value_or(0);
  const double wait = parseWait(args, 2.0);
  TopicDiscovery discovery(domain, toolSecurity(args, "operator"));
  sleepFor(wait);
  const std::vector<DiscoveredTopic> topics = discovery.topics();
  if (args.has("json")) {
    nlohmann::json out = nlohmann::json::array();
    for (const DiscoveredTopic& t : topics) {
      nlohmann::json w = nlohmann::json::array(), r = nlohmann::json::array();
      for (const auto& e : t.writers) w.push_back(endpointJson(e));
      for (const auto& e : t.readers) r.push_back(endpointJson(e));
      out.push_back({{"topic", t.name}, {"types", t.dds_types}, {"writers", w}, {"readers", r}});
    }
    std::cout << nlohmann::json({{"domain", domain}, {"topics", out}}).dump(2) << "\n";
    return 0;
  }
  if (topics.empty()) std::cerr << "singularis topic list: no topic seen on domain " << domain << " in " << wait << " s\n";
  for (const DiscoveredTopic& t : topics) {
    std::cout << t.name << " [" << joinTypes(t.dds_types) << "]  " << t.writers.size() << " writer"
              << (t.writers.size() == 1 ? "" : "s") << ", " << t.readers.size() << " reader"
              << (t.readers.size() == 1 ? "" : "s") << "\n";
    for (const auto* list : {&t.writers, &t.readers})
      for (const DiscoveredEndpoint& e : *list)
        std::cout << "  " << (e.writer ? "writer" : "reader") << "  " << (e.participant.empty() ? "?" : e.participant)
                  << "  " << e.guid << "  " << e.reliability << " " << e.durability << "\n";
  }
  return 0;
}

}  // namespace

int runTopicCommand(int argc, char** argv) {
  const std::string usage =
      "singularis topic list [--domain N] [--wait S] [--json] | info TOPIC [--domain N] [--json] | echo TOPIC "
      "[--domain N] [--count K] [--wait S] [--deployment FILE.xml|--plugin LIB...] | hz TOPIC [--domain N] [--window N] "
      "[--duration S] [--wait S] | pub TOPIC VALUE [--type TYPE] [--count K] [--rate HZ]";
  if (argc < 3) throw UsageError("expected a sub-verb: " + usage);
  const std::string sub = argv[2];
  if (sub == "list") return runList(argc, argv);
  if (sub == "echo") return runTopicEcho(argc, argv);
  if (sub == "hz") return runTopicHz(argc, argv);
  if (sub == "info") return runTopicInfo(argc, argv);
  if (sub == "pub") return runTopicPub(argc, argv);
  throw UsageError("unknown sub-verb '" + sub + "': " + usage);
}

}  // namespace singularis::cli
