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

OptionSpec domain() { return value("domain", "N", "DDS domain id, an integer in [0, 232] (default: the deployment's, else 0)"); }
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
      value("friction-compensation", "on|off", "the controller's friction compensation (default on)"),
      value("velocity", "estimated|difference|exact", "what the controller sees as qd (default estimated)"),
      value("encoder-counts", "N", "encoder counts per joint revolution (0: no quantisation)"),
      value("noise", "COUNTS", "encoder noise, standard deviation in counts"),
      value("seed", "N", "seed of the noise"),
      value("payload", "KG", "a payload at the flange, kg >= 0"),
      value("s0-scale", "F", "scale the singular-region threshold s0 by F > 0"),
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
                value("csv", "FILE", "the output: t,q1..q6,qd1..qd6 at every step (required)")},
               "", runPlantCommand));
  std::vector<OptionSpec> sim = {
      value("scenario", "NAME|FILE", "one run: a shipped scenario or a scenario file"),
      value("controller", "NAME", "one run: the control law"),
      value("csv", "FILE", "one run: the trajectory as CSV"),
      value("json", "FILE", "the metrics as JSON"),
      flag("compare", "every scenario against every controller (or those of --scenarios/--controllers)"),
      value("scenarios", "A,B", "--compare: these scenarios"),
      value("controllers", "X,Y", "--compare: these controllers"),
      value("markdown", "FILE", "--compare: the table as Markdown"),
  };
  for (OptionSpec& o : conditions()) sim.push_back(o);
  v.push_back(verb("sim", "a scenario against the plant, direct calls (no DDS)",
               "--scenario NAME --controller NAME [options] | --compare [options]", sim, "", runSimCommand));
  v.push_back(verb("validate", "check a deployment file as a whole; nothing is started or loaded", "FILE.xml [options]",
               {domain()}, "Exit status: 0 valid, 2 not valid (every problem printed with file:line:column).",
               runValidateCommand));
  v.push_back(verb("security", "make or check the keystore of a secure deployment", "init|check FILE.xml [options]",
               {value("keystore", "DIR", "the keystore (default: the deployment's <security keystore>)"),
                value("days", "N", "init: validity of the certificates and permissions, days (default 3650)"),
                flag("force", "init: replace an existing keystore")},
               "init makes a CA, one identity per process and per tool, governance and permissions derived from "
               "the deployment (idempotent; refuses to overwrite without --force); check verifies them against it.",
               runSecurityCommand));
  v.push_back(verb("deploy", "run a deployment: every process, or one", "FILE.xml [options]",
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
                flag("quiet", "no progress and no report table"),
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
                flag("quiet", "no start message and no progress line"), keystore(), identity("tool/recorder"),
                internal(value("ready-file", "FILE", "written once every reader exists"))},
               "", runRecordCommand));
  v.push_back(verb("replay", "republish a recording on DDS", "FILE.mcap [options]",
               {topics(), domain(), value("rate", "R", "speed factor (2: twice as fast)"),
                flag("fast", "as fast as the readers take it"), flag("quiet", "no progress line"),
                value("wait-readers", "N", "wait for N readers before the first sample"),
                value("wait-timeout", "S", "how long to wait for them"), keystore(), identity("tool/replayer")},
               "", runReplayCommand));
  v.push_back(verb("analyze", "the metrics (JSON) and the CSV of a recorded run", "FILE.mcap [options]",
               {value("json", "OUT", "the metrics as JSON"), value("csv", "OUT", "the run as CSV"),
                value("scenario", "NAME|FILE", "the scenario (default: the file's metadata)"),
                value("controller", "NAME", "the controller's name for the report (default: from the commands)"),
                value("truth-topic", "TOPIC", "the true joint state (default joint_state_truth)"),
                value("command-topic", "TOPIC", "the torque commands (default torque)"),
                value("reference-topic", "TOPIC", "the task reference (default task_reference)"),
                value("regions-topic", "TOPIC", "the region state (default region_state)")},
               "", runAnalyzeCommand));
  v.push_back(verb("topic", "the topics of a domain: list them, print the samples of one, measure its rate",
               "list|echo|hz [TOPIC] [options]", {},
               "sub-verbs: list, echo, hz (singularis topic SUB-VERB --help)", runTopicCommand, {"list", "echo", "hz"}));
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
  const std::vector<OptionSpec> typed = {
      value("deployment", "FILE.xml", "the deployment whose plugins know the topic's type"),
      repeated("plugin", "LIB", "a plugin whose types join the catalog")};
  v.push_back(verb("topic echo", "the samples of a topic, decoded, as JSON lines (like ros2 topic echo)", "TOPIC [options]",
               plus(plus(join_as("recorder"), typed), {value("count", "K", "stop after K samples")}), "", nullptr));
  v.push_back(verb("topic hz", "the rate of a topic and the statistics of its period (like ros2 topic hz)", "TOPIC [options]",
               plus(plus(join_as("recorder"), typed),
                    {value("window", "N", "statistics over the last N periods"),
                     value("duration", "S", "stop after S seconds"),
                     value("times", "FILE", "write each reception time to FILE"), flag("json", "print JSON")}),
               "", nullptr));
  v.push_back(verb("describe", "every registered component type's ports and parameters", "[TYPE] [options]",
               {repeated("plugin", "LIB", "a plugin whose component types join"), flag("json", "print JSON"),
                flag("markdown", "print Markdown tables (the README's)")},
               "", runDescribeCommand));
  v.push_back(verb("list-controllers", "every switch group's controllers and their state (like ros2 control list_controllers)",
               "--deployment FILE.xml [options]",
               plus({value("deployment", "FILE.xml", "the running deployment's file (its switch groups)")},
                    plus(join, {flag("json", "print JSON"), internal(flag("list", "given by singularis switch --list"))})),
               "", [](int argc, char** argv) { return runListControllers(argc, argv, 2); }));
  v.push_back(verb("bridge", "serve the DDS topics live to Foxglove (WebSocket) until Ctrl-C", "[options]",
               {value("port", "N", "TCP port (default 8765; 0: any free port)"),
                value("address", "IP", "address to listen on (default 127.0.0.1)"), topics(),
                flag("all", "every topic (default: the deployment's, else every topic)"), domain(),
                value("deployment", "FILE.xml", "serve this deployment's topics"),
                repeated("plugin", "LIB", "a plugin whose types join the catalog"), keystore(), identity("recorder"),
                value("queue", "N", "messages queued per client before they are dropped"),
                flag("reliable", "reliable readers (start the deployment with deploy --extra-readers 1)"),
                flag("quiet", "print nothing but errors"),
                internal(value("ready-file", "FILE", "written with the port once the bridge listens"))},
               "", runBridgeCommand));
  v.push_back(verb("info", "what a recording holds (like ros2 bag info)", "FILE.mcap [options]",
               {flag("json", "print JSON")}, "Exit status: 0 a complete file, 1 a truncated one, 2 not a recording.",
               runInfoCommand));
  v.push_back(verb("completion", "print a bash completion script", "bash",
               {}, "Install: singularis completion bash > /etc/bash_completion.d/singularis (or source it).",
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
