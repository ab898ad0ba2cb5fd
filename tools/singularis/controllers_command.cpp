// singularis list-controllers: every switch group of a running deployment with its controllers
// and their state (like ros2 control list_controllers).
//
//   singularis list-controllers --deployment FILE.xml [--domain N] [--wait S] [--json]
//                               [--keystore DIR [--identity NAME]]
//   singularis switch --list ...  (the same)
//
// The groups come from the deployment file (ComponentStatus does not carry them); the states
// from what the running deployment publishes on its <status> topic (ComponentStatus, every
// component once per status period). The reader is BEST_EFFORT and VOLATILE with data-sharing
// off, so the deployment's status writer never waits for it. Waits until every grouped
// component has reported, at most --wait S (default 5 s). Exit status 0; 1 when the deployment
// has no <status>, no switch group, or some component did not report in time (listed as
// "unknown"); 2 for a bad command line or file.
#include "args.hpp"
#include "commands.hpp"
#include "recording.hpp"

#include "singularis/framework/participant.hpp"
#include "singularis/framework/registry.hpp"
#include "singularis/framework/topic_type.hpp"
#include "singularis/msg/ComponentStatusPubSubTypes.h"

#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace singularis::cli {
namespace {

namespace fdds = eprosima::fastdds::dds;

const char* stateName(unsigned short s) {
  switch (s) {
    case msg::COMPONENT_UNCONFIGURED: return "unconfigured";
    case msg::COMPONENT_INACTIVE: return "inactive";
    case msg::COMPONENT_ACTIVE: return "active";
    case msg::COMPONENT_FINISHED: return "finished";
    case msg::COMPONENT_ERROR: return "error";
  }
  return "?";
}

struct Controller {
  std::string group, name, type, process;
  std::string state = "unknown";  // until its status arrives
  unsigned long long since_cycle = 0;
};

}  // namespace

int runListControllers(int argc, char** argv, int first_option) {
  const Args args(argc, argv, first_option, verbSpec("list-controllers"));
  if (!args.positional().empty()) throw UsageError("unexpected argument '" + args.positional().front() + "'");
  if (!args.has("deployment"))
    throw UsageError("--deployment FILE.xml is required: the switch groups are the file's (the status topic does not carry them)");
  const std::optional<int> domain = domainOption(args);
  double wait = 5.0;
  if (args.has("wait")) {
    wait = parseNumberIn(args.get("wait"), "wait", 0.0, 3600.0, "seconds");
  }
  framework::ComponentRegistry registry;
  const DeploymentTopics dt = deploymentTopics(args.get("deployment"), domain, registry);
  const framework::Deployment& d = dt.deployment;
  std::vector<Controller> controllers;
  for (const framework::ProcessSpec& p : d.processes)
    for (const framework::ComponentSpec& c : p.components)
      if (!c.group.empty()) controllers.push_back({c.group, c.name, c.type, p.name});
  if (controllers.empty()) {
    std::cerr << "singularis list-controllers: " << args.get("deployment") << ": no component has a switch group (group=\"...\")\n";
    return 1;
  }
  if (!d.status.enabled) {
    std::cerr << "singularis list-controllers: " << args.get("deployment")
              << ": the deployment publishes no status (<status topic=\"...\" period=\"...\"/>): the states cannot be read\n";
    return 1;
  }

  framework::ParticipantOptions po;
  po.name = "singularis/list-controllers";
  po.quick_discovery = true;
  po.properties = toolSecurity(args, "operator", &d);
  framework::DdsParticipant dds(dt.domain, po);
  fdds::Topic* topic = dds.topic(d.status.topic, framework::TopicTraits<msg::ComponentStatus>::type());
  fdds::DataReaderQos q = dds.subscriber()->get_default_datareader_qos();
  q.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  q.data_sharing().off();
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 64;
  fdds::DataReader* reader = dds.subscriber()->create_datareader(topic, q, nullptr, fdds::StatusMask::none());
  if (reader == nullptr) throw std::runtime_error("Fast DDS could not create a reader on '" + d.status.topic + "'");
  reader->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
  fdds::WaitSet waitset;
  waitset.attach_condition(reader->get_statuscondition());

  std::size_t reported = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait);
  while (reported < controllers.size() && std::chrono::steady_clock::now() < until) {
    fdds::ConditionSeq active;
    waitset.wait(active, eprosima::fastrtps::Duration_t(0, 100000000u));
    msg::ComponentStatus s;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&s, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      for (Controller& c : controllers)
        if (c.name == s.name().to_string() && c.process == s.process().to_string()) {
          if (c.state == "unknown") ++reported;
          c.state = stateName(s.state());
          c.since_cycle = s.state_since_cycle();
        }
    }
  }
  waitset.detach_condition(reader->get_statuscondition());

  if (args.has("json")) {
    nlohmann::json groups = nlohmann::json::object();
    for (const Controller& c : controllers)
      groups[c.group].push_back({{"name", c.name}, {"type", c.type}, {"process", c.process}, {"state", c.state},
                                 {"state_since_cycle", c.since_cycle}});
    std::cout << nlohmann::json({{"deployment", d.name}, {"domain", dt.domain}, {"groups", groups}}).dump(2) << "\n";
  } else {
    std::map<std::string, std::vector<const Controller*>> by_group;
    for (const Controller& c : controllers) by_group[c.group].push_back(&c);
    for (const auto& [group, list] : by_group) {
      std::cout << group << ":\n";
      for (const Controller* c : list)
        std::cout << "  " << c->name << "  " << c->type << "  " << c->state << "  (process " << c->process
                  << (c->state == "unknown" ? "" : ", since cycle " + std::to_string(c->since_cycle)) << ")\n";
    }
  }
  if (reported < controllers.size()) {
    std::cerr << "singularis list-controllers: " << controllers.size() - reported << " of " << controllers.size()
              << " controllers did not report on '" << d.status.topic << "' (domain " << dt.domain << ") within "
              << wait << " s: is the deployment running?\n";
    return 1;
  }
  return 0;
}

}  // namespace singularis::cli
