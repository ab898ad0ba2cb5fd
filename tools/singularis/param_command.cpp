// singularis param get COMPONENT[.PARAM] --deployment FILE.xml|NAME: a component's parameters
// (or one) with the values its deployment runs with (like ros2 param get): the file's <param>, a
// deployment-wide value, else the declared default, as the validator resolves them (a parameter
// does not change while its component is configured, so these are the running values, unless the
// run was started with deploy --set or --metrics, which the deployment file does not record).
// With a <status> topic, the running deployment's ComponentStatus confirms that the component runs
// and gives its state; without one, the values are printed with a note.
//
// Exit status: 0; 1 when the deployment has a <status> topic and the component did not report on
// it within --wait S (default 3; 0: do not look); 2 for a bad command line, a component or
// parameter the deployment does not have.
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

// The component's state on the status topic, or "" if it did not report within `wait` s.
std::string runningState(const framework::Deployment& d, int domain, const framework::ComponentSpec& c,
                         const std::string& process, double wait,
                         const std::vector<std::pair<std::string, std::string>>& security) {
  framework::ParticipantOptions po;
  po.name = "singularis/param";
  po.quick_discovery = true;
  po.properties = security;
  framework::DdsParticipant dds(domain, po);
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
  std::string state;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait);
  while (state.empty() && std::chrono::steady_clock::now() < until) {
    fdds::ConditionSeq active;
    waitset.wait(active, eprosima::fastrtps::Duration_t(0, 100000000u));
    msg::ComponentStatus s;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&s, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
      if (info.valid_data && s.name().to_string() == c.name && s.process().to_string() == process)
        state = std::string(stateName(s.state())) + " since cycle " + std::to_string(s.state_since_cycle());
  }
  waitset.detach_condition(reader->get_statuscondition());
  return state;
}

int runGet(int argc, char** argv) {
  const Args args(argc, argv, 3, verbSpec("param get"));
  if (args.positional().size() > 1) throw UsageError("unexpected argument '" + args.positional()[1] + "'");
  if (args.positional().size() != 1)
    throw UsageError("expected a component: singularis param get COMPONENT[.PARAM] --deployment FILE.xml|NAME");
  if (!args.has("deployment"))
    throw UsageError("--deployment FILE.xml|NAME is required: the parameters and their values are the deployment's");
  const std::string target = args.positional().front();
  const std::size_t dot = target.find('.');
  const std::string component = target.substr(0, dot);
  const std::string only = dot == std::string::npos ? std::string() : target.substr(dot + 1);
  double wait = 3.0;
  if (args.has("wait")) {
    wait = parseNumber(args.get("wait"), "wait");
    if (!(wait >= 0.0) || wait > 3600.0) throw UsageError("--wait: expected seconds in [0, 3600]");
  }
  framework::ComponentRegistry registry;
  const DeploymentTopics dt = deploymentTopics(args.get("deployment"), domainOption(args), registry);
  const framework::Deployment& d = dt.deployment;
  const framework::ComponentSpec* spec = nullptr;
  std::string process;
  std::string names;
  for (const framework::ProcessSpec& p : d.processes)
    for (const framework::ComponentSpec& c : p.components) {
      names += (names.empty() ? "" : ", ") + c.name;
      if (c.name == component) {
        spec = &c;
        process = p.name;
      }
    }
  if (spec == nullptr)
    throw UsageError("no component '" + component + "' in deployment '" + d.name + "' (its components: " + names + ")");
  const std::unique_ptr<framework::Component> c = registry.find(spec->type)->make();
  nlohmann::ordered_json params = nlohmann::ordered_json::array();
  std::string declared;
  for (const framework::ParameterBase* p : c->parameters()) {
    declared += (declared.empty() ? "" : ", ") + p->name();
    if (!only.empty() && p->name() != only) continue;
    const framework::ParamSetting* set = nullptr;
    for (const framework::ParamSetting& s : spec->params)
      if (s.name == p->name()) set = &s;
    std::string source = set ? (set->where.str().empty() ? "the deployment" : set->where.str()) : "default";
    params.push_back({{"name", p->name()},
                      {"type", framework::toString(p->kind())},
                      {"value", set ? nlohmann::ordered_json(set->value)
                                    : p->required() ? nlohmann::ordered_json() : nlohmann::ordered_json(p->defaultText())},
                      {"default", p->required() ? nlohmann::ordered_json() : nlohmann::ordered_json(p->defaultText())},
                      {"from", source},
                      {"description", p->description()}});
  }
  if (!only.empty() && params.empty())
    throw UsageError("component '" + component + "' (" + spec->type + ") has no parameter '" + only +
                     "' (its parameters: " + declared + ")");
  const auto security = toolSecurity(args, "operator", &d);  // a bad --keystore is refused even with --wait 0
  std::string state;
  bool looked = false;
  if (d.status.enabled && wait > 0.0) {
    looked = true;
    state = runningState(d, dt.domain, *spec, process, wait, security);
  }
  if (args.has("json")) {
    std::cout << nlohmann::ordered_json({{"deployment", d.name},
                                         {"component", component},
                                         {"type", spec->type},
                                         {"process", process},
                                         {"running", looked ? nlohmann::ordered_json(!state.empty()) : nlohmann::ordered_json()},
                                         {"state", state},
                                         {"parameters", params}})
                     .dump(2)
              << "\n";
  } else {
    std::cout << component << " (" << spec->type << ", process " << process << "): "
              << (!looked ? "not checked against a running deployment" : state.empty() ? "not running" : state) << "\n";
    for (const auto& p : params)
      std::cout << "  " << p["name"].get<std::string>() << " = "
                << (p["value"].is_null() ? std::string("(required, not set)") : p["value"].get<std::string>()) << "  ("
                << p["type"].get<std::string>() << ", " << p["from"].get<std::string>() << ")\n";
  }
  if (looked && state.empty()) {
    std::cerr << "singularis param get: component '" << component << "' did not report on '" << d.status.topic
              << "' (domain " << dt.domain << ") within " << wait << " s: is the deployment running? (--wait 0: the "
              << "file's values without looking)\n";
    return 1;
  }
  return 0;
}

}  // namespace

int runParamCommand(int argc, char** argv) {
  const std::string usage = "singularis param get COMPONENT[.PARAM] --deployment FILE.xml|NAME [--domain N] [--wait S] [--json]";
  if (argc < 3) throw UsageError("expected a sub-verb: " + usage);
  const std::string sub = argv[2];
  if (sub == "get") return runGet(argc, argv);
  throw UsageError("unknown sub-verb '" + sub + "': " + usage);
}

}  // namespace singularis::cli
