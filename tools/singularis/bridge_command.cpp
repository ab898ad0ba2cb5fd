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
#include "args.hpp"
#include "stop_signals.hpp"
#include "commands.hpp"
#include "plugins.hpp"
#include "recording.hpp"

#include "singularis/bridge/bridge.hpp"
#include "singularis/framework/atomic_file.hpp"
#include "singularis/framework/registry.hpp"
#include "singularis/websocket/server.hpp"

#include <atomic>
#include <csignal>
#include <iostream>

namespace singularis::cli {
namespace {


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
  if (args.has("domain")) o.domain = parseDomain(args.get("domain"));
  if (args.has("topics") && args.has("all")) throw UsageError("--topics and --all exclude each other");
  if (args.has("topics")) o.filter = parseTopicFilter(args.get("topics"));
  if (args.has("queue")) {
    o.queue_depth = static_cast<std::size_t>(parseInteger(args.get("queue"), "queue", 1, 1000000, "messages per client"));
  }
  framework::ComponentRegistry registry;
  loadPlugins(registry, args.getAll("plugin"));
  if (args.has("deployment")) {
    const DeploymentTopics dt = deploymentTopics(
        args.get("deployment"), args.has("domain") ? std::optional<int>(o.domain) : std::nullopt, registry);
    o.known = dt.topics;
    if (!args.has("domain")) o.domain = dt.domain;
    // The recorder's identity: the bridge reads what the recorder reads, and writes nothing.
    o.participant_properties = toolSecurity(args, "recorder", &dt.deployment);
  } else {
    o.participant_properties = toolSecurity(args, "recorder");
  }
  for (const framework::TopicType* t : registry.topicTypes()) o.types.push_back(*t);

  installStopSignals();

  std::unique_ptr<bridge::Bridge> b;
  try {
    b = std::make_unique<bridge::Bridge>(o);
  } catch (const websocket::BindError& e) {
    std::cerr << "singularis bridge: error: " << e.what()
              << (e.address_in_use ? " (another program listens there: choose another --port)" : "") << "\n";
    return 1;
  }
  // (internal, for the tests and bench/bridge) the port, once the server listens and the readers exist.
  if (args.has("ready-file")) framework::writeFileAtomically(args.get("ready-file"), std::to_string(b->port()) + "\n");
  if (!args.has("quiet"))
    std::cerr << "singularis bridge: serving " << o.filter.describe() << " of domain " << o.domain << " at ws://"
              << o.address << ":" << b->port() << " (Ctrl-C to stop)\n";
  b->run(stopRequested());
  const bridge::BridgeSummary s = b->summary();
  b.reset();
  if (!args.has("quiet")) std::cout << bridge::Bridge::formatTopics(s);
  std::cout << "singularis bridge: " << bridge::Bridge::formatSummary(s) << "\n";
  return 0;
}

}  // namespace singularis::cli
