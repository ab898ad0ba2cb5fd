// singularis bridge: serves the DDS topics of a running deployment to Foxglove (the Foxglove
// WebSocket protocol, ws://ADDRESS:PORT) until SIGINT or SIGTERM, then prints one summary line
// (clients, messages sent, dropped) and the per-topic counts.
//
// It serves the topics the recorder would record, with the same type catalog: the framework's
// types, those of the deployment's <plugin> libraries (--deployment, whose topics are then
// subscribed from the start) and those of every --plugin LIB; any topic a writer appears on
// (--all, the default, or --topics A,B with globs). Its readers are best-effort (the deployment's
// writers never wait for it); --reliable makes them follow the writers like the recorder's, for
// a deployment started with deploy --extra-readers 1. Exit 0 after a signal, 1 when the port
// cannot be bound (one message), 2 for a usage error.
//
// Beside the topics: the robot's /robot_description, /joint_states and /tf (the deployment's
// robot, or --urdf FILE), the `time` capability (--log-time sim, the default for a lockstep
// --deployment), `clientPublish` (a switch request on singularis/switch/request, sent by
// requestSwitch exactly as `singularis switch` sends it, with the operator identity under
// --keystore; --read-only: none), `parameters` (the deployment's parameters, read only) and the
// web view over HTTP on the same port.
#include "args.hpp"
#include "stop_signals.hpp"
#include "commands.hpp"
#include "plugins.hpp"
#include "recording.hpp"
#include "robot_channels.hpp"
#include "switch_request.hpp"

#include "singularis/bridge/bridge.hpp"
#include "singularis/framework/atomic_file.hpp"
#include "singularis/framework/registry.hpp"
#include "singularis/model/model.hpp"
#include "singularis/websocket/server.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <iostream>

namespace singularis::cli {
namespace {

double secondsOption(const Args& args, const char* name, double lo, double hi) {
  const double v = parseNumber(args.get(name), name);
  if (!(v >= lo && v <= hi))
    throw UsageError(std::string("--") + name + ": expected seconds in [" + std::to_string(lo).substr(0, 3) + ", " +
                     std::to_string(static_cast<int>(hi)) + "], got '" + args.get(name) + "'");
  return v;
}

std::size_t countOption(const Args& args, const char* name, long long hi) {
  return static_cast<std::size_t>(parseInteger(args.get(name), name, 1, hi, "a count"));
}

bridge::Parameter parameterOf(const std::string& name, const std::string& value) {
  bridge::Parameter p;
  p.name = name;
  char* end = nullptr;
  const double x = std::strtod(value.c_str(), &end);
  if (!value.empty() && end != nullptr && *end == '\0' && std::isfinite(x)) {
    p.kind = bridge::Parameter::Kind::kNumber;
    p.number = x;
  } else if (value == "true" || value == "false") {
    p.kind = bridge::Parameter::Kind::kBool;
    p.flag = value == "true";
  } else {
    p.text = value;
  }
  return p;
}

// The deployment's parameters as the protocol names them: /NAME (deployment-wide) and
// /COMPONENT/NAME, and its switch groups in serverInfo's metadata ("switch_groups":
// "GROUP=A,B,C;..."; "active": the members that start active).
void deploymentParameters(const framework::Deployment& d, bridge::BridgeOptions& o) {
  for (const framework::ParamSetting& p : d.params) o.parameters.push_back(parameterOf("/" + p.name, p.value));
  std::map<std::string, std::string> groups;
  std::string active;
  for (const framework::ProcessSpec& proc : d.processes)
    for (const framework::ComponentSpec& c : proc.components) {
      o.parameters.push_back(parameterOf("/" + c.name + "/type", c.type));
      for (const framework::ParamSetting& p : c.params)
        o.parameters.push_back(parameterOf("/" + c.name + "/" + p.name, p.value));
      if (c.group.empty()) continue;
      groups[c.group] += (groups[c.group].empty() ? "" : ",") + c.name;
      if (c.start_active) active += (active.empty() ? "" : ",") + c.name;
    }
  std::string list;
  for (const auto& [g, members] : groups) list += (list.empty() ? "" : ";") + g + "=" + members;
  if (!list.empty()) {
    o.metadata["switch_groups"] = list;
    o.metadata["start_active"] = active;
  }
  o.metadata["deployment"] = d.name;
  o.metadata["time_mode"] = d.time_mode == framework::TimeMode::kLockstep ? "lockstep" : "realtime";
}

}  // namespace

int runBridgeCommand(int argc, char** argv) {
  const Args args(argc, argv, 2, verbSpec("bridge"));
  if (!args.positional().empty()) throw UsageError("unexpected argument '" + args.positional().front() + "'");
  bridge::BridgeOptions o;
  if (args.has("port")) {
    o.port = static_cast<int>(parseInteger(args.get("port"), "port", 0, 65535, "a TCP port (0: any free port)"));
  }
  if (args.has("address")) o.address = args.get("address");
  o.reliable = args.has("reliable");
  const std::optional<int> domain = domainOption(args);
  if (domain) o.domain = *domain;
  if (args.has("topics") && args.has("all")) throw UsageError("--topics and --all exclude each other");
  if (args.has("topics")) o.topics.filter = parseTopicFilter(args.get("topics"));
  if (args.has("queue")) {
    o.queue_depth = static_cast<std::size_t>(parseInteger(args.get("queue"), "queue", 1, 1000000, "messages per client"));
  }
  if (args.has("idle-timeout")) o.limits.idle_timeout_ms = static_cast<int>(secondsOption(args, "idle-timeout", 0.5, 3600) * 1000);
  if (args.has("handshake-timeout"))
    o.limits.handshake_timeout_ms = static_cast<int>(secondsOption(args, "handshake-timeout", 0.5, 600) * 1000);
  if (args.has("max-clients")) o.limits.max_clients = countOption(args, "max-clients", 4096);
  if (args.has("max-per-address")) o.limits.max_per_address = countOption(args, "max-per-address", 4096);
  std::string log_time;
  if (args.has("log-time")) {
    log_time = args.get("log-time");
    if (log_time != "sim" && log_time != "receive")
      throw UsageError("--log-time: expected 'receive' or 'sim', got '" + log_time + "'");
  }
  if (args.has("recording")) o.recording = args.get("recording");
  framework::ComponentRegistry registry;
  loadPlugins(registry, args.getAll("plugin"));
  std::string urdf = args.has("urdf") ? args.get("urdf") : std::string();
  std::string joint_state_topic = "joint_state";
  std::vector<std::pair<std::string, std::string>> operator_security;
  bool lockstep = false;
  if (args.has("deployment")) {
    const DeploymentTopics dt = deploymentTopics(
        args.get("deployment"), domain, registry);
    o.topics.known = dt.topics;
    o.domain = dt.domain;
    // The recorder's identity: the bridge reads what the recorder reads, and writes nothing; a
    // switch asked for by a client goes as `singularis switch` goes, with the operator's.
    o.participant_properties = toolSecurity(args, "recorder", &dt.deployment);
    if (!args.has("read-only")) operator_security = toolSecurity(args, "operator", &dt.deployment);
    if (urdf.empty()) urdf = dt.urdf;
    joint_state_topic = dt.joint_state_topic;
    lockstep = dt.deployment.time_mode == framework::TimeMode::kLockstep;
    deploymentParameters(dt.deployment, o);
  } else {
    o.participant_properties = toolSecurity(args, "recorder");
    if (!args.has("read-only")) operator_security = toolSecurity(args, "operator");
  }
  if (log_time == "sim" || (log_time.empty() && lockstep)) {
    o.log_time = record::LogTime::kSim;
    // As the recorder's: the whole second at which the bridge starts.
    const auto now = std::chrono::system_clock::now().time_since_epoch();
    o.log_time_epoch =
        static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::seconds>(now).count()) * 1000000000ULL;
  }
  for (const framework::TopicType* t : registry.topicTypes()) o.topics.types.push_back(*t);
  if (!urdf.empty() && !joint_state_topic.empty()) {
    auto robot = loadRobotMessages(urdf);
    o.robot.robot = robot;
    o.robot.joint_state_topic = joint_state_topic;
    auto decoder = std::make_shared<JointStateDecoder>();
    o.robot.decode = [decoder](const std::uint8_t* data, std::size_t size, int& dof, const double*& q,
                               const double*& qd, const double*& tau) {
      if (!decoder->decode(data, size)) return false;
      dof = decoder->dof();
      q = decoder->q();
      qd = decoder->qd();
      tau = decoder->tauApplied();
      return true;
    };
    o.parameters.push_back(parameterOf("/robot_description", robot->urdf()));
    o.parameters.back().kind = bridge::Parameter::Kind::kString;
    o.parameters.back().text = robot->urdf();
  }
  if (!args.has("read-only")) {
    const int domain = o.domain;
    o.switcher = [domain, operator_security](const bridge::SwitchAsk& ask) {
      SwitchCall call;
      call.domain = domain;
      call.security = operator_security;
      call.activate = ask.activate;
      call.deactivate = ask.deactivate;
      call.best_effort = ask.best_effort;
      call.timeout = ask.timeout;
      call.client = "singularis-bridge-" + std::to_string(getpid());
      const SwitchResult r = requestSwitch(call);
      bridge::SwitchAnswer a;
      a.done = r.done;
      a.message = r.out + r.err;
      while (!a.message.empty() && a.message.back() == '\n') a.message.pop_back();
      return a;
    };
  }
  try {
    o.web_root = dataDirectory() + "/web";
  } catch (const std::exception&) {
    o.web_root.clear();  // no data directory: no page (GET / answers 404 saying so)
  }

  installStopSignals();

  std::unique_ptr<bridge::Bridge> b;
  try {
    b = std::make_unique<bridge::Bridge>(o);
  } catch (const websocket::BindError& e) {
    std::cerr << "singularis bridge: error: " << e.what()
              << (e.address_in_use ? " (another program listens there: choose another --port)" : "") << "\n";
    return 1;
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).rfind("--recording", 0) == 0) throw UsageError(e.what());
    throw;
  }
  // (internal, for the tests and bench/bridge) the port, once the server listens and the readers exist.
  if (args.has("ready-file")) framework::writeFileAtomically(args.get("ready-file"), std::to_string(b->port()) + "\n");
  if (!args.has("quiet"))
    std::cerr << "singularis bridge: serving " << o.topics.filter.describe() << " of domain " << o.domain
              << " at ws://" << o.address << ":" << b->port() << ", the web view at http://" << o.address << ":"
              << b->port() << "/ (Ctrl-C to stop)\n";
  b->run(stopRequested());
  const bridge::BridgeSummary s = b->summary();
  b.reset();
  if (!args.has("quiet")) std::cout << bridge::Bridge::formatTopics(s);
  std::cout << "singularis bridge: " << bridge::Bridge::formatSummary(s) << "\n";
  return 0;
}

}  // namespace singularis::cli
