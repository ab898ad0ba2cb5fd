#include "verbs.hpp"

#include "commands.hpp"

#include <stdexcept>

namespace singularis::cli {

namespace {

using K = OptionSpec::Kind;

OptionSpec value(std::string name, std::string what, std::string help) {
  return {std::move(name), K::kValue, std::move(what), std::move(help)};
}
OptionSpec flag(std::string name, std::string help) { return {std::move(name), K::kFlag, "", std::move(help)}; }
OptionSpec repeated(std::string name, std::string what, std::string help) {
  return {std::move(name), K::kRepeated, std::move(what), std::move(help)};
}
OptionSpec internal(OptionSpec o) {
  o.internal = true;
  return o;
}
OptionSpec withShort(OptionSpec o, char c) {
  o.short_name = c;
  return o;
}

OptionSpec domain() {
  return value("domain", "N",
               "DDS domain id, an integer in [0, 232] (default: $SINGULARIS_DOMAIN_ID, else the deployment's, else 0)");
}
OptionSpec overwrite() { return flag("overwrite", "replace an output file that exists (default: refuse)"); }
OptionSpec keystore() {
  return value("keystore", "DIR", "join a secure deployment with an identity of this keystore (made by security init)");
}
OptionSpec identity(const std::string& fallback) {
  return value("identity", "NAME", "the keystore identity to join as (default " + fallback + ")");
}
OptionSpec topics() { return value("topics", "A,B", "only these topics (names; * ? [ make a name a glob)"); }

std::vector<OptionSpec> conditions() {
  return {
      flag("ideal", "idealised run for comparison: frictionless plant, exact q and qd"),
      value("friction", "on|off", "joint friction in the plant (and its compensation; default on)"),
      value("friction-compensation", "on|off", "the controller's friction feed-forward (default on)"),
      value("friction-handling", "NAME", "observer (default), intent (the old compensation), rate-limited, "
                                         "observer-sensor-rate, off"),
      value("friction-set", "NAME=V,...", "constants of the friction handling (FrictionConfig field names)"),
      value("law-set", "NAME=V,...", "constants of the laws (ControllerConfig field names, over the tuned ones)"),
      value("velocity", "estimated|difference|exact", "what the controller sees as qd (default estimated)"),
      value("encoder-counts", "N", "encoder counts per joint revolution (0: no quantisation)"),
      value("noise", "COUNTS", "encoder noise, standard deviation in counts"),
      value("seed", "N", "seed of the noise"),
      value("payload", "KG", "a payload at the flange, kg >= 0"),
      value("s0-scale", "F", "scale the singular-region threshold s0 by F > 0"),
      value("shoulder-type", "1|2", "the PUMA model's shoulder handled as type 1 (default) or type 2"),
  };
}

VerbSpec verb(std::string name, std::string summary, std::string usage, std::vector<OptionSpec> options,
              std::string footer, int (*run)(int, char**), std::vector<std::string> subverbs = {}) {
  VerbSpec v;
  v.name = std::move(name);
  v.summary = std::move(summary);
  v.usage = std::move(usage);
  v.options = std::move(options);
  v.footer = std::move(footer);
  v.run = run;
  v.subverbs = std::move(subverbs);
  return v;
}

std::vector<VerbSpec> makeVerbs() {
  std::vector<VerbSpec> v;
  v.push_back(verb("model", "kinematics and dynamics at one state", "--q q1,...,q6 [options]",
               {value("q", "q1,...,q6", "joint positions, rad (required)"),
                value("qd", "qd1,...,qd6", "joint velocities, rad/s (default 0)"),
                value("qdd", "qdd1,...,qdd6", "joint accelerations, rad/s^2 (default 0)"),
                value("urdf", "FILE", "the robot (default: the shipped PUMA 560)"), flag("json", "print JSON")},
               "", runModelCommand));
  v.push_back(verb("plant", "run the ODE plant alone and write a CSV", "--q0 q1,...,q6 --duration S --csv FILE [options]",
               {value("q0", "q1,...,q6", "initial joint positions, rad (required)"),
                value("qd0", "qd1,...,qd6", "initial joint velocities, rad/s"),
                value("duration", "S", "simulated seconds (required)"), value("dt", "S", "step, s in (0, 0.01]"),
                value("torque", "zero|gravity", "the applied torque"), value("friction", "on|off", "joint friction"),
                value("limits", "on|off", "joint limits"), value("urdf", "FILE", "the robot"),
                value("safety", "on|report|off", "the safety monitor (default on: a trip holds the arm and fails the run)"),
                value("csv", "FILE", "the output: t,q1..q6,qd1..qd6 at every step (required)"), overwrite()},
               "", runPlantCommand));
  std::vector<OptionSpec> sim = {
      value("scenario", "NAME|FILE", "one run: a shipped scenario or a scenario file"),
      value("controller", "NAME", "one run: the control law"),
      value("csv", "FILE", "one run: the trajectory as CSV"),
      value("json", "FILE", "the metrics as JSON"),
      flag("compare", "every scenario against every controller (or those of --scenarios/--controllers)"),
      value("scenarios", "A,B", "--compare: these scenarios"),
      value("controllers", "X,Y", "--compare, --family: these controllers"),
      value("markdown", "FILE", "--compare, --family: the table as Markdown"),
      value("family", "A,B|all", "the held-out benchmark: these scenario families' paths against --controllers"),
      value("set", "train|test", "--family: the seed set (default test)"),
      value("paths", "N", "--family: paths per family (default 200)"),
      value("first", "I", "--family: the first path's index (default 0)"),
      value("jobs", "N", "--family: parallel runs (default 1)"),
      value("write-scenario", "FILE", "--family: write path --first of the family as a scenario file and stop"),
      overwrite(),
  };
  for (OptionSpec& o : conditions()) sim.push_back(o);
  v.push_back(verb("sim", "a scenario against the plant, direct calls (no DDS)",
               "--scenario NAME --controller NAME [options] | --compare [options] | --family NAME [options]", sim, "", runSimCommand));
  v.push_back(verb("validate", "check a deployment file as a whole; nothing is started", "FILE.xml [options]",
               {domain(), flag("manifests-only", "load no plugin, not even the installation's (their components' "
                                                  "own parameter checks are then not made)")},
               "A plugin outside the installation is checked from its manifest and never loaded (the "
               "installation's own are loaded, to run their components' checks). Exit status: 0 valid, 2 not valid "
               "(every problem printed with file:line:column).",
               runValidateCommand));
  v.push_back(verb("security", "make or check the keystore of a secure deployment", "init|check|sign-plugins FILE.xml [options]",
               {value("keystore", "DIR", "the keystore (default: the deployment's <security keystore>)"),
                value("days", "N", "init: validity of the certificates and permissions, days (default 3650)"),
                flag("force", "init: replace an existing keystore")},
               "init makes a CA, one identity per process and per tool, governance and permissions derived from "
               "the deployment (idempotent; refuses to overwrite without --force), and signs the manifests of "
               "the plugins it may load; check verifies them against it; sign-plugins signs the plugins' manifests "
               "again (after a rebuild, or a library added to a <plugin_dir>).",
               runSecurityCommand));
  v.push_back(verb("deploy", "run a deployment: every process, or one",
               "FILE.xml|NAME [options] (NAME: a shipped deployment, e.g. wrist-crossing)",
               {value("process", "NAME", "run only this process (the others run elsewhere)"), domain(),
                value("duration", "S", "end after S seconds of run (default: the deployment's)"),
                value("metrics", "FILE", "write the run's metrics (JSON) to FILE"),
                repeated("set", "COMPONENT.PARAM=VALUE", "override a parameter (checked as the validator does)"),
                value("record", "OUT.mcap", "record every topic to MCAP from the first cycle"),
                value("log-time", "receive|sim",
                      "--record: the MCAP log time of lockstep samples: when received (default) or their simulated "
                      "time"),
                value("extra-readers", "N",
                      "writers wait for N readers outside the deployment before cycle 0 (a recorder or bridge "
                      "started beforehand)"),
                flag("quiet", "no progress and no report table"), overwrite(),
                flag("strict-scheduling", "a <scheduling> the host refuses is an error, not a warning"),
                internal(value("report-out", "FILE", "the process's report, for the supervisor"))},
               "Exit status: 0 clean run, 1 a process or component failed (named), 2 bad command line or "
               "deployment, 3 over a <budget>.",
               runDeployCommand));
  v.push_back(verb("switch", "switch controllers of a running deployment, or load one into it",
               "--activate NAME [options] | --load FILE.xml --process NAME [options]",
               {value("activate", "NAME[,NAME]", "the controller(s) to activate, one per switch group"),
                value("deactivate", "NAME[,NAME]", "the controller(s) to deactivate"),
                flag("strict", "refuse the switch unless every condition holds (default)"),
                flag("best-effort", "switch what can be switched"),
                value("timeout", "S", "how long to wait for the reply"), domain(),
                value("deployment", "NAME", "only the deployment of this name answers"),
                value("load", "FILE.xml", "load the <component> of FILE, inactive, into the running deployment"),
                value("process", "NAME", "--load: the process to load it into"),
                value("library", "LIB",
                      "--load: the plugin library (one of the deployment's <plugin> files or directly in one of "
                      "its <plugin_dir>s)"),
                value("participant", "NAME",
                      "the DDS participant name to ask as (default singularis/operator, what the deployment's "
                      "<operator participant> declares)"),
                keystore(), identity("operator"),
                flag("list", "list the controllers instead (as singularis list-controllers; needs --deployment FILE.xml)")},
               "Exit status: 0 done, 1 refused, no deployment answered or no reply in time, 2 bad command line.",
               runSwitchCommand));
  v.push_back(verb("record", "record DDS topics to MCAP until Ctrl-C, or rewrite a cut file",
               "-o FILE [options] | --recover FILE",
               {withShort(value("output", "FILE", "the MCAP file to write"), 'o'), topics(),
                flag("all", "every topic (default: the deployment's, else every topic)"), domain(),
                value("deployment", "FILE.xml", "subscribe to this deployment's topics before it starts"),
                repeated("plugin", "LIB", "a plugin whose types join the catalog"),
                value("compression", "zstd|lz4|none", "chunk compression (default zstd)"),
                value("chunk-size", "KiB", "chunk size, KiB in [1, 1048576]"),
                value("recover", "FILE", "rewrite a file cut short (recorder killed) with a summary"),
                value("log-time", "receive|sim",
                      "the MCAP log time of lockstep samples: when received (default) or their simulated time "
                      "(needs --deployment)"),
                flag("quiet", "no start message and no progress line"), overwrite(), keystore(), identity("tool/recorder"),
                internal(value("ready-file", "FILE", "written once every reader exists"))},
               "Types: the framework's, the plugins', and those the deployments describe on singularis/types (no flag "
               "needed); a topic whose type cannot be learned is recorded without a schema and the exit status is 1.",
               runRecordCommand));
  v.push_back(verb("replay", "republish a recording on DDS", "FILE.mcap [options]",
               {topics(), domain(), value("rate", "R", "speed factor (2: twice as fast)"),
                flag("fast", "as fast as the readers take it"), flag("loop", "play the file again and again until Ctrl-C"),
                flag("quiet", "no progress line"),
                value("wait-for-readers", "N", "wait until each topic has N readers before the first sample (default: play at once)"),
                value("wait-timeout", "S", "--wait-for-readers: how long to wait, s (default 10)"), keystore(),
                identity("tool/replayer")},
               "", runReplayCommand));
  v.push_back(verb("analyze", "the metrics (JSON) and the CSV of a recorded run", "FILE.mcap [options]",
               {value("json", "OUT", "the metrics as JSON"), value("csv", "OUT", "the run as CSV"), overwrite(),
                value("scenario", "NAME|FILE", "the scenario (default: the file's metadata)"),
                value("controller", "NAME", "the controller's name for the report (default: from the commands)"),
                value("truth-topic", "TOPIC", "the true joint state (default joint_state_truth)"),
                value("command-topic", "TOPIC", "the torque commands (default torque)"),
                value("reference-topic", "TOPIC", "the task reference (default task_reference)"),
                value("regions-topic", "TOPIC", "the region state (default region_state)")},
               "", runAnalyzeCommand));
  v.push_back(verb("topic", "the topics of a domain: list them, print the samples of one, measure its rate",
               "list|info|echo|hz|pub [TOPIC] [options]", {},
               "sub-verbs: list, info, echo, hz, pub (singularis topic SUB-VERB --help)", runTopicCommand,
               {"list", "info", "echo", "hz", "pub"}));
  // topic list joins as the operator (every topic readable); echo and hz, which read samples, as
  // the recorder (topic_echo.cpp), like the bridge.
  auto join_as = [](const std::string& who) {
    return std::vector<OptionSpec>{domain(), value("wait", "S", "how long to wait for discovery, s"), keystore(),
                                   identity(who)};
  };
  const std::vector<OptionSpec> join = join_as("operator");
  auto plus = [](std::vector<OptionSpec> a, const std::vector<OptionSpec>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  };
  v.push_back(verb("topic list", "every topic with its types, writers and readers (like ros2 topic list -v)", "[options]",
               plus(join, {flag("json", "print JSON")}), "", nullptr));
  v.push_back(verb("topic info", "one topic: its type, its writers and readers with their participants and QoS (like ros2 "
                                 "topic info -v)",
               "TOPIC [options]", plus(join, {flag("json", "print JSON")}), "Exit status: 1 when no endpoint of TOPIC was seen.",
               nullptr));
  const std::vector<OptionSpec> typed = {
      value("deployment", "FILE.xml", "the deployment whose plugins know the topic's type"),
      repeated("plugin", "LIB", "a plugin whose types join the catalog")};
  v.push_back(verb("topic echo", "the samples of a topic, decoded, as JSON lines (like ros2 topic echo)", "TOPIC [options]",
               plus(plus(join_as("recorder"), typed), {value("count", "K", "stop after K samples")}), "", nullptr));
  v.push_back(verb("topic hz", "the rate of a topic and the statistics of its period (like ros2 topic hz)", "TOPIC [options]",
               plus(plus(join_as("recorder"), typed),
                    {value("window", "N", "statistics over the last N periods"),
                     value("duration", "S", "stop after S seconds"),
                     value("times", "FILE", "write each reception time to FILE"), overwrite(), flag("json", "print JSON")}),
               "", nullptr));
  v.push_back(verb("topic pub", "write samples to a topic, from YAML or JSON (like ros2 topic pub)",
               "TOPIC VALUE [options] (VALUE: YAML or JSON of the members, e.g. '{dof: 6, tau: [1, 2]}')",
               plus(plus(join_as("replayer"), typed),
                    {value("type", "TYPE", "the topic's type (a DDS or short name; default: the type its endpoints have)"),
                     value("file", "FILE", "the value from FILE instead of VALUE"),
                     value("count", "K", "write K samples (default 1)"), value("rate", "HZ", "samples per second (default 10)"),
                     value("wait-for-readers", "N", "wait until N readers matched before the first sample (default 1)"),
                     flag("stamp", "stamp.cycle counts up from the value's, one per sample")}),
               "Members left out are zero; the value is checked against the type's IDL text (range, bounds, names).",
               nullptr));
  v.push_back(verb("describe", "every registered component type's ports and parameters (default: of every installed plugin)",
               "[TYPE] [options]",
               {repeated("plugin", "LIB", "only this plugin's component types (default: every plugin in the plugin directories)"),
                flag("json", "print JSON"),
                flag("markdown", "print Markdown tables (the README's)")},
               "Read from the plugins' manifests: no plugin is loaded.", runDescribeCommand));
  v.push_back(verb("list-controllers", "every switch group's controllers and their state (like ros2 control list_controllers)",
               "--deployment FILE.xml [options]",
               plus({value("deployment", "FILE.xml", "the running deployment's file (its switch groups)")},
                    plus(join, {flag("json", "print JSON"), internal(flag("list", "given by singularis switch --list"))})),
               "", [](int argc, char** argv) { return runListControllers(argc, argv, 2); }));
  v.push_back(verb("param", "the parameters of a running deployment's components (like ros2 param get)", "get [TARGET] [options]",
               {}, "sub-verbs: get (singularis param get --help)", runParamCommand, {"get"}));
  v.push_back(verb("param get", "a component's parameters, or one, with their values in the running deployment",
               "COMPONENT[.PARAM] --deployment FILE.xml|NAME [options]",
               plus({value("deployment", "FILE.xml|NAME", "the deployment (its components' parameters and values)")},
                    plus(join, {flag("json", "print JSON")})),
               "Values are those the deployment runs with: its file, the deployment-wide parameters and each "
               "parameter's default, as validated; the running deployment's status topic confirms the component "
               "is running (and its state). Exit status: 1 when the component is not running within --wait.",
               nullptr));
  v.push_back(verb("bridge", "serve the DDS topics live to Foxglove (WebSocket) until Ctrl-C", "[options]",
               {value("port", "N", "TCP port (default 8765; 0: any free port)"),
                value("address", "IP", "address to listen on (default 127.0.0.1)"), topics(),
                flag("all", "every topic (default: the deployment's, else every topic)"), domain(),
                value("deployment", "FILE.xml", "serve this deployment's topics"),
                repeated("plugin", "LIB", "a plugin whose types join the catalog"), keystore(), identity("recorder"),
                value("queue", "N", "messages queued per client before they are dropped"),
                flag("reliable", "reliable readers (start the deployment with deploy --extra-readers 1)"),
                value("log-time", "receive|sim", "frame times: reception, or simulated time (the time capability; "
                                                 "default for a lockstep --deployment)"),
                value("urdf", "FILE", "the robot for /robot_description, /joint_states, /tf (default: the deployment's)"),
                value("recording", "FILE.mcap", "a recording the web view replays (served at /recording.mcap)"),
                flag("read-only", "no clientPublish: clients cannot ask for a switch"),
                value("idle-timeout", "S", "close a client silent this long (pinged at half; default 30)"),
                value("handshake-timeout", "S", "drop a connection without a complete request after S (default 5)"),
                value("max-clients", "N", "connections at once (default 64)"),
                value("max-per-address", "N", "connections from one IP address (default 8)"),
                flag("quiet", "print nothing but errors"),
                internal(value("ready-file", "FILE", "written with the port once the bridge listens"))},
               "Serves the web view at http://ADDRESS:PORT/. Limits: a client silent for --idle-timeout is closed, a "
               "connection must complete its request within --handshake-timeout of its accept, at most "
               "--max-per-address connections per address and --max-clients in all (more get 503).",
               runBridgeCommand));
  v.push_back(verb("info", "what a recording holds (like ros2 bag info)", "FILE.mcap [options]",
               {flag("json", "print JSON")}, "Exit status: 0 a complete file, 1 a truncated one, 2 not a recording.",
               runInfoCommand));
  v.push_back(verb("completion", "print a bash completion script", "bash",
               {internal(domain())},
               "Install: singularis completion bash > /etc/bash_completion.d/singularis (or source it). It completes "
               "verbs, options, choices, files, and the names of topics (of the domain: --domain on the line, or "
               "$SINGULARIS_DOMAIN_ID), controllers, scenarios and shipped deployments.",
               runCompletionCommand));
  return v;
}

}  // namespace

const std::vector<VerbSpec>& verbSpecs() {
  static const std::vector<VerbSpec> verbs = makeVerbs();
  return verbs;
}

const VerbSpec* findVerb(const std::string& name) {
  for (const VerbSpec& v : verbSpecs())
    if (v.name == name) return &v;
  return nullptr;
}

const VerbSpec& verbSpec(const std::string& name) {
  if (const VerbSpec* v = findVerb(name)) return *v;
  throw std::logic_error("verb '" + name + "' is not in the verb table (verbs.cpp)");
}

std::string verbNames() {
  std::string out;
  for (const VerbSpec& v : verbSpecs())
    if (!v.isSubverb()) out += (out.empty() ? "" : ", ") + v.name;
  return out;
}

}  // namespace singularis::cli
