// singularis topic info TOPIC: one topic as DDS discovery sees it (like ros2 topic info -v): its
// type (and whether this program can decode it: the catalog's or described on singularis/types),
// then every writer and reader with its participant's name, GUID and the QoS discovery announces
// (reliability, durability, deadline, liveliness, ownership, partitions). Waits --wait S
// (default 2) for discovery; exit 1 when no endpoint of TOPIC was seen.
#include "args.hpp"
#include "commands.hpp"
#include "topic_discovery.hpp"

#include "singularis/framework/registry.hpp"
#include "singularis/record/type_catalog.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <iostream>
#include <thread>

namespace singularis::cli {

namespace {

nlohmann::json endpointJson(const DiscoveredEndpoint& e) {
  return {{"participant", e.participant}, {"guid", e.guid},         {"reliability", e.reliability},
          {"durability", e.durability},   {"deadline", e.deadline}, {"liveliness", e.liveliness},
          {"ownership", e.ownership},     {"partitions", e.partitions}};
}

}  // namespace

int runTopicInfo(int argc, char** argv) {
  const Args args(argc, argv, 3, verbSpec("topic info"));
  if (args.positional().size() > 1) throw UsageError("unexpected argument '" + args.positional()[1] + "'");
  if (args.positional().size() != 1) throw UsageError("expected one topic: singularis topic info TOPIC [options]");
  const std::string topic = args.positional().front();
  const int domain = domainOption(args).value_or(0);
  double wait = 2.0;
  if (args.has("wait")) {
    wait = parseNumber(args.get("wait"), "wait");
    if (!(wait >= 0.0) || wait > 3600.0) throw UsageError("--wait: expected seconds in [0, 3600]");
  }
  TopicDiscovery discovery(domain, toolSecurity(args, "operator"));
  framework::ComponentRegistry registry;  // the framework's types (plugins: learned on the wire)
  std::vector<framework::TopicType> known;
  for (const framework::TopicType* t : registry.topicTypes()) known.push_back(*t);
  record::TypeCatalogOptions co;
  co.who = "singularis topic info";
  record::TypeCatalog catalog(known, co);
  catalog.learnFrom(discovery.participant());
  std::this_thread::sleep_for(std::chrono::duration<double>(wait));
  const std::vector<DiscoveredTopic> topics = discovery.topics();
  const DiscoveredTopic* t = nullptr;
  for (const DiscoveredTopic& d : topics)
    if (d.name == topic) t = &d;
  if (t == nullptr) {
    catalog.stop();
    std::cerr << "singularis topic info: no writer or reader of topic '" << topic << "' on domain " << domain << " in "
              << wait << " s (singularis topic list --domain " << domain << " shows the topics)\n";
    return 1;
  }
  nlohmann::json types = nlohmann::json::array();
  for (const std::string& name : t->dds_types) {
    const framework::TopicType* type = catalog.find(name);
    types.push_back({{"name", name},
                     {"known", type != nullptr},
                     {"max_serialized_size", type != nullptr ? nlohmann::json(type->max_serialized_size) : nlohmann::json()}});
  }
  catalog.stop();
  if (args.has("json")) {
    nlohmann::json w = nlohmann::json::array(), r = nlohmann::json::array();
    for (const auto& e : t->writers) w.push_back(endpointJson(e));
    for (const auto& e : t->readers) r.push_back(endpointJson(e));
    std::cout << nlohmann::json({{"domain", domain}, {"topic", t->name}, {"types", types}, {"writers", w}, {"readers", r}})
                     .dump(2)
              << "\n";
    return 0;
  }
  std::cout << "topic: " << t->name << "\n";
  for (const auto& ty : types)
    std::cout << "type: " << ty["name"].get<std::string>()
              << (ty["known"].get<bool>() ? "  (decodable: max " + std::to_string(ty["max_serialized_size"].get<std::uint64_t>()) + " bytes)"
                                          : "  (not described: no plugin here, not on singularis/types)")
              << "\n";
  std::cout << "writers: " << t->writers.size() << "\nreaders: " << t->readers.size() << "\n";
  for (const auto* list : {&t->writers, &t->readers})
    for (const DiscoveredEndpoint& e : *list) {
      std::cout << "\n" << (e.writer ? "writer" : "reader") << "  " << (e.participant.empty() ? "?" : e.participant)
                << "\n  guid         " << e.guid << "\n  reliability  " << e.reliability << "\n  durability   "
                << e.durability << "\n  deadline     " << e.deadline << "\n  liveliness   " << e.liveliness
                << "\n  ownership    " << e.ownership << "\n";
      if (!e.partitions.empty()) {
        std::cout << "  partitions  ";
        for (const std::string& p : e.partitions) std::cout << " " << p;
        std::cout << "\n";
      }
    }
  return 0;
}

}  // namespace singularis::cli
